"""The Reynolds equation on one rotor position: from surfaces to the pressure field and its loads.

Module map (each imports only those above it):

- ``grid``          the uniform (θ, z) grid, its faces and quadrature weights
- ``fluid``         the lubricant (viscosity)
- ``film``          curved-film coefficients C0, C1, C2 in their stable form, and the classical limit
- ``factor``        direct solves on a film set, reusing one factorization across nearby sets (bordered)
- ``cavitation``    one strategy per cavitation model (solve, warm start, default grid, linearized treatment)
  and the registry from the ``[model] cavitation`` name to it
- ``options``       model options: film and cavitation model, boundary pressures, tolerances
- ``problem``       :class:`FilmProblem` (built once per case) and what is derived from it once: the stencil
  pattern, the stator surfaces, the cavitation strategy
- ``assembly``      the 5-point finite-volume operator (COO → CSC), periodic in θ, for a (problem, state)
- ``pressure``      :func:`solve_pressure` (problem, state, speed) → :class:`PressureSolution`
- ``quadrature``    force integration, smooth across the rupture line, with its exact gradient
- ``loads``         film force, friction, side flow, extremes of one solution
- ``linearization`` the linearized Reynolds problems: ∂f/∂q and ∂f/∂q̇ against the kept factorization

Frames, signs and formulas: ``docs/conventions.md``.
"""

"""The rotor in its film: static equilibrium, the eight dynamic coefficients, stability.

Module map:

- ``equilibrium``  Newton on f(q) + W = 0 with the linearized film stiffness as the Jacobian
- ``coefficients`` K and C by the linearized Reynolds equation or the paper's least-squares perturbation
- ``stability``    Lund's rigid-rotor threshold, k_xx − k_xy
- ``sweep_table`` :class:`SweepTable`, the results against a swept parameter (speed, preload, wear)
- ``analytic``     closed-form references (short and long bearing) used for starts and tests
- ``galerkin_film`` a fast approximate film (one axial Galerkin term, batched): the general surrogate's base
"""

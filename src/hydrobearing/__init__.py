"""hydrobearing: hydrodynamic journal bearings.

Layers (each imports only those above it; the physics core never imports the ML layers):

- core: ``errors``, ``_checks``, ``geometry`` (surfaces), ``reynolds`` (the film equation on one position),
  ``dynamics`` (equilibrium, coefficients, stability), ``case`` (case files and results)
- ``studies`` (sweeps, the paper's studies); presentation: ``plots``, ``export``
- data: ``datasets`` (designs, parallel runner, Parquet store)
- learning: ``surrogates`` (PyTorch network, polynomial chaos), ``tracking`` (MLflow)
- ``uq`` (Monte Carlo, Sobol); ``commands`` (the command line and the main job)

Frames, signs and formulas: docs/conventions.md.
"""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["__version__", "run_case"]


def run_case(case):
    """Run a case (a dict or a TOML path) and return its JSON-ready result dict (see ``hydrobearing.case``)."""
    from .case import run_case as _run_case

    return _run_case(case)

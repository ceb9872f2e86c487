"""Uncertainty quantification: Monte Carlo and Sobol sensitivity through a surrogate or the solver.

Modules (each imports only those above it):

- ``spec``: the study TOML -> :class:`UQSpec` (distributions, correlation, sampling, evaluator, thresholds)
- ``sampling``: random / LHS / Sobol' points, Gaussian copula, inverse-CDF marginals
- ``evaluators``: :class:`SurrogateEvaluator` (training-box check), :class:`SolverEvaluator` (pool / Dask)
- ``montecarlo``: statistics with CLT intervals, Wilson intervals for probabilities, running statistics
- ``thresholds``: min-film, k_xx − k_xy and whirl-instability events
- ``sobol``: Saltelli/Jansen Monte Carlo indices, indices from PCE coefficients
- ``export``: coefficients per speed for ROSS's ``ST_BearingElement``
- ``rotor_spec``, ``rotor``: the ``[rotor]`` table — every sample's bearings in a ROSS rotor (docs/rotor.md)
- ``plots``: convergence, histograms, Sobol bars (PNG)
- ``study``: :func:`run_uq`, :func:`write_report`, :func:`compare_evaluators`, :func:`compare_with_solver`

Typical use::

    from hydrobearing import uq
    result = uq.run_uq(uq.load_spec("uq/paper-comparison.toml"), outdir="report/uq")
    result.statistics_table()
"""

from __future__ import annotations

from .evaluators import Evaluation, SolverEvaluator, SurrogateEvaluator, make_evaluator
from .export import RossExport, load_ross_export, ross_export, save_ross_export, st_bearing_element
from .montecarlo import OutputStatistics, Probability, output_statistics, running_statistics
from .sampling import sample_inputs
from .sobol import SobolIndices, pce_fit_indices, pce_indices, saltelli_indices
from .spec import UQSpec, load_spec, spec_from_dict
from .study import (
    Comparison,
    UQResult,
    compare_evaluators,
    compare_with_solver,
    log_study,
    run_uq,
    tolerances_from_metrics,
    write_report,
)

__all__ = [
    "Comparison",
    "Evaluation",
    "OutputStatistics",
    "Probability",
    "RossExport",
    "SobolIndices",
    "SolverEvaluator",
    "SurrogateEvaluator",
    "UQResult",
    "UQSpec",
    "compare_evaluators",
    "compare_with_solver",
    "load_ross_export",
    "load_spec",
    "log_study",
    "make_evaluator",
    "output_statistics",
    "pce_fit_indices",
    "pce_indices",
    "ross_export",
    "run_uq",
    "running_statistics",
    "saltelli_indices",
    "sample_inputs",
    "save_ross_export",
    "spec_from_dict",
    "st_bearing_element",
    "tolerances_from_metrics",
    "write_report",
]

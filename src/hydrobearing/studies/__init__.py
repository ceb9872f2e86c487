"""Studies built on solved cases: speed sweeps, the stability threshold, the seed paper's section 7.

Module map:

- ``sweep``  :class:`SweepTable`, :func:`speed_sweep`, :func:`threshold_speed`, the paper's studies
"""

from .sweep import SweepTable, paper_studies, speed_sweep, threshold_speed

__all__ = ["SweepTable", "paper_studies", "speed_sweep", "threshold_speed"]

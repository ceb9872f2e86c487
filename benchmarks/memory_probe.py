"""Peak memory of one case solve (equilibrium, K and C) per grid node: the figure behind
``hydrobearing.runtime.memory.BYTES_PER_GRID_NODE``.

    PYTHONPATH=src python benchmarks/memory_probe.py 512 128 gumbel

One grid per process (peak RSS only grows): prints n_theta, n_z, model, nodes, peak growth (bytes) over the
interpreter with the solver imported, and bytes per node.
"""

from __future__ import annotations

import resource
import sys

from hydrobearing.case import solve_case


def main() -> None:
    n_theta, n_z, cavitation = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    solve_case(
        {
            "bearing": {"stator_radius": 0.015, "clearance": 90e-6, "length": 0.02},
            "fluid": {"viscosity": 0.05},
            "operation": {"speed": 261.8, "load": 100.0},
            "grid": {"n_theta": n_theta, "n_z": n_z},
            "model": {"cavitation": cavitation},
        }
    )
    grown = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) * 1024  # KiB on Linux
    nodes = n_theta * n_z
    print(n_theta, n_z, cavitation, nodes, grown, round(grown / nodes))


if __name__ == "__main__":
    main()

"""Grid convergence of the general surrogate's training data: K, C, ε, φ at 64×16 … 256×64 on corner points.

For one point per corner type of ``datasets/general.toml`` (heavy and light load, short and long, plain,
preloaded, worn), solves equilibrium, K and C with Reynolds cavitation and the curved film on each grid and
prints each K and C term's error against the largest entry of its matrix, and the ε and φ differences, relative
to the finest grid, with the wall time per sample (state the machine load with the table).

    python benchmarks/grid_general.py
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from hydrobearing.case import run_case

GRIDS = [(64, 16), (96, 24), (128, 32), (256, 64)]
# (S, L/D, m, d0/F, gamma deg, F/R)
POINTS = [
    (0.03, 0.25, 0.0, 0.0, 0.0, 1e-3),
    (3.0, 1.0, 0.0, 0.0, 0.0, 1e-3),
    (0.3, 0.5, 0.5, 0.3, 20.0, 2e-3),
    (0.05, 1.0, 0.7, 0.5, -30.0, 5e-4),
    (2.0, 0.25, 0.7, 0.5, 30.0, 2.5e-3),
]


def case(s, ld, m, d0f, gamma, fr, n_theta, n_z, radius=0.05, viscosity=0.05, speed=300.0):
    clearance, length = fr * radius, 2 * ld * radius
    load = viscosity * speed * length * radius**3 / (math.pi * s * clearance**2)
    return {
        "bearing": {
            "geometry": "elliptical",
            "stator_radius": radius,
            "clearance": clearance,
            "length": length,
            "preload": m,
            "wear_depth": d0f * clearance,
            "wear_angle_deg": gamma,
        },
        "fluid": {"viscosity": viscosity},
        "operation": {"speed": speed, "load": load},
        "grid": {"n_theta": n_theta, "n_z": n_z},
        "model": {"cavitation": "reynolds", "film": "curved"},
    }


def main() -> None:
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()}")
    print("S, L/D, m, d0/F, gamma, F/R                grid      wall s   eps     d eps    d phi   K err   C err")
    for point in POINTS:
        results = {}
        for grid in GRIDS:
            start = time.perf_counter()
            results[grid] = (run_case(case(*point, *grid)), time.perf_counter() - start)
        ref = results[GRIDS[-1]][0]
        k0, c0 = np.array(ref["stiffness"]), np.array(ref["damping"])
        for grid, (r, seconds) in results.items():
            k, c = np.array(r["stiffness"]), np.array(r["damping"])
            print(
                f"{point!s:<42} {grid[0]:>3}x{grid[1]:<3} {seconds:7.2f}  {r['eccentricity_ratio']:.4f} "
                f"{r['eccentricity_ratio'] - ref['eccentricity_ratio']:+.4f} "
                f"{r['attitude_angle_deg'] - ref['attitude_angle_deg']:+.3f}° "
                f"{100 * np.abs(k - k0).max() / np.abs(k0).max():6.2f} % "
                f"{100 * np.abs(c - c0).max() / np.abs(c0).max():6.2f} %"
            )


if __name__ == "__main__":
    main()

"""Rotor level against independent references: beam theory, Lund's rigid-rotor threshold, statics.

- A uniform shaft on near-rigid supports: pinned-pinned Euler–Bernoulli and Timoshenko frequencies.
- A Jeffcott rotor (near-massless, near-rigid shaft, central disk) on two hydrodynamic bearings: ROSS's
  threshold (smallest log decrement through zero) against Lund's (dynamics/stability.py, through
  studies/sweep.py threshold_speed); with a flexible shaft the threshold drops.
- The weight share against the lever rule by hand.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("ross", reason="ross-rotordynamics (the 'rotor' extra) is not installed")

from hydrobearing.case import load_case
from hydrobearing.dynamics.stability import GRAVITY
from hydrobearing.rotor import analyze_rotor, rotor_from_dict, weight_share
from hydrobearing.rotor.bearings import fixed_coefficients
from hydrobearing.rotor.modal import modes_at
from hydrobearing.rotor.model import build_rotor
from hydrobearing.studies.sweep import speed_sweep, threshold_speed

STEEL = {"density": 7850.0, "youngs_modulus": 2.05e11, "poisson_ratio": 0.29}
#: Support stiffness for "rigid" pins, N/m: 1e6 times the shaft's midspan stiffness 48 EI / L³, so the
#: support flexibility shifts the frequencies by ~1e-6 relative.
RIGID = 1e13


def _uniform(length: float, diameter: float, n_elements: int) -> dict:
    el = {"length": length / n_elements, "outer_diameter": diameter}
    return {
        "shaft": {"material": STEEL, "elements": [el] * n_elements},
        "bearings": [{"node": 0, "kxx": RIGID, "kyy": RIGID}, {"node": n_elements, "kxx": RIGID, "kyy": RIGID}],
        "analysis": {"speeds": [1.0, 2.0], "modes": 6},
    }


def _pinned_frequencies(spec, speed: float = 0.0) -> np.ndarray:
    tables = [fixed_coefficients(b.stiffness, b.damping, spec.analysis.speeds) for b in spec.bearings]
    modes = modes_at(build_rotor(spec, tables), speed, spec.analysis.modes)
    # x and y modes are degenerate pairs at zero speed: one value per pair.
    return modes.damped[::2]


def _euler_bernoulli(n: int, length: float, diameter: float) -> float:
    area, inertia = math.pi * diameter**2 / 4, math.pi * diameter**4 / 64
    return (n * math.pi / length) ** 2 * math.sqrt(STEEL["youngs_modulus"] * inertia / (STEEL["density"] * area))


def _timoshenko(n: int, length: float, diameter: float) -> float:
    """Pinned-pinned Timoshenko beam (shear and rotary inertia): the lower root of
    (ρ² I / κG) ω⁴ − (ρA + ρI α² (1 + E/κG)) ω² + EI α⁴ = 0, α = nπ/L; κ = 6(1+ν)/(7+6ν) (Cowper, solid
    circle, what ROSS's ShaftElement uses by default)."""
    rho, e, nu = STEEL["density"], STEEL["youngs_modulus"], STEEL["poisson_ratio"]
    g = e / (2 * (1 + nu))
    kappa = 6 * (1 + nu) / (7 + 6 * nu)
    area, inertia = math.pi * diameter**2 / 4, math.pi * diameter**4 / 64
    a = n * math.pi / length
    c4 = rho**2 * inertia / (kappa * g)
    c2 = rho * area + rho * inertia * a**2 * (1 + e / (kappa * g))
    c0 = e * inertia * a**4
    return math.sqrt((c2 - math.sqrt(c2**2 - 4 * c4 * c0)) / (2 * c4))


#: The Timoshenko elements converge at second order or faster (error ratio 4.1–6.5 from 12 to 24 elements,
#: measured): require at least 3.5 ...
MIN_ERROR_RATIO = 3.5
#: ... and the Richardson extrapolation (4 f_24 − f_12) / 3 within 2e-4 of the closed form (measured ≤ 1e-4:
#: the higher-order remainder).
RICHARDSON_TOL = 2e-4
SHAFTS = {"slender": (1.0, 0.025), "stocky": (0.5, 0.1)}  # L, d in m: L/d = 40 and 5


@pytest.mark.parametrize("shaft", list(SHAFTS))
def test_uniform_shaft_converges_to_timoshenko(shaft):
    length, diameter = SHAFTS[shaft]
    coarse, fine = (_pinned_frequencies(rotor_from_dict(_uniform(length, diameter, n))) for n in (12, 24))
    for n in (1, 2, 3):
        ti, eb = _timoshenko(n, length, diameter), _euler_bernoulli(n, length, diameter)
        e_coarse, e_fine = (coarse[n - 1] - ti) / ti, (fine[n - 1] - ti) / ti
        assert e_coarse > e_fine > 0  # FE frequencies converge from above
        assert e_coarse / e_fine > MIN_ERROR_RATIO
        assert abs((4 * fine[n - 1] - coarse[n - 1]) / 3 - ti) / ti < RICHARDSON_TOL
        # Euler–Bernoulli (no shear, no rotary inertia) is above Timoshenko by O((nπ r_g / L)²), r_g = d / 4.
        correction = (n * math.pi * diameter / 4 / length) ** 2
        assert correction / 3 < (eb - fine[n - 1]) / eb < 3 * correction
    eb1, eb3 = _euler_bernoulli(1, length, diameter), _euler_bernoulli(3, length, diameter)
    if shaft == "slender":
        assert (eb1 - fine[0]) / eb1 < 1e-3  # Euler–Bernoulli is good to 0.1 % on mode 1 at L/d = 40
    else:
        assert (eb3 - fine[2]) / eb3 > 0.2  # ... and 25 % high on mode 3 at L/d = 5


def test_weight_share_is_the_lever_rule():
    """Shaft elements 0.1, 0.2, 0.3 m (d = 40 mm), bearings at nodes 0 and 2 (x = 0, 0.3 m), disks of 5 kg at
    node 1 (x = 0.1) and 3 kg overhung at node 3 (x = 0.6). Hand: each element's weight at its middle."""
    lengths, d = [0.1, 0.2, 0.3], 0.04
    data = {
        "shaft": {"material": STEEL, "elements": [{"length": x, "outer_diameter": d} for x in lengths]},
        "disks": [
            {"node": 1, "mass": 5.0, "polar_inertia": 0.01, "diametral_inertia": 0.005},
            {"node": 3, "mass": 3.0, "polar_inertia": 0.01, "diametral_inertia": 0.005},
        ],
        "bearings": [{"node": 0, "kxx": 1e8}, {"node": 2, "kxx": 1e8}],
        "analysis": {"speeds": [10.0, 20.0]},
    }
    spec = rotor_from_dict(data)
    rho_a = STEEL["density"] * math.pi * d**2 / 4
    masses = [(rho_a * 0.1, 0.05), (rho_a * 0.2, 0.2), (rho_a * 0.3, 0.45), (5.0, 0.1), (3.0, 0.6)]
    total = sum(m for m, _ in masses) * GRAVITY
    right = sum(m * x for m, x in masses) * GRAVITY / 0.3  # moments about the left bearing
    left = total - right
    shares = weight_share(spec)
    np.testing.assert_allclose(shares, [left, right], rtol=1e-9)
    assert shares.sum() == pytest.approx(total, rel=1e-12)


# --- Jeffcott rotor on two hydrodynamic bearings -------------------------------------------------------
JEFFCOTT_CASE = {
    "bearing": {"geometry": "cylindrical", "stator_radius": 0.015, "clearance": 9e-5, "length": 0.02},
    "fluid": {"viscosity": 0.05449},
    "operation": {"speed": 300.0},
    "grid": {"n_theta": 48, "n_z": 8},  # coarse: both methods see the same coefficients
}
MASS_PER_BEARING = 6.0  # kg: the disk is 2 m
SPEEDS = [float(s) for s in np.linspace(650.0, 1050.0, 17)]  # Lund: onset near 860 rad/s


def _jeffcott(tmp_path: Path, youngs_modulus: float, density: float, diameter: float) -> dict:
    case = tmp_path / "bearing.toml"
    lines = []
    for table, values in JEFFCOTT_CASE.items():
        lines.append(f"[{table}]")
        lines += [f"{k} = {v!r}" if not isinstance(v, str) else f'{k} = "{v}"' for k, v in values.items()]
    case.write_text("\n".join(lines) + "\n")
    el = {"length": 0.1, "outer_diameter": diameter}
    return {
        "shaft": {
            "material": {"density": density, "youngs_modulus": youngs_modulus, "poisson_ratio": 0.29},
            "elements": [el] * 4,
        },
        # Small disk inertias keep the conical modes far above the cylindrical one (Lund's is the latter).
        "disks": [{"node": 2, "mass": 2 * MASS_PER_BEARING, "polar_inertia": 1e-4, "diametral_inertia": 1e-4}],
        "bearings": [{"node": 0, "case": str(case)}, {"node": 4, "case": str(case)}],
        "analysis": {"speeds": SPEEDS, "modes": 4},
    }


@pytest.fixture(scope="module")
def lund_threshold():
    case = load_case({**JEFFCOTT_CASE, "operation": {"speed": 300.0, "load": MASS_PER_BEARING * GRAVITY}})
    table = speed_sweep(case, SPEEDS)
    return threshold_speed(table, rotor_mass=MASS_PER_BEARING)


#: ROSS interpolates the log decrement linearly between analysis speeds, Lund's threshold interpolates
#: 1 / m_crit linearly: on a 25 rad/s grid the two differ by the curvature of those curves, measured 0.1 %.
THRESHOLD_TOL = 0.005


def test_rigid_jeffcott_threshold_matches_lund(tmp_path, lund_threshold):
    # Shaft mass 0.3 g against a 12 kg disk; shaft stiffness 1e5 times the bearings'.
    spec = rotor_from_dict(_jeffcott(tmp_path, 2e16, 1.0, 0.06))
    result = analyze_rotor(spec)
    shares = [b.weight_share for b in result.bearings]
    np.testing.assert_allclose(shares, MASS_PER_BEARING * GRAVITY, rtol=1e-4)
    assert lund_threshold is not None
    found = result.verdict.threshold
    print(f"Lund threshold {lund_threshold:.3f} rad/s, ROSS {found:.3f} rad/s")
    assert found is not None
    assert abs(found - lund_threshold) / lund_threshold < THRESHOLD_TOL


def test_flexible_shaft_lowers_the_threshold(tmp_path, lund_threshold):
    """A steel shaft of 30 mm (k ≈ 48 EI / L³ ≈ 6e6 N/m, the order of the film's K) in series with the film
    softens the support the disk sees and lowers the whirl frequency at onset: the threshold drops."""
    spec = rotor_from_dict(_jeffcott(tmp_path, 2.05e11, 1.0, 0.03))
    verdict = analyze_rotor(spec).verdict
    print(f"rigid-rotor (Lund) threshold {lund_threshold:.2f} rad/s; flexible shaft: {verdict.stability}")
    if verdict.threshold is None:
        assert verdict.stability.startswith("unstable at the lowest analysis speed")
    else:
        assert verdict.threshold < 0.9 * lund_threshold

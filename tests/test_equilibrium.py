"""Static equilibrium: the film force balances the load for every bore, both cavitation models; the short-
bearing (Ocvirk) limit; invariance under a rotated load; the load-capacity error; the stable JSON names."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from hydrobearing.case import load_case, run_case, solve_case
from hydrobearing.dynamics import analytic
from hydrobearing.dynamics.equilibrium import MIN_FILM_FRACTION, find_equilibrium
from hydrobearing.errors import LoadCapacityError
from hydrobearing.reynolds.loads import film_force
from hydrobearing.studies.sweep import ELLIPTICAL_OPERATION, WORN_OPERATION, paper_case

#: Newton's target. The issue asks for |f + W| / W <= 1e-8; the default tolerance is 1e-10.
RESIDUAL_GOAL = 1e-8
#: Pressure solves from a cold start on the paper's cases (the issue's goal; a count, not a timing).
MAX_PRESSURE_SOLVES = 15
#: Ocvirk limit at L/D = 1/16: epsilon and phi within 1 % (issue 3). Measured 0.3 % (ε) and 0.01 % (φ) on
#: 256 × 32: the remaining gap is the finite L/D itself (it falls with L/D, next test).
OCVIRK_TOL = 0.01
#: A rotation of the load by a whole number of grid steps maps the discrete problem onto itself, so the
#: equilibrium rotates with it to the Newton tolerance (1e-10 W of force is ~1e-10 F of position).
ROTATION_TOL = 1e-7

CAVITATION = ("gumbel", "reynolds")


def friswell_case(slenderness: float = 0.3, *, cavitation: str = "gumbel", grid=(256, 32), film="classical"):
    """Friswell et al. ex. 5.5.1 (R = 0.05 m, c = 0.1 mm, μ = 0.1 Pa·s, 1500 rpm) at a given L/D, with the load
    scaled by L³ so that the short-bearing eccentricity stays the book's ε = 0.2663."""
    radius, clearance = 0.05, 1e-4
    length = slenderness * 2 * (radius - clearance)
    load = 525.0 * (length / 0.03) ** 3
    return {
        "bearing": {"geometry": "cylindrical", "stator_radius": radius, "clearance": clearance, "length": length},
        "fluid": {"viscosity": 0.1},
        "operation": {"speed": 1500 * math.pi / 30, "load": load},
        "grid": {"n_theta": grid[0], "n_z": grid[1]},
        "model": {"film": film, "cavitation": cavitation},
    }


def ocvirk_errors(slenderness: float, cavitation: str = "gumbel") -> tuple[float, float]:
    data = friswell_case(slenderness, cavitation=cavitation)
    d = run_case(data)
    b = data["bearing"]
    ref = analytic.short_bearing_equilibrium(
        data["operation"]["load"],
        b["stator_radius"] - b["clearance"],
        b["clearance"],
        b["length"],
        data["fluid"]["viscosity"],
        data["operation"]["speed"],
    )
    eps_err = abs(d["eccentricity_ratio"] / ref["eccentricity_ratio"] - 1)
    phi_err = abs(math.radians(d["attitude_angle_deg"]) / ref["attitude_angle"] - 1)
    return eps_err, phi_err


def test_friswell_short_bearing_reference_values():
    """The closed form reproduces the book's ε = 0.2663, φ = 70.6° at L/D = 0.3 (the reference used below)."""
    ref = analytic.short_bearing_equilibrium(525.0, 0.0499, 1e-4, 0.03, 0.1, 1500 * math.pi / 30)
    assert ref["eccentricity_ratio"] == pytest.approx(0.2663, abs=5e-4)  # the book prints 4 digits
    assert math.degrees(ref["attitude_angle"]) == pytest.approx(70.6, abs=0.05)


@pytest.mark.parametrize("cavitation", CAVITATION)
def test_ocvirk_limit_equilibrium(cavitation):
    """At L/D = 1/16 ε and φ are within 1 % of Ocvirk's, with the thin-film model and either cavitation
    (at this L/D the cavitated half-turn of the short-bearing solution is nearly exact for Reynolds too)."""
    eps_err, phi_err = ocvirk_errors(1 / 16, cavitation)
    assert eps_err < OCVIRK_TOL
    assert phi_err < OCVIRK_TOL


def test_ocvirk_error_falls_with_slenderness():
    """The finite-length correction is O((L/D)²): the ε error shrinks from L/D = 0.3 to 1/8 to 1/16."""
    errors = [ocvirk_errors(s)[0] for s in (0.3, 1 / 8, 1 / 16)]
    assert errors[0] > errors[1] > errors[2]
    assert errors[0] > 0.02  # at L/D = 0.3 the finite bearing differs by several percent (docs/conventions.md)


def _paper_cases():
    return {
        "cylindrical": dict(geometry="cylindrical"),
        "elliptical": dict(geometry="elliptical", preload=0.4, **ELLIPTICAL_OPERATION),
        "worn": dict(geometry="worn", wear_depth=50e-6, **WORN_OPERATION),
    }


@pytest.mark.parametrize("cavitation", CAVITATION)
@pytest.mark.parametrize("name", ["cylindrical", "elliptical", "worn"])
def test_equilibrium_balances_load(name, cavitation):
    kw = dict(_paper_cases()[name])
    case = paper_case(kw.pop("geometry"), cavitation=cavitation, **kw)
    eq = find_equilibrium(case.problem, case.speed, case.load)
    assert eq.converged, eq.message
    assert eq.residual <= RESIDUAL_GOAL
    force = film_force(eq.solution)
    # Independent of the reported residual: recompute the balance from the stored pressure field.
    assert np.linalg.norm(force - np.array([0.0, case.load])) / case.load <= RESIDUAL_GOAL
    assert eq.solution.film_thickness.min() > MIN_FILM_FRACTION * case.bearing.clearance
    assert eq.pressure_solves <= MAX_PRESSURE_SOLVES
    # A counter-clockwise rotor under a downward load is displaced towards +x (docs/conventions.md); a plain or
    # worn bore holds it below the centre, the preloaded lower lobe of the elliptical one lifts it to y ≈ 0.
    assert eq.position[0] > 0
    if name != "elliptical":
        assert eq.position[1] < 0


@pytest.mark.parametrize("cavitation", CAVITATION)
def test_worn_bore_rotor_sinks_past_clearance_circle(cavitation):
    """At low speed the rotor of the worn comparison bore (d0 = 50 µm) sits beyond the nominal clearance
    circle (ε > 1) — only possible because the bore there is deeper than F — with a positive film."""
    case = paper_case("worn", wear_depth=50e-6, speed=50.0, cavitation=cavitation)
    d = run_case(case)
    assert d["converged"]
    assert d["eccentricity_ratio"] > 1.0
    assert d["min_film"] > 0.0
    assert np.hypot(*d["force"]) == pytest.approx(case.load, rel=RESIDUAL_GOAL)


@pytest.mark.parametrize("cavitation", CAVITATION)
def test_elliptical_bore_sits_nearer_the_centre(cavitation):
    """Preload lifts the rotor towards the centre: ε(m = 0.4) < ε(m = 0) and |y| much smaller (the lower lobe
    pushes up; the paper's Fig. 'rotor centre vs preload')."""
    plain = run_case(paper_case("cylindrical", cavitation=cavitation))
    ell = run_case(paper_case("elliptical", preload=0.4, cavitation=cavitation))
    assert ell["eccentricity_ratio"] < plain["eccentricity_ratio"]
    assert abs(ell["position"][1]) < 0.5 * abs(plain["position"][1])


@pytest.mark.parametrize("cavitation", CAVITATION)
def test_grooved_bore(cavitation):
    """Two horizontal axial grooves fed at 50 kPa: the equilibrium converges and balances the load, the groove
    nodes hold the supply pressure, and the grooves change the equilibrium."""
    base = paper_case("cylindrical", cavitation=cavitation)
    supply = 5e4
    data = {
        "bearing": {
            "geometry": "cylindrical",
            "stator_radius": 0.015,
            "clearance": 9e-5,
            "length": 0.02,
            "grooves": [
                {"angle_deg": 0.0, "width_deg": 20.0, "pressure": supply},
                {"angle_deg": 180.0, "width_deg": 20.0, "pressure": supply},
            ],
        },
        "fluid": {"viscosity": 0.05449},
        "operation": {"speed": 261.8, "load": 100.0},
        "model": {"cavitation": cavitation},
    }
    result = solve_case(data)
    d = result.to_dict()
    assert d["converged"]
    assert d["residual"] <= RESIDUAL_GOAL
    covered = np.zeros(result.case.grid.n_theta, bool)
    for g in result.case.bearing.grooves:
        covered |= g.covers(result.theta)
    assert covered.sum() >= 2 * math.floor(math.radians(20.0) / result.case.grid.dtheta)  # 20° per groove
    assert np.allclose(result.pressure[covered, 1:-1], supply, rtol=1e-12)
    # The supply pressure adds to the film ahead of the pressure peak: the attitude angle drops by ~4°.
    shift = np.subtract(d["position"], run_case(base)["position"])
    assert np.hypot(*shift) / base.bearing.clearance > 0.02


@pytest.mark.parametrize("cavitation", CAVITATION)
@pytest.mark.parametrize("turn_deg", [45.0, 135.0])
def test_position_rotates_with_the_load(cavitation, turn_deg):
    """Cylindrical bore: turning the load by β turns the equilibrium by β (β a multiple of Δθ on the default
    grids, 5.625° and 2.8125°, so the discrete problem is the same) and ε, φ do not change."""
    down = paper_case("cylindrical", cavitation=cavitation)
    assert math.isclose((turn_deg / (360 / down.grid.n_theta)) % 1, 0.0, abs_tol=1e-12)
    beta = math.radians(turn_deg)
    eq0 = find_equilibrium(down.problem, down.speed, down.load)
    eq1 = find_equilibrium(down.problem, down.speed, down.load, -math.pi / 2 + beta)
    rot = np.array([[math.cos(beta), -math.sin(beta)], [math.sin(beta), math.cos(beta)]])
    assert np.linalg.norm(rot @ eq0.position - eq1.position) / down.bearing.clearance < ROTATION_TOL
    assert eq1.attitude_angle == pytest.approx(eq0.attitude_angle, abs=ROTATION_TOL)


def test_load_angle_from_case_file():
    """``load_angle_deg`` in the case reaches the solver: a horizontal load (0°, towards +x) is balanced by a
    film force along −x."""
    data = {
        "bearing": {"geometry": "cylindrical", "stator_radius": 0.015, "clearance": 9e-5, "length": 0.02},
        "fluid": {"viscosity": 0.05449},
        "operation": {"speed": 261.8, "load": 100.0, "load_angle_deg": 0.0},
    }
    d = run_case(data)
    assert d["force"][0] == pytest.approx(-100.0, rel=RESIDUAL_GOAL)
    assert abs(d["force"][1]) < RESIDUAL_GOAL * 100.0


def test_load_capacity_error_names_smallest_film():
    case = paper_case("cylindrical", speed=5.0, load=5e4)
    with pytest.raises(LoadCapacityError, match="smallest film reached was") as info:
        solve_case(case)
    film = float(re.search(r"smallest film reached was ([0-9.eE+-]+) m", str(info.value)).group(1))
    # The iteration stopped at the film floor: the smallest film named is near MIN_FILM_FRACTION · F.
    floor = MIN_FILM_FRACTION * case.bearing.clearance
    assert floor < film < 3 * floor


ITEM7_KEYS = {
    "position": list,
    "eccentricity_ratio": float,
    "attitude_angle_deg": float,
    "sommerfeld": float,
    "force": list,
    "stiffness": list,
    "damping": list,
    "min_film": float,
    "max_pressure": float,
    "pressure_solves": int,
    "converged": bool,
}


@pytest.mark.parametrize("method", ["perturbation", "least-squares"])
def test_run_case_json_names(method):
    """The names other tools read (issue 3, item 7), their types and their consistency."""
    case = paper_case("elliptical", preload=0.4, coefficients=method)
    d = run_case(case)
    for key, kind in ITEM7_KEYS.items():
        assert isinstance(d[key], kind), key
    assert d["coefficients_method"] == method
    assert np.shape(d["stiffness"]) == (2, 2) and np.shape(d["damping"]) == (2, 2)
    b = case.bearing
    assert d["eccentricity_ratio"] == pytest.approx(np.hypot(*d["position"]) / b.clearance, rel=1e-12)
    x, y = d["position"]
    assert d["attitude_angle_deg"] == pytest.approx(math.degrees(math.atan2(x, -y)), abs=1e-9)
    s = case.fluid.viscosity * case.speed * b.length * b.stator_radius**3 / (math.pi * case.load * b.clearance**2)
    assert d["sommerfeld"] == pytest.approx(s, rel=1e-12)
    assert d["force"] == pytest.approx([0.0, case.load], abs=RESIDUAL_GOAL * case.load)
    assert 0 < d["min_film"] < b.clearance
    assert d["max_pressure"] > 0


def test_case_file_example_runs():
    """The shipped Friswell example loads and solves (grid and cavitation from the file and the defaults)."""
    from importlib.resources import files

    case = load_case(str(files("hydrobearing") / "examples" / "friswell-5.5.1.toml"))
    d = run_case(case)
    assert d["converged"]
    # L/D = 0.3: the finite bearing is within a few percent of the short-bearing ε = 0.2663, and above it
    # (the circumferential flow the short-bearing theory drops lowers the load capacity).
    assert 0.2663 < d["eccentricity_ratio"] < 0.2663 * 1.1


def test_unconverged_reynolds_solve_is_reported_not_a_crash():
    """An active-set iteration cut short (max_iterations = 2) must surface as a library error or as
    converged = false — not as a ValueError from scipy, and not as a converged equilibrium."""
    from hydrobearing.errors import HydrobearingError

    case = paper_case("elliptical", preload=0.4, cavitation="reynolds")
    data = {
        "bearing": {
            "geometry": "elliptical",
            "preload": 0.4,
            "stator_radius": 0.015,
            "clearance": 9e-5,
            "length": 0.02,
        },
        "fluid": {"viscosity": case.fluid.viscosity},
        "operation": {"speed": case.speed, "load": case.load},
        "model": {"cavitation": "reynolds", "max_iterations": 2},
    }
    try:
        d = run_case(data)
    except HydrobearingError:
        return
    assert not d["converged"]


def _bisected_reach(problem, tilted, direction, steps=40):
    """Reference for the closed-form reach of the start: bisection on the nodal film (what the start did)."""
    from hydrobearing.reynolds.assembly import grid_surfaces

    floor = MIN_FILM_FRACTION * problem.bearing.clearance

    def ok(e):
        r_o, r_i = grid_surfaces(problem, tilted.at(*(e * direction)), "node")
        return float(np.min(r_o - r_i)) > floor

    lo, hi = 0.0, 3.0 * problem.bearing.clearance
    if ok(hi):
        return hi
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return hi


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(geometry="cylindrical"),
        dict(geometry="elliptical", preload=0.4),
        dict(geometry="worn", wear_depth=50e-6),
    ],
)
@pytest.mark.parametrize("tilt", [(0.0, 0.0), (1e-3, -2e-3)])
def test_start_reach_matches_bisection(kwargs, tilt):
    """The start's largest offset along a direction (closed form, per-node quadratic) equals a bisection on the
    nodal film to 1e-9 F, along the load, across it and in between, with and without tilt."""
    from hydrobearing.dynamics.equilibrium import _max_eccentricity_along
    from hydrobearing.geometry.rotor import RotorState

    problem = paper_case(**kwargs).problem
    tilted = RotorState(0.0, 0.0, *tilt)
    for angle in np.radians([-90.0, -30.0, 0.0, 45.0, 160.0]):
        d = np.array([math.cos(angle), math.sin(angle)])
        ref = _bisected_reach(problem, tilted, d)
        assert abs(_max_eccentricity_along(problem, tilted, d) - ref) < 1e-9 * problem.bearing.clearance

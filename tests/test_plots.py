"""Field figures: files written where asked, for either result type; the exaggerated outlines."""

from __future__ import annotations

import math

import matplotlib.image
import numpy as np
import pytest

from hydrobearing.case import solve_case
from hydrobearing.errors import InvalidParameterError
from hydrobearing.plots import (
    FIELD_FIGURES,
    bearing_outlines,
    film_thickness_profile,
    midplane_pressure,
    outline_radii,
    pressure_map,
    pressure_surface,
    save_field_figures,
)
from hydrobearing.plots.field import OUTLINE_CLEARANCE_FRACTION, _midplane

PRELOAD = 0.4
CASE = {
    "name": "plot test",
    "bearing": {
        "geometry": "elliptical",
        "stator_radius": 0.015,
        "clearance": 9e-5,
        "length": 0.02,
        "preload": PRELOAD,
        "grooves": [{"angle_deg": 180.0, "width_deg": 20.0, "pressure": 5e4}],
    },
    "fluid": {"viscosity": 0.05449},
    "operation": {"speed": 261.8, "position": [1e-5, -3e-5], "tilt": [0.0, 5e-4]},
    "grid": {"n_theta": 48, "n_z": 12},
}
FUNCTIONS = [pressure_map, pressure_surface, midplane_pressure, film_thickness_profile, bearing_outlines]
# Display radii are affine maps of radii of size R = 0.015 m with a factor ~30 per F: rounding only.
DISPLAY_TOL = 1e-9


@pytest.fixture(scope="module")
def result():
    return solve_case(CASE)


def _is_png(path) -> bool:
    image = matplotlib.image.imread(path)
    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and image.shape[0] > 100 and image.shape[1] > 100


@pytest.mark.parametrize("make", FUNCTIONS, ids=lambda f: f.__name__)
def test_each_figure_is_written_for_a_case_result(make, result, tmp_path):
    path = tmp_path / "deep" / "folder" / f"{make.__name__}.png"  # parents are created
    assert make(result, path) == path
    assert _is_png(path)


def test_a_pressure_solution_is_accepted_too(result, tmp_path):
    path = pressure_map(result.solution, str(tmp_path / "figure.png"))
    assert _is_png(path)


def test_save_field_figures_leaves_no_pyplot_state(result, tmp_path):
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    paths = save_field_figures(result, tmp_path / "out")
    assert [p.name for p in paths] == list(FIELD_FIGURES)
    assert all(_is_png(p) for p in paths)
    assert plt.get_fignums() == before


def test_other_objects_are_refused(tmp_path):
    with pytest.raises(InvalidParameterError, match="result must be a CaseResult or a PressureSolution; got dict"):
        pressure_map({}, tmp_path / "x.png")


def test_outlines_exaggerate_the_preload(result):
    """Nominal clearance F drawn as OUTLINE_CLEARANCE_FRACTION of the rotor radius: the elliptical bore's gap to
    a centred rotor is F(1 − m) at top and bottom, so its display radius there is 1 + fraction (1 − m)."""
    theta, bore, rotor = outline_radii(result, samples=9)  # θ = 0, 45°, …, 360°
    assert theta[2] == pytest.approx(math.pi / 2)
    assert bore[[2, 6]] == pytest.approx(1.0 + OUTLINE_CLEARANCE_FRACTION * (1.0 - PRELOAD), abs=DISPLAY_TOL)
    assert bore[[0, 4]] == pytest.approx(1.0 + OUTLINE_CLEARANCE_FRACTION, abs=1e-3)  # √(R² − ε_p²) ≈ R
    # Rotor: along its line of centres it sits e further out, drawn at the same scale (e / F · fraction).
    x, y = CASE["operation"]["position"]
    e = math.hypot(x, y)
    theta, _, rotor = outline_radii(result, samples=4097)
    k = int(np.argmax(rotor))
    assert theta[k] == pytest.approx(math.atan2(y, x) % (2 * math.pi), abs=2e-3)
    assert rotor[k] == pytest.approx(1.0 + OUTLINE_CLEARANCE_FRACTION * e / 9e-5, abs=1e-6)


def test_midplane_interpolation_is_exact_for_a_linear_field():
    z = np.linspace(0.0, 0.02, 12)  # even count: no node at mid-length
    field = np.outer(np.arange(5.0), np.ones_like(z)) + 3.0 * z
    assert _midplane(field, z) == pytest.approx(np.arange(5.0) + 3.0 * 0.01, abs=1e-14)

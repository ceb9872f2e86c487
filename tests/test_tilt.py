"""A misaligned (tilted) rotor under load: the tilt reaches the equilibrium, the coefficients and the sweeps.

The independent check is the position-given problem: the equilibrium returned for a tilted rotor must be an
equilibrium of the tilted film (its force balances the load there) and its h_min and K must be those of a
pressure solve at that position and tilt. A mirror symmetry (z → L − z maps tilt t onto −t on a bore that is
symmetric in z with p_in = p_out) gives a second reference that does not come from the same code path.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hydrobearing.case import run_case, solve_case
from hydrobearing.dynamics.coefficients import dynamic_coefficients
from hydrobearing.geometry import RotorState
from hydrobearing.reynolds.loads import film_force
from hydrobearing.studies.sweep import ELLIPTICAL_OPERATION, paper_case, speed_sweep

CAVITATION = ("gumbel", "reynolds")
#: Newton stops at |f + W| / W ≤ 1e-10; re-solving at the returned state reproduces that force, so the
#: balance holds to the same order (with room for rounding in the force integral).
BALANCE_TOL = 1e-8
#: The position-given solve at the returned state is the same discrete problem, so h_min agrees to rounding
#: and K (one linearization of the same factor) to rounding too.
SAME_STATE_TOL = 1e-9
#: Tilt of the rotor, dx/dz and dy/dz: the ends move by (L/2)·|t| ≈ 0.3 F — a real misalignment that
#: keeps the film open at the paper's elliptical operating point.
TILT = (1.5e-3, -2.0e-3)
#: The tilt moves h_min by tens of percent; a change below 5 % would mean it was not applied.
TILT_EFFECT = 0.05
#: Two sweep points at the same speed solve the same problem (one cold, one warm-started): equal to the
#: Newton tolerance (1e-10 W of force ~ 1e-9 relative in K through the position).
SAME_SPEED_TOL = 1e-7
#: z → L − z mirror: the discrete problem maps onto itself exactly (the grid is symmetric in z), so the
#: tilted and the counter-tilted equilibria agree to the Newton tolerance.
MIRROR_TOL = 1e-7


def _case(cavitation: str, tilt: tuple[float, float] = TILT, grid=(48, 12)):
    case = paper_case("elliptical", preload=0.4, grid=grid, cavitation=cavitation, **ELLIPTICAL_OPERATION)
    return dataclasses.replace(case, tilt=tilt)


@pytest.mark.parametrize("cavitation", CAVITATION)
def test_tilted_equilibrium_is_the_equilibrium_of_the_tilted_film(cavitation):
    tilted = solve_case(_case(cavitation))
    aligned = solve_case(_case(cavitation, tilt=(0.0, 0.0)))
    state = tilted.solution.state
    assert state.tilt == TILT
    # Position-given run at the returned position and tilt: the same film, so the same force, h_min and K.
    at = solve_case(dataclasses.replace(_case(cavitation), position=state, load=None))
    load = tilted.equilibrium.load
    assert np.linalg.norm(film_force(at.solution) + load) / np.linalg.norm(load) < BALANCE_TOL
    assert at.loads.min_film == pytest.approx(tilted.loads.min_film, rel=SAME_STATE_TOL)
    k_at = dynamic_coefficients(at.solution).stiffness
    np.testing.assert_allclose(k_at, tilted.coefficients.stiffness, rtol=0, atol=SAME_STATE_TOL * np.abs(k_at).max())
    # And the tilt changes the answer: the ends come closer to the bore, the centre and K move.
    assert tilted.loads.min_film < (1 - TILT_EFFECT) * aligned.loads.min_film
    shift = np.linalg.norm(tilted.equilibrium.position - aligned.equilibrium.position)
    assert shift > 1e-3 * tilted.case.bearing.clearance
    k_change = np.abs(tilted.coefficients.stiffness - aligned.coefficients.stiffness).max()
    assert k_change > 1e-3 * np.abs(aligned.coefficients.stiffness).max()
    # The aligned equilibrium is not an equilibrium of the tilted film (what ignoring the tilt returned).
    wrong = solve_case(
        dataclasses.replace(_case(cavitation), position=RotorState(*aligned.equilibrium.position, *TILT), load=None)
    )
    assert np.linalg.norm(film_force(wrong.solution) + load) / np.linalg.norm(load) > 100 * BALANCE_TOL


@pytest.mark.parametrize("cavitation", CAVITATION)
def test_mirrored_tilt_gives_the_same_equilibrium(cavitation):
    """z → L − z turns tilt t into −t on this z-symmetric bore: same position, h_min and K."""
    a = run_case(_case(cavitation))
    b = run_case(_case(cavitation, tilt=(-TILT[0], -TILT[1])))
    clearance = _case(cavitation).bearing.clearance
    assert np.linalg.norm(np.subtract(a["position"], b["position"])) / clearance < MIRROR_TOL
    assert a["min_film"] == pytest.approx(b["min_film"], rel=MIRROR_TOL)
    k = np.array(a["stiffness"])
    np.testing.assert_allclose(b["stiffness"], k, rtol=0, atol=MIRROR_TOL * np.abs(k).max())


@pytest.mark.parametrize("cavitation", CAVITATION)
def test_sweep_points_at_the_same_speed_agree_with_tilt(cavitation):
    """The first point (cold start) and the second (warm start from the first) solve the same tilted problem."""
    speed = ELLIPTICAL_OPERATION["speed"]
    table = speed_sweep(_case(cavitation), [speed, speed])
    assert table["converged"].all()
    for name in ("x", "y", "min_film", "kxx", "kxy", "kyx", "kyy", "cxx", "cyy"):
        assert table[name][1] == pytest.approx(table[name][0], rel=SAME_SPEED_TOL), name
    single = run_case(_case(cavitation))
    aligned = run_case(_case(cavitation, tilt=(0.0, 0.0)))
    assert table["min_film"].max() < (1 - TILT_EFFECT) * aligned["min_film"]  # both points are tilted
    assert table["min_film"][0] == pytest.approx(single["min_film"], rel=SAME_SPEED_TOL)
    np.testing.assert_allclose(table.stiffness[0], single["stiffness"], rtol=SAME_SPEED_TOL)

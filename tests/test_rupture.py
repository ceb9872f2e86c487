"""The rupture line inside the cell (reynolds/rupture.py): where the multiplier puts it, and what it changes.

The second-order convergence of K and C it brings is fitted in tests/test_grooves.py (grooved lemon bore).
Here: the located line against a grid four times finer, the fractions' range, and that the linearized problem
stays what it was where there is no free boundary.
"""

from __future__ import annotations

import numpy as np

from hydrobearing.reynolds.cavitation import cavitation_model
from hydrobearing.reynolds.grid import Grid
from hydrobearing.reynolds.linearization import force_sensitivity
from hydrobearing.reynolds.options import ModelOptions
from hydrobearing.reynolds.pressure import solve_pressure
from hydrobearing.reynolds.problem import FilmProblem
from hydrobearing.reynolds.rupture import rupture_segments
from test_grooves import FLUID, LEMON, POSITION, SPEED

#: Mean and largest distance (in θ-spacings of the coarse grid) between the rupture line located inside the cell
#: at 128 × 32 and the one of a grid four times finer each way. Measured against 1024 × 256: 0.038 mean, 0.117
#: largest; on the nodes (the first cavitated node) 0.26 and 0.58.
LOCATION_MEAN, LOCATION_MAX = 0.1, 0.25


def _solution(shape, cavitation="reynolds"):
    problem = FilmProblem(LEMON, FLUID, Grid(*shape, LEMON.length), ModelOptions(cavitation=cavitation))
    return solve_pressure(problem, POSITION, SPEED)


def _line(solution, node: bool = False):
    """(segments, z, θ of the rupture line) on each rupture segment of ``solution``."""
    seg = rupture_segments(solution)
    grid = solution.grid
    reach = np.ones(seg.size) if node else seg.fraction
    return seg, grid.z[seg.i], grid.theta[seg.j] + seg.step * reach * grid.dtheta


def _wrapped(a):
    return np.angle(np.exp(1j * a))


def test_multiplier_locates_the_rupture_line_inside_the_cell():
    coarse = _solution((128, 32))
    fine_seg, fine_z, fine_theta = _line(_solution((512, 128)))
    seg, z, theta = _line(coarse)
    _, _, theta_node = _line(coarse, node=True)
    dtheta = coarse.grid.dtheta
    assert seg.size >= 2 * 20  # two pads, a line across most of the length on each
    errors, node_errors = [], []
    for k in range(seg.size):
        # The fine line on the same pad (same side of the film, within 0.3 rad), at this z.
        same = (fine_seg.step == seg.step[k]) & (np.abs(_wrapped(fine_theta - theta[k])) < 0.3)
        order = np.argsort(fine_z[same])
        zs, ts = fine_z[same][order], fine_theta[same][order]
        if z[k] < zs[0] or z[k] > zs[-1]:
            continue
        true = np.interp(z[k], zs, ts)
        errors.append(abs(_wrapped(theta[k] - true)) / dtheta)
        node_errors.append(abs(_wrapped(theta_node[k] - true)) / dtheta)
    assert len(errors) >= 0.8 * seg.size
    assert np.mean(errors) < LOCATION_MEAN and np.max(errors) < LOCATION_MAX
    # ... where the first cavitated node is far off (otherwise this test could not tell them apart).
    assert np.mean(node_errors) > 2 * LOCATION_MEAN


def test_fractions_are_within_the_cell_pair_and_the_matrix_stays_positive_definite():
    """½ ≤ s ≤ 3/2 (the two inequalities of the obstacle problem bound the line to ±½ cell about K), both
    cavitation ends are found, and the moved matrix factorizes as a band Cholesky (symmetric positive definite)."""
    from hydrobearing.reynolds.factor import BandedCholesky
    from hydrobearing.reynolds.rupture import subcell_factor

    solution = _solution((128, 32))
    seg = rupture_segments(solution)
    assert np.all((seg.fraction >= 0.5) & (seg.fraction <= 1.5))
    assert np.ptp(seg.fraction) > 0.5  # really inside the cells, not all on a node
    assert set(np.unique(seg.step)) <= {1, -1} and np.all(seg.conductance > 0)
    assert isinstance(subcell_factor(solution, seg), BandedCholesky)


def test_gumbel_and_an_uncavitated_film_keep_the_node_linearization():
    """No free boundary (Gumbel) or no cavitated node: K and C are the discrete derivative, no factorization."""
    gumbel = _solution((64, 16), "gumbel")
    assert cavitation_model("gumbel").rupture_segments(gumbel) is None
    a, b = force_sensitivity(gumbel), force_sensitivity(gumbel, discrete=True)
    assert np.array_equal(a.position, b.position) and a.factorizations == 0
    # A centred rotor in a plain bore: a uniform film, no pressure, nothing cavitated.
    from hydrobearing.geometry import Bearing, Cylindrical

    plain = Bearing(Cylindrical(0.015, 90e-6), 0.02)
    problem = FilmProblem(plain, FLUID, Grid(64, 16, plain.length), ModelOptions(cavitation="reynolds"))
    centred = solve_pressure(problem, POSITION.at(0.0, 0.0), SPEED)
    assert centred.active.all() and rupture_segments(centred).size == 0
    assert force_sensitivity(centred).factorizations == 0


def test_the_mirrored_film_gives_the_mirrored_line():
    """θ → −θ: the bore (elliptical, grooves at 0° and 180°) is symmetric about the x axis, so the rotor at (x, −y)
    spinning the other way has the mirrored field. Its rupture segments are the mirrored ones — same fractions,
    steps reversed — so the rule does not depend on which side of K the film is."""
    shape = (128, 32)
    problem = FilmProblem(LEMON, FLUID, Grid(*shape, LEMON.length), ModelOptions(cavitation="reynolds"))
    ahead = rupture_segments(solve_pressure(problem, POSITION, SPEED))
    mirrored = rupture_segments(solve_pressure(problem, POSITION.at(POSITION.x, -POSITION.y), -SPEED))
    assert ahead.size == mirrored.size > 0
    n = shape[0]

    def key(seg, sign):
        return sorted(zip((sign * seg.j) % n, seg.i, sign * seg.step, np.round(seg.fraction, 9), strict=True))

    assert key(ahead, 1) == key(mirrored, -1)

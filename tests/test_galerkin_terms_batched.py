"""The batched smoothed n-term film (dynamics/galerkin_terms_batched.py) against what is independent of it.

- The one-bearing n-term film (dynamics/galerkin_terms.py): sparse LU factorizations one bearing at a time,
  where this one solves all bearings by one banded Cholesky, node 0 of each ring taken out as a border.
- One term on 360 nodes with the shipped smoothing: the batched one-term film (dynamics/galerkin_film.py),
  nested grids and cyclic tridiagonal solves.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from film_solver import worst
from hydrobearing.dynamics import galerkin_film, galerkin_terms, galerkin_terms_batched
from hydrobearing.errors import InvalidParameterError
from hydrobearing.surrogates.short_bearing import bore_deviation

# (L/D, S, m, d0/F, γ deg): a plain bore, a worn elliptical one, and the heavy-preload corner of the hidden points
CASES = np.array([(1.0, 0.3, 0.0, 0.0, 0.0), (0.5, 0.3, 0.5, 0.3, 20.0), (0.74, 0.18, 0.7, 0.41, 29.0)])


def bores() -> np.ndarray:
    one = np.ones(len(CASES))
    return bore_deviation(1e-3 * one, CASES[:, 2], CASES[:, 3], CASES[:, 4], galerkin_film.bore_angles())


@pytest.mark.parametrize("terms", [2, 4])
def test_batched_is_the_one_bearing_film(terms):
    b = bores()
    batched = galerkin_terms_batched.equilibrium(b, CASES[:, 0], CASES[:, 1], terms=terms)
    assert batched.converged.all()
    for i, (ld, s, *_) in enumerate(CASES):
        eps, phi = batched.eccentricity_ratio[i], math.radians(batched.attitude_angle_deg[i])
        one = galerkin_terms.equilibrium(
            b[i],
            ld,
            s,
            terms=terms,
            smoothing=galerkin_terms_batched.SMOOTHING,
            stride=2,
            start=(eps * math.sin(phi), -eps * math.cos(phi)),
        )
        assert one.eccentricity_ratio == pytest.approx(eps, abs=1e-9)
        assert one.attitude_angle_deg == pytest.approx(batched.attitude_angle_deg[i], abs=1e-7)
        assert worst(batched.stiffness[i], one.stiffness) < 1e-8
        assert worst(batched.damping[i], one.damping) < 1e-8
        assert one.min_film == pytest.approx(batched.min_film[i], abs=1e-9)


def test_one_term_on_the_finest_grid_is_the_batched_one_term_film():
    b = bores()
    ours = galerkin_terms_batched.equilibrium(
        b, CASES[:, 0], CASES[:, 1], terms=1, smoothing=galerkin_film.SMOOTHING, stride=1
    )
    one = galerkin_film.equilibrium(b, CASES[:, 0], CASES[:, 1])
    assert ours.converged.all() and one.converged.all()
    np.testing.assert_allclose(ours.eccentricity_ratio, one.eccentricity_ratio, atol=1e-8)
    np.testing.assert_allclose(ours.attitude_angle_deg, one.attitude_angle_deg, atol=1e-6)
    for i in range(len(CASES)):
        assert worst(ours.stiffness[i], one.stiffness[i]) < 1e-7
        assert worst(ours.damping[i], one.damping[i]) < 1e-7


def test_bad_inputs_are_refused():
    b = bores()
    with pytest.raises(InvalidParameterError, match="need bore"):
        galerkin_terms_batched.equilibrium(b[:, :10], CASES[:, 0], CASES[:, 1])
    with pytest.raises(InvalidParameterError, match="must be > 0"):
        galerkin_terms_batched.equilibrium(b, 0.0 * CASES[:, 0], CASES[:, 1])
    with pytest.raises(InvalidParameterError, match="smoothing must be > 0"):
        galerkin_terms_batched.equilibrium(b, CASES[:, 0], CASES[:, 1], smoothing=0.0)
    with pytest.raises(InvalidParameterError, match=r"stride must be one of \[1, 2, 4\]"):
        galerkin_terms_batched.equilibrium(b, CASES[:, 0], CASES[:, 1], stride=3)

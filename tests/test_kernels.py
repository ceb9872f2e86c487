"""The compiled kernels (reynolds/kernels.py) compute what the numpy functions they stand in for compute.

The physics of each function is tested elsewhere against independent references (the film functions against
60-digit arithmetic in test_film.py, the quadrature against closed forms in test_quadrature.py), on whichever
path is active; here the two paths are compared with each other, to rounding, so both stay verified.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from hydrobearing.reynolds import film, kernels, quadrature

pytestmark = pytest.mark.skipif(not kernels.AVAILABLE, reason="numba not installed or HYDROBEARING_JIT=0")


@pytest.fixture(autouse=True)
def compiled(monkeypatch):
    """The compiled kernels on, for this test only (a single solve does not turn them on by itself)."""
    monkeypatch.setattr(kernels, "ENABLED", True)


@pytest.fixture
def numpy_path(monkeypatch):
    """Calls the functions with the compiled kernels turned off."""

    def call(function, *args, **kwargs):
        with monkeypatch.context() as m:
            m.setattr(kernels, "ENABLED", False)
            return function(*args, **kwargs)

    return call


def _relative(a, b):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b)) / np.maximum(np.abs(b), 1e-300)))


@pytest.mark.parametrize("thickness", [(1e-7, 1e-3), (1e-3, 0.6), (1e-6, 0.9)])
def test_film_terms_equal_numpy(numpy_path, thickness):
    """Thin films (series), thick ones (closed forms) and a mix of both, on a 2-D array, with and without the
    derivative: equal to a few units in the last place."""
    rng = np.random.default_rng(3)
    r_i = 0.01 + 0.1 * rng.random((40, 7))
    r_o = r_i * (1.0 + np.exp(rng.uniform(*np.log(thickness), r_i.shape)))
    for function in (film.reynolds_coefficients, film.reynolds_coefficients_and_derivative):
        compiled = function(r_o, r_i, 0.03, 7.5)
        reference = numpy_path(function, r_o, r_i, 0.03, 7.5)
        assert len(compiled) == len(reference)
        for a, b in zip(compiled, reference, strict=True):
            assert a.shape == b.shape == r_o.shape
            assert _relative(a, b) < 1e-13


def test_film_terms_at_zero_film(numpy_path):
    r = np.full(5, 0.02)
    for a, b in zip(
        film.reynolds_coefficients_and_derivative(r, r, 0.05, 3.0),
        numpy_path(film.reynolds_coefficients_and_derivative, r, r, 0.05, 3.0),
        strict=True,
    ):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("per_plane", [False, True])
def test_segment_integrals_equal_numpy(numpy_path, per_plane):
    """Segments of every kind (both ends positive, both negative, crossing either way, a zero end, equal ends)
    and weights shared by the planes or not."""
    rng = np.random.default_rng(5)
    q = rng.normal(size=(24, 6))
    q[3] = q[4]  # dq = 0 on a whole segment row
    q[7, :] = 0.0
    c = rng.normal(size=(2, 24, 6 if per_plane else 1))
    compiled = quadrature._segments(q, c)
    reference = numpy_path(quadrature._segments, q, c)
    for a, b in zip(compiled, reference, strict=True):
        assert a.shape == b.shape == (2, 24, 6)
        np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-15)


def test_face_terms_equal_numpy(numpy_path):
    """The face coefficients and their derivatives per unit R_θ, tilted rotor; a touching rotor still raises the
    numpy path's ContactError."""
    from hydrobearing.errors import ContactError
    from hydrobearing.geometry.rotor import RotorState
    from hydrobearing.reynolds.assembly import _face_terms
    from hydrobearing.studies.sweep import ELLIPTICAL_OPERATION, paper_case

    case = paper_case("elliptical", grid=(48, 12), preload=0.4, **ELLIPTICAL_OPERATION)
    state = RotorState(12e-6, -30e-6, 2e-4, -1e-4)
    compiled = _face_terms(case.problem, state, case.speed, None, True)
    reference = numpy_path(_face_terms, case.problem, state, case.speed, None, True)
    for a, b in zip(compiled, reference, strict=True):
        for name in ("g_theta", "g_z", "c0", "rotor"):
            np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-13, err_msg=name)
    with pytest.raises(ContactError, match="film thickness must be > 0"):
        _face_terms(case.problem, RotorState(0.0, -1.5 * case.problem.bearing.clearance), case.speed, None, True)


@pytest.mark.parametrize("bore", ["elliptical", "grooved"])
def test_assembled_operator_equal_numpy(numpy_path, bore):
    """The operator's matrix and right-hand-side parts, on a plain ring and with grooves (prescribed rows)."""
    from hydrobearing.geometry.rotor import RotorState
    from hydrobearing.reynolds.assembly import assemble
    from hydrobearing.studies.sweep import ELLIPTICAL_OPERATION, paper_case

    case = paper_case("elliptical", grid=(48, 12), preload=0.4, **ELLIPTICAL_OPERATION)
    problem = case.problem
    if bore == "grooved":
        import dataclasses
        import math

        from hydrobearing.geometry.grooves import Groove

        grooves = (Groove(0.0, math.radians(20.0), 2e4, 0.6), Groove(math.pi, math.radians(20.0)))
        problem = problem.on_grid(problem.grid, dataclasses.replace(problem.bearing, grooves=grooves))
    state = RotorState(12e-6, -30e-6)
    compiled = assemble(problem, state, case.speed)
    reference = numpy_path(assemble, problem, state, case.speed)
    np.testing.assert_array_equal(compiled.matrix.indptr, reference.matrix.indptr)
    np.testing.assert_array_equal(compiled.matrix.indices, reference.matrix.indices)
    np.testing.assert_allclose(compiled.matrix.data, reference.matrix.data, rtol=1e-14)
    for part in ("rhs_couette", "rhs_fixed", "rhs_squeeze_x", "rhs_squeeze_y"):
        a, b = getattr(compiled, part), getattr(reference, part)
        np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-13 * np.abs(b).max(), err_msg=part)


@pytest.mark.parametrize(("tilted", "moving"), [(False, False), (True, False), (False, True)])
def test_force_sensitivity_equal_numpy(numpy_path, tilted, moving):
    """∂f/∂q and ∂f/∂q̇ of a solved field, with a tilted rotor (the centre varies along z) and a moving one (the
    squeeze term enters the residual derivatives)."""
    from hydrobearing.geometry.rotor import RotorState
    from hydrobearing.reynolds.linearization import force_sensitivity
    from hydrobearing.reynolds.pressure import solve_pressure
    from hydrobearing.studies.sweep import ELLIPTICAL_OPERATION, paper_case

    case = paper_case("elliptical", grid=(48, 12), preload=0.4, **ELLIPTICAL_OPERATION)
    tilt = (2e-4, -1e-4) if tilted else (0.0, 0.0)
    velocity = (3e-4, -2e-4) if moving else (0.0, 0.0)
    solution = solve_pressure(case.problem, RotorState(12e-6, -30e-6, *tilt, *velocity), case.speed)
    compiled = force_sensitivity(solution)
    reference = numpy_path(force_sensitivity, solution)
    for a, b in ((compiled.position, reference.position), (compiled.velocity, reference.velocity)):
        assert np.abs(a - b).max() < 1e-12 * np.abs(b).max()


def test_sample_equal_with_and_without_kernels(numpy_path):
    """A whole sample (equilibrium from a cold start, K and C) on the paper's elliptical case."""
    from hydrobearing.dynamics.coefficients import dynamic_coefficients
    from hydrobearing.dynamics.equilibrium import find_equilibrium
    from hydrobearing.studies.sweep import ELLIPTICAL_OPERATION, paper_case

    case = paper_case("elliptical", grid=(48, 12), cavitation="gumbel", preload=0.4, **ELLIPTICAL_OPERATION)

    def sample():
        eq = find_equilibrium(case.problem, case.speed, case.load)
        kc = dynamic_coefficients(eq.solution, "perturbation")
        return eq, np.concatenate([kc.stiffness.ravel(), kc.damping.ravel()])

    eq, coefficients = sample()
    eq_ref, coefficients_ref = numpy_path(sample)
    assert eq.iterations == eq_ref.iterations
    np.testing.assert_allclose(eq.position, eq_ref.position, rtol=1e-12)
    scale = np.abs(coefficients_ref).max()
    assert np.abs(coefficients - coefficients_ref).max() < 1e-11 * scale


@pytest.mark.parametrize(
    ("setting", "expected"), [("0", "False False False"), ("", "False True False"), ("1", "True True True")]
)
def test_environment_variable(setting, expected):
    """Unset, a process uses the kernels only inside batch work; 1: always; 0: never, not even there."""
    env = {**os.environ, kernels.JIT_VARIABLE: setting}
    code = (
        "from hydrobearing.reynolds import kernels\n"
        "before = kernels.ENABLED\n"
        "with kernels.batch() as inside: pass\n"
        "print(before, inside, kernels.ENABLED)"
    )
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == expected


def test_a_dataset_chunk_uses_the_kernels(monkeypatch):
    """A chunk of samples is batch work: it runs with the kernels on and leaves the process as it was."""
    from hydrobearing.datasets import evaluate

    monkeypatch.setattr(kernels, "ENABLED", False)
    seen = []

    def evaluator(case, keep_pressure):
        seen.append(kernels.ENABLED)
        return evaluate.solve_sample(case, keep_pressure)

    base = {
        "bearing": {"geometry": "elliptical", "stator_radius": 0.015, "clearance": 90e-6, "length": 0.02},
        "fluid": {"viscosity": 0.05449},
        "operation": {"speed": 261.8, "load": 100.0},
        "grid": {"n_theta": 32, "n_z": 8},
    }
    result = evaluate.evaluate_chunk(evaluator, base, 0, [0], {"preload": [0.3]}, False)
    assert result.rows[0]["status"] == "ok"
    assert seen == [True]
    assert not kernels.ENABLED

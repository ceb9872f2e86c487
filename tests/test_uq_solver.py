"""UQ through the solver: the solver evaluator, and surrogate Monte Carlo checked against solver Monte Carlo."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from hydrobearing.uq import SolverEvaluator, SurrogateEvaluator, compare_with_solver, sample_inputs, spec_from_dict
from hydrobearing.uq.sampling import unit_samples
from hydrobearing.uq.spec import OUTPUTS as UQ_OUTPUTS

# The paper's comparison bearing, elliptical m = 0.4, on a coarse grid: the surrogate is checked
# against the solver it was trained on, so the grid only has to be the same for both.
CASE = {
    "bearing": {"geometry": "elliptical", "stator_radius": 0.015, "clearance": 9e-5, "length": 0.02, "preload": 0.4},
    "fluid": {"viscosity": 0.05449},
    "operation": {"speed": 261.8, "load": 100.0},
    "grid": {"n_theta": 32, "n_z": 8},
}
BOX = {"speed": (200.0, 400.0), "load": (60.0, 140.0), "preload": (0.3, 0.5)}
# The study lies inside the box by a margin: the training box is the span of the LHS rows, a little
# smaller than BOX.
PARAMETERS = {
    "speed": {"distribution": "truncnormal", "mean": 300.0, "std": 40.0, "lower": 205.0, "upper": 395.0},
    "load": {"distribution": "truncnormal", "mean": 100.0, "std": 15.0, "lower": 62.0, "upper": 138.0},
    "preload": {"distribution": "uniform", "lower": 0.305, "upper": 0.495},
}
OUTPUTS = UQ_OUTPUTS  # ε, φ, the eight coefficients and h_min: what the UQ layer propagates


def _spec(kind="solver", n=256, **over):
    ev = {"kind": "solver", "workers": 2} if kind == "solver" else {"kind": "surrogate", "model": "in-memory"}
    data = {
        "name": "solver-check",
        "case": CASE,
        "n_samples": n,
        "sampling": "sobol",
        "seed": 11,
        "parameters": PARAMETERS,
        "evaluator": ev,
        "tracking": {"enabled": False},
    }
    data.update(over)
    return spec_from_dict(data)


def _box_design(n, seed):
    u = unit_samples(n, len(BOX), "lhs", seed)
    low = np.array([b[0] for b in BOX.values()])
    high = np.array([b[1] for b in BOX.values()])
    return pd.DataFrame(low + u * (high - low), columns=list(BOX))


def test_solver_evaluator_matches_run_case_and_records_failures():
    from hydrobearing.case import run_case

    spec = _spec(n=4)
    samples = pd.DataFrame({"speed": [300.0, 300.0, 0.5], "load": [100.0, 120.0, 5e4], "preload": [0.4, 0.3, 0.4]})
    ev = SolverEvaluator(spec, workers=1)(samples)
    direct = run_case(
        {**CASE, "operation": {"speed": 300.0, "load": 120.0}, "bearing": {**CASE["bearing"], "preload": 0.3}}
    )
    assert ev.outputs.loc[1, "kxy"] == pytest.approx(direct["stiffness"][0][1], rel=1e-12)
    assert ev.outputs.loc[1, "cyx"] == pytest.approx(direct["damping"][1][0], rel=1e-12)
    assert ev.outputs.loc[1, "min_film"] == pytest.approx(direct["min_film"], rel=1e-12)
    # 50 kN at 0.5 rad/s is far beyond this bearing's capacity: a failed sample, not an exception.
    assert list(ev.failed) == [False, False, True]
    assert ev.reasons[2] and np.isnan(ev.outputs.loc[2, "kxx"])


def test_process_pool_gives_the_same_outputs():
    samples = sample_inputs(_spec(n=8))
    inline = SolverEvaluator(_spec(n=8), workers=1)(samples)
    pooled = SolverEvaluator(_spec(n=8), workers=2)(samples)
    pd.testing.assert_frame_equal(inline.outputs, pooled.outputs)
    assert inline.reasons == pooled.reasons


def test_dask_scheduler_gives_the_same_outputs():
    distributed = pytest.importorskip("dask.distributed")
    samples = sample_inputs(_spec(n=8))
    local = SolverEvaluator(_spec(n=8), workers=1)(samples)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cl:
        remote = SolverEvaluator(_spec(n=8), scheduler=cl.scheduler_address)(samples)
    pd.testing.assert_frame_equal(local.outputs, remote.outputs)


# Training rows on the box, test rows to measure the surrogate's error, study samples to compare.
N_TRAIN, N_TEST, N_STUDY = 160, 64, 256
# τ = test RMSE × 1.5: the bound |Δmean|, |Δstd| ≤ rms error is exact on the study's own samples; the
# factor covers the RMSE being measured on 64 other rows (its relative sampling error ~ 1/√(2·64) ≈ 9 %,
# and heavier errors near the box corners that a uniform test split sees more than the study does).
TOLERANCE_FACTOR = 1.5


def test_surrogate_monte_carlo_matches_solver_monte_carlo():
    from hydrobearing.surrogates.base import BearingSurrogate

    solver = SolverEvaluator(_spec(), workers=1)  # in-process: a pool's start-up outweighs 480 small solves
    train = _box_design(N_TRAIN, seed=1)
    test = _box_design(N_TEST, seed=2)
    ev_train, ev_test = solver(train), solver(test)
    assert ev_train.n_failed == 0 and ev_test.n_failed == 0
    frame = pd.concat([train, ev_train.outputs], axis=1).assign(status="ok")
    model = BearingSurrogate(
        kind="pce",
        params={"orders": (2, 3, 4), "solvers": ("lstsq",)},
        inputs=tuple(BOX),
        outputs=OUTPUTS,
        clearance=CASE["bearing"]["clearance"],
    ).fit(frame)
    pred = model.predict(test)
    rmse = {o: float(np.sqrt(np.mean((pred[o] - ev_test.outputs[o]) ** 2))) for o in OUTPUTS}

    spec = _spec(kind="surrogate", n=N_STUDY)
    tolerances = {o: TOLERANCE_FACTOR * rmse[o] for o in OUTPUTS}
    cmp = compare_with_solver(spec, SurrogateEvaluator(model, spec), tolerances, n_samples=N_STUDY, workers=1)
    print(cmp.table.to_string(), f"wall-time ratio {cmp.wall_time_ratio:.3g}")
    assert cmp.passed, cmp.table.to_string()
    assert cmp.wall_time_ratio > 1.0
    # Negative control: the same surrogate with kxx off by 3 tolerances must fail the check.
    shifted = _Shifted(model, "kxx", 3.0 * tolerances["kxx"])
    bad = compare_with_solver(spec, SurrogateEvaluator(shifted, spec), tolerances, n_samples=64, workers=1)
    assert not bad.table.set_index("output").loc["kxx", "within"]
    assert bad.table.set_index("output").drop(index="kxx")["within"].all()


class _Shifted:
    """A predictor whose ``output`` is offset by ``delta`` (same box, same other outputs)."""

    def __init__(self, model, output, delta):
        self.model, self.output, self.delta = model, output, delta
        self.input_names, self.output_names, self.bounds = model.input_names, model.output_names, model.bounds

    def predict(self, inputs):
        out = self.model.predict(inputs)
        out[self.output] = out[self.output] + self.delta
        return out


def test_whirl_event_matches_the_solvers_critical_mass():
    # The study's whirl event (Lund from the flattened K, C) against the critical mass run_case reports
    # for the same cases; the rotor mass is set to their median so that both outcomes occur.
    from hydrobearing.case import run_case
    from hydrobearing.uq.thresholds import rotor_mass, whirl_unstable

    case = {**CASE, "bearing": {**CASE["bearing"], "preload": 0.0}}
    params = {
        "speed": {"distribution": "uniform", "lower": 100.0, "upper": 550.0},
        "load": {"distribution": "uniform", "lower": 10.0, "upper": 300.0},
    }
    samples = sample_inputs(_spec(case=case, n=32, sampling="lhs", parameters=params))
    critical = np.array(
        [
            run_case({**case, "operation": {"speed": r.speed, "load": r.load}})["critical_mass"]
            for r in samples.itertuples()
        ]
    )
    mass = float(np.median(critical[np.isfinite(critical)]))
    spec = _spec(case=case, n=32, sampling="lhs", parameters=params, rotor_mass_per_bearing=mass)
    ev = SolverEvaluator(spec, workers=1)(samples)
    unstable, decided = whirl_unstable(ev.outputs, samples["speed"].to_numpy(), rotor_mass(spec, samples))
    assert decided.all()
    np.testing.assert_array_equal(unstable, mass > critical)
    assert 0 < unstable.sum() < len(unstable)

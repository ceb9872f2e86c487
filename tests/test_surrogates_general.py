"""The general surrogate (``hydrobearing.surrogates.pretrained()``): similarity, domain, error bars, accuracy.

Accuracy is judged against fresh solver runs at points drawn here, independently of the training data, on a
bearing of another size, oil and speed than the training base case (the groups are what the model knows).
"""

from __future__ import annotations

import json
import math
import shutil
import time

import numpy as np
import pandas as pd
import pytest

from hydrobearing.case import run_case
from hydrobearing.errors import ArtifactError, InvalidParameterError
from hydrobearing.surrogates import groups, load, metrics, pretrained
from hydrobearing.surrogates.ensemble import Z95, coverage
from hydrobearing.surrogates.general import GeneralSurrogate

# Two bearings with the same groups give the same dimensionless prediction up to round-off in the groups
# (products of a few doubles, then a float32 network).
SIMILAR_REL = 1e-5
# The solver's own similarity: exact in the equations; the discrete solutions agree to the equilibrium
# tolerance (residual 1e-8 of the load, ε to ~1e-6).
SOLVER_SIMILAR_ABS = 1e-5
# Share of hidden-point errors that must lie inside the predicted 95 % band: the goal is 90 %; with n points
# per output the observed share scatters by about sqrt(0.95 · 0.05 / n) ≈ 0.04 for 30 points, so the fast
# check asks 80 % over all outputs together (several hundred errors) and the slow one 90 %.
FAST_COVERAGE = 0.80
GOAL_COVERAGE = 0.90


@pytest.fixture(scope="module")
def model() -> GeneralSurrogate:
    return pretrained()


def bearing_query(radius, clearance_ratio, ld, viscosity, speed, s, preload=0.0, wear_ratio=0.0, gamma=0.0):
    clearance = clearance_ratio * radius
    length = 2 * ld * radius
    load = viscosity * speed * length * radius**3 / (math.pi * s * clearance**2)
    return {
        "stator_radius": radius,
        "clearance": clearance,
        "length": length,
        "viscosity": viscosity,
        "speed": speed,
        "load": load,
        "preload": preload,
        "wear_depth": wear_ratio * clearance,
        "wear_angle_deg": gamma,
    }


def solve(query: dict, n_theta: int, n_z: int) -> dict:
    keys = ("stator_radius", "clearance", "length", "preload", "wear_depth", "wear_angle_deg")
    case = {
        "bearing": {"geometry": "elliptical", **{k: query[k] for k in keys}},
        "fluid": {"viscosity": query["viscosity"]},
        "operation": {"speed": query["speed"], "load": query["load"]},
        "grid": {"n_theta": n_theta, "n_z": n_z},
        "model": {"cavitation": "reynolds", "film": "curved"},
    }
    r = run_case(case)
    k, c = np.asarray(r["stiffness"]), np.asarray(r["damping"])
    return {
        "eccentricity_ratio": r["eccentricity_ratio"],
        "attitude_angle_deg": r["attitude_angle_deg"],
        **{f"k{ij}": k.flat[n] for n, ij in enumerate(("xx", "xy", "yx", "yy"))},
        **{f"c{ij}": c.flat[n] for n, ij in enumerate(("xx", "xy", "yx", "yy"))},
        "min_film": r["min_film"],
    }


# ---------------------------------------------------------------------------------------------- groups
def test_targets_and_outputs_are_inverse():
    rng = np.random.default_rng(0)
    n = 20
    query = {
        "load": rng.uniform(10, 1e4, n),
        "clearance": rng.uniform(2e-5, 2e-4, n),
        "speed": rng.uniform(50, 1000, n),
    }
    out = {name: rng.normal(size=n) * 1e7 for name in groups.STIFFNESS + groups.DAMPING}
    out.update(eccentricity_ratio=rng.uniform(0, 1, n), attitude_angle_deg=rng.uniform(0, 90, n))
    out["min_film"] = rng.uniform(1e-6, 1e-4, n)
    back = groups.outputs(groups.targets(out, query), query)
    expected = np.column_stack([out[name] for name in groups.OUTPUTS])
    np.testing.assert_allclose(back, expected, rtol=1e-12)


def test_solver_similarity_same_groups_same_answer():
    # The physics the surrogate rests on: two bearings, 2.5 times apart in size, other oil and speed, same groups.
    a = bearing_query(0.05, 1.5e-3, 0.5, 0.02, 300.0, 0.4, preload=0.3)
    b = bearing_query(0.02, 1.5e-3, 0.5, 0.1, 700.0, 0.4, preload=0.3)
    ra, rb = solve(a, 32, 8), solve(b, 32, 8)
    assert abs(ra["eccentricity_ratio"] - rb["eccentricity_ratio"]) < SOLVER_SIMILAR_ABS
    ka = np.array([ra[n] for n in groups.STIFFNESS]) * a["clearance"] / a["load"]
    kb = np.array([rb[n] for n in groups.STIFFNESS]) * b["clearance"] / b["load"]
    np.testing.assert_allclose(ka, kb, atol=SOLVER_SIMILAR_ABS * np.abs(ka).max())


def test_dimensional_round_trip_same_sommerfeld_same_eccentricity(model):
    a = bearing_query(0.05, 1.5e-3, 0.5, 0.02, 300.0, 0.4, preload=0.3, wear_ratio=0.1, gamma=10.0)
    b = bearing_query(0.02, 1.5e-3, 0.5, 0.1, 700.0, 0.4, preload=0.3, wear_ratio=0.1, gamma=10.0)
    pa, pb = model.predict(a), model.predict(b)
    assert pa["eccentricity_ratio"].iloc[0] == pytest.approx(pb["eccentricity_ratio"].iloc[0], rel=SIMILAR_REL)
    for names, fa, fb in (
        (groups.STIFFNESS, a["clearance"] / a["load"], b["clearance"] / b["load"]),
        (groups.DAMPING, a["clearance"] * a["speed"] / a["load"], b["clearance"] * b["speed"] / b["load"]),
    ):
        np.testing.assert_allclose(pa[list(names)].to_numpy() * fa, pb[list(names)].to_numpy() * fb, rtol=SIMILAR_REL)
    # The dimensional answers differ: the larger bearing is stiffer here.
    assert not np.isclose(pa["kxx"].iloc[0], pb["kxx"].iloc[0])


# ---------------------------------------------------------------------------------------------- queries
def test_missing_columns_default_to_the_base_case(model):
    full = model.complete_query({"load": [1000.0, 2000.0]})
    assert list(full.columns) == list(groups.QUERY_COLUMNS)
    assert full["clearance"].tolist() == [model.defaults["clearance"]] * 2
    assert full["load"].tolist() == [1000.0, 2000.0]


def test_outside_domain_is_flagged_by_default(model):
    inside = bearing_query(0.05, 1.5e-3, 0.5, 0.02, 300.0, 0.4)
    outside = bearing_query(0.05, 1.5e-3, 0.5, 0.02, 300.0, 10.0)  # S = 10 > 3
    result = model.predict(pd.DataFrame([inside, outside]))
    assert result["outside_domain"].tolist() == [False, True]
    assert np.all(np.isfinite(result[list(groups.OUTPUTS)].to_numpy()))


def test_outside_domain_is_refused_on_request(model):
    outside = bearing_query(0.05, 1.5e-3, 0.5, 0.02, 300.0, 10.0)
    with pytest.raises(InvalidParameterError, match=r"S = .* = 10 is outside the trained domain \[0\.03, 3\]"):
        model.predict(outside, outside="refuse")


def test_outside_domain_by_length_to_diameter(model):
    q = bearing_query(0.05, 1.5e-3, 1.5, 0.02, 300.0, 0.4)
    with pytest.raises(InvalidParameterError, match=r"L/D = length/\(2·stator_radius\) = 1\.5"):
        model.predict(q, outside="refuse")


def test_unknown_column_is_refused(model):
    with pytest.raises(InvalidParameterError, match=r"unknown column\(s\) \['visocity'\]"):
        model.predict({"visocity": 0.02})


def test_negative_clearance_is_refused_with_its_unit(model):
    with pytest.raises(InvalidParameterError, match=r"clearance must be in \(0, inf\) m; got -1e-05"):
        model.predict({"clearance": -1e-5})


def test_a_wear_deeper_than_the_bore_can_have_is_refused_in_the_query_units(model):
    """Dufrane wear deeper than 2 × clearance cannot be built (geometry/profiles.py). The film used to refuse it
    in its own scaled units (radius 1: "wear_depth must be in [0, 0.0032] m; got 0.02" for 1.7e-4 m); the
    query names the row, the key and the range in metres."""
    query = {"clearance": [8e-5, 8e-5], "wear_depth": [1e-5, 1.7e-4]}
    with pytest.raises(
        InvalidParameterError,
        match=r"^query row 1: wear_depth must be in \[0, 2 × clearance\] = \[0, 0.00016\] m; got 0.00017$",
    ):
        model.predict(query)


def test_a_clearance_not_below_the_radius_is_refused_in_the_query_units(model):
    """The film used to say "clearance must be in (0, 1) m (less than the stator radius); got 1.0" for 0.05 m."""
    with pytest.raises(
        InvalidParameterError,
        match=r"^query row 0: clearance must be in \(0, stator_radius\) = \(0, 0.05\) m; got 0.05$",
    ):
        model.predict({"stator_radius": 0.05, "clearance": 0.05})


def test_a_wear_angle_on_the_upper_half_is_refused_in_degrees(model):
    """The film used to refuse it in radians under another name ("wear_angle must be in [-1.5708, 1.5708] rad")."""
    with pytest.raises(InvalidParameterError, match=r"^wear_angle_deg must be in \[-90, 90\] deg; got 120.0$"):
        model.predict({"wear_angle_deg": 120.0})


def test_outside_mode_is_checked(model):
    with pytest.raises(InvalidParameterError, match="outside must be one of"):
        model.predict({"load": 1000.0}, outside="ignore")


# ---------------------------------------------------------------------------------------------- artifacts
def test_pretrained_round_trip(tmp_path, model):
    copy = model.save(tmp_path / "copy")
    again = load(copy)
    q = bearing_query(0.04, 1e-3, 0.7, 0.03, 400.0, 0.2, preload=0.5)
    pd.testing.assert_frame_equal(model.predict(q), again.predict(q))
    assert isinstance(load("pretrained"), GeneralSurrogate)


def test_replaced_weights_are_refused(tmp_path, model):
    copy = model.save(tmp_path / "copy")
    weights = copy / "ensemble" / "member-0" / "nn_weights.pt"
    shutil.copy(copy / "ensemble" / "member-1" / "nn_weights.pt", weights)
    with pytest.raises(ArtifactError, match="corrupt or was replaced"):
        load(copy)


def test_artifact_is_small(model):
    from hydrobearing.surrogates import PRETRAINED

    size = sum(p.stat().st_size for p in PRETRAINED.rglob("*") if p.is_file())
    assert size < 3 * 2**20  # bytes: "a few MB at most" for the package


# ---------------------------------------------------------------------------------------------- accuracy
def hidden_points(n: int, seed: int) -> list[dict]:
    """``n`` points uniform over the published domain (log-uniform S), on a bearing unlike the training one."""
    rng = np.random.default_rng(seed)
    points = []
    for _ in range(n):
        points.append(
            bearing_query(
                radius=0.03,
                clearance_ratio=math.exp(rng.uniform(math.log(5e-4), math.log(2.5e-3))),
                ld=rng.uniform(0.25, 1.0),
                viscosity=0.012,
                speed=600.0,
                s=math.exp(rng.uniform(math.log(0.03), math.log(3.0))),
                preload=rng.uniform(0.0, 0.7),
                wear_ratio=rng.uniform(0.0, 0.5),
                gamma=rng.uniform(-30.0, 30.0),
            )
        )
    return points


def score(model, points: list[dict], n_theta: int, n_z: int) -> tuple[dict, float]:
    query = pd.DataFrame(points)
    true = pd.DataFrame([solve(p, n_theta, n_z) for p in points])
    predicted = model.predict(query)
    assert not predicted["outside_domain"].any()
    summary = metrics.goal_summary(metrics.point_errors(true, predicted))
    err = predicted[list(groups.OUTPUTS)].to_numpy() - true[list(groups.OUTPUTS)].to_numpy()
    half = Z95 * predicted[[f"{n}_std" for n in groups.OUTPUTS]].to_numpy()
    return summary, float(coverage(err.ravel()[:, None], half.ravel()[:, None])[0])


def test_error_bars_cover_fresh_solver_runs(model):
    # 12 fresh points on the training grid (128 x 32): the band must hold most of the errors.
    summary, share = score(model, hidden_points(12, seed=101), 128, 32)
    assert share >= FAST_COVERAGE, summary


def test_hidden_points_meet_the_goal_and_the_band(model):
    """40 fresh points on a finer grid than the training data (160 x 40): the per-point goal and 90 % coverage.
    The shipped model meets both here (it failed this with its predecessors), as on the 150 points of
    benchmarks/surrogate_hidden.py (max 2.63 %, docs/surrogates-general.md)."""
    summary, share = score(model, hidden_points(40, seed=202), 160, 40)
    assert share >= GOAL_COVERAGE
    assert summary["meets_goal"], metrics.format_goal(summary)


# ---------------------------------------------------------------------------------------------- config
def test_config_refuses_an_unknown_ensemble_key():
    from hydrobearing.surrogates.config import config_from_dict

    with pytest.raises(InvalidParameterError, match=r"\[ensemble\]"):
        config_from_dict({"data": {"dataset": "d"}, "surrogates": ["ensemble"], "ensemble": {"member": 5}})


def test_config_refuses_adaptive_rounds_without_the_ensemble():
    from hydrobearing.surrogates.config import config_from_dict

    with pytest.raises(InvalidParameterError, match=r"\[adaptive\] rounds need 'ensemble' in surrogates"):
        config_from_dict({"data": {"dataset": "d"}, "surrogates": ["nn"], "adaptive": {"rounds": 1}})


def test_disagreement_scores_a_failed_film_zero():
    """A candidate whose Galerkin film found no equilibrium (NaN answer) scores 0: it cannot be learnt relative
    to the film, and a NaN would poison the draw's probabilities."""
    from hydrobearing.surrogates.train_general import disagreement

    class Fake:
        def mean_and_spread(self, query):
            mean = np.ones((2, len(groups.OUTPUTS)))
            spread = np.full((2, len(groups.OUTPUTS)), 0.01)
            mean[1], spread[1] = np.nan, np.nan
            return mean, spread

    score = disagreement(Fake(), pd.DataFrame({"speed": [1.0, 2.0]}))
    assert score[1] == 0.0
    assert score[0] == pytest.approx(0.01 / metrics.GOAL["eccentricity_max"])


def test_nearest_error_scores_a_candidate_by_the_error_at_its_nearest_solved_row():
    """``criterion = "disagreement_or_error"``: a candidate next to a solved row the model misses by 5 % of
    kxx's matrix maximum scores 5 (in units of the goal's 1 % p95); one next to a row it answers exactly, 0.
    Nearness is in the groups, each scaled to the solved rows' span."""
    from hydrobearing.surrogates.general import query_from_rows
    from hydrobearing.surrogates.train_general import nearest_error

    base = {"bearing": {"geometry": "elliptical", "stator_radius": 0.05}, "fluid": {"viscosity": 0.05}}
    base["operation"] = {"speed": 300.0}
    inputs = pd.DataFrame(
        {
            "speed": 300.0,
            "sommerfeld_number": [0.1, 0.3, 1.0, 2.0],
            "clearance_ratio": 1e-3,
            "length_to_diameter": [0.3, 0.5, 0.7, 0.9],
            "preload": [0.0, 0.2, 0.4, 0.6],
            "wear_ratio": 0.0,
            "wear_angle_deg": 0.0,
        }
    )
    truth = pd.DataFrame({n: np.linspace(1.0, 2.0, 4) for n in groups.OUTPUTS}, index=inputs.index).assign(
        eccentricity_ratio=0.5
    )
    solved = pd.concat([inputs, truth], axis=1)
    off = truth.copy()
    off.loc[2, "kxx"] += 0.05 * truth.loc[2, list(groups.STIFFNESS)].abs().max()

    class Fake:
        def predict(self, query):
            assert len(query) == len(solved)
            return off

    near = inputs.iloc[[2, 0]].reset_index(drop=True)
    near["sommerfeld_number"] *= 1.01
    score = nearest_error(Fake(), solved, base, query_from_rows(near, base))
    assert score == pytest.approx([5.0, 0.0])


def test_config_refuses_an_unknown_adaptive_criterion():
    from hydrobearing.surrogates.config import config_from_dict

    with pytest.raises(InvalidParameterError, match=r"adaptive.criterion.*disagreement_or_error"):
        config_from_dict({"data": {"dataset": "d"}, "surrogates": ["ensemble"], "adaptive": {"criterion": "spread"}})


@pytest.mark.parametrize(
    ("key", "value", "message"), [("members", 1, "adaptive.members"), ("max_epochs", 0, "adaptive.max_epochs")]
)
def test_config_refuses_a_picking_model_it_cannot_fit(key, value, message):
    from hydrobearing.surrogates.config import config_from_dict

    with pytest.raises(InvalidParameterError, match=message):
        config_from_dict({"data": {"dataset": "d"}, "surrogates": ["ensemble"], "adaptive": {"rounds": 1, key: value}})


def test_config_takes_the_ensemble_beside_other_kinds_with_its_own_network():
    from hydrobearing.surrogates.config import config_from_dict

    nn = {"hidden_layers": [16], "loss_weighting": "dimensional"}
    config = config_from_dict({"data": {"dataset": "d"}, "surrogates": ["ensemble", "pce"], "nn": nn})
    assert config.ensemble_network == {"hidden_layers": [16]}  # [nn], less the nn surrogate's loss weighting
    network = {"hidden_layers": [8], "optimizer": "lbfgs"}
    config = config_from_dict(
        {"data": {"dataset": "d"}, "surrogates": ["nn", "ensemble"], "nn": nn, "ensemble": {"network": network}}
    )
    assert config.ensemble_network == network
    with pytest.raises(InvalidParameterError, match=r"\[ensemble\.network\]"):
        config_from_dict({"data": {"dataset": "d"}, "surrogates": ["ensemble"], "ensemble": {"network": {"width": 8}}})
    with pytest.raises(InvalidParameterError, match=r"ensemble\.workers"):
        config_from_dict({"data": {"dataset": "d"}, "surrogates": ["ensemble"], "ensemble": {"workers": 0}})


def test_members_fitted_side_by_side_are_the_members_fitted_in_turn():
    """[ensemble] workers: each member depends on its seed only, so two worker processes give the same model."""
    from hydrobearing.surrogates.ensemble import EnsembleRegressor

    rng = np.random.default_rng(0)
    X = rng.uniform(-1, 1, (120, 3))
    y = np.column_stack([np.sin(3 * X[:, 0]) + X[:, 1] ** 2, X[:, 2]])
    params = {"hidden_layers": [8], "max_epochs": 4, "patience": 4, "optimizer": "lbfgs", "device": "cpu"}
    alone = EnsembleRegressor(2, params, 0, workers=1).fit(X[:80], y[:80], X[80:], y[80:])
    told = []
    pooled = EnsembleRegressor(2, params, 0, workers=2).fit(
        X[:80], y[:80], X[80:], y[80:], progress=lambda k, n, member: told.append((k, n))
    )
    np.testing.assert_array_equal(alone.predict_members(X), pooled.predict_members(X))
    assert told == [(1, 2), (2, 2)]  # told as each member finishes
    # each member's fit CPU is counted in the process that ran it (the parent's clock does not see it)
    assert all(m.fit_cpu_seconds_ > 0 for m in pooled.members_)
    assert pooled.fit_cpu_seconds_ == pytest.approx(sum(m.fit_cpu_seconds_ for m in pooled.members_))


def test_domain_defaults_to_the_design_box_in_the_groups():
    """A one-bearing dataset (speed, load, preload, wear) trains a domain that is its design box in the groups:
    S from the box's slowest, most loaded corner to its fastest, least loaded one, d0/F from 0 to d0_max / F."""
    import math

    from hydrobearing.surrogates.general import _design_box_groups
    from hydrobearing.surrogates.synthetic import CLEARANCE, LENGTH, RADIUS, VISCOSITY, synthetic_frame

    metadata = synthetic_frame(8).attrs["metadata"]
    bearing = metadata["spec"]["base"]["bearing"]
    bearing["stator_radius"] = bearing.pop("radius")  # the case's name for the bore radius
    box = _design_box_groups(metadata)
    s = lambda speed, load: VISCOSITY * speed * LENGTH * RADIUS**3 / (math.pi * load * CLEARANCE**2)  # noqa: E731
    assert box["sommerfeld"] == pytest.approx((s(50.0, 300.0), s(550.0, 10.0)), rel=1e-12)
    assert box["wear_ratio"] == pytest.approx((0.0, 50e-6 / CLEARANCE), rel=1e-12)
    assert box["preload"] == (0.0, 0.7)
    assert box["length_to_diameter"] == pytest.approx((LENGTH / (2 * RADIUS),) * 2)


def test_general_training_config_is_valid():
    from pathlib import Path

    from hydrobearing.surrogates.config import load_config

    config = load_config(Path(__file__).resolve().parents[1] / "training" / "general.toml")
    assert config.surrogates == ("ensemble",)
    assert config.ensemble["domain"]["sommerfeld"] == [0.03, 3.0]


def test_the_packaged_model_is_what_the_training_config_trains_within_its_budgets():
    """The artifact behind pretrained() records its training: the rows of training/general.toml's split plus
    its adaptive rounds (none failed), within the issue's budgets of 30,000 solves and 20 minutes of CPU."""
    from pathlib import Path

    from hydrobearing.fileio.toml import read_toml
    from hydrobearing.surrogates.config import load_config

    root = Path(__file__).resolve().parents[1]
    config = load_config(root / "training" / "general.toml")
    samples = read_toml(root / "datasets" / "general.toml", "dataset spec")["design"]["samples"]
    meta = json.loads((root / "src/hydrobearing/surrogates/pretrained/general/surrogate.json").read_text())
    record = meta["record"]
    sizes, rounds = record["sizes"], config.adaptive
    assert meta["galerkin_film"].get("terms", 1) == config.ensemble.get("galerkin_terms", 1)
    assert sizes["rows"] == samples and sizes["failed"] == 0
    assert sizes["train_final"] == sizes["train"] + rounds.rounds * rounds.samples_per_round
    assert samples + rounds.rounds * rounds.samples_per_round <= 30_000
    assert record["cpu_seconds"]["total"] <= 20 * 60


# ---------------------------------------------------------------------------------------------- UQ
# The Monte Carlo mean of the surrogate may differ from the solver's by its systematic error: bounded here by
# the mean stated 95 % half-width (errors of neighbouring samples are correlated, so they do not average out).
MC_SAMPLES = 16


def test_uq_example_spec_loads_with_the_new_parameters():
    from pathlib import Path

    from hydrobearing import uq

    spec = uq.load_spec(Path(__file__).resolve().parents[1] / "uq" / "general-tolerances.toml")
    assert set(spec.parameter_names) == {"oil_temperature", "clearance", "length", "stator_radius"}
    # Vogel's law at the base temperature gives the base viscosity of the case.
    assert spec.viscosity_law.viscosity(50.0) == pytest.approx(spec.case["fluid"]["viscosity"], rel=1e-3)


def test_uq_oil_temperature_needs_a_viscosity_law():
    from hydrobearing import uq

    data = {
        "case": {"operation": {"speed": 100.0, "load": 10.0}},
        "parameters": {"oil_temperature": {"distribution": "uniform", "lower": 40.0, "upper": 60.0}},
        "evaluator": {"kind": "solver"},
    }
    with pytest.raises(InvalidParameterError, match=r"oil_temperature needs a \[viscosity_law\]"):
        uq.spec_from_dict(data)


def test_surrogate_monte_carlo_agrees_with_solver_monte_carlo(model):
    from pathlib import Path

    from hydrobearing import uq
    from hydrobearing.uq.evaluators import SolverEvaluator, SurrogateEvaluator

    spec = uq.load_spec(Path(__file__).resolve().parents[1] / "uq" / "general-tolerances.toml")
    samples = uq.sample_inputs(spec, n=MC_SAMPLES, seed=5)
    by_surrogate = SurrogateEvaluator(model, spec)(samples)
    by_solver = SolverEvaluator(spec, workers=1)(samples)
    assert not by_solver.failed.any() and not by_surrogate.outside.any()
    names = ["eccentricity_ratio", *groups.STIFFNESS, *groups.DAMPING]
    err = by_surrogate.outputs[names].to_numpy() - by_solver.outputs[names].to_numpy()
    half = Z95 * by_surrogate.uncertainty[[f"{n}_std" for n in names]].to_numpy()
    assert np.mean(np.abs(err) <= half) >= FAST_COVERAGE
    mean_gap = np.abs(err.mean(axis=0))
    assert np.all(mean_gap <= half.mean(axis=0)), dict(zip(names, mean_gap / half.mean(axis=0), strict=True))
    share = by_surrogate.surrogate_error_share()
    assert set(names) <= set(share.index) and np.all(share[names] >= 0)


def test_uq_report_shows_the_surrogate_error_share(model, tmp_path):
    """The UQ report of a surrogate study gives, per output, mean(σ²)/var: the spread its own error explains."""
    import json
    from pathlib import Path

    import pandas as pd

    from hydrobearing import uq

    spec = uq.load_spec(Path(__file__).resolve().parents[1] / "uq" / "general-tolerances.toml")
    spec = uq.spec_from_dict({**spec.source, "n_samples": 64, "sobol": {"enabled": False}})
    result = uq.run_uq(spec, predictor=model, outdir=tmp_path)
    share = result.evaluation.surrogate_error_share()
    table = pd.read_csv(tmp_path / "statistics.csv").set_index("name")
    for name in ("eccentricity_ratio", "kxx", "cyy"):
        # Independent arithmetic on the saved samples and error bars.
        assert table.loc[name, "surrogate_error_share"] == pytest.approx(share[name], rel=1e-9)
        sigma = result.evaluation.uncertainty[f"{name}_std"].to_numpy()
        values = result.evaluation.outputs[name].to_numpy()
        assert share[name] == pytest.approx(np.mean(sigma**2) / np.var(values), rel=1e-9)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["surrogate_error_share"]["kxx"] == pytest.approx(share["kxx"], rel=1e-9)
    report = (tmp_path / "report.md").read_text()
    assert "surrogate_error_share" in report and "mean(σ_surrogate²) / var(output)" in report


@pytest.fixture(scope="module")
def adaptive_data(tmp_path_factory):
    """A tiny general dataset (60 samples of datasets/general.toml on a 32 x 8 grid) for the adaptive rounds."""
    from pathlib import Path

    from hydrobearing import datasets
    from hydrobearing.fileio.toml import read_toml

    root = Path(__file__).resolve().parents[1]
    data = read_toml(root / "datasets" / "general.toml", "dataset spec")
    data["base"]["grid"] = {"n_theta": 32, "n_z": 8}
    data["design"].update(samples=60, seed=3)
    out = tmp_path_factory.mktemp("adaptive") / "data"
    datasets.generate(datasets.load_spec(data), out, workers=1, progress=False)
    return out


def _adaptive_config(data, out, **adaptive):
    from hydrobearing.surrogates.config import config_from_dict

    return config_from_dict(
        {
            "name": "tiny",
            "surrogates": ["ensemble"],
            "output_dir": str(out),
            "data": {"dataset": str(data)},
            "split": {"validation": 0.2, "test": 0.2, "train_size": 20, "seed": 0},
            "ensemble": {"members": 3, "seed": 0},
            "nn": {"hidden_layers": [8, 8], "max_epochs": 3, "patience": 5, "optimizer": "lbfgs", "device": "cpu"},
            "adaptive": {
                "rounds": 1,
                "samples_per_round": 6,
                "candidates": 40,
                "seed": 1,
                "workers": 1,
                "members": 2,
                "max_epochs": 1,
                **adaptive,
            },
        }
    )


def test_adaptive_rounds_add_solved_rows_and_compare_with_plain_lhs(tmp_path, adaptive_data):
    """[adaptive]: one round on a tiny general dataset (32 x 8 grid) solves the picked candidates, adds them to
    the training rows, refits, and scores a plain-LHS fit of the same size beside it; the curve is drawn. The
    model that only picks the samples is the cheaper one ``[adaptive] members`` and ``max_epochs`` ask for."""
    from hydrobearing import datasets
    from hydrobearing.surrogates.train_general import train_general

    frame = datasets.load(adaptive_data)
    config = _adaptive_config(adaptive_data, tmp_path / "models", criterion="disagreement_or_error", stop_at_goal=True)
    messages: list[str] = []
    spent = time.process_time()
    result = train_general(config, frame, tmp_path / "models", log=messages.append)
    spent = time.process_time() - spent
    # Everything ran in this process (workers = 1): the training's CPU is within this process's clock and
    # counts each fit once; the adaptive solves are left out of it.
    cpu = result["cpu_seconds"]
    assert 0 < cpu["fits"] < cpu["total"] <= spent
    assert cpu["total"] == pytest.approx(cpu["fits"] + cpu["main"])
    assert any(m.startswith("training CPU: ") for m in messages)
    members = [m.strip() for m in messages if m.strip().startswith("member ")]
    # the picking model: 2 members of 1 epoch; then the final model and the plain-LHS one: 3 of 3 epochs
    assert members[:2] == ["member 1/2: 1 epochs, best 1", "member 2/2: 1 epochs, best 1"]
    assert [m.split(":")[0] for m in members[2:]] == ["member 1/3", "member 2/3", "member 3/3"] * 2
    assert all(m.split(": ")[1].startswith("3 epochs") for m in members[2:])
    assert len(result["model"].ensemble_.members_) == 3
    # the round's solved samples are kept beside the model
    assert len(pd.read_parquet(tmp_path / "models" / "adaptive_rows.parquet")) == 6
    curve = result["curve"]
    assert list(curve["stage"]) == ["initial", "adaptive 1", "plain lhs"]
    assert list(curve["train_size"]) == [20, 26, 26]
    assert result["sizes"]["train"] == 26 and result["solve_seconds"] > 0
    assert (tmp_path / "models" / "adaptive_curve.png").stat().st_size > 10_000
    saved = pd.read_csv(tmp_path / "models" / "adaptive_curve.csv")
    assert saved["coefficient_p95"].between(0, 10).all()
    # The saved model keeps the case its rows were solved in (a re-solve of a query needs it).
    from hydrobearing.surrogates.general import base_of

    assert load(result["model_dir"]).base_case_ == base_of(frame)
    # the tiny model is far from the goal: stop_at_goal let the round run
    assert result["rounds_run"] == 1 and not result["stopped_at_goal"]


def test_adaptive_rounds_stop_once_the_goal_is_met(tmp_path, adaptive_data, monkeypatch):
    """[adaptive] stop_at_goal: once a round's model meets the accuracy goal on the validation rows no more
    samples are solved, and the final model (not the cheaper one that picks samples) is fitted on the rows so
    far. A goal every model meets stands in for a model good enough; without the option the round runs."""
    from hydrobearing import datasets
    from hydrobearing.surrogates.train_general import train_general

    frame = datasets.load(adaptive_data)
    monkeypatch.setattr(
        metrics,
        "GOAL",
        {"coefficient_p95": 1e9, "coefficient_max": 1e9, "eccentricity_max": 1e9, "attitude_deg_max": 1e9},
    )
    messages: list[str] = []
    config = _adaptive_config(adaptive_data, tmp_path / "stop", rounds=3, stop_at_goal=True)
    result = train_general(config, frame, tmp_path / "stop", log=messages.append)
    assert result["rounds_run"] == 0 and result["stopped_at_goal"] and result["solve_seconds"] == 0
    assert any(m.startswith("round 0's model meets the goal on the 12 validation rows") for m in messages)
    members = [m.strip() for m in messages if m.strip().startswith("member ")]
    # the picking model (2 members of 1 epoch), then the final one: 3 members of 3 epochs
    assert [m.split(":")[0] for m in members] == ["member 1/2", "member 2/2", "member 1/3", "member 2/3", "member 3/3"]
    assert len(result["model"].ensemble_.members_) == 3 and result["sizes"]["train"] == 20
    assert list(result["curve"]["stage"]) == ["initial", "final"]
    assert not (tmp_path / "stop" / "adaptive_rows.parquet").exists()
    saved = json.loads((tmp_path / "stop" / "ensemble" / "surrogate.json").read_text())["record"]
    assert saved["adaptive_rounds"] == {"run": 0, "stopped_at_goal": True}
    # the same goal without the option: the round runs
    config = _adaptive_config(adaptive_data, tmp_path / "all", rounds=1)
    assert train_general(config, frame, tmp_path / "all", log=lambda m: None)["rounds_run"] == 1


def test_stop_at_goal_is_a_boolean():
    from hydrobearing.surrogates.config import config_from_dict

    with pytest.raises(InvalidParameterError, match=r"adaptive\.stop_at_goal must be true or false; got 'yes'"):
        config_from_dict(
            {"data": {"dataset": "d"}, "surrogates": ["ensemble"], "adaptive": {"rounds": 1, "stop_at_goal": "yes"}}
        )

"""Surrogate answers where the error bar is narrow, solver answers where it is wide (``surrogates.refine``).

The re-solved rows are checked against the solver run directly on a case built here by hand (not through the
surrogate's stored base case), so a wrong grid, film or cavitation model in the base case would show.
"""

from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pandas as pd
import pytest

from hydrobearing.errors import ArtifactError, HydrobearingError, InvalidParameterError
from hydrobearing.names import DAMPING, STIFFNESS
from hydrobearing.surrogates import PRETRAINED, groups, load, pretrained
from hydrobearing.surrogates.ensemble import Z95
from hydrobearing.surrogates.refine import Tolerance, band_exceeds, coefficient_band, predict_or_solve
from test_surrogates_general import bearing_query, solve

# The same solver on the same case: the equilibrium is converged to a residual of 1e-8 of the load, so the
# answers agree to about that (relative), not to the last digit (the two paths build the case differently).
SAME_SOLVE_REL = 1e-6
WIDE_OPEN = Tolerance(coefficient=1e9, eccentricity=1e9, attitude_deg=1e9)
CLOSED = Tolerance(coefficient=1e-12, eccentricity=1e-12, attitude_deg=1e-12)


@pytest.fixture(scope="module")
def model():
    return pretrained()


def queries() -> pd.DataFrame:
    """Three bearings unlike the training base case, inside the published domain."""
    return pd.DataFrame(
        [
            bearing_query(0.04, 1.2e-3, 0.5, 0.02, 400.0, 0.4, preload=0.2, wear_ratio=0.1, gamma=5.0),
            bearing_query(0.08, 8e-4, 0.8, 0.04, 150.0, 1.5, preload=0.5),
            bearing_query(0.02, 2e-3, 0.3, 0.01, 900.0, 0.08, wear_ratio=0.3, gamma=-20.0),
        ]
    )


def prediction(**bands) -> pd.DataFrame:
    """One predicted row of unit K and C entries (largest |entry| 2), with the given 95 % half-bands."""
    row = {n: 1.0 for n in groups.OUTPUTS} | {"kxy": 2.0, "cxy": -2.0}
    row |= {f"{n}_std": 0.0 for n in groups.OUTPUTS}
    row |= {f"{n}_std": half / Z95 for n, half in bands.items()}
    return pd.DataFrame([row])


def _widest_band(predicted: pd.DataFrame) -> np.ndarray:
    widest = np.zeros(len(predicted))
    for names in (STIFFNESS, DAMPING):
        half = Z95 * predicted[[f"{n}_std" for n in names]].to_numpy()
        widest = np.maximum(widest, half.max(axis=1) / np.abs(predicted[list(names)].to_numpy()).max(axis=1))
    return widest


def test_band_is_judged_against_the_matrix_largest_entry_and_absolutely_for_position():
    tol = Tolerance(coefficient=0.03, eccentricity=0.01, attitude_deg=1.0)
    assert coefficient_band(prediction(kyy=0.059))[0] == pytest.approx(0.0295)  # half-band / largest entry 2
    assert not band_exceeds(prediction(kyy=0.059, cxx=0.059), tol)[0]  # 0.059 / 2 < 3 %
    assert band_exceeds(prediction(kyy=0.061), tol)[0]  # 0.061 / 2 > 3 %
    assert band_exceeds(prediction(cyx=0.061), tol)[0]
    assert not band_exceeds(prediction(eccentricity_ratio=0.0099, attitude_angle_deg=0.99), tol)[0]
    assert band_exceeds(prediction(eccentricity_ratio=0.0101), tol)[0]
    assert band_exceeds(prediction(attitude_angle_deg=1.01), tol)[0]
    assert band_exceeds(prediction(kxx=math.nan), tol)[0]  # an unknown band is not a narrow one


def test_tolerance_and_workers_are_checked(model):
    with pytest.raises(InvalidParameterError, match=r"tolerance\.coefficient"):
        Tolerance(coefficient=0.0)
    with pytest.raises(InvalidParameterError, match=r"tolerance\.attitude_deg.*deg"):
        Tolerance(attitude_deg=-1.0)
    with pytest.raises(InvalidParameterError, match="workers"):
        predict_or_solve(model, queries(), workers=0)


def test_narrow_bands_keep_the_surrogate_answer(model):
    q = queries()
    out = predict_or_solve(model, q, WIDE_OPEN)
    expected = model.predict(q)
    pd.testing.assert_frame_equal(out[expected.columns], expected)
    assert (out["source"] == "surrogate").all() and out["reason"].isna().all()


def test_wide_bands_get_the_solver_answer_on_the_training_case(model):
    q = queries()
    out = predict_or_solve(model, q, CLOSED)
    assert (out["source"] == "solver").all()
    grid = model.record_["dataset"]["grid"]
    for i, query in q.iterrows():
        direct = solve(query.to_dict(), grid["n_theta"], grid["n_z"])
        for name in groups.OUTPUTS:
            assert out.loc[i, name] == pytest.approx(direct[name], rel=SAME_SOLVE_REL, abs=1e-12), name
            assert out.loc[i, f"{name}_std"] == 0.0


def test_only_the_rows_whose_band_is_too_wide_are_solved(model):
    q = queries()
    predicted = model.predict(q)
    # A K/C tolerance between the rows' own widest bands: the rows above it are solved, the others kept.
    widest = _widest_band(predicted)
    cut = float(np.median(widest))
    tol = Tolerance(coefficient=cut, eccentricity=1e9, attitude_deg=1e9)
    out = predict_or_solve(model, q, tol)
    solved = widest > cut
    assert solved.any() and not solved.all()
    assert list(out["source"]) == ["solver" if s else "surrogate" for s in solved]
    kept = ~solved
    pd.testing.assert_frame_equal(out.loc[kept, predicted.columns], predicted.loc[kept])


def test_a_failed_solve_is_reported_not_answered(model, monkeypatch):
    import hydrobearing.datasets.evaluate as evaluate

    def fails(case, keep_pressure):
        raise HydrobearingError("equilibrium not found (test)")

    monkeypatch.setattr(evaluate, "solve_sample", fails)
    out = predict_or_solve(model, queries().iloc[:1], CLOSED)
    assert out.loc[0, "source"] == "failed"
    assert "equilibrium not found" in out.loc[0, "reason"]
    assert out.loc[0, list(groups.OUTPUTS)].isna().all()


def test_a_surrogate_saved_without_its_base_case_cannot_resolve(tmp_path):
    shutil.copytree(PRETRAINED, tmp_path / "old")
    meta_path = tmp_path / "old" / "surrogate.json"
    meta = json.loads(meta_path.read_text())
    del meta["base_case"]
    meta_path.write_text(json.dumps(meta))
    old = load(tmp_path / "old")
    assert old.predict(queries()).shape[0] == 3  # it still predicts
    with pytest.raises(ArtifactError, match="base case"):
        predict_or_solve(old, queries())


# ---------------------------------------------------------------------------------------------- CLI
def _flags(query: pd.Series) -> list[str]:
    return [f for name, v in query.items() for f in (f"--{name.replace('_', '-')}", repr(float(v)))]


def test_cli_refine_tells_which_rows_the_solver_answered(capsys):
    from hydrobearing.commands.cli import main

    q = queries().iloc[1]
    assert main(["predict", "pretrained", *_flags(q), "--refine", "--json"]) == 0
    captured = capsys.readouterr()
    (record,) = json.loads(captured.out)  # strict JSON on stdout, the summary on stderr
    assert record["source"] in ("surrogate", "solver")
    assert "re-solved with the solver" in captured.err
    assert main(["predict", "pretrained", *_flags(q), "--refine", "--tolerance", "0", "--json"]) == 2
    assert "tolerance.coefficient" in capsys.readouterr().err
    assert main(["predict", "pretrained", *_flags(q), "--tolerance", "0.02"]) == 2
    assert "apply with --refine only" in capsys.readouterr().err
    # A --workers given without --refine is refused even at its default value, not silently ignored.
    assert main(["predict", "pretrained", *_flags(q), "--workers", "1"]) == 2
    assert "apply with --refine only" in capsys.readouterr().err


def test_cli_refine_exits_nonzero_when_a_solve_fails(capsys, monkeypatch):
    import hydrobearing.datasets.evaluate as evaluate
    from hydrobearing.commands.cli import main

    def fails(case, keep_pressure):
        raise HydrobearingError("equilibrium not found (test)")

    monkeypatch.setattr(evaluate, "solve_sample", fails)
    args = ["predict", "pretrained", *_flags(queries().iloc[0]), "--refine", "--tolerance", "1e-12", "--json"]
    assert main(args) == 1
    captured = capsys.readouterr()
    assert json.loads(captured.out)[0]["kxx"] is None  # NaN is null in strict JSON
    assert "a re-solve failed" in captured.err and "equilibrium not found" in captured.err


# ---------------------------------------------------------------------------------------------- UQ
def test_refined_monte_carlo_takes_the_solver_where_the_band_is_wide(model):
    from pathlib import Path

    from hydrobearing import uq
    from hydrobearing.uq.evaluators import SolverEvaluator, SurrogateEvaluator

    spec = uq.load_spec(Path(__file__).resolve().parents[1] / "uq" / "general-tolerances.toml")
    samples = uq.sample_inputs(spec, n=8, seed=5)
    plain = SurrogateEvaluator(model, spec)(samples)
    both = pd.concat([plain.outputs, plain.uncertainty], axis=1)
    cut = float(np.median(_widest_band(both)))
    # Here every ε band is wider than the goal's 0.01 (about 0.016), so ε and φ are let through and the K/C
    # cut splits the samples.
    tolerance = Tolerance(coefficient=cut, eccentricity=1e9, attitude_deg=1e9)
    refined = SurrogateEvaluator(model, spec, refine=True, tolerance=tolerance)(samples)
    by_solver = SolverEvaluator(spec, workers=1)(samples)
    solved = refined.solved
    assert solved.any() and not solved.all() and refined.n_solved == solved.sum()
    names = ["eccentricity_ratio", *STIFFNESS, *DAMPING]
    np.testing.assert_allclose(
        refined.outputs.loc[solved, names], by_solver.outputs.loc[solved, names], rtol=SAME_SOLVE_REL
    )
    assert (refined.uncertainty.loc[solved] == 0).all().all()
    pd.testing.assert_frame_equal(refined.outputs.loc[~solved], plain.outputs.loc[~solved])


def test_uq_spec_refine_keys_are_checked():
    from hydrobearing import uq

    def spec(**evaluator):
        return uq.spec_from_dict(
            {
                "case": {"operation": {"speed": 100.0, "load": 10.0}},
                "n_samples": 1024,
                "parameters": {"load": {"distribution": "uniform", "lower": 5.0, "upper": 15.0}},
                "evaluator": evaluator,
            }
        )

    ok = spec(kind="surrogate", model="pretrained", refine=True, tolerance=0.02, workers=2)
    assert ok.evaluator.refine and ok.evaluator.tolerance == 0.02 and ok.evaluator.workers == 2
    with pytest.raises(InvalidParameterError, match=r"evaluator\.tolerance applies with evaluator\.refine"):
        spec(kind="surrogate", model="pretrained", tolerance=0.02)
    with pytest.raises(InvalidParameterError, match=r"evaluator\.refine applies to the surrogate"):
        spec(kind="solver", refine=True)
    with pytest.raises(InvalidParameterError, match=r"evaluator\.workers"):
        spec(kind="surrogate", model="pretrained", workers=2)
    with pytest.raises(InvalidParameterError, match=r"evaluator\.tolerance"):
        spec(kind="surrogate", model="pretrained", refine=True, tolerance=-1.0)

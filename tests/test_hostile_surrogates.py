"""Hostile inputs and faults against surrogates, training and UQ (issue 10).

Each test is one defect class and fails on the code before the fix: tampered artifacts loading silently, a
study of another bearing answered with the trained bearing's numbers, NaN for impossible queries, warnings
inside ``--json`` output, an unreachable tracking server retried for minutes, a chain that fails after
saving a model, and a study with no successful sample exiting 0.
"""

from __future__ import annotations

import copy
import json
import shutil
import time
from dataclasses import replace
from pathlib import Path

import pytest

from hydrobearing import errors
from hydrobearing.commands.cli import main
from hydrobearing.errors import ArtifactError, InvalidParameterError
from hydrobearing.surrogates import BearingSurrogate, load
from hydrobearing.surrogates.synthetic import synthetic_frame

ROOT = Path(__file__).resolve().parents[1]
#: The training bearing of these tests: the paper-comparison bore on a coarse grid.
BASE = {
    "bearing": {"geometry": "elliptical", "stator_radius": 0.015, "clearance": 90e-6, "length": 0.02},
    "fluid": {"viscosity": 0.05449},
    "operation": {"speed": 261.8, "load": 100.0},
    "grid": {"n_theta": 24, "n_z": 6},
}
#: Seconds within which an unreachable tracking server must be reported, MLflow already imported: the probe
#: waits at most 5 s; the margin is a loaded machine. Before the fix MLflow retried for 4–5 minutes.
UNREACHABLE_WITHIN_S = 10.0
#: A local port nothing listens on: the connection is refused at once, no network needed.
DEAD_URI = "http://127.0.0.1:9"


@pytest.fixture(scope="module")
def model_dir(tmp_path_factory) -> Path:
    frame = synthetic_frame(80, seed=2)
    frame.attrs["metadata"]["spec"]["base"] = copy.deepcopy(BASE)
    model = BearingSurrogate("pce", {"orders": [1, 2], "solvers": ["lstsq"]}).fit(frame)
    return model.save(tmp_path_factory.mktemp("models") / "pce")


@pytest.fixture
def copied(model_dir, tmp_path) -> Path:
    target = tmp_path / "pce"
    shutil.copytree(model_dir, target)
    return target


# -- 5: every artifact file is covered by a checksum --------------------------------------------------------
@pytest.mark.parametrize(
    ("name", "change"),
    [
        ("surrogate.json", lambda m: m.update(clearance=200e-6)),
        ("surrogate.json", lambda m: m["bounds"]["speed"].__setitem__(1, 5000.0)),
        ("pce.json", lambda m: m["input_scaler"].__setitem__("low", [v * 2 for v in m["input_scaler"]["low"]])),
    ],
    ids=["clearance", "widened-bounds", "scaler"],
)
def test_a_changed_artifact_file_is_refused(copied, name, change):
    meta = json.loads((copied / name).read_text())
    change(meta)
    (copied / name).write_text(json.dumps(meta))
    with pytest.raises(ArtifactError, match=rf"{name} is corrupt or was changed after saving"):
        load(copied)


def test_an_artifact_without_its_manifest_is_refused(copied):
    (copied / "checksums.json").unlink()
    with pytest.raises(ArtifactError, match=r"has no checksums\.json"):
        load(copied)


# -- 3: a base case the surrogate cannot represent is refused, naming what differs -------------------------
def test_the_training_base_case_is_represented(model_dir):
    assert load(model_dir).base_case_mismatch(BASE) == []


@pytest.mark.parametrize(
    ("table", "key", "value", "named"),
    [
        ("bearing", "clearance", 200e-6, "bearing.clearance"),
        ("fluid", "viscosity", 0.5449, "fluid.viscosity"),
        ("bearing", "geometry", "cylindrical", "bearing.geometry"),
        ("bearing", "stator_radius", 0.02, "bearing.stator_radius"),
        ("grid", "n_theta", 48, "grid.n_theta"),
    ],
)
def test_another_bearing_is_named_in_the_mismatch(model_dir, table, key, value, named):
    case = copy.deepcopy(BASE)
    case[table][key] = value
    assert [d.split(":")[0] for d in load(model_dir).base_case_mismatch(case)] == [named]


def test_a_uq_study_of_another_bearing_through_the_surrogate_is_refused(model_dir):
    from hydrobearing.uq import spec_from_dict
    from hydrobearing.uq.evaluators import make_evaluator

    case = copy.deepcopy(BASE)
    case["bearing"]["clearance"] = 200e-6
    spec = spec_from_dict(
        {
            "name": "other-bearing",
            "case": case,
            "n_samples": 64,
            "parameters": {"speed": {"distribution": "uniform", "lower": 100.0, "upper": 200.0}},
            "evaluator": {"kind": "surrogate", "model": str(model_dir)},
            "tracking": {"enabled": False},
        }
    )
    with pytest.raises(InvalidParameterError, match=r"bearing\.clearance: trained 9e-05, given 0\.0002"):
        make_evaluator(spec)


# -- 6, 12: impossible queries refused; stdout JSON strict, warnings on stderr ------------------------------
@pytest.mark.parametrize(("speed", "load_n", "match"), [(-300.0, 100.0, "speed must be in"), (300.0, 0.0, "load must")])
def test_predict_refuses_impossible_inputs(model_dir, capsys, speed, load_n, match):
    code = main(
        [
            "predict",
            str(model_dir),
            "--speed",
            str(speed),
            "--load",
            str(load_n),
            "--preload",
            "0.1",
            "--wear-depth",
            "0",
        ]
    )
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and match in err


def test_predict_json_outside_the_box_is_strict_json_with_the_warning_on_stderr(model_dir, capsys):
    code = main(
        [
            "predict",
            str(model_dir),
            "--speed",
            "900",
            "--load",
            "100",
            "--preload",
            "0.1",
            "--wear-depth",
            "0",
            "--json",
        ]
    )
    out, err = capsys.readouterr()
    assert code == 0
    records = json.loads(out, parse_constant=lambda token: pytest.fail(f"non-strict JSON token {token}"))
    assert records[0]["outside_training_box"] is True
    assert "outside the training box" in err


# -- 10: tracking failures are fast and lose nothing ---------------------------------------------------------
def test_an_unreachable_tracking_server_is_reported_in_seconds():
    from hydrobearing import tracking

    start = time.monotonic()
    with pytest.raises(errors.TrackingError, match=r"http://127\.0\.0\.1:9 is unreachable.*--no-tracking"):
        tracking.check_store(DEAD_URI)
    assert time.monotonic() - start < UNREACHABLE_WITHIN_S


def test_train_with_an_unreachable_server_stops_before_reading_or_training(tmp_path, capsys):
    code = main(
        [
            "train",
            str(ROOT / "training" / "smoke.toml"),
            "--tracking-uri",
            DEAD_URI,
            "--output-dir",
            str(tmp_path / "models"),
            "--dataset",
            str(tmp_path / "no-such-dataset"),
        ]
    )
    err = capsys.readouterr().err
    assert code == 2 and DEAD_URI in err and "--no-tracking" in err
    assert not (tmp_path / "models").exists()  # checked before anything was read or trained


def test_an_invalid_registered_model_name_is_refused_before_training(tmp_path):
    from hydrobearing.surrogates.config import load_config
    from hydrobearing.surrogates.train import train

    config = load_config(ROOT / "training" / "smoke.toml")
    config = replace(config, tracking=replace(config.tracking, registered_model="smoke/v1"))
    with pytest.raises(errors.TrackingError, match=r"tracking\.registered_model is not a valid MLflow model name"):
        train(config, tracking_uri=f"sqlite:///{tmp_path}/mlflow.db", output_dir=tmp_path / "models")
    assert not (tmp_path / "models").exists()


def test_a_uq_study_with_an_unreachable_server_writes_nothing(tmp_path):
    from hydrobearing.uq import run_uq, spec_from_dict

    spec = spec_from_dict(
        {
            "name": "tracked",
            "case": BASE,
            "n_samples": 8,
            "parameters": {"speed": {"distribution": "uniform", "lower": 100.0, "upper": 200.0}},
            "evaluator": {"kind": "solver", "workers": 1},
            "tracking": {"enabled": True, "uri": DEAD_URI},
        }
    )
    with pytest.raises(errors.TrackingError, match="unreachable"):
        run_uq(spec, outdir=tmp_path / "report")
    assert not (tmp_path / "report").exists()


# -- 15: the shipped quick chain works; an unfittable surrogate says so before training ---------------------
def test_a_pce_that_cannot_be_fitted_is_refused_before_anything_is_trained(tmp_path):
    from hydrobearing.surrogates.config import load_config
    from hydrobearing.surrogates.train import train

    config = load_config(ROOT / "training" / "smoke.toml")
    frame = synthetic_frame(8, seed=3)  # 4 training rows after the split: the order-1 PCE needs 6
    with pytest.raises(
        InvalidParameterError, match=r"4 training rows cannot fit any PCE candidate.*nothing was trained"
    ):
        train(config, frame=frame, tracking=False, output_dir=tmp_path / "models")
    assert not any((tmp_path / "models").glob("*/surrogate.json"))


def test_the_shipped_smoke_spec_and_config_work_together(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["generate", str(ROOT / "datasets" / "smoke.toml"), "--workers", "1", "--no-progress"]) == 0
    assert main(["train", str(ROOT / "training" / "smoke.toml"), "--no-tracking"]) == 0
    assert (tmp_path / "models" / "smoke" / "pce" / "surrogate.json").is_file()
    assert "best:" in capsys.readouterr().out


# -- 16: a study where every sample failed says so and exits non-zero ---------------------------------------
def test_a_solver_study_where_every_sample_failed_exits_non_zero_with_reasons(tmp_path, capsys):
    spec_path = tmp_path / "uq.toml"
    spec_path.write_text(
        """
name = "hopeless"
n_samples = 4
[case.bearing]
stator_radius = 0.015
clearance = 90e-6
length = 0.02
[case.fluid]
viscosity = 0.05449
[case.operation]
speed = 261.8
load = 1e30
[case.grid]
n_theta = 24
n_z = 6
[parameters.speed]
distribution = "uniform"
lower = 100.0
upper = 200.0
[evaluator]
kind = "solver"
workers = 1
[tracking]
enabled = false
"""
    )
    code = main(["uq", str(spec_path), "--out", str(tmp_path / "report")])
    err = capsys.readouterr().err
    assert code == 2
    assert "all 4 samples failed" in err and "not converged" in err


def test_run_uq_raises_study_error_when_nothing_succeeded():
    from hydrobearing.uq import run_uq, spec_from_dict

    case = copy.deepcopy(BASE)
    case["operation"]["load"] = 1e30
    spec = spec_from_dict(
        {
            "name": "hopeless",
            "case": case,
            "n_samples": 4,
            "parameters": {"speed": {"distribution": "uniform", "lower": 100.0, "upper": 200.0}},
            "evaluator": {"kind": "solver", "workers": 1},
            "tracking": {"enabled": False},
        }
    )
    with pytest.raises(errors.StudyError, match="all 4 samples failed"):
        run_uq(spec)


# -- 11: a ragged correlation matrix is refused naming the key ---------------------------------------------
def test_a_ragged_correlation_matrix_is_refused_naming_the_key():
    from hydrobearing.uq import spec_from_dict

    with pytest.raises(InvalidParameterError, match=r"correlation\.matrix must be a square table of numbers"):
        spec_from_dict(
            {
                "name": "ragged",
                "case": BASE,
                "n_samples": 64,
                "parameters": {
                    "speed": {"distribution": "uniform", "lower": 100.0, "upper": 200.0},
                    "load": {"distribution": "uniform", "lower": 50.0, "upper": 150.0},
                },
                "correlation": {"parameters": ["speed", "load"], "matrix": [[1.0, 0.2], [0.2]]},
                "evaluator": {"kind": "solver"},
                "tracking": {"enabled": False},
            }
        )

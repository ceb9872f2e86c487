"""``hydrobearing uq SPEC`` on a saved surrogate: the printed table, the report folder, refusals."""

from __future__ import annotations

import json

import pytest

from hydrobearing.commands.cli import main

SPEC = """
name = "cli"
n_samples = 1024
outputs = ["eccentricity_ratio", "kxx", "kxy"]   # fewer figure panels: a faster test
sampling = "sobol"
seed = 4

[case.bearing]
geometry = "elliptical"
stator_radius = 0.015
clearance = 90e-6
length = 0.02
preload = 0.4
wear_depth = 10e-6   # inside the training box

[case.fluid]
viscosity = 0.05449

[case.operation]
speed = 261.8
load = 100.0

[parameters.load]
distribution = "{dist}"
{load}

[parameters.speed]
distribution = "uniform"
lower = 200.0
upper = 300.0

[evaluator]
kind = "surrogate"
model = "{model}"

[sobol]
n_base = 1024
n_bootstrap = 10

[export]
speeds = [100.0, 300.0]
n_samples = 8
"""


@pytest.fixture(scope="module")
def model_dir(tmp_path_factory):
    from hydrobearing.surrogates.base import BearingSurrogate
    from hydrobearing.surrogates.synthetic import synthetic_frame

    frame = synthetic_frame(400, seed=1)
    model = BearingSurrogate(kind="pce", params={"orders": (2, 3), "solvers": ("lstsq",)}).fit(frame)
    path = tmp_path_factory.mktemp("model") / "pce"
    model.save(path)
    return path


def _write(tmp_path, model_dir, dist="truncnormal", load="mean = 100.0\nstd = 20.0\nlower = 40.0\nupper = 160.0"):
    spec = tmp_path / "study.toml"
    spec.write_text(SPEC.format(model=model_dir.as_posix(), dist=dist, load=load))
    return spec


def test_uq_command_prints_and_writes_report(tmp_path, model_dir, capsys):
    spec = _write(tmp_path, model_dir)
    out = tmp_path / "report"
    assert main(["uq", str(spec), "--out", str(out), "--no-tracking"]) == 0
    text = capsys.readouterr().out
    assert "1024 samples (sobol)" in text and "kxx" in text and "P(kxx - kxy < 0)" in text
    for name in ("report.md", "statistics.csv", "histograms.png", "convergence.png", "sobol.png", "ross_export.json"):
        assert (out / name).is_file(), name
    assert json.loads((out / "summary.json").read_text())["n_outside_training_box"] == 0


def test_uq_command_refuses_outside_box_then_allows(tmp_path, model_dir, capsys):
    # A normal load reaches above 300 N, the training box's upper end, in ~7 % of the samples.
    spec = _write(tmp_path, model_dir, dist="normal", load="mean = 270.0\nstd = 20.0")
    assert main(["uq", str(spec), "--out", str(tmp_path / "r1"), "--no-tracking"]) == 2
    err = capsys.readouterr().err
    assert "error:" in err and "samples lie outside the surrogate's training box (load:" in err
    assert main(["uq", str(spec), "--out", str(tmp_path / "r2"), "--no-tracking", "--allow-outside"]) == 0
    assert "note:" in capsys.readouterr().out


def test_uq_command_n_samples_override(tmp_path, model_dir, capsys):
    spec = _write(tmp_path, model_dir)
    assert main(["uq", str(spec), "--out", str(tmp_path / "r"), "--no-tracking", "--n-samples", "256"]) == 0
    assert "256 samples" in capsys.readouterr().out


def test_uq_command_checks_against_the_solver(tmp_path, model_dir, capsys):
    # The synthetic surrogate is not a model of this solver: the check must run and flag the gaps.
    spec = _write(tmp_path, model_dir)
    metrics = tmp_path / "pce_test_metrics.csv"
    metrics.write_text("output,r2,rmse\neccentricity_ratio,0.999,1e-4\nkxx,0.999,1e3\n")
    out = tmp_path / "r"
    argv = ["uq", str(spec), "--out", str(out), "--no-tracking", "--check-solver", "4", "--test-metrics", str(metrics)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "surrogate vs solver on 4 samples" in text and "EXCEEDED" in text and "wall-time ratio" in text
    table = (out / "solver_check.csv").read_text()
    assert table.startswith("output,n,") and "kxx" in table


def test_check_solver_needs_test_metrics(tmp_path, model_dir, capsys):
    spec = _write(tmp_path, model_dir)
    assert main(["uq", str(spec), "--no-tracking", "--check-solver", "4"]) == 2
    assert "--check-solver needs --test-metrics" in capsys.readouterr().err


def test_model_option_turns_a_solver_study_into_a_surrogate_study(tmp_path, model_dir, capsys):
    spec = _write(tmp_path, model_dir)
    text = spec.read_text().replace('kind = "surrogate"', 'kind = "solver"\nworkers = 1')
    text = text.replace(f'model = "{model_dir.as_posix()}"\n', "").replace(
        "[sobol]\nn_base = 1024\nn_bootstrap = 10\n", ""
    )
    spec.write_text(text)
    argv = ["uq", str(spec), "--out", str(tmp_path / "r"), "--no-tracking", "--model", str(model_dir)]
    assert main(argv) == 0
    assert f"by surrogate {model_dir}" in capsys.readouterr().out

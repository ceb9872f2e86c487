"""The main job (``hydrobearing demo``) end to end on tiny inputs: dataset, the surrogates, UQ study, report.

The shipped demo inputs are the same files at full size; here they are shrunk (a few dozen samples on a
coarse grid, a short training, a small study) so the chain runs in well under a minute.
"""

from __future__ import annotations

import json
import re
import sqlite3
from pathlib import Path

import pytest

from hydrobearing.commands.cli import main
from hydrobearing.commands.pipeline import DEFAULT_DATASET_SPEC, DEFAULT_TRAINING, DEFAULT_UQ, run_demo
from hydrobearing.errors import InvalidParameterError

ROOT = Path(__file__).resolve().parents[1]


def _shrunk(tmp: Path) -> tuple[Path, Path, Path]:
    """Copies of the demo inputs with their sizes cut down (everything else as shipped)."""
    data = (ROOT / DEFAULT_DATASET_SPEC).read_text()
    # 120 samples: the ensemble needs 10 validation rows.
    assert "samples = 4000" in data and "n_theta = 128\nn_z = 32" in data
    data = data.replace("samples = 4000", "samples = 120").replace("n_theta = 128\nn_z = 32", "n_theta = 32\nn_z = 8")
    (tmp / "datasets").mkdir()
    (tmp / "datasets" / "demo.toml").write_text(data)
    training = (ROOT / DEFAULT_TRAINING).read_text()
    training = (
        training.replace("hidden_layers = [64, 64, 64]", "hidden_layers = [16, 16]")
        .replace("max_epochs = 1500", "max_epochs = 40")
        .replace("orders = [2, 3, 4, 5, 6]", "orders = [1, 2]")
        .replace('solvers = ["lstsq", "lasso_lars"]', 'solvers = ["lstsq"]')
        .replace("sizes = [100, 300, 600]", "sizes = [20]")
        .replace("max_epochs = 300", "max_epochs = 20")
        .replace("max_epochs = 700", "max_epochs = 20")
        .replace("samples_per_round = 1200", "samples_per_round = 6")
        .replace("candidates = 20000", "candidates = 60")
        .replace("max_epochs = 150", "max_epochs = 20")
    )
    # the learning curve's, the ensemble's and the adaptive round's picking model's
    assert training.count("max_epochs = 20") == 3
    assert "samples_per_round = 6" in training and "candidates = 60" in training
    (tmp / "training.toml").write_text(training)
    (tmp / "uq").mkdir()
    uq = (ROOT / DEFAULT_UQ).read_text()
    uq = uq.replace("n_samples = 65536", "n_samples = 512").replace("n_base = 4096", "n_base = 128")
    uq = uq.replace("n_bootstrap = 100", "n_bootstrap = 5").replace("n_samples = 64", "n_samples = 4")
    (tmp / "uq" / "demo.toml").write_text(uq)
    return tmp / "datasets" / "demo.toml", tmp / "training.toml", tmp / "uq" / "demo.toml"


def test_demo_inputs_ship_with_the_repository():
    for path in (DEFAULT_DATASET_SPEC, DEFAULT_TRAINING, DEFAULT_UQ):
        assert (ROOT / path).is_file(), path


def test_main_job_writes_every_stage_and_tracks_it(tmp_path):
    dataset, training, uq = _shrunk(tmp_path)
    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    result = run_demo(
        tmp_path / "report",
        dataset_spec=dataset,
        training=training,
        uq_spec=uq,
        workers=1,
        tracking_uri=uri,
        progress=False,
        log=lambda _: None,
    )
    out = tmp_path / "report"
    assert result.best_surrogate in {"nn", "pce", "ensemble"}
    report = result.report.read_text()
    for heading in ("## Dataset", "## Surrogates", "### nn", "### pce", "### ensemble", "## Uncertainty study"):
        assert heading in report
    assert "mlflow ui" in report and "120 ok" in report
    # Judged per point, with the ensemble's error bars checked on the test rows.
    assert report.count("Per point on the test split") == 3 and "inside the predicted 95 % band" in report
    # Written for the engineer: units in the tables, the probabilities explained, links that work from the folder.
    assert "(MN/m)" in report and "kN·s/m" in report and "max_abs_error" not in report
    assert "What the probabilities mean" in report and "surrogate test RMSE" in report
    links = re.findall(r"\]\(([^)]+)\)", report)
    assert links and all(not link.startswith("/") and (out / link).exists() for link in links), links
    assert (out / "uq" / "report.md").is_file() and (out / "uq" / "histograms.png").is_file()
    assert list((out / "figures" / "dataset").glob("*.png"))
    assert set(json.loads((out / "timings.json").read_text())) == {"dataset", "surrogates", "uq"}
    # training/demo.toml's adaptive round solved its picks and kept them beside the models
    assert (out / "models" / "adaptive_rows.parquet").is_file()
    # uq/demo.toml asks the solver to answer where the band is wide: done when the best has error bars.
    uq_summary = json.loads((out / "uq" / "summary.json").read_text())
    refined = "refined by the solver" in uq_summary["evaluator"]
    assert refined == (result.best_surrogate == "ensemble")
    assert uq_summary["n_solved_by_solver"] >= 0 and (refined or uq_summary["n_solved_by_solver"] == 0)
    with sqlite3.connect(tmp_path / "mlflow.db") as db:
        experiments = {row[0] for row in db.execute("select name from experiments")}
        runs = db.execute("select count(*) from runs").fetchone()[0]
    assert {"demo-surrogates", "demo-uq"} <= experiments
    assert runs >= 4  # one per surrogate and the UQ study


def test_missing_input_is_refused_with_its_name(tmp_path):
    with pytest.raises(InvalidParameterError, match="dataset_spec must be an existing file"):
        run_demo(tmp_path / "out", dataset_spec=tmp_path / "nope.toml")


def test_cli_reports_a_missing_input_as_an_error(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path / "o"), "--dataset-spec", str(tmp_path / "nope.toml")]) == 2
    assert "dataset_spec" in capsys.readouterr().err

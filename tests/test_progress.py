"""Progress displays: the training progress reports the fit's own losses, and `datasets plot` shows its count."""

from __future__ import annotations

import io

import numpy as np
import pytest

from hydrobearing.surrogates.nn import NeuralNetRegressor
from hydrobearing.surrogates.progress import TrainingProgress, format_duration


class _Recorder:
    def __init__(self):
        self.epochs = []

    def epoch(self, kind, epoch, max_epochs, train_loss, validation_loss, best_epoch, stale, patience):
        self.epochs.append((epoch, max_epochs, train_loss, validation_loss, best_epoch, stale, patience))


def _problem(n, seed):
    rng = np.random.default_rng(seed)
    X = rng.uniform(-1, 1, size=(n, 2))
    return X, np.sin(X[:, :1]) + X[:, 1:] ** 2


def test_network_reports_every_epoch_with_the_losses_it_records():
    X, y = _problem(60, 0)
    recorder = _Recorder()
    model = NeuralNetRegressor(hidden_layers=[8], max_epochs=12, patience=50, device="cpu")
    model.fit(X, y, progress=recorder)
    assert [e[0] for e in recorder.epochs] == list(range(1, model.n_epochs_ + 1))
    assert [e[3] for e in recorder.epochs] == model.history_["validation_loss"]
    assert [e[2] for e in recorder.epochs] == pytest.approx(model.history_["train_loss"], rel=1e-12)
    assert recorder.epochs[-1][4] == model.best_epoch_


def test_progress_does_not_change_the_fit():
    X, y = _problem(60, 1)
    params = {"hidden_layers": [8], "max_epochs": 6, "patience": 5, "device": "cpu", "seed": 3}
    plain = NeuralNetRegressor(**params).fit(X, y).predict(X)
    shown = NeuralNetRegressor(**params).fit(X, y, progress=TrainingProgress(io.StringIO(), interval=0)).predict(X)
    np.testing.assert_array_equal(plain, shown)


def test_progress_lines_name_epoch_losses_and_eta():
    stream = io.StringIO()
    progress = TrainingProgress(stream, interval=0.0)
    progress.start("nn", 400)
    progress.epoch("nn", 1, 100, 1e-2, 2e-2, 1, 0, 20)
    progress.epoch("nn", 10, 100, 1e-3, 2e-3, 9, 1, 20)
    progress.done("nn", 75.0)
    lines = stream.getvalue().splitlines()
    assert lines[0] == "fitting nn on 400 rows …"
    assert "epoch 10/100" in lines[2] and "validation loss 2.000e-03" in lines[2] and "ETA" in lines[2]
    assert "ETA" not in lines[1]  # no estimate from the start-up epoch alone
    assert lines[3] == "nn fitted in 1m15s"


def test_format_duration():
    assert [format_duration(s) for s in (12.4, 75, 3700)] == ["12s", "1m15s", "1h01m"]


def test_datasets_plot_reports_each_figure(tmp_path, capsys):
    pytest.importorskip("hydrobearing.datasets")
    import re
    from pathlib import Path

    from hydrobearing.commands.cli import main

    root = Path(__file__).resolve().parents[1]
    spec = (root / "datasets" / "smoke.toml").read_text().replace("pressure = true", "pressure = false")
    (tmp_path / "spec.toml").write_text(spec)
    assert main(["generate", str(tmp_path / "spec.toml"), "--out", str(tmp_path / "d"), "--workers", "1"]) == 0
    capsys.readouterr()
    assert main(["datasets", "plot", str(tmp_path / "d"), "--outputs", "kxx,min_film"]) == 0
    err = capsys.readouterr().err
    assert re.findall(r"\[(\d)/3\]", err) == ["1", "2", "3"] and "ETA" in err

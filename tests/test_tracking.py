"""MLflow tracking: the SQLite default, a real tracking server, registry aliases and `mlflow models serve`."""

from __future__ import annotations

import contextlib
import copy
import json
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("mlflow")

from hydrobearing import tracking
from hydrobearing.surrogates import load
from hydrobearing.surrogates.config import config_from_dict
from hydrobearing.surrogates.synthetic import synthetic_frame
from hydrobearing.surrogates.train import train

MLFLOW = str(Path(sys.executable).with_name("mlflow"))
HOST = "127.0.0.1"
# Bounded waits: a cold `mlflow server` or `mlflow models serve` is up in 5-20 s on this machine.
SERVER_START_TIMEOUT = 120.0
# JSON carries doubles as shortest round-trip decimals: the served values equal the local ones to 1 ulp.
SERVED_RTOL = 1e-12
OUTPUTS = ["eccentricity_ratio", "attitude_angle_deg", "kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy"]


def _config(name: str):
    return config_from_dict(
        {
            "name": name,
            "data": {"dataset": "synthetic", "outputs": OUTPUTS},
            "split": {"validation": 0.15, "test": 0.2, "seed": 0},
            "nn": {"hidden_layers": [8], "max_epochs": 5, "patience": 5, "device": "cpu"},
            "pce": {"orders": [1, 2], "solvers": ["lstsq"]},
            "tracking": {"experiment": f"test-{name}", "registered_model": name, "alias": "best"},
        }
    )


@pytest.fixture(scope="module")
def frame() -> pd.DataFrame:
    return synthetic_frame(160, seed=7)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind((HOST, 0))
        return s.getsockname()[1]


def _wait_for(url: str, process: subprocess.Popen, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise RuntimeError(f"{url}: the process exited with status {process.returncode}")
        try:
            with urllib.request.urlopen(url, timeout=2) as response:
                if response.status == 200:
                    return
        except (urllib.error.URLError, ConnectionError, TimeoutError, OSError):
            pass
        time.sleep(0.5)
    raise TimeoutError(f"{url} did not answer within {timeout:.0f} s")


@contextlib.contextmanager
def _process(args: list[str], health_url: str, log: Path, env: dict | None = None):
    with open(log, "wb") as out:
        process = subprocess.Popen(
            args, stdout=out, stderr=subprocess.STDOUT, env=env, cwd=log.parent, start_new_session=True
        )
    try:
        try:
            _wait_for(health_url, process, SERVER_START_TIMEOUT)
        except (RuntimeError, TimeoutError) as exc:
            raise RuntimeError(f"{exc}\n--- log ---\n{log.read_text(errors='replace')[-3000:]}") from None
        yield process
    finally:
        # The server forks workers: end the whole session we started, then make sure.
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGTERM)
        try:
            process.wait(timeout=15)
        except subprocess.TimeoutExpired:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=15)


@pytest.fixture(scope="module")
def mlflow_server(tmp_path_factory):
    """A real `mlflow server` on 127.0.0.1 (free port), SQLite backend and proxied artifacts in a tmp dir."""
    root = tmp_path_factory.mktemp("mlflow-server")
    port = _free_port()
    args = [
        MLFLOW,
        "server",
        "--host",
        HOST,
        "--port",
        str(port),
        "--workers",
        "1",
        "--backend-store-uri",
        f"sqlite:///{root / 'server.db'}",
        "--artifacts-destination",
        str(root / "artifacts"),
    ]
    url = f"http://{HOST}:{port}"
    with _process(args, f"{url}/health", root / "server.log"):
        yield url


def test_default_store_is_sqlite_in_the_working_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)
    assert tracking.resolve_tracking_uri() == "sqlite:///mlflow.db"
    with tracking.start_run("defaults", run_name="r") as run:
        tracking.log_params({"nn": {"hidden_layers": [8, 8]}, "seed": 0})
        tracking.log_metrics({"test_r2_kxx": 0.99, "skipped": float("nan")})
        tracking.log_series("loss", [3.0, 2.0, 1.0])
    assert (tmp_path / "mlflow.db").is_file()
    stored = tracking.get_run(run.info.run_id)
    assert stored.data.params["nn.hidden_layers"] == "[8, 8]"
    assert stored.data.metrics["test_r2_kxx"] == 0.99
    assert "skipped" not in stored.data.metrics
    assert stored.data.metrics["loss"] == 1.0  # the last step


def test_environment_and_argument_override_the_default(monkeypatch):
    monkeypatch.setenv("MLFLOW_TRACKING_URI", "sqlite:///elsewhere.db")
    assert tracking.resolve_tracking_uri() == "sqlite:///elsewhere.db"
    assert tracking.resolve_tracking_uri("http://127.0.0.1:5000") == "http://127.0.0.1:5000"


def test_training_run_is_tracked_and_the_best_model_registered(tmp_path, monkeypatch, frame):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)
    result = train(_config("sqlite-default"), frame=frame, output_dir=tmp_path / "out")
    assert (tmp_path / "mlflow.db").is_file()
    parent = tracking.get_run(result.parent_run_id)
    assert parent.data.params["dataset.spec_hash"] == frame.attrs["metadata"]["spec_hash"]
    assert int(parent.data.params["sizes.train"]) == result.sizes["train"]
    assert parent.data.tags["best_surrogate"] == result.best
    assert "config/split.json" in tracking.list_artifacts(result.parent_run_id, "config")
    for kind, run in result.runs.items():
        child = tracking.get_run(run.run_id)
        assert child.data.metrics[f"test_r2_{OUTPUTS[2]}"] == pytest.approx(run.scores.loc[OUTPUTS[2], "r2"])
        assert f"plots/{kind}_parity.png" in tracking.list_artifacts(run.run_id, "plots")
    # The alias points to the best of the two versions; loading by alias gives that model.
    best = result.runs[result.best]
    assert result.alias_version == best.registered_version
    by_alias = load("models:/sqlite-default@best")
    local = load(best.model_dir)
    rows = frame[list(local.input_names)].iloc[:20]
    pd.testing.assert_frame_equal(by_alias.predict(rows), local.predict(rows))

    # The alias moves only to a better score: the other version, with its own lower score, does not take it.
    loser = result.runs[next(k for k in result.runs if k != result.best)]
    assert not tracking.promote_if_better("sqlite-default", loser.registered_version, "best", loser.score)
    assert tracking.alias_version("sqlite-default", "best") == best.registered_version
    assert tracking.promote_if_better("sqlite-default", loser.registered_version, "best", 2.0)
    assert tracking.alias_version("sqlite-default", "best") == loser.registered_version


@pytest.fixture(scope="module")
def server_training(tmp_path_factory, mlflow_server, frame):
    out = tmp_path_factory.mktemp("server-models")
    return train(_config("server"), frame=frame, tracking_uri=mlflow_server, output_dir=out)


def test_training_against_a_tracking_server(server_training, mlflow_server, frame):
    result = server_training
    assert result.alias_version is not None
    remote = load("models:/server@best", tracking_uri=mlflow_server)
    local = load(result.runs[result.best].model_dir)
    rows = frame[list(local.input_names)].iloc[:10]
    pd.testing.assert_frame_equal(remote.predict(rows), local.predict(rows))


def test_models_serve_answers_a_rest_query(tmp_path, server_training, mlflow_server, frame):
    result = server_training
    local = load(result.runs[result.best].model_dir)
    port = _free_port()
    # The scoring server runs `uvicorn` from PATH: put this interpreter's scripts first (venv not activated).
    path = os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")])
    env = {**os.environ, "MLFLOW_TRACKING_URI": mlflow_server, "PATH": path}
    args = [MLFLOW, "models", "serve", "-m", "models:/server@best", "--env-manager", "local"]
    args += ["--host", HOST, "--port", str(port)]
    rows = frame[list(local.input_names)].iloc[:4].reset_index(drop=True)
    with _process(args, f"http://{HOST}:{port}/ping", tmp_path / "serve.log", env=env):
        body = json.dumps({"dataframe_split": rows.to_dict(orient="split")}).encode()
        request = urllib.request.Request(
            f"http://{HOST}:{port}/invocations", data=body, headers={"Content-Type": "application/json"}
        )
        with urllib.request.urlopen(request, timeout=60) as response:
            answer = json.loads(response.read())
    served = pd.DataFrame(answer["predictions"])
    expected = local.predict(rows)
    assert list(served.columns) == list(expected.columns)
    np.testing.assert_allclose(served[OUTPUTS].to_numpy(float), expected[OUTPUTS].to_numpy(float), rtol=SERVED_RTOL)
    assert served["outside_training_box"].tolist() == expected["outside_training_box"].tolist()


def test_a_sqlite_store_keeps_its_artifacts_beside_the_database(tmp_path, monkeypatch):
    elsewhere = tmp_path / "cwd"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    store = tmp_path / "store" / "runs.db"
    store.parent.mkdir()
    note = tmp_path / "note.txt"
    note.write_text("x")
    with tracking.start_run("beside the db", f"sqlite:///{store}") as run:
        tracking.log_artifacts(note, "files")
    assert tracking.list_artifacts(run.info.run_id, "files", f"sqlite:///{store}") == ["files/note.txt"]
    assert list((tmp_path / "store" / "mlruns").rglob("note.txt"))
    assert not (elsewhere / "mlruns").exists()


def test_the_ensemble_beside_the_network_is_tracked_registered_and_loaded_by_version(tmp_path, monkeypatch, frame):
    """surrogates = ["nn", "ensemble"] (the main job's form): both are child runs and registered versions; the
    ensemble's run carries the per-point goal and the band coverage, and its registered version loads back as
    the same model, error bars included."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)
    config = config_from_dict(
        {
            "name": "mixed",
            "surrogates": ["nn", "ensemble"],
            "data": {"dataset": "synthetic", "outputs": [*OUTPUTS, "min_film"]},
            "split": {"validation": 0.15, "test": 0.2, "seed": 0},
            "nn": {"hidden_layers": [8], "max_epochs": 5, "patience": 5, "device": "cpu"},
            "ensemble": {
                "members": 2,
                "network": {"hidden_layers": [8], "max_epochs": 3, "optimizer": "lbfgs", "device": "cpu"},
            },
            "tracking": {"experiment": "test-mixed", "registered_model": "mixed", "alias": "best"},
        }
    )
    # The ensemble builds its dimensional queries from the base case: give it the bore radius by its case name.
    mixed = frame.copy()
    mixed.attrs = copy.deepcopy(frame.attrs)
    bearing = mixed.attrs["metadata"]["spec"]["base"]["bearing"]
    bearing["stator_radius"] = bearing.pop("radius")
    result = train(config, frame=mixed, output_dir=tmp_path / "out")
    assert set(result.runs) == {"nn", "ensemble"}
    run = result.runs["ensemble"]
    child = tracking.get_run(run.run_id)
    assert child.data.metrics["test_coefficient_p95"] == pytest.approx(run.goal["coefficient_p95"])
    assert child.data.metrics["test_coverage_kxx"] == pytest.approx(run.coverage["kxx"])
    assert result.runs["nn"].goal is not None  # the network is judged per point too
    registered = load(f"models:/mixed/{run.registered_version}")
    local = load(run.model_dir)
    query = frame[["speed", "load", "preload", "wear_depth"]].iloc[:5]
    pd.testing.assert_frame_equal(registered.predict(query), local.predict(query))
    assert "kxx_std" in registered.predict(query)

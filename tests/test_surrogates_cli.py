"""`hydrobearing train` on a small solver dataset (datasets.load layout) and `hydrobearing predict`."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from hydrobearing.commands.cli import main

ROOT = Path(__file__).resolve().parents[1]
# 48 solver samples on the smoke grid: a few seconds with one worker.
SAMPLES = 48


@pytest.fixture(scope="module")
def dataset(tmp_path_factory) -> Path:
    pytest.importorskip("hydrobearing.datasets")
    root = tmp_path_factory.mktemp("smoke-dataset")
    spec = (ROOT / "datasets" / "smoke.toml").read_text()
    spec = re.sub(r"samples = \d+", f"samples = {SAMPLES}", spec)
    spec = spec.replace("pressure = true", "pressure = false")
    (root / "spec.toml").write_text(spec)
    assert main(["generate", str(root / "spec.toml"), "--out", str(root / "data"), "--workers", "1"]) == 0
    return root / "data"


@pytest.fixture(scope="module")
def trained(dataset, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("smoke-models")
    config = ROOT / "training" / "smoke.toml"
    assert main(["train", str(config), "--dataset", str(dataset), "--output-dir", str(out), "--no-tracking"]) == 0
    return out


def test_train_prints_the_metric_table_and_saves_both_models(trained, capsys, dataset, tmp_path):
    out = tmp_path / "again"
    config = ROOT / "training" / "smoke.toml"
    assert main(["train", str(config), "--dataset", str(dataset), "--output-dir", str(out), "--no-tracking"]) == 0
    printed = capsys.readouterr().out
    assert "nn R²" in printed and "pce R²" in printed
    for output in ("eccentricity_ratio", "kxx", "cyy"):
        assert re.search(rf"^{output}\s+\|", printed, flags=re.MULTILINE), output
    assert (out / "nn" / "surrogate.json").is_file() and (out / "pce" / "surrogate.json").is_file()
    assert (out / "nn_parity.png").is_file()


def test_predict_prints_dimensional_outputs_and_the_box_flag(trained, capsys):
    args = ["predict", str(trained / "pce"), "--speed", "100", "300", "--load", "50", "--preload", "0.2"]
    args += ["--wear-depth", "1e-5", "--json"]
    assert main(args) == 0
    records = json.loads(capsys.readouterr().out.split("\nwarning")[0])
    assert len(records) == 2
    assert {"kxx", "cyy", "eccentricity_ratio", "outside_training_box"} <= set(records[0])
    assert records[0]["speed"] == 100.0 and records[1]["load"] == 50.0


def test_predict_flags_a_query_outside_the_training_box(trained, capsys):
    args = ["predict", str(trained / "nn"), "--speed", "5000", "--load", "50", "--preload", "0.2"]
    args += ["--wear-depth", "1e-5"]
    assert main(args) == 0
    captured = capsys.readouterr()
    # The table (or JSON) alone on stdout; the warning on stderr.
    assert "outside the training box" in captured.err and "True" in captured.out
    assert "outside the training box" not in captured.out


def test_predict_refuses_missing_inputs_and_missing_models(trained, capsys, tmp_path):
    assert main(["predict", str(trained / "nn"), "--speed", "100", "--load", "50"]) == 2
    assert "needs --preload --wear-depth" in capsys.readouterr().err
    assert main(["predict", str(tmp_path / "nothing"), "--speed", "1"]) == 2
    assert "no surrogate at" in capsys.readouterr().err


def _queries(n: int = 5):
    import numpy as np
    import pandas as pd

    return pd.DataFrame(
        {
            "case": [f"q{i}" for i in range(n)],  # an extra column, carried through
            "speed": np.linspace(100.0, 400.0, n),
            "load": 50.0,
            "preload": 0.2,
            "wear_depth": 1e-5,
        }
    )


def test_predict_batch_from_csv_to_csv_equals_the_flag_queries(trained, capsys, tmp_path):
    import pandas as pd

    _queries().to_csv(tmp_path / "q.csv", index=False)
    out = tmp_path / "p.csv"
    assert main(["predict", str(trained / "pce"), "--input", str(tmp_path / "q.csv"), "--output", str(out)]) == 0
    assert "wrote 5 predictions" in capsys.readouterr().out
    frame = pd.read_csv(out)
    assert list(frame["case"]) == [f"q{i}" for i in range(5)]
    assert {"kxx", "cyy", "eccentricity_ratio", "outside_training_box"} <= set(frame.columns)
    args = ["predict", str(trained / "pce"), "--speed", str(frame["speed"][2]), "--load", "50", "--preload", "0.2"]
    assert main([*args, "--wear-depth", "1e-5", "--json"]) == 0
    single = json.loads(capsys.readouterr().out)[0]
    assert frame["kxx"][2] == pytest.approx(single["kxx"], rel=1e-12)


def test_predict_batch_from_parquet_prints_strict_json(trained, capsys, tmp_path):
    _queries(3).to_parquet(tmp_path / "q.parquet", index=False)
    assert main(["predict", str(trained / "nn"), "--input", str(tmp_path / "q.parquet"), "--json"]) == 0

    def refuse(token):
        raise AssertionError(f"non-strict JSON constant {token}")

    records = json.loads(capsys.readouterr().out, parse_constant=refuse)
    assert len(records) == 3 and records[0]["case"] == "q0"


def test_predict_batch_writes_parquet(trained, capsys, tmp_path):
    import pandas as pd

    _queries(4).to_csv(tmp_path / "q.csv", index=False)
    out = tmp_path / "sub" / "p.parquet"
    assert main(["predict", str(trained / "nn"), "--input", str(tmp_path / "q.csv"), "--output", str(out)]) == 0
    assert len(pd.read_parquet(out)) == 4


def test_predict_batch_refuses_bad_files_with_one_line(trained, capsys, tmp_path):
    _queries().drop(columns=["preload"]).to_csv(tmp_path / "q.csv", index=False)
    model = str(trained / "nn")
    assert main(["predict", model, "--input", str(tmp_path / "q.csv")]) == 2
    assert "lacks the column(s) preload" in capsys.readouterr().err
    assert main(["predict", model, "--input", str(tmp_path / "q.txt")]) == 2
    assert "--input must name a .csv or .parquet file" in capsys.readouterr().err
    assert main(["predict", model, "--input", str(tmp_path / "q.csv"), "--output", str(tmp_path / "p.json")]) == 2
    assert "--output must name a .csv or .parquet file" in capsys.readouterr().err
    assert main(["predict", model, "--input", str(tmp_path / "q.csv"), "--speed", "100"]) == 2
    assert "either on flags or in --input" in capsys.readouterr().err

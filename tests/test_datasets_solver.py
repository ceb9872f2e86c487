"""Datasets with the real solver: the smoke spec end to end, spec checks that reuse the solver's validation.

The machinery (chunks, lock, failures) is tested with a synthetic evaluator in ``test_datasets.py``;
here each stored row is checked against an independent direct call of the solver on the same inputs,
and against the definitions of the dimensionless groups (docs/conventions.md).
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from hydrobearing.case import run_case, solve_case
from hydrobearing.commands.cli import main
from hydrobearing.datasets import load, load_pressure
from hydrobearing.datasets.design import design_inputs
from hydrobearing.datasets.evaluate import OUTPUT_COLUMNS, case_for_sample, flatten_result
from hydrobearing.datasets.runner import generate
from hydrobearing.datasets.spec import load_spec
from hydrobearing.errors import InvalidParameterError
from hydrobearing.reynolds import kernels

ROOT = Path(__file__).resolve().parents[1]
SMOKE = ROOT / "datasets" / "smoke.toml"
PAPER = ROOT / "datasets" / "paper-comparison.toml"
# The solver is deterministic: the same inputs in another process give the same floating-point result.
# The tolerance only allows for a different summation order (e.g. another BLAS build on a worker).
SOLVER_RTOL = 1e-9
# K̄ = K F / W and S = μ ω L R³ / (π W F²) are formulas of stored values; rounding only.
DEFINITION_RTOL = 1e-12
# A converged equilibrium has |f + W| / W <= 1e-10 (the solver's default tolerance); 1e-9 leaves margin.
EQUILIBRIUM_RTOL = 1e-9


@pytest.fixture(scope="module")
def smoke_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("smoke") / "data"
    assert main(["generate", str(SMOKE), "--out", str(out), "--workers", "2", "--no-progress"]) == 0
    return out


def _assert_rows_close(a, b, rtol: float) -> None:
    assert list(a["sample_id"]) == list(b["sample_id"])
    assert list(a["status"]) == list(b["status"])
    for name in a.attrs["inputs"]:
        assert np.array_equal(a[name].to_numpy(), b[name].to_numpy()), name  # bitwise
    for name in OUTPUT_COLUMNS:
        np.testing.assert_allclose(
            a[name].to_numpy(dtype=float, na_value=np.nan),
            b[name].to_numpy(dtype=float, na_value=np.nan),
            rtol=rtol,
            atol=0.0,
            equal_nan=True,
            err_msg=name,
        )


def test_shipped_specs_are_valid():
    paper = load_spec(PAPER)
    assert paper.n_samples == 10_000 and paper.design.method == "lhs"
    ranges = {i.name: (i.low, i.high) for i in paper.inputs}
    assert ranges == {
        "speed": (50.0, 550.0),
        "load": (10.0, 300.0),
        "preload": (0.0, 0.7),
        "wear_depth": (0.0, 50e-6),
        "wear_angle_deg": (10.0, 10.0),
    }
    base = paper.base["bearing"]
    assert (base["stator_radius"], base["clearance"], base["length"]) == (0.015, 90e-6, 0.02)
    assert paper.base["fluid"]["viscosity"] == 0.05449
    assert load_spec(SMOKE).n_samples <= 12


def test_smoke_rows_match_a_direct_solve(smoke_dir):
    df = load(smoke_dir)
    spec = load_spec(SMOKE)
    assert len(df) == spec.n_samples and (df["status"] == "ok").all()
    design = design_inputs(spec)
    base = spec.base
    for k in (0, len(df) - 1):
        inputs = {name: design.loc[k, name] for name in spec.input_names}
        with kernels.batch():  # the same arithmetic as the dataset's workers, to the last bit
            direct = flatten_result(run_case(case_for_sample(base, inputs)))
        for name in OUTPUT_COLUMNS:
            np.testing.assert_allclose(float(df.loc[k, name]), float(direct[name]), rtol=SOLVER_RTOL, err_msg=name)


def test_smoke_dimensionless_columns_follow_their_definitions(smoke_dir):
    df = load(smoke_dir)
    base = df.attrs["metadata"]["spec"]["base"]
    f, r, length, mu = (
        base["bearing"]["clearance"],
        base["bearing"]["stator_radius"],
        base["bearing"]["length"],
        base["fluid"]["viscosity"],
    )
    w, omega = df["load"].to_numpy(), df["speed"].to_numpy()
    for ij in ("xx", "xy", "yx", "yy"):
        np.testing.assert_allclose(df[f"k{ij}_bar"], df[f"k{ij}"] * f / w, rtol=DEFINITION_RTOL)
        np.testing.assert_allclose(df[f"c{ij}_bar"], df[f"c{ij}"] * f * omega / w, rtol=DEFINITION_RTOL)
    np.testing.assert_allclose(
        df["sommerfeld"], mu * omega * length * r**3 / (math.pi * w * f**2), rtol=DEFINITION_RTOL
    )
    e = np.hypot(df["x"], df["y"])
    np.testing.assert_allclose(df["eccentricity_ratio"], e / f, rtol=DEFINITION_RTOL)
    # The film carries the load at equilibrium: f = (0, W) for a downward load.
    np.testing.assert_allclose(df["fy"], w, rtol=EQUILIBRIUM_RTOL)
    np.testing.assert_allclose(df["fx"], 0.0, atol=EQUILIBRIUM_RTOL * w.max())


def test_smoke_pressure_fields_match_a_direct_solve(smoke_dir):
    spec = load_spec(SMOKE)
    design = design_inputs(spec)
    k = 3
    with kernels.batch():  # the same arithmetic as the dataset's workers
        solved = solve_case(case_for_sample(spec.base, {n: design.loc[k, n] for n in spec.input_names}))
    pressure, theta, z = load_pressure(smoke_dir, k)
    np.testing.assert_allclose(pressure, solved.pressure, rtol=SOLVER_RTOL, atol=0.0)
    np.testing.assert_array_equal(theta, solved.theta)
    np.testing.assert_array_equal(z, solved.z)


def test_smoke_same_results_in_process_pool_and_dask(smoke_dir, tmp_path):
    distributed = pytest.importorskip("distributed")
    pool = load(smoke_dir)  # 2 worker processes
    generate(SMOKE, tmp_path / "one", workers=1, progress=False)
    _assert_rows_close(load(tmp_path / "one"), pool, SOLVER_RTOL)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl:
        argv = ["generate", str(SMOKE), "--out", str(tmp_path / "dask"), "--scheduler", cl.scheduler_address]
        assert main([*argv, "--no-progress"]) == 0
    _assert_rows_close(load(tmp_path / "dask"), pool, SOLVER_RTOL)


def test_info_and_plot_on_the_smoke_dataset(smoke_dir, tmp_path, capsys):
    assert main(["datasets", "info", str(smoke_dir)]) == 0
    text = capsys.readouterr().out
    assert "samples: 12/12 done (complete), 12 ok, 0 failed" in text and "failures: none" in text
    assert main(["datasets", "plot", str(smoke_dir), "--out", str(tmp_path)]) == 0
    assert (tmp_path / "kxx.png").stat().st_size > 0 and (tmp_path / "status.png").stat().st_size > 0


KILL_SCRIPT = """
from hydrobearing.datasets.runner import generate
from hydrobearing.datasets.spec import load_spec
import sys
spec = load_spec(sys.argv[1])
generate(spec, sys.argv[2], workers=2, progress=False)
"""
KILL_WAIT_S = 120.0  # generous: a loaded CI machine may start the worker processes slowly


def test_real_job_resumed_after_sigkill_matches_an_uninterrupted_run(tmp_path):
    # The smoke spec made longer (60 samples in 30 chunks) so the kill lands part-way.
    spec_file = tmp_path / "longer.toml"
    spec_file.write_text(
        SMOKE.read_text().replace("samples = 12", "samples = 60").replace("pressure = true", "pressure = false")
    )
    spec = load_spec(spec_file)
    assert spec.n_chunks == 30
    out = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-c", KILL_SCRIPT, str(spec_file), str(out)], start_new_session=True)
    try:
        deadline = time.monotonic() + KILL_WAIT_S
        while time.monotonic() < deadline and proc.poll() is None:
            if len(list((out / "parts").glob("part-*.parquet"))) >= 3:
                break
            time.sleep(0.002)
        assert proc.poll() is None, "the job finished before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)  # the orphaned workers of the killed job
        except ProcessLookupError:
            pass
    done = len(list((out / "parts").glob("part-*.parquet")))
    assert 3 <= done < 30
    with pytest.warns(UserWarning, match="taking over the stale lock"):
        summary = generate(spec, out, workers=2, progress=False)
    assert summary.skipped == 2 * done and summary.computed == 60 - 2 * done
    generate(spec, tmp_path / "ref", workers=2, progress=False)
    resumed = load(out)
    assert resumed["sample_id"].is_unique and len(resumed) == 60
    _assert_rows_close(resumed, load(tmp_path / "ref"), SOLVER_RTOL)


def _refused(tmp_path: Path, old: str, new: str, match: str) -> None:
    text = PAPER.read_text()
    assert old in text
    path = tmp_path / "bad.toml"
    path.write_text(text.replace(old, new, 1))
    with pytest.raises(InvalidParameterError, match=match):
        load_spec(path)


def test_spec_refuses_wear_deeper_than_the_profile_allows(tmp_path):
    # Dufrane's wear stays within the swept clearance circle: d0 <= 2F = 180 µm.
    _refused(
        tmp_path,
        "wear_depth = [0.0, 50e-6]",
        "wear_depth = [0.0, 200e-6]",
        r"invalid case at .*wear_depth=0.0002.*wear_depth must be in \[0, 0.00018\] m",
    )


def test_spec_refuses_preload_on_a_cylindrical_base(tmp_path):
    _refused(
        tmp_path,
        'geometry = "elliptical"',
        'geometry = "cylindrical"',
        r"invalid case at .*preload=0.7.*preload must be 0 for geometry 'cylindrical'",
    )


def test_spec_refuses_a_bad_base_case_key(tmp_path):
    _refused(tmp_path, "n_z = 18", "n_zz = 18", r"invalid case at .*unknown key\(s\) in \[grid\]: n_zz")


def test_spec_refuses_preload_of_one_from_the_file(tmp_path):
    _refused(tmp_path, "preload = [0.0, 0.7]", "preload = [0.0, 1.0]", r"inputs.preload high must be in \[0, 1\)")


def test_spec_refuses_negative_load_from_the_file(tmp_path):
    _refused(tmp_path, "load = [10.0, 300.0]", "load = [-10.0, 300.0]", r"inputs.load low must be in \(0, inf\) N")

"""Dataset machinery: chunks, resume after SIGKILL, lock, spec refusals, failures, executors, readers.

These tests run a fast synthetic evaluator (closed-form outputs of the inputs) through the real runner,
so they check the machinery, not the physics; ``test_datasets_solver.py`` runs the real solver on the
smoke spec.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hydrobearing.commands.cli import main
from hydrobearing.datasets import load, load_pressure
from hydrobearing.datasets.design import design_inputs, unit_design
from hydrobearing.datasets.evaluate import OUTPUT_COLUMNS, case_for_sample, evaluate_sample, flatten_result
from hydrobearing.datasets.lock import LOCK_NAME, acquire, release
from hydrobearing.datasets.runner import generate
from hydrobearing.datasets.spec import Design, load_spec
from hydrobearing.errors import DatasetError, InvalidParameterError, LoadCapacityError

TESTS_DIR = Path(__file__).resolve().parent
# The synthetic evaluator is deterministic and computed identically in every process, so results must
# agree exactly; any difference is a bookkeeping error (a sample solved with another's inputs).
EXACT = 0.0
LOAD_LIMIT = 250.0  # N: the synthetic bearing "cannot carry" more (a LoadCapacityError)
SLOW_SPEED = 60.0  # rad/s: below this the synthetic iteration "does not converge"
N_THETA, N_Z = 6, 3  # synthetic pressure field shape
# Seconds per sample while the kill test runs, so the kill lands part-way through the job.
SLEEP_ENV = "HB_TEST_DATASET_SLEEP"


def fake_evaluator(case: dict, keep_pressure: bool) -> tuple[dict, dict | None]:
    """A closed-form stand-in for ``solve_sample``: same contract, microseconds per sample."""
    sleep = float(os.environ.get(SLEEP_ENV, "0"))
    if sleep:
        time.sleep(sleep)
    op, brg = case["operation"], case["bearing"]
    w, omega, m = op["load"], op["speed"], brg.get("preload", 0.0)
    if w > LOAD_LIMIT:
        raise LoadCapacityError(f"load {w:g} N exceeds the synthetic capacity {LOAD_LIMIT:g} N")
    if brg.get("wear_depth", 0.0) > 49e-6 and m > 0.69:
        raise ZeroDivisionError("synthetic bug")
    eps = w / (w + omega)
    k = w / 90e-6 * (1.0 + m)
    result = {
        "position": [eps * 1e-5, -eps * 2e-5],
        "eccentricity_ratio": eps,
        "attitude_angle_deg": 90.0 * (1.0 - eps),
        "sommerfeld": omega / w,
        "force": [0.0, w],
        "stiffness": [[k, 0.5 * k], [-0.5 * k, 2.0 * k]],
        "damping": [[k / omega, 0.0], [0.0, 2.0 * k / omega]],
        "stiffness_dimensionless": [[1.0 + m, 0.5], [-0.5, 2.0]],
        "damping_dimensionless": [[1.0, 0.0], [0.0, 2.0]],
        "min_film": 90e-6 * (1.0 - eps),
        "max_pressure": w / 6e-4,
        "friction_torque": 1e-3 * omega,
        "power_loss": 1e-3 * omega**2,
        "side_flow": 1e-7 * omega,
        "whirl_ratio": None if m > 0.5 else 0.48,
        "critical_mass": None,
        "kxx_minus_kxy": 0.5 * k,
        "iterations": 3 + int(10 * eps),
        "pressure_solves": 7,
        "factorizations": 3,
        "residual": 1e-12,
        "converged": omega >= SLOW_SPEED,
        "message": "converged" if omega >= SLOW_SPEED else "iteration limit reached",
    }
    field = None
    if keep_pressure:
        theta = np.linspace(0.0, 2.0 * np.pi, N_THETA, endpoint=False)
        z = np.linspace(0.0, 0.02, N_Z)
        field = {"pressure": w * np.outer(np.sin(theta), z + omega), "theta": theta, "z": z}
    return result, field


CRASH_LOAD = 280.0  # N: above this the crashing evaluator takes its worker process down


def crashing_evaluator(case: dict, keep_pressure: bool) -> tuple[dict, dict | None]:
    """Like ``fake_evaluator``, but a heavy load kills the worker process outright (a segfault, an OOM kill)."""
    if case["operation"]["load"] > CRASH_LOAD:
        os._exit(3)
    return fake_evaluator(case, keep_pressure)


BASE = {
    "bearing": {"geometry": "elliptical", "stator_radius": 0.015, "clearance": 90e-6, "length": 0.02},
    "fluid": {"viscosity": 0.05449},
    "operation": {"speed": 100.0, "load": 100.0},
    "grid": {"n_theta": N_THETA, "n_z": N_Z},
}


def spec_dict(samples: int = 23, chunk_size: int = 4, method: str = "lhs", pressure: bool = False) -> dict:
    design = {"method": method, "seed": 7}
    if method == "grid":
        design["levels"] = {"speed": 3, "load": 2, "preload": 2, "wear_depth": 2}
    else:
        design["samples"] = samples
    return {
        "name": "synthetic",
        "base": BASE,
        "inputs": {
            "speed": [50.0, 550.0],
            "load": [10.0, 300.0],
            "preload": [0.0, 0.7],
            "wear_depth": [0.0, 50e-6],
            "wear_angle_deg": 10.0,
        },
        "design": design,
        "outputs": {"pressure": pressure},
        "run": {"chunk_size": chunk_size},
    }


def make_spec(**kwargs):
    return load_spec(spec_dict(**kwargs), check_cases=False)


def run(spec, out: Path, **kwargs):
    kwargs.setdefault("workers", 1)
    return generate(spec, out, progress=False, evaluator=fake_evaluator, **kwargs)


def comparable(df: pd.DataFrame) -> pd.DataFrame:
    # solve_time is a wall-clock measurement, the only column allowed to differ between runs.
    return df.drop(columns=["solve_time"]).reset_index(drop=True)


def assert_same_dataset(a: pd.DataFrame, b: pd.DataFrame, inputs: list[str]) -> None:
    assert list(a["sample_id"]) == list(b["sample_id"])
    for name in inputs:  # bitwise: the design is drawn once, from the seed alone
        assert np.array_equal(a[name].to_numpy(), b[name].to_numpy()), name
    assert list(a["status"]) == list(b["status"])
    assert list(a["reason"].fillna("")) == list(b["reason"].fillna(""))
    for name in OUTPUT_COLUMNS:
        x = a[name].to_numpy(dtype=float, na_value=np.nan)
        y = b[name].to_numpy(dtype=float, na_value=np.nan)
        np.testing.assert_allclose(x, y, rtol=EXACT, atol=0.0, equal_nan=True, err_msg=name)


# ---------------------------------------------------------------------------------------------- designs


def test_lhs_has_one_point_per_stratum_in_every_dimension():
    n, d = 40, 4
    u = unit_design(Design("lhs", n, 3), d)
    assert u.shape == (n, d)
    for j in range(d):
        strata = np.floor(u[:, j] * n).astype(int)
        assert sorted(strata) == list(range(n))


def test_lhs_random_cd_fills_space_better_than_plain_lhs():
    # The centred discrepancy is what random-cd minimises; on average over seeds it must be lower.
    from scipy.stats import qmc

    n, d, seeds = 32, 4, range(5)
    cd_opt = [qmc.discrepancy(unit_design(Design("lhs", n, s), d)) for s in seeds]
    cd_plain = [qmc.discrepancy(unit_design(Design("lhs", n, s, optimization="none"), d)) for s in seeds]
    assert np.mean(cd_opt) < np.mean(cd_plain)


def test_designs_are_reproducible_and_depend_on_the_seed():
    for method in ("lhs", "sobol"):
        a = unit_design(Design(method, 16, 11), 3)
        b = unit_design(Design(method, 16, 11), 3)
        c = unit_design(Design(method, 16, 12), 3)
        assert np.array_equal(a, b)
        assert not np.array_equal(a, c)
        assert np.all((a >= 0.0) & (a < 1.0))


def test_grid_design_is_the_full_factorial_with_the_ends():
    spec = make_spec(method="grid")
    df = design_inputs(spec)
    assert len(df) == 3 * 2 * 2 * 2 == spec.n_samples
    assert sorted(set(df["speed"])) == [50.0, 300.0, 550.0]
    assert sorted(set(df["wear_depth"])) == [0.0, 50e-6]
    assert len(df.drop_duplicates(["speed", "load", "preload", "wear_depth"])) == len(df)
    assert set(df["wear_angle_deg"]) == {10.0}


def test_design_scales_onto_the_ranges():
    df = design_inputs(make_spec(samples=64))
    assert df["speed"].between(50.0, 550.0).all() and df["load"].between(10.0, 300.0).all()
    assert list(df["sample_id"]) == list(range(64))


def test_case_for_sample_puts_inputs_in_place_and_leaves_base_alone():
    base = json.loads(json.dumps(BASE))
    case = case_for_sample(base, {"speed": 1.0, "preload": 0.3, "viscosity": 0.1, "clearance": 1e-4})
    assert case["operation"]["speed"] == 1.0 and case["bearing"]["preload"] == 0.3
    assert case["fluid"]["viscosity"] == 0.1 and case["bearing"]["clearance"] == 1e-4
    assert base == BASE


def test_flatten_result_maps_matrices_row_wise():
    result, _ = fake_evaluator(case_for_sample(BASE, {"speed": 100.0, "load": 100.0, "preload": 0.6}), False)
    flat = flatten_result(result)
    assert list(flat) == list(OUTPUT_COLUMNS)
    k = result["stiffness"]
    assert (flat["kxx"], flat["kxy"], flat["kyx"], flat["kyy"]) == (k[0][0], k[0][1], k[1][0], k[1][1])
    assert math.isnan(flat["whirl_ratio"])  # None in the contract
    assert flat["iterations"] == result["iterations"]


# ---------------------------------------------------------------------------------------------- spec


def test_spec_hash_is_the_same_from_toml_and_from_dict(tmp_path):
    toml = tmp_path / "s.toml"
    toml.write_text(
        textwrap.dedent(
            """
            name = "synthetic"
            [base.bearing]
            geometry = "elliptical"
            stator_radius = 0.015
            clearance = 90e-6
            length = 0.02
            [base.fluid]
            viscosity = 0.05449
            [base.operation]
            speed = 100.0
            load = 100.0
            [base.grid]
            n_theta = 6
            n_z = 3
            [inputs]
            speed = [50.0, 550.0]
            load = [10.0, 300.0]
            preload = [0.0, 0.7]
            wear_depth = [0.0, 50e-6]
            wear_angle_deg = 10.0
            [design]
            method = "lhs"
            samples = 23
            seed = 7
            [outputs]
            pressure = false
            [run]
            chunk_size = 4
            """
        )
    )
    assert load_spec(toml, check_cases=False).hash == make_spec().hash
    assert make_spec(samples=24).hash != make_spec().hash


def test_spec_base_case_from_a_file(tmp_path):
    case = tmp_path / "case.toml"
    case.write_text('[bearing]\ngeometry = "elliptical"\nstator_radius = 0.015\nclearance = 90e-6\n')
    data = spec_dict()
    data["base"] = {"case": str(case)}
    spec = load_spec(data, check_cases=False)
    assert spec.base == {"bearing": {"geometry": "elliptical", "stator_radius": 0.015, "clearance": 90e-6}}


def _refuse(data: dict, match: str) -> None:
    with pytest.raises(InvalidParameterError, match=match):
        load_spec(data, check_cases=False)


def test_spec_refuses_unknown_top_level_key():
    _refuse({**spec_dict(), "sampels": 3}, r"unknown key\(s\) in dataset spec: sampels")


def test_spec_refuses_unknown_input():
    data = spec_dict()
    data["inputs"]["temperature"] = [1.0, 2.0]
    _refuse(data, r"unknown key\(s\) in \[inputs\]: temperature")


def test_spec_refuses_unknown_design_key():
    data = spec_dict()
    data["design"]["smaples"] = 3
    _refuse(data, r"unknown key\(s\) in \[design\]: smaples")


def test_spec_refuses_missing_required_input():
    data = spec_dict()
    del data["inputs"]["wear_depth"]
    _refuse(data, r"missing: wear_depth")


def test_spec_refuses_preload_of_one():
    data = spec_dict()
    data["inputs"]["preload"] = [0.0, 1.0]
    _refuse(data, r"inputs.preload high must be in \[0, 1\); got 1.0")


def test_spec_refuses_negative_load():
    data = spec_dict()
    data["inputs"]["load"] = [-10.0, 300.0]
    _refuse(data, r"inputs.load low must be in \(0, inf\) N; got -10.0")


def test_spec_refuses_reversed_range():
    data = spec_dict()
    data["inputs"]["speed"] = [550.0, 50.0]
    _refuse(data, r"inputs.speed must be \[low, high\] with low <= high")


def test_spec_refuses_unknown_design_method():
    data = spec_dict()
    data["design"]["method"] = "random"
    _refuse(data, r"design.method must be one of 'lhs', 'sobol', 'grid'; got 'random'")


def test_spec_refuses_zero_samples():
    _refuse(spec_dict(samples=0), r"design.samples must be an integer in \[1, ")


def test_spec_refuses_missing_seed():
    data = spec_dict()
    del data["design"]["seed"]
    _refuse(data, r"design.seed is required")


def test_spec_refuses_levels_on_lhs():
    data = spec_dict()
    data["design"]["levels"] = 3
    _refuse(data, r"design.levels applies to grid only")


def test_spec_refuses_zero_chunk_size():
    _refuse(spec_dict(chunk_size=0), r"run.chunk_size must be an integer in \[1, inf\]")


def test_spec_refuses_unknown_base_table():
    data = spec_dict()
    data["base"] = {**BASE, "rotor": {}}
    _refuse(data, r"unknown key\(s\) in \[base\]: rotor")


# ---------------------------------------------------------------------------------------------- samples


def test_a_failed_sample_is_recorded_with_its_reason():
    base = {**BASE, "operation": {"speed": 100.0, "load": 100.0}}
    row, _ = evaluate_sample(fake_evaluator, base, {"load": 300.0}, False)
    assert row["status"] == "failed"
    assert row["reason"] == "LoadCapacityError: load 300 N exceeds the synthetic capacity 250 N"
    assert math.isnan(row["kxx"])
    row, _ = evaluate_sample(fake_evaluator, base, {"speed": 55.0}, False)
    assert (row["status"], row["reason"]) == ("failed", "not converged: iteration limit reached")
    assert row["iterations"] is not None  # diagnostics of a non-converged solve are kept
    row, _ = evaluate_sample(fake_evaluator, base, {"wear_depth": 50e-6, "preload": 0.7}, False)
    assert (row["status"], row["reason"]) == ("failed", "ZeroDivisionError: synthetic bug")


def test_failed_samples_do_not_stop_the_job(tmp_path):
    spec = make_spec(samples=40, chunk_size=7)
    summary = run(spec, tmp_path / "d")
    df = load(tmp_path / "d")
    assert len(df) == 40 and summary.complete
    failed = df[df["status"] == "failed"]
    expected_capacity = df["load"] > LOAD_LIMIT
    expected_slow = df["speed"] < SLOW_SPEED
    assert (failed["reason"].str.startswith("LoadCapacityError")).sum() == expected_capacity.sum() > 0
    assert summary.failed == len(failed) == (expected_capacity | expected_slow).sum()
    assert summary.ok == (df["status"] == "ok").sum() > 0
    assert df.loc[df["status"] == "ok", "reason"].isna().all()


# ---------------------------------------------------------------------------------------------- store


def test_load_returns_inputs_outputs_and_metadata(tmp_path):
    spec = make_spec()
    run(spec, tmp_path / "d")
    df = load(tmp_path / "d")
    inputs = ["speed", "load", "preload", "wear_depth", "wear_angle_deg"]
    assert list(df.columns) == ["sample_id", *inputs, "status", "reason", *OUTPUT_COLUMNS, "solve_time"]
    assert list(df["sample_id"]) == list(range(23))
    assert df["iterations"].dtype == "Int64"
    meta = df.attrs["metadata"]
    assert df.attrs["inputs"] == inputs and df.attrs["outputs"] == list(OUTPUT_COLUMNS)
    assert meta["spec_hash"] == spec.hash and meta["spec"] == spec.to_dict()
    assert meta["hydrobearing_version"]
    assert "git_commit" in meta and meta["grid"] == {"n_theta": N_THETA, "n_z": N_Z}
    assert meta["n_chunks"] == 6 and meta["complete"] and meta["counts"]["done"] == 23
    assert meta["runs"][0]["computed"] == 23 and meta["runs"][0]["wall_time"] > 0
    # The design matches a fresh draw from the seed bitwise.
    fresh = design_inputs(spec)
    for name in inputs:
        assert np.array_equal(df[name].to_numpy(), fresh[name].to_numpy())
    assert len(list((tmp_path / "d" / "parts").glob("part-*.parquet"))) == 6


def test_pressure_fields_are_stored_by_sample_id(tmp_path):
    spec = make_spec(samples=10, chunk_size=3, pressure=True)
    run(spec, tmp_path / "d")
    df = load(tmp_path / "d")
    for _, row in df.iterrows():
        p, theta, z = load_pressure(tmp_path / "d", int(row["sample_id"]))
        assert z.shape == (N_Z,)
        assert p.shape == (N_THETA, N_Z)
        if row["status"] == "ok":
            case = case_for_sample(BASE, {n: row[n] for n in df.attrs["inputs"]})
            np.testing.assert_array_equal(p, fake_evaluator(case, True)[1]["pressure"])
            np.testing.assert_array_equal(theta, fake_evaluator(case, True)[1]["theta"])
        else:
            assert np.isnan(p).all()
    with pytest.raises(DatasetError, match=r"sample_id must be in \[0, 9\]; got 10"):
        load_pressure(tmp_path / "d", 10)


def test_load_refuses_a_directory_without_dataset(tmp_path):
    with pytest.raises(DatasetError, match="no dataset in"):
        load(tmp_path)


def test_generate_refuses_a_non_empty_foreign_directory(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(DatasetError, match="is not empty and holds no dataset"):
        run(make_spec(), tmp_path)


# ---------------------------------------------------------------------------------------------- resume, lock


def test_a_second_run_of_a_finished_job_computes_nothing(tmp_path):
    spec = make_spec()
    run(spec, tmp_path / "d")
    before = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "d" / "parts").iterdir()}
    summary = run(spec, tmp_path / "d")
    assert summary.computed == 0 and summary.skipped == 23 and summary.complete
    assert {p.name: p.stat().st_mtime_ns for p in (tmp_path / "d" / "parts").iterdir()} == before


def test_resume_recomputes_only_missing_parts_and_drops_half_written_files(tmp_path):
    spec = make_spec()
    run(spec, tmp_path / "ref")
    run(spec, tmp_path / "d")
    parts = tmp_path / "d" / "parts"
    (parts / "part-000002.parquet").unlink()
    (parts / "part-000005.parquet").unlink()
    (parts / "part-000005.parquet.tmp-12345").write_bytes(b"PAR1 half a file")
    summary = run(spec, tmp_path / "d")
    assert summary.computed == 4 + 3  # chunk 2 (4 samples) and the last chunk (23 = 5*4 + 3)
    assert not list(parts.glob("*.tmp-*"))
    assert_same_dataset(comparable(load(tmp_path / "d")), comparable(load(tmp_path / "ref")), spec.input_names)


KILL_SCRIPT = """
import sys
sys.path.insert(0, {tests!r})
from test_datasets import fake_evaluator, spec_dict
from hydrobearing.datasets.runner import generate
from hydrobearing.datasets.spec import load_spec
spec = load_spec(spec_dict(samples=40, chunk_size=2), check_cases=False)
generate(spec, {out!r}, workers=2, progress=False, evaluator=fake_evaluator)
"""
KILL_AFTER_PARTS = 4  # of 20: the kill lands well inside the job
KILL_WAIT_S = 60.0  # generous: a loaded CI machine may start the worker processes slowly


def test_resume_after_sigkill_matches_an_uninterrupted_run(tmp_path):
    out = tmp_path / "killed"
    script = KILL_SCRIPT.format(tests=str(TESTS_DIR), out=str(out))
    env = {**os.environ, SLEEP_ENV: "0.05"}
    proc = subprocess.Popen([sys.executable, "-c", script], env=env, start_new_session=True)
    try:
        deadline = time.monotonic() + KILL_WAIT_S
        while time.monotonic() < deadline and proc.poll() is None:
            if len(list((out / "parts").glob("part-*.parquet"))) >= KILL_AFTER_PARTS:
                break
            time.sleep(0.01)
        assert proc.poll() is None, "the job finished before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    finally:
        # The workers outlive their killed parent for a moment; they belong to the session started above.
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    done = len(list((out / "parts").glob("part-*.parquet")))
    assert KILL_AFTER_PARTS <= done < 20
    assert (out / LOCK_NAME).exists()  # left behind by the killed writer

    spec = load_spec(spec_dict(samples=40, chunk_size=2), check_cases=False)
    with pytest.warns(UserWarning, match="taking over the stale lock"):
        summary = run(spec, out, workers=2)
    assert summary.skipped == 2 * done and summary.computed == 40 - 2 * done
    assert not (out / LOCK_NAME).exists()
    runs = json.loads((out / "metadata.json").read_text())["runs"]
    assert [r["status"] for r in runs] == ["killed", "finished"]
    run(spec, tmp_path / "ref", workers=1)
    resumed, reference = comparable(load(out)), comparable(load(tmp_path / "ref"))
    assert len(resumed) == 40 and resumed["sample_id"].is_unique
    assert_same_dataset(resumed, reference, spec.input_names)


def test_a_dead_worker_stops_the_job_cleanly_and_the_rerun_completes_it(tmp_path):
    spec = make_spec(samples=40, chunk_size=4)
    out = tmp_path / "d"
    with pytest.raises(DatasetError, match=r"a worker failed while solving chunk \d+ .*run the same command again"):
        generate(spec, out, workers=2, progress=False, evaluator=crashing_evaluator)
    assert not (out / LOCK_NAME).exists()
    assert json.loads((out / "metadata.json").read_text())["runs"][-1]["status"] == "interrupted"
    run(spec, out)
    run(spec, tmp_path / "ref")
    assert_same_dataset(comparable(load(out)), comparable(load(tmp_path / "ref")), spec.input_names)


def test_a_second_writer_is_refused(tmp_path):
    out = tmp_path / "d"
    spec = make_spec()
    run(spec, out)
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        (out / LOCK_NAME).write_text(json.dumps({"pid": holder.pid, "host": os.uname().nodename, "started": ""}))
        with pytest.raises(DatasetError, match=rf"is locked by process {holder.pid} on "):
            run(spec, out)
    finally:
        holder.kill()
        holder.wait()


def test_lock_is_exclusive_within_a_process_too(tmp_path):
    path = acquire(tmp_path)
    try:
        with pytest.raises(DatasetError, match=rf"locked by process {os.getpid()}"):
            acquire(tmp_path)
    finally:
        release(path)
    assert not path.exists()


def test_a_different_spec_in_an_existing_directory_is_refused(tmp_path):
    run(make_spec(), tmp_path / "d")
    with pytest.raises(DatasetError, match=r"was generated from a different spec \(differs in design.samples\)"):
        run(make_spec(samples=30), tmp_path / "d")


# ---------------------------------------------------------------------------------------------- executors


def test_same_inputs_and_outputs_with_one_or_two_workers(tmp_path):
    spec = make_spec(samples=30, chunk_size=4)
    run(spec, tmp_path / "w1", workers=1)
    run(spec, tmp_path / "w2", workers=2)
    assert_same_dataset(comparable(load(tmp_path / "w1")), comparable(load(tmp_path / "w2")), spec.input_names)


def test_same_inputs_and_outputs_on_a_dask_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    spec = make_spec(samples=30, chunk_size=4, pressure=True)
    run(spec, tmp_path / "pool", workers=2)
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        distributed.Client(cluster) as client,
    ):
        summary = run(spec, tmp_path / "dask", scheduler=cluster.scheduler_address)
        workers_seen = len(client.run(os.getpid))
    assert summary.executor.startswith("dask tcp://") and summary.workers == 2 == workers_seen
    pool, dask = load(tmp_path / "pool"), load(tmp_path / "dask")
    assert_same_dataset(comparable(pool), comparable(dask), spec.input_names)
    for sample_id in (0, 17, 29):
        np.testing.assert_array_equal(
            load_pressure(tmp_path / "pool", sample_id)[0], load_pressure(tmp_path / "dask", sample_id)[0]
        )


# ---------------------------------------------------------------------------------------------- CLI


def test_info_command_prints_counts_ranges_and_failures(tmp_path, capsys):
    run(make_spec(samples=40, chunk_size=8), tmp_path / "d")
    df = load(tmp_path / "d")
    assert main(["datasets", "info", str(tmp_path / "d")]) == 0
    text = capsys.readouterr().out
    n_ok = int((df["status"] == "ok").sum())
    assert f"samples: 40/40 done (complete), {n_ok} ok, {40 - n_ok} failed" in text
    n_capacity = int((df["load"] > LOAD_LIMIT).sum())
    assert f"{n_capacity:>7}  LoadCapacityError  (e.g. LoadCapacityError: load " in text
    n_slow = int(((df["speed"] < SLOW_SPEED) & (df["load"] <= LOAD_LIMIT)).sum())
    assert (f"{n_slow:>7}  not converged  (e.g. not converged: iteration limit" in text) == (n_slow > 0)
    speed_line = next(line for line in text.splitlines() if line.strip().startswith("speed "))
    assert f"{df['speed'].min():.5g}" in speed_line and f"{df['speed'].max():.5g}" in speed_line


def test_plot_command_saves_one_figure_per_output(tmp_path, capsys):
    run(make_spec(samples=20), tmp_path / "d")
    assert main(["datasets", "plot", str(tmp_path / "d"), "--outputs", "kxx,eccentricity_ratio"]) == 0
    files = sorted(p.name for p in (tmp_path / "d" / "plots").iterdir())
    assert files == ["eccentricity_ratio.png", "kxx.png", "status.png"]
    for name in files:
        assert (tmp_path / "d" / "plots" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["datasets", "plot", str(tmp_path / "d"), "--outputs", "kzz"]) == 2
    assert "unknown output(s) kzz" in capsys.readouterr().err


def test_info_command_on_a_missing_dataset_is_an_error(tmp_path, capsys):
    assert main(["datasets", "info", str(tmp_path / "nothing")]) == 2
    assert "error: no dataset in" in capsys.readouterr().err


_TAKE_OVER = """
import sys, time, warnings
warnings.simplefilter("ignore")
from hydrobearing.datasets.lock import acquire
from hydrobearing.errors import DatasetError
start = float(sys.argv[2])
while time.time() < start:
    pass
try:
    acquire(sys.argv[1])
except DatasetError:
    print("refused")
else:
    print("took")
    time.sleep(1.0)
"""


def test_two_writers_taking_over_one_stale_lock_at_once_cannot_both_win(tmp_path):
    """A stale lock (dead PID) is taken over under the kernel lock: of two processes that find it at the same
    instant, exactly one wins, the other is refused. Repeated to give a race room to show."""
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    for attempt in range(5):
        directory = tmp_path / f"d{attempt}"
        directory.mkdir()
        (directory / LOCK_NAME).write_text(json.dumps({"pid": dead.pid, "host": os.uname().nodename, "started": ""}))
        start = f"{time.time() + 1.0:.3f}"
        procs = [
            subprocess.Popen(
                [sys.executable, "-c", _TAKE_OVER, str(directory), start], stdout=subprocess.PIPE, text=True
            )
            for _ in range(2)
        ]
        outcomes = sorted(p.communicate(timeout=60)[0].strip() for p in procs)
        assert outcomes == ["refused", "took"], outcomes

"""Hostile inputs and faults against the datasets layer: damaged parts, lock tricks, a full disk, orphans.

Each test is one defect class of issue 10 and fails on the code before the fix. The synthetic evaluator of
``test_datasets`` keeps them fast: they test the machinery, not the physics.
"""

from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import hydrobearing
from hydrobearing.commands.cli import main
from hydrobearing.datasets import load, store
from hydrobearing.datasets.lock import LOCK_NAME, acquire
from hydrobearing.errors import DatasetError
from test_datasets import comparable, make_spec, run, spec_dict

TESTS_DIR = Path(__file__).resolve().parent
# The package this test imported (the job must run the same code, whichever checkout is on the path).
SRC_DIR = Path(hydrobearing.__file__).resolve().parents[1]
#: Seconds the job's workers may outlive a SIGKILL of the job: the pidfd wakes them at once; the margin is
#: for a loaded machine scheduling the exiting processes (measured: under 1 s on 2 busy cores).
ORPHAN_GRACE_S = 10.0
#: Seconds to wait for the workers to start the slow evaluator (forkserver start and imports, loaded machine).
WORKER_START_S = 120.0


def _flip_byte(path: Path, offset: int) -> None:
    data = bytearray(path.read_bytes())
    data[offset] ^= 0xFF
    path.write_bytes(bytes(data))


@pytest.fixture
def dataset(tmp_path):
    spec = make_spec(samples=12, chunk_size=4)
    out = tmp_path / "ds"
    run(spec, out)
    return spec, out


# -- 4: a damaged part is named and refused, and a resume repairs it -------------------------------------
def test_a_flipped_byte_in_a_part_is_refused_naming_the_part(dataset):
    _, out = dataset
    part = store.part_path(out, 1)
    # Inside the data pages (past the 4-byte magic), where a flip changes values without breaking the file.
    _flip_byte(part, part.stat().st_size // 3)
    with pytest.raises(DatasetError, match=r"part-000001\.parquet.*SHA-256"):
        load(out)


def test_datasets_info_refuses_a_damaged_part_in_one_line(dataset, capsys):
    _, out = dataset
    store.part_path(out, 0).write_bytes(b"not parquet at all")
    assert main(["datasets", "info", str(out)]) == 2
    err = capsys.readouterr().err
    assert "part-000000.parquet" in err and "damaged" in err and "Traceback" not in err


def test_a_resume_solves_the_damaged_chunks_again(dataset, capsys):
    spec, out = dataset
    before = comparable(load(out))
    _flip_byte(store.part_path(out, 2), 100)
    summary = run(spec, out)
    assert summary.computed == 4  # the one damaged chunk of 4 samples, nothing else
    assert "part-000002.parquet is damaged" in capsys.readouterr().err
    after = comparable(load(out))
    assert after.equals(before)


def test_a_damaged_design_is_redrawn_from_the_seed_on_resume(dataset):
    spec, out = dataset
    design = out / store.DESIGN_NAME
    _flip_byte(design, design.stat().st_size // 2)
    run(spec, out)
    assert store.verify_file(design) is None


# -- 7, 8: the lock --------------------------------------------------------------------------------------
def test_a_symlinked_lock_is_refused_and_its_target_untouched(tmp_path):
    out = tmp_path / "ds"
    out.mkdir()
    victim = tmp_path / "precious.txt"
    victim.write_text("keep me")
    (out / LOCK_NAME).symlink_to(victim)
    with pytest.raises(DatasetError, match="symbolic link"):
        acquire(out)
    assert victim.read_text() == "keep me"


def test_a_writer_whose_lock_is_deleted_mid_run_stops_before_writing_more(tmp_path):
    from hydrobearing.datasets.runner import generate
    from test_datasets import fake_evaluator

    spec = make_spec(samples=12, chunk_size=4)
    out = tmp_path / "ds"

    def deleting_evaluator(case, keep_pressure):
        (out / LOCK_NAME).unlink(missing_ok=True)  # someone removes the lock while the job runs
        return fake_evaluator(case, keep_pressure)

    with pytest.raises(DatasetError, match="deleted or replaced while this job ran"):
        generate(spec, out, workers=1, progress=False, evaluator=deleting_evaluator)
    assert store.finished_chunks(out) == set()  # nothing written beside a possible second writer


def test_a_second_writer_is_refused_while_the_first_one_runs(tmp_path):
    spec = make_spec(samples=12, chunk_size=4)
    out = tmp_path / "ds"
    run(spec, out)
    metadata = store.read_metadata(out)
    # The record a live writer leaves: this test's parent process stands in for it (alive, another pid).
    metadata["runs"].append({"started": "now", "status": "running", "pid": os.getppid(), "host": os.uname()[1]})
    store.write_metadata(out, metadata)
    with pytest.raises(DatasetError, match=f"being written by process {os.getppid()}"):
        run(spec, out)
    runs = store.read_metadata(out)["runs"]
    assert runs[-1]["status"] == "running"  # the first writer's record is not rewritten as killed


# -- 11: a full disk leaves no temporary and names the file ----------------------------------------------
def test_a_full_disk_names_the_file_and_leaves_no_temporary(tmp_path, monkeypatch):
    out = tmp_path / "ds"
    out.mkdir()

    def full(self, *args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Path, "write_text", full)
    with pytest.raises(DatasetError, match=r"cannot write .*metadata\.json: No space left on device"):
        store.write_json(out / store.METADATA_NAME, {"a": 1})
    assert list(out.iterdir()) == []


# -- 14: workers exit when the job dies ------------------------------------------------------------------
def _descendants(pid: int) -> set[int]:
    children: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        children.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    found, todo = set(), [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            found.add(child)
            todo.append(child)
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_workers_exit_when_the_job_is_killed(tmp_path):
    marks = tmp_path / "marks"
    marks.mkdir()
    spec = tmp_path / "spec.json"
    import json

    spec.write_text(json.dumps(spec_dict(samples=8, chunk_size=2)))
    script = textwrap.dedent(
        f"""
        import json
        from hydrobearing.datasets import generate
        from hydrobearing.datasets.spec import load_spec
        from hostile_evaluators import slow_evaluator
        spec = load_spec(json.load(open({str(spec)!r})), check_cases=False)
        generate(spec, {str(tmp_path / "ds")!r}, workers=2, progress=False, evaluator=slow_evaluator)
        """
    )
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(TESTS_DIR), str(SRC_DIR)]),
        "HYDROBEARING_TEST_MARK_DIR": str(marks),
    }
    job = subprocess.Popen([sys.executable, "-c", script], env=env)
    try:
        deadline = time.monotonic() + WORKER_START_S
        while len(list(marks.iterdir())) < 2 and time.monotonic() < deadline and job.poll() is None:
            time.sleep(0.2)
        assert len(list(marks.iterdir())) == 2, "the workers never started"
        workers = {int(p.name.split("-")[1]) for p in marks.iterdir()}
        tree = _descendants(job.pid) | workers
    finally:
        job.send_signal(signal.SIGKILL)
        job.wait()
    deadline = time.monotonic() + ORPHAN_GRACE_S
    while any(_alive(p) for p in tree) and time.monotonic() < deadline:
        time.sleep(0.1)
    left = sorted(p for p in tree if _alive(p))
    for p in left:  # do not leave them behind on failure either
        os.kill(p, signal.SIGKILL)
    assert not left, f"processes {left} outlived the killed job by {ORPHAN_GRACE_S} s"
    assert np.all([not _alive(p) for p in workers])

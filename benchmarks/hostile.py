"""Hostile campaign: many bad inputs and injected faults, each classified by what the project did with it.

    PYTHONPATH=src python benchmarks/hostile.py [--out hostile.json] [--flips 40]

Every trial runs in this process through the real command line (``hydrobearing.commands.cli.main``) or the
library, and lands in one class:

- ``refused``: non-zero exit (or a HydrobearingError) with one ``error:`` line and no traceback;
- ``recovered``: a fault the project repairs or survives (a damaged part re-solved, a killed job resumed);
- ``accepted``: a valid but extreme input answered with a finite, converged result or an explicit
  ``converged: false`` (exit 3) — a correct outcome, not a refusal;
- ``silent``: exit 0 with a plausible output for an input that is invalid, or damaged data read back;
- ``unclear``: a traceback, a raw library error, several error lines, or non-strict JSON on stdout.

The table printed at the end is the one docs/reliability.md quotes. Items assigned elsewhere (booleans and
quoted numbers in case files, issue 10 item 2) are counted in their own ``known`` column, so they are not
hidden and not mistaken for regressions.
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import io
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import traceback
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from hydrobearing.commands.cli import main  # noqa: E402
from hydrobearing.errors import HydrobearingError  # noqa: E402

CLASSES = ("refused", "recovered", "accepted", "silent", "unclear", "known")
VALID_CASE = {
    "bearing": {"geometry": "elliptical", "stator_radius": 0.015, "clearance": 90e-6, "length": 0.02, "preload": 0.4},
    "fluid": {"viscosity": 0.05449},
    "operation": {"speed": 261.8, "load": 100.0},
    "grid": {"n_theta": 32, "n_z": 8},
}
# (table, key) -> bad values that must be refused; booleans and quoted numbers are item 2 (known).
INVALID = [-1.0, 0.0, float("nan"), float("inf"), "abc", [1, 2], {"a": 1}]
KNOWN = [True, "261.8"]
EXTREME = [1e300, 1e-300, 1e12, 1e-12]
KEYS = [
    ("bearing", "stator_radius"),
    ("bearing", "clearance"),
    ("bearing", "length"),
    ("bearing", "preload"),
    ("bearing", "wear_depth"),
    ("bearing", "wear_angle_deg"),
    ("fluid", "viscosity"),
    ("fluid", "density"),
    ("operation", "speed"),
    ("operation", "load"),
    ("operation", "load_angle_deg"),
    ("grid", "n_theta"),
    ("grid", "n_z"),
    ("model", "p_in"),
    ("model", "p_out"),
    ("model", "p_cav"),
    ("model", "tolerance"),
    ("model", "max_iterations"),
]
# Keys where -1 is a valid value (an angle, a pressure), and where 0 is: those values are "extreme", not invalid.
SIGNED = {"wear_angle_deg", "load_angle_deg", "p_in", "p_out", "p_cav"}
ZERO_OK = SIGNED | {"wear_depth", "preload"}


class Campaign:
    def __init__(self) -> None:
        self.rows: list[dict] = []

    def record(self, group: str, what: str, outcome: str, detail: str = "") -> None:
        self.rows.append({"group": group, "input": what, "class": outcome, "detail": detail[:300]})

    def cli(self, argv: list[str]) -> tuple[int | None, str, str, str]:
        """Run the command line; returns (exit code or None on an uncaught exception, stdout, stderr, traceback)."""
        out, err = io.StringIO(), io.StringIO()
        tb = ""
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(argv)
            except SystemExit as exc:  # argparse refusals
                code = exc.code if isinstance(exc.code, int) else 2
            except Exception:
                code, tb = None, traceback.format_exc()
        return code, out.getvalue(), err.getvalue(), tb

    def classify_refusal(self, group: str, what: str, argv: list[str], known: bool = False) -> None:
        code, out, err, tb = self.cli(argv)
        errors = [line for line in err.splitlines() if line.startswith("error:") or "error:" in line[:40]]
        if tb or code is None:
            self.record(group, what, "unclear", tb.strip().splitlines()[-1] if tb else "no exit code")
        elif code == 0:
            self.record(group, what, "known" if known else "silent", out[:200])
        elif len(errors) == 1 and "Traceback" not in err:
            self.record(group, what, "refused", errors[0])
        elif code == 3:
            self.record(group, what, "accepted", "converged: false, exit 3")
        else:
            self.record(group, what, "unclear", err[-300:])

    def summary(self) -> dict:
        table: dict[str, Counter] = {}
        for row in self.rows:
            table.setdefault(row["group"], Counter())[row["class"]] += 1
        return {g: {c: n[c] for c in CLASSES} for g, n in table.items()}


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, float):
        if v != v:
            return "nan"
        if v in (float("inf"), float("-inf")):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"
    return str(v)


def write_case(path: Path, case: dict) -> Path:
    lines = []
    for table, keys in case.items():
        lines.append(f"[{table}]")
        lines += [f"{k} = {_toml_value(v)}" for k, v in keys.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def case_inputs(c: Campaign, tmp: Path) -> None:
    for table, key in KEYS:
        values = [(v, "invalid") for v in INVALID] + [(v, "known") for v in KNOWN] + [(v, "extreme") for v in EXTREME]
        for value, kind in values:
            if isinstance(value, float) and ((key in SIGNED and value == -1.0) or (key in ZERO_OK and value == 0.0)):
                kind = "extreme"
            case = copy.deepcopy(VALID_CASE)
            case.setdefault(table, {})[key] = value
            path = write_case(tmp / "case.toml", case)
            what = f"[{table}] {key} = {_toml_value(value)}"
            if kind == "extreme":
                code, out, err, tb = c.cli(["solve", str(path), "--json"])
                if tb or code is None:
                    c.record("case values", what, "unclear", tb.strip().splitlines()[-1])
                    continue
                if code == 0:
                    try:
                        data = json.loads(out, parse_constant=lambda t: (_ for _ in ()).throw(ValueError(t)))
                    except ValueError as exc:
                        c.record("case values", what, "unclear", f"non-strict JSON: {exc}")
                        continue
                    ok = data.get("converged") is True
                    c.record("case values", what, "accepted" if ok else "silent", data.get("message", ""))
                elif code == 3:
                    data = json.loads(out)
                    clean = data["converged"] is False and "stiffness" not in data
                    c.record("case values", what, "accepted" if clean else "silent", "exit 3, converged false")
                else:
                    errors = [line for line in err.splitlines() if line.startswith("error:")]
                    c.record("case values", what, "refused" if len(errors) == 1 else "unclear", err[-200:])
            else:
                c.classify_refusal("case values", what, ["solve", str(path)], known=kind == "known")
    # Structure: missing tables, unknown keys, damaged TOML, grooves of the wrong shape, a plot onto a file.
    structural = {
        "no [bearing]": {k: v for k, v in VALID_CASE.items() if k != "bearing"},
        "unknown key": {**VALID_CASE, "fluid": {"viscosity": 0.05, "colour": 1.0}},
        "grooves = 5": {**VALID_CASE, "bearing": {**VALID_CASE["bearing"], "grooves": 5}},
        "grooves = [5]": {**VALID_CASE, "bearing": {**VALID_CASE["bearing"], "grooves": [5]}},
        "groove at -1e9 Pa": {
            **VALID_CASE,
            "bearing": {**VALID_CASE["bearing"], "grooves": [{"angle_deg": 90.0, "width_deg": 20.0, "pressure": -1e9}]},
        },
        "position and load": {**VALID_CASE, "operation": {"speed": 100.0, "load": 10.0, "position": [0.0, 0.0]}},
        "grid 4000 x 1000": {**VALID_CASE, "grid": {"n_theta": 4000, "n_z": 1000}},
        "geometry = 'hexagonal'": {**VALID_CASE, "bearing": {**VALID_CASE["bearing"], "geometry": "hexagonal"}},
        "cavitation = 'magic'": {**VALID_CASE, "model": {"cavitation": "magic"}},
    }
    for what, case in structural.items():
        c.classify_refusal("case structure", what, ["solve", str(write_case(tmp / "case.toml", case))])
    (tmp / "broken.toml").write_text("[bearing\nstator_radius = ")
    c.classify_refusal("case structure", "broken TOML", ["solve", str(tmp / "broken.toml")])
    (tmp / "binary.toml").write_bytes(os.urandom(256))
    c.classify_refusal("case structure", "random bytes", ["solve", str(tmp / "binary.toml")])
    c.classify_refusal("case structure", "missing file", ["solve", str(tmp / "nope.toml")])
    (tmp / "plotfile").write_text("x")
    good = write_case(tmp / "good.toml", VALID_CASE)
    c.classify_refusal("case structure", "--plot onto a file", ["solve", str(good), "--plot", str(tmp / "plotfile")])
    for speeds in ("50:550:1e11", "0:10:5", "a,b", "-1,2", "50:550:1", "550:50:5", "1:2:3:4", "nan,1"):
        c.classify_refusal("sweep", f"--speeds {speeds}", ["sweep", str(good), "--speeds", speeds, "--out", str(tmp)])


def dataset_faults(c: Campaign, tmp: Path, flips: int) -> None:
    from hydrobearing.datasets import load, store
    from hydrobearing.datasets.lock import LOCK_NAME

    spec = ROOT / "datasets" / "smoke.toml"
    base = tmp / "smoke"
    assert main(["generate", str(spec), "--out", str(base), "--workers", "1", "--no-progress"]) == 0
    reference = load(base).drop(columns="solve_time")
    rng = random.Random(10)
    parts = sorted((base / store.PARTS_DIR).glob("*.parquet"))
    for k in range(flips):
        work = tmp / "flip"
        shutil.rmtree(work, ignore_errors=True)
        shutil.copytree(base, work)
        part = work / store.PARTS_DIR / parts[k % len(parts)].name
        data = bytearray(part.read_bytes())
        offset = rng.randrange(len(data))
        data[offset] ^= 1 << rng.randrange(8)
        part.write_bytes(bytes(data))
        what = f"bit flip at byte {offset} of {part.name}"
        try:
            df = load(work)
        except HydrobearingError as exc:
            c.record("dataset faults", what, "refused", str(exc))
        else:
            same = df.drop(columns="solve_time").equals(reference)
            c.record("dataset faults", what, "silent" if not same else "unclear", "read back")
        if k < 3:  # a resume repairs it: the same rows as the undamaged dataset
            with contextlib.redirect_stderr(io.StringIO()):
                main(["generate", str(spec), "--out", str(work), "--workers", "1", "--no-progress"])
            repaired = load(work).drop(columns="solve_time").equals(reference)
            c.record("dataset faults", f"resume after {what}", "recovered" if repaired else "silent")
    damage = {
        "truncated part": lambda d: _truncate(next((d / store.PARTS_DIR).glob("*.parquet"))),
        "part replaced by text": lambda d: next((d / store.PARTS_DIR).glob("*.parquet")).write_text("hello"),
        "checksum file deleted": lambda d: next((d / store.PARTS_DIR).glob("*.sha256")).unlink(),
        "metadata.json garbage": lambda d: (d / store.METADATA_NAME).write_text("{not json"),
        "metadata.json deleted": lambda d: (d / store.METADATA_NAME).unlink(),
    }
    for what, hurt in damage.items():
        work = tmp / "damaged"
        shutil.rmtree(work, ignore_errors=True)
        shutil.copytree(base, work)
        hurt(work)
        c.classify_refusal("dataset faults", f"datasets info: {what}", ["datasets", "info", str(work)])
    # A damaged design is redrawn from the seed on resume.
    work = tmp / "design"
    shutil.rmtree(work, ignore_errors=True)
    shutil.copytree(base, work)
    _truncate(work / store.DESIGN_NAME)
    with contextlib.redirect_stderr(io.StringIO()):
        code = main(["generate", str(spec), "--out", str(work), "--workers", "1", "--no-progress"])
    ok = code == 0 and load(work).drop(columns="solve_time").equals(reference)
    c.record("dataset faults", "truncated design.parquet, resume", "recovered" if ok else "silent")
    # Lock tricks.
    work = tmp / "locked"
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir()
    victim = tmp / "victim.txt"
    victim.write_text("keep")
    (work / LOCK_NAME).symlink_to(victim)
    c.classify_refusal("dataset faults", "symlinked .lock", ["generate", str(spec), "--out", str(work)])
    if victim.read_text() != "keep":
        c.record("dataset faults", "symlink target overwritten", "silent")
    # A second writer while the metadata names a live one.
    work = tmp / "second"
    shutil.rmtree(work, ignore_errors=True)
    shutil.copytree(base, work)
    meta = store.read_metadata(work)
    meta["runs"].append({"started": "now", "status": "running", "pid": os.getppid(), "host": os.uname()[1]})
    store.write_metadata(work, meta)
    c.classify_refusal("dataset faults", "second writer, lock deleted", ["generate", str(spec), "--out", str(work)])
    # SIGKILL mid-run, then resume: the same rows as the uninterrupted run.
    for k in range(2):
        work = tmp / f"killed{k}"
        shutil.rmtree(work, ignore_errors=True)
        env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
        argv = [sys.executable, "-m", "hydrobearing.commands.cli", "generate", str(spec), "--out", str(work)]
        job = subprocess.Popen([*argv, "--workers", "1", "--no-progress"], env=env, stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and len(list((work / store.PARTS_DIR).glob("*.parquet"))) < 1 + 2 * k:
            time.sleep(0.05)
        job.send_signal(signal.SIGKILL)
        job.wait()
        with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
            code = main(["generate", str(spec), "--out", str(work), "--workers", "1", "--no-progress"])
        ok = code == 0 and load(work).drop(columns="solve_time").equals(reference)
        c.record("dataset faults", f"SIGKILL #{k + 1} mid-run, resume", "recovered" if ok else "silent")
    bad_specs = {
        "samples = 1e8": ("samples = 12", "samples = 100000000"),
        "samples = 0": ("samples = 12", "samples = 0"),
        "chunk_size = 0": ("chunk_size = 2", "chunk_size = 0"),
        "preload range [0, 1.5]": ("preload = [0.0, 0.7]", "preload = [0.0, 1.5]"),
        "unknown input": ("[inputs]", "[inputs]\ncolour = [1.0, 2.0]"),
        "grid 4000 x 1000": ("n_theta = 24\nn_z = 6", "n_theta = 4000\nn_z = 1000"),
    }
    text = spec.read_text()
    for what, (old, new) in bad_specs.items():
        (tmp / "bad_spec.toml").write_text(text.replace(old, new))
        c.classify_refusal("dataset specs", what, ["generate", str(tmp / "bad_spec.toml"), "--out", str(tmp / "x")])


def _truncate(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def surrogate_faults(c: Campaign, tmp: Path, flips: int) -> None:
    from hydrobearing.surrogates import BearingSurrogate, load
    from hydrobearing.surrogates.synthetic import synthetic_frame

    frame = synthetic_frame(80, seed=2)
    frame.attrs["metadata"]["spec"]["base"] = copy.deepcopy(VALID_CASE)
    model = BearingSurrogate("pce", {"orders": [1, 2], "solvers": ["lstsq"]}).fit(frame)
    base = model.save(tmp / "pce")
    rng = random.Random(11)
    files = sorted(p for p in base.iterdir() if p.name != "checksums.json")
    for k in range(flips):
        work = tmp / "sflip"
        shutil.rmtree(work, ignore_errors=True)
        shutil.copytree(base, work)
        target = work / files[k % len(files)].name
        data = bytearray(target.read_bytes())
        offset = rng.randrange(len(data))
        data[offset] ^= 1 << rng.randrange(8)
        target.write_bytes(bytes(data))
        try:
            load(work)
        except HydrobearingError as exc:
            c.record("surrogate faults", f"bit flip in {target.name}", "refused", str(exc))
        else:
            c.record("surrogate faults", f"bit flip in {target.name}", "silent")
    edits = {
        "clearance 90 -> 200 µm": ("surrogate.json", lambda m: m.update(clearance=200e-6)),
        "bounds widened": ("surrogate.json", lambda m: m["bounds"]["speed"].__setitem__(1, 5e3)),
        "scaler changed": (
            "pce.json",
            lambda m: m["input_scaler"].__setitem__("high", [2 * v for v in m["input_scaler"]["high"]]),
        ),
    }
    for what, (name, change) in edits.items():
        work = tmp / "sedit"
        shutil.rmtree(work, ignore_errors=True)
        shutil.copytree(base, work)
        meta = json.loads((work / name).read_text())
        change(meta)
        (work / name).write_text(json.dumps(meta))
        c.classify_refusal(
            "surrogate faults",
            what,
            ["predict", str(work), "--speed", "300", "--load", "100", "--preload", "0.3", "--wear-depth", "0"],
        )
    queries = {
        "speed -300": ["--speed", "-300", "--load", "100"],
        "load 0": ["--speed", "300", "--load", "0"],
        "preload 1.5": ["--speed", "300", "--load", "100", "--preload", "1.5"],
        "wear depth -1e-5": ["--speed", "300", "--load", "100", "--wear-depth", "-1e-5"],
        "speed nan": ["--speed", "nan", "--load", "100"],
        "speed inf": ["--speed", "inf", "--load", "100"],
        "missing --load": ["--speed", "300"],
        "ragged lists": ["--speed", "300", "400", "--load", "1", "2", "3"],
    }
    for what, q in queries.items():
        argv = ["predict", str(base), *q]
        argv += [] if "--preload" in q else ["--preload", "0.3"]
        argv += [] if "--wear-depth" in q else ["--wear-depth", "0"]
        c.classify_refusal("predict queries", what, argv)
    code, out, err, _ = c.cli(
        ["predict", str(base), "--speed", "900", "--load", "100", "--preload", "0.3", "--wear-depth", "0", "--json"]
    )
    try:
        json.loads(out, parse_constant=lambda t: (_ for _ in ()).throw(ValueError(t)))
        strict = "outside the training box" in err
    except ValueError:
        strict = False
    c.record("predict queries", "outside the box, --json", "accepted" if strict and code == 0 else "unclear")
    mismatches = {
        "clearance 200 µm": ("bearing", "clearance", 200e-6),
        "viscosity x10": ("fluid", "viscosity", 0.5449),
        "radius 20 mm": ("bearing", "stator_radius", 0.02),
        "length 30 mm": ("bearing", "length", 0.03),
        "cylindrical bore": ("bearing", "geometry", "cylindrical"),
        "a groove": ("bearing", "grooves", [{"angle_deg": 90.0, "width_deg": 20.0}]),
        "Reynolds cavitation": ("model", "cavitation", "reynolds"),
        "classical film": ("model", "film", "classical"),
        "grid 64 x 16": ("grid", "n_theta", 64),
        "load from +x": ("operation", "load_angle_deg", 0.0),
    }
    loaded = load(base)
    for what, (table, key, value) in mismatches.items():
        case = copy.deepcopy(VALID_CASE)
        case.setdefault(table, {})[key] = value
        diffs = loaded.base_case_mismatch(case)
        c.record("surrogate base case", what, "refused" if diffs else "silent", "; ".join(diffs))


def uq_and_tracking(c: Campaign, tmp: Path) -> None:
    text = """
name = "hostile"
n_samples = {n}
[case.bearing]
stator_radius = 0.015
clearance = 90e-6
length = 0.02
[case.fluid]
viscosity = 0.05449
[case.operation]
speed = 261.8
load = {load}
[case.grid]
n_theta = 24
n_z = 6
[parameters.speed]
distribution = "uniform"
lower = 100.0
upper = 200.0
{extra}
[evaluator]
kind = "solver"
workers = 1
[tracking]
enabled = {tracking}
{uri}
"""
    cases = {
        "every sample fails": dict(n=4, load="1e30", extra="", tracking="false", uri=""),
        "n_samples = 1e8": dict(n=100000000, load="100.0", extra="", tracking="false", uri=""),
        "ragged correlation": dict(
            n=4,
            load="100.0",
            tracking="false",
            uri="",
            extra='[parameters.load]\ndistribution = "uniform"\nlower = 50.0\nupper = 150.0\n'
            '[correlation]\nparameters = ["speed", "load"]\nmatrix = [[1.0, 0.2], [0.2]]',
        ),
        "correlation not positive definite": dict(
            n=4,
            load="100.0",
            tracking="false",
            uri="",
            extra='[parameters.load]\ndistribution = "uniform"\nlower = 50.0\nupper = 150.0\n'
            '[correlation]\nparameters = ["speed", "load"]\nmatrix = [[1.0, 1.5], [1.5, 1.0]]',
        ),
        "unreachable MLflow server": dict(
            n=4, load="100.0", extra="", tracking="true", uri='uri = "http://127.0.0.1:9"'
        ),
    }
    for what, fields in cases.items():
        (tmp / "uq.toml").write_text(text.format(**fields))
        start = time.monotonic()
        c.classify_refusal("uq specs", what, ["uq", str(tmp / "uq.toml"), "--out", str(tmp / "uq-report")])
        if what.startswith("unreachable") and time.monotonic() - start > 30:
            c.record("uq specs", "unreachable server: slow", "unclear", f"{time.monotonic() - start:.0f} s")
    c.classify_refusal("uq specs", "--n-samples 1e8", ["uq", str(tmp / "uq.toml"), "--n-samples", "1e8"])
    smoke = ROOT / "training" / "smoke.toml"
    c.classify_refusal(
        "training",
        "unreachable MLflow server",
        ["train", str(smoke), "--tracking-uri", "http://127.0.0.1:9", "--output-dir", str(tmp / "m")],
    )
    bad_name = tmp / "bad-name.toml"
    bad_name.write_text(smoke.read_text().replace('registered_model = "smoke"', 'registered_model = "smoke/v1"'))
    c.classify_refusal(
        "training",
        "registered_model = 'smoke/v1'",
        [
            "train",
            str(bad_name),
            "--tracking-uri",
            f"sqlite:///{tmp}/mlflow.db",
            "--output-dir",
            str(tmp / "m2"),
            "--dataset",
            str(tmp / "none"),
        ],
    )
    c.classify_refusal(
        "training",
        "missing dataset",
        ["train", str(smoke), "--no-tracking", "--dataset", str(tmp / "none"), "--output-dir", str(tmp / "m3")],
    )


def main_campaign() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=None, help="write every trial as JSON here")
    parser.add_argument("--flips", type=int, default=40, help="random bit flips per artifact kind")
    args = parser.parse_args()
    out = Path(args.out).resolve() if args.out else None
    c = Campaign()
    start = time.perf_counter()
    import warnings

    warnings.simplefilter("ignore")
    with tempfile.TemporaryDirectory(prefix="hydrobearing-hostile-") as tmp:
        tmp = Path(tmp)
        os.chdir(tmp)
        for name, step in (
            ("case inputs", lambda: case_inputs(c, tmp)),
            ("dataset faults", lambda: dataset_faults(c, tmp, args.flips)),
            ("surrogate faults", lambda: surrogate_faults(c, tmp, args.flips)),
            ("uq and tracking", lambda: uq_and_tracking(c, tmp)),
        ):
            t = time.perf_counter()
            step()
            print(f"{name}: done in {time.perf_counter() - t:.0f} s ({len(c.rows)} trials so far)", file=sys.stderr)
    table = c.summary()
    print(f"{'group':<22}" + "".join(f"{k:>10}" for k in CLASSES) + f"{'total':>8}")
    totals = Counter()
    for group, counts in table.items():
        totals.update(counts)
        print(f"{group:<22}" + "".join(f"{counts[k]:>10}" for k in CLASSES) + f"{sum(counts.values()):>8}")
    print(f"{'all':<22}" + "".join(f"{totals[k]:>10}" for k in CLASSES) + f"{sum(totals.values()):>8}")
    print(f"{len(c.rows)} trials in {time.perf_counter() - start:.0f} s; load: {os.getloadavg()[0]:.1f} (1 min)")
    for row in c.rows:
        if row["class"] in ("silent", "unclear"):
            print(f"  {row['class']}: {row['group']}: {row['input']}: {row['detail'][:160]}")
    if out is not None:
        out.write_text(json.dumps({"summary": table, "trials": c.rows}, indent=1))


if __name__ == "__main__":
    main_campaign()

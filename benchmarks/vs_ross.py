"""hydrobearing against ROSS 3.1's fluid-film engine, side by side in one run, at equal accuracy.

Run: ``OMP_NUM_THREADS=1 python benchmarks/vs_ross.py [--quick] [--no-ross]`` (from the repository, with
hydrobearing importable). Prints the machine and its load, then one table per case and the speed ratio.

ROSS 3.1 (ross-rotordynamics 3.1.0, with numba) needs Python ≥ 3.13. The script looks for one (``$HB_ROSS_PYTHON``,
``python3.13``/``python3.14`` on the path, ``~/.pyenv/versions/3.1[3-9]*``) and builds ROSS in its own
virtual environment under ``~/.cache/hydrobearing-bench/ross31`` (``$HB_BENCH_CACHE`` moves it) the first time
— several minutes — then reuses it. Without such a Python it says so and prints the hydrobearing rows only.
ROSS runs in a child process of that environment (it cannot import into this one); the two engines run one
after the other, never at the same time, on one core each.

Cases
-----
1. The grooved lemon bore: elliptical preload m = 0.4, two 12° gaps at p = 0 at 0° and 180°, Reynolds
   cavitation, R_o = 15 mm, F = 90 µm (lobe clearance), L = 20 mm, μ = 0.05449 Pa·s, W = 100 N downwards,
   ω = 261.8 rad/s. In ROSS: ``EllipticalBearing`` with ``pad_arc = 168°`` (lobes centred at 90° and 270°),
   ``radial_clearance = (1 − m) F`` (ROSS's set clearance; its lobe clearance is radial_clearance / (1 − m)),
   journal diameter 2 (R_o − F), isoviscous (``thermal_type=None``, both viscosity points at μ).
2. The seed paper's plain 360° cases at their default grids (cylindrical and elliptical m = 0.4, Gumbel and
   Reynolds cavitation). ROSS's engine has no 360° land (every bore is pads between axial grooves), so it has
   no row there.

Measures
--------
A *sample* is what a dataset row costs: a cold-start equilibrium for the load, then K and C. Time per sample is
the best of ``REPEATS`` wall-clock runs (``time.perf_counter``); ROSS's first call compiles its numba kernels,
which is timed once and reported apart; hydrobearing's compiled kernels (numba, where installed) are on, as in a
dataset's workers, and their loading is not counted either. Errors are against each engine's own finest mesh:
matrix-wise (each K term against the largest |K| entry, each C term against the largest |C|), ε relative, φ in
degrees; the two finest answers are also compared with each other, which checks that both solve the same bearing.
The speed ratio divides ROSS's time at its default mesh (40 × 20 per pad) by hydrobearing's at the coarsest of its
grids from which on every listed grid is within 1 % matrix-wise — provided ROSS's default mesh is itself within 1
%; a second line does the same at the accuracy ROSS's default mesh actually reaches. Every grid between the
coarsest and the finest is listed, so that a grid that happens to land close is not picked alone.
"""

from __future__ import annotations

import argparse
import glob
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

# ---- the case, in SI ------------------------------------------------------------------------------------
STATOR_RADIUS = 0.015
CLEARANCE = 90e-6  # lobe (machined) clearance F
PRELOAD = 0.4
LENGTH = 0.02
VISCOSITY = 0.05449
DENSITY = 870.0
LOAD = 100.0
SPEED = 261.8
GAP_DEG = 12.0  # the two p = 0 gaps between the lobes, centred at 0° and 180°
ROSS_VERSION = "3.1.0"

HB_GRIDS = ((48, 12), (64, 16), (80, 20), (96, 24), (128, 32), (160, 40), (192, 48), (256, 64))
HB_REFERENCE = (512, 128)
ROSS_MESHES = ((20, 10), (40, 20), (60, 30), (80, 40))
ROSS_REFERENCE = (160, 80)
ROSS_DEFAULT = (40, 20)
QUICK_HB_GRIDS = ((64, 16), (128, 32), (192, 48))
QUICK_HB_REFERENCE = (384, 96)
QUICK_ROSS_MESHES = ((40, 20), (60, 30))
QUICK_ROSS_REFERENCE = (80, 40)
REPEATS = 3
ACCURACY = 0.01  # the 1 % matrix-wise accuracy at which the speeds are compared
NAMES = ("eps", "phi", "kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")


# ---- the ROSS side (runs in ROSS's own environment; imports nothing of hydrobearing) -----------------------
def ross_worker(meshes: list[list[int]], repeats: int, out: str) -> None:
    """Solve the grooved lemon bore with ROSS at each (n_theta per pad, n_z) mesh; write JSON to ``out``."""
    import warnings

    warnings.filterwarnings("ignore")
    t0 = time.perf_counter()
    import ross
    from ross.bearings.lubricants import lubricants_dict

    import_s = time.perf_counter() - t0
    lubricant = dict(lubricants_dict["TEST"])
    lubricant.update(liquid_viscosity1=VISCOSITY, liquid_viscosity2=VISCOSITY, liquid_density=DENSITY)

    def sample(n_theta: int, n_z: int):
        return ross.EllipticalBearing(
            n=0,
            speed=[SPEED],
            pad_arc=math.radians(180.0 - GAP_DEG),
            preload=PRELOAD,
            journal_diameter=2 * (STATOR_RADIUS - CLEARANCE),
            radial_clearance=CLEARANCE * (1 - PRELOAD),
            pad_thickness=0.01,
            pad_axial_length=[LENGTH, LENGTH],
            lubricant=lubricant,
            oil_supply_temperature=313.15,
            oil_flow_v=1e-6,
            weight=LOAD,
            thermal_type=None,
            total_ex_film=n_theta,
            total_ez_film=n_z,
        )

    print(f"  ROSS imported in {import_s:.1f} s; compiling its numba kernels ...", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    sample(*meshes[0])  # compiles the numba kernels
    compile_s = time.perf_counter() - t0
    print(f"  ROSS compiled in {compile_s:.1f} s", file=sys.stderr, flush=True)
    rows = []
    for index, (n_theta, n_z) in enumerate(meshes):
        best, b = math.inf, None
        for _ in range(repeats if index < len(meshes) - 1 else 1):  # the reference is timed once
            t0 = time.perf_counter()
            b = sample(n_theta, n_z)
            best = min(best, time.perf_counter() - t0)
        o = b._results.outputs[0]
        k = [float(getattr(b, name)[0]) for name in ("kxx", "kxy", "kyx", "kyy")]
        c = [float(getattr(b, name)[0]) for name in ("cxx", "cxy", "cyx", "cyy")]
        rows.append(
            dict(
                mesh=[n_theta, n_z],
                seconds=best,
                eccentricity=float(o["eccentricity"][0]),
                attitude=float(o["attitude"][0]),
                k=k,
                c=c,
            )
        )
        print(f"  ROSS {n_theta}x{n_z} per pad: {best:.3f} s", file=sys.stderr, flush=True)
    Path(out).write_text(json.dumps(dict(version=ross.__version__, import_s=import_s, compile_s=compile_s, rows=rows)))


# ---- ROSS's environment -----------------------------------------------------------------------------------
def _cache() -> Path:
    return Path(os.environ.get("HB_BENCH_CACHE", Path.home() / ".cache" / "hydrobearing-bench")) / "ross31"


def _python_version(exe: str) -> tuple[int, int] | None:
    try:
        out = subprocess.run(
            [exe, "-c", "import sys; print(sys.version_info[0], sys.version_info[1])"],
            capture_output=True,
            text=True,
            timeout=60,
        )
        major, minor = (int(v) for v in out.stdout.split())
        return major, minor
    except (OSError, ValueError, subprocess.SubprocessError):
        return None


def find_python313() -> str | None:
    """A Python ≥ 3.13 interpreter, or None."""
    candidates = [os.environ.get("HB_ROSS_PYTHON")]
    candidates += [shutil.which(name) for name in ("python3.13", "python3.14")]
    candidates += sorted(glob.glob(str(Path.home() / ".pyenv" / "versions" / "3.1[3-9]*" / "bin" / "python")))
    for exe in candidates:
        if exe and (v := _python_version(exe)) is not None and v >= (3, 13):
            return exe
    return None


def ross_python() -> tuple[str | None, str]:
    """(the ROSS environment's interpreter or None, a line saying what was found or done)."""
    venv = _cache()
    exe = venv / "bin" / "python"
    check = f"import ross, numba; assert ross.__version__ == {ROSS_VERSION!r}"
    if exe.exists() and subprocess.run([str(exe), "-c", check], capture_output=True).returncode == 0:
        return str(exe), f"ROSS {ROSS_VERSION} environment found at {venv}"
    base = find_python313()
    if base is None:
        return None, (
            "ROSS 3.1 needs Python >= 3.13 and none was found (set HB_ROSS_PYTHON, or install one, e.g. with pyenv): "
            "hydrobearing rows only"
        )
    print(f"building ROSS {ROSS_VERSION} in {venv} with {base} (several minutes, once) ...", flush=True)
    subprocess.run([base, "-m", "venv", str(venv)], check=True)
    pip = subprocess.run(
        [str(exe), "-m", "pip", "install", "-q", f"ross-rotordynamics=={ROSS_VERSION}", "numba"],
        capture_output=True,
        text=True,
    )
    if pip.returncode != 0 or subprocess.run([str(exe), "-c", check], capture_output=True).returncode != 0:
        return None, f"installing ROSS {ROSS_VERSION} into {venv} failed: {pip.stderr.strip()[-500:]}"
    return str(exe), f"ROSS {ROSS_VERSION} environment built at {venv}"


def run_ross(exe: str, meshes, repeats: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "ross.json"
        cmd = [
            exe,
            str(Path(__file__).resolve()),
            "--worker",
            json.dumps([list(m) for m in meshes]),
            str(repeats),
            str(out),
        ]
        # Stream ROSS's progress lines as they come (its numba compile alone takes minutes on a busy machine).
        with subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True) as proc:
            tail = []
            for line in proc.stderr:
                if line.startswith("  ROSS "):
                    print(line.rstrip(), flush=True)
                tail = [*tail, line][-40:]
        if proc.returncode != 0:
            raise RuntimeError("ROSS run failed:\n" + "".join(tail))
        return json.loads(out.read_text())


# ---- the hydrobearing side --------------------------------------------------------------------------------
def lemon_case():
    from hydrobearing.geometry import Bearing, Groove
    from hydrobearing.geometry.profiles import Elliptical
    from hydrobearing.reynolds.fluid import Fluid

    gap = math.radians(GAP_DEG)
    bearing = Bearing(Elliptical(STATOR_RADIUS, CLEARANCE, PRELOAD), LENGTH, (Groove(0.0, gap), Groove(math.pi, gap)))
    return bearing, Fluid(VISCOSITY, DENSITY)


def hb_sample(bearing, fluid, grid, speed, load, options):
    """One cold-start sample (the film problem built, equilibrium, K, C); returns (seconds, quantities (10,),
    factorizations)."""
    import numpy as np

    from hydrobearing.dynamics.coefficients import dynamic_coefficients
    from hydrobearing.dynamics.equilibrium import find_equilibrium
    from hydrobearing.reynolds.problem import FilmProblem

    t0 = time.perf_counter()
    # The problem is part of the sample: a dataset row is a new case (another bearing, grid or model).
    eq = find_equilibrium(FilmProblem(bearing, fluid, grid, options), speed, load)
    kc = dynamic_coefficients(eq.solution)
    seconds = time.perf_counter() - t0
    if not eq.converged:
        raise RuntimeError(f"hydrobearing equilibrium not converged at {grid.n_theta}x{grid.n_z}: {eq.message}")
    q = np.concatenate([[eq.eccentricity_ratio, eq.attitude_angle], kc.stiffness.ravel(), kc.damping.ravel()])
    return seconds, q, eq.factorizations + kc.factorizations


def hb_rows(bearing, fluid, grids, options, speed=SPEED, load=LOAD, repeats=REPEATS, reference=False):
    """One row per grid (best of ``repeats``; the last grid once when it is the ``reference``)."""
    from hydrobearing.reynolds.grid import Grid

    rows = []
    for index, (n_theta, n_z) in enumerate(grids):
        grid = Grid(n_theta, n_z, bearing.length)
        n = 1 if reference and index == len(grids) - 1 else repeats
        runs = [hb_sample(bearing, fluid, grid, speed, load, options) for _ in range(n)]
        rows.append(dict(mesh=(n_theta, n_z), seconds=min(r[0] for r in runs), q=runs[0][1], factorizations=runs[0][2]))
    return rows


# ---- errors and tables ------------------------------------------------------------------------------------
def errors(q, ref) -> dict:
    """Matrix-wise K and C errors, ε relative error, φ error (deg)."""
    import numpy as np

    q, ref = np.asarray(q, float), np.asarray(ref, float)
    k = np.abs(q[2:6] - ref[2:6]).max() / np.abs(ref[2:6]).max()
    c = np.abs(q[6:] - ref[6:]).max() / np.abs(ref[6:]).max()
    return dict(k=k, c=c, eps=abs(q[0] - ref[0]) / abs(ref[0]), phi=math.degrees(abs(q[1] - ref[1])))


def ross_quantities(row) -> list[float]:
    """ROSS's answer in hydrobearing's measures: ε over the lobe clearance F (ROSS's is over its set clearance
    (1 − m) F), φ as hydrobearing's attitude angle (from the load line, positive with the rotation)."""
    eps = row["eccentricity"] * (1 - PRELOAD)
    return [eps, row["attitude"], *row["k"], *row["c"]]


def print_table(title: str, rows: list[dict], ref: list[float], unit_mesh: str) -> list[dict]:
    print()
    print(title)
    header = (
        f"{'mesh':>12} {'ms/sample':>10} {'K err %':>8} {'C err %':>8} {'eps err %':>9} {'phi err °':>9} {'factor.':>7}"
    )
    print(header)
    print("-" * len(header))
    for row in rows:
        e = errors(row["q"], ref)
        row["err"] = max(e["k"], e["c"])
        fac = row.get("factorizations")
        print(
            f"{row['mesh'][0]:>5}x{row['mesh'][1]:<3}{unit_mesh:>3} {row['seconds'] * 1e3:>10.1f} {e['k'] * 100:>8.3f} "
            f"{e['c'] * 100:>8.3f} {e['eps'] * 100:>9.3f} {e['phi']:>9.4f} {'' if fac is None else fac:>7}"
        )
    return rows


def coarsest_within(rows: list[dict], tolerance: float) -> dict | None:
    """The coarsest row from which on every (finer) row is within ``tolerance``."""
    found = None
    for row in reversed(rows):
        if row["err"] >= tolerance:
            break
        found = row
    return found


def machine_line() -> str:
    load = os.getloadavg()
    return (
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}; load average (1, 5, 15 min) {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}"
    )


def paper_cases_table(quick: bool) -> None:
    from hydrobearing.reynolds.grid import Grid
    from hydrobearing.studies.sweep import ELLIPTICAL_OPERATION, paper_case

    print()
    print("Plain 360° paper cases at their default grids (ROSS has no 360° land: hydrobearing only)")
    header = (
        f"{'case':>22} {'cavitation':>10} {'grid':>8} {'ms/sample':>10} {'K err %':>8} {'C err %':>8} {'factor.':>7}"
    )
    print(header)
    print("-" * len(header))
    for name, kw in (("cylindrical", {}), ("elliptical m=0.4", dict(preload=0.4, **ELLIPTICAL_OPERATION))):
        geometry = "cylindrical" if name == "cylindrical" else "elliptical"
        for cavitation in ("gumbel", "reynolds"):
            case = paper_case(geometry, cavitation=cavitation, **kw)
            g = case.grid
            (row,) = hb_rows(case.bearing, case.fluid, [(g.n_theta, g.n_z)], case.options, case.speed, case.load)
            fine = (2 * g.n_theta, 2 * g.n_z) if quick else (4 * g.n_theta, 4 * g.n_z)
            _, ref, _ = hb_sample(
                case.bearing, case.fluid, Grid(*fine, case.bearing.length), case.speed, case.load, case.options
            )
            e = errors(row["q"], ref)
            print(
                f"{name:>22} {cavitation:>10} {g.n_theta:>4}x{g.n_z:<3} {row['seconds'] * 1e3:>10.1f} "
                f"{e['k'] * 100:>8.3f} {e['c'] * 100:>8.3f} {row['factorizations']:>7}   (vs {fine[0]}x{fine[1]})"
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer meshes and coarser references")
    parser.add_argument("--no-ross", action="store_true", help="hydrobearing rows only")
    args = parser.parse_args()

    from hydrobearing.reynolds import kernels

    # A sample as in a dataset: batch work, with hydrobearing's compiled kernels where numba is installed (their
    # loading, like ROSS's numba compile, happens once per process and is not counted).
    print(machine_line())
    with kernels.batch() as on:
        _compare(args, "on" if on else "off (numba not installed)")


def _compare(args: argparse.Namespace, state: str) -> None:
    from hydrobearing.reynolds.options import ModelOptions

    print(f"hydrobearing's compiled kernels: {state}")
    hb_grids, hb_ref = (QUICK_HB_GRIDS, QUICK_HB_REFERENCE) if args.quick else (HB_GRIDS, HB_REFERENCE)
    ross_meshes, ross_ref = (QUICK_ROSS_MESHES, QUICK_ROSS_REFERENCE) if args.quick else (ROSS_MESHES, ROSS_REFERENCE)
    exe, note = (None, "ROSS skipped (--no-ross)") if args.no_ross else ross_python()
    print(note, flush=True)

    bearing, fluid = lemon_case()
    options = ModelOptions(cavitation="reynolds")
    print(f"hydrobearing: {len(hb_grids)} grids and the reference {hb_ref[0]}x{hb_ref[1]} ...", flush=True)
    hb = hb_rows(bearing, fluid, [*hb_grids, hb_ref], options, reference=True)
    hb_fine = hb.pop()
    ross = None
    if exe is not None:
        print(f"ROSS: {len(ross_meshes)} meshes and the reference {ross_ref[0]}x{ross_ref[1]} per pad ...", flush=True)
        ross = run_ross(exe, [*ross_meshes, ross_ref], REPEATS if not args.quick else 2)
    print(machine_line())

    title = (
        f"Grooved lemon bore (m = {PRELOAD}, two {GAP_DEG:g}° gaps, Reynolds cavitation, W = {LOAD:g} N, "
        f"ω = {SPEED} rad/s): hydrobearing, errors against its {hb_ref[0]}x{hb_ref[1]} grid"
    )
    print_table(title, hb, hb_fine["q"], "")
    if ross is not None:
        rows = [dict(mesh=r["mesh"], seconds=r["seconds"], q=ross_quantities(r)) for r in ross["rows"]]
        ross_fine = rows.pop()
        print_table(
            f"ROSS {ross['version']} EllipticalBearing (pad_arc {180 - GAP_DEG:g}°), errors against its "
            f"{ross_ref[0]}x{ross_ref[1]}-per-pad mesh (numba compile {ross['compile_s']:.1f} s, not counted)",
            rows,
            ross_fine["q"],
            "/pd",
        )
        e = errors(hb_fine["q"], ross_fine["q"])
        print()
        print(
            f"finest answers compared: K {e['k'] * 100:.2f} %, C {e['c'] * 100:.2f} % (matrix-wise), "
            f"eps {e['eps'] * 100:.2f} %, phi {e['phi']:.3f}°"
        )
        default = next(r for r in rows if tuple(r["mesh"]) == ROSS_DEFAULT)
        ours = coarsest_within(hb, ACCURACY)
        print(
            f"ROSS at its default mesh {ROSS_DEFAULT[0]}x{ROSS_DEFAULT[1]} per pad: {default['seconds']:.3f} s per "
            f"sample, {default['err'] * 100:.2f} % from its fine answer"
        )
        if ours is None:
            print(f"hydrobearing: no listed grid within {ACCURACY:.0%} from there on")
        else:
            ratio = default["seconds"] / ours["seconds"]
            print(
                f"hydrobearing within {ACCURACY:.0%} from {ours['mesh'][0]}x{ours['mesh'][1]} on: "
                f"{ours['seconds'] * 1e3:.1f} ms per sample -> {ratio:.1f}x faster than ROSS at its default mesh "
                f"(goal >= 10x: {'met' if ratio >= 10 and default['err'] < ACCURACY else 'NOT met'})"
            )
        # The stricter reading: hydrobearing at least as accurate as ROSS's default mesh actually is.
        matched = coarsest_within(hb, default["err"])
        if matched is not None:
            print(
                f"at ROSS's own default accuracy ({default['err'] * 100:.2f} %): hydrobearing from "
                f"{matched['mesh'][0]}x{matched['mesh'][1]} on, {matched['seconds'] * 1e3:.1f} ms per sample -> "
                f"{default['seconds'] / matched['seconds']:.1f}x"
            )
    paper_cases_table(args.quick)
    print()
    print(machine_line())


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "--worker":
        ross_worker(json.loads(sys.argv[2]), int(sys.argv[3]), sys.argv[4])
    else:
        main()

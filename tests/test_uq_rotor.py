"""Stochastic rotor studies ([rotor] in a UQ spec) against a closed form, the spec checks, MLflow, ST_Rotor.

The stand-in surrogate is an isotropic bearing with speed-proportional cross-coupling: kxx = kyy = k,
kxy = −kyx = β Ω, cxx = cyy = c, with β = β0 (1 + preload). Under a rigid, near-massless shaft with a
central disk of mass 2 m the cylindrical modes solve m s² + c s + k ∓ i β Ω = 0 exactly (s = iν: forward
whirl ν = √(k/m), onset at β Ω = c √(k/m)), so every sample's log decrement and threshold have closed forms.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import ClassVar

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("ross", reason="ross-rotordynamics (the 'rotor' extra) is not installed")

import hydrobearing
from hydrobearing.errors import InvalidParameterError
from hydrobearing.uq import run_uq, spec_from_dict

K, C, BETA0, MASS = 1e6, 2000.0, 1600.0, 6.0  # N/m, N·s/m, N·s/m per (rad/s)·… , kg per bearing
OMEGA_N = math.sqrt(K / MASS)


class CrossCoupledBearing:
    """Surrogate contract (input_names, output_names, bounds, predict) with closed-form coefficients."""

    input_names = ("speed", "load", "preload", "wear_depth")
    output_names = ("eccentricity_ratio", "kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")
    bounds: ClassVar[dict] = {
        "speed": (10.0, 1000.0),
        "load": (1.0, 1000.0),
        "preload": (0.0, 0.9),
        "wear_depth": (0.0, 1e-4),
    }

    def predict(self, inputs: pd.DataFrame) -> pd.DataFrame:
        speed = inputs["speed"].to_numpy(float)
        q = BETA0 * (1.0 + inputs["preload"].to_numpy(float)) * speed
        n = len(inputs)
        out = {"eccentricity_ratio": np.full(n, 0.3), "kxx": np.full(n, K), "kxy": q, "kyx": -q, "kyy": np.full(n, K)}
        out.update({"cxx": np.full(n, C), "cxy": np.zeros(n), "cyx": np.zeros(n), "cyy": np.full(n, C)})
        low = np.array([self.bounds[k][0] for k in self.input_names])
        high = np.array([self.bounds[k][1] for k in self.input_names])
        x = inputs[list(self.input_names)].to_numpy(float)
        out["outside_training_box"] = ~np.all((x >= low) & (x <= high), axis=1)
        return pd.DataFrame(out, index=inputs.index)


def _rotor_files(tmp_path, speeds="100:600:21", name="rotor.toml"):
    (tmp_path / "bearing.toml").write_text(
        "[bearing]\ngeometry = 'elliptical'\nstator_radius = 0.015\nclearance = 9e-5\nlength = 0.02\n"
        "preload = 0.3\n[fluid]\nviscosity = 0.05\n"
    )
    el = "{ length = 0.1, outer_diameter = 0.06 }"
    (tmp_path / name).write_text(
        "[shaft]\nmaterial = { density = 1.0, youngs_modulus = 2e16, poisson_ratio = 0.29 }\n"
        f"elements = [{', '.join([el] * 4)}]\n"
        f"[[disks]]\nnode = 2\nmass = {2 * MASS}\npolar_inertia = 1e-4\ndiametral_inertia = 1e-4\n"
        "[[bearings]]\nnode = 0\ncase = 'bearing.toml'\n[[bearings]]\nnode = 4\ncase = 'bearing.toml'\n"
        f"[analysis]\nspeeds = '{speeds}'\nmodes = 4\n"
    )
    return tmp_path / name


def _spec(tmp_path, **over):
    _rotor_files(tmp_path)
    data = {
        "name": "rotor-uq",
        "case": {
            "bearing": {"geometry": "elliptical", "stator_radius": 0.015, "clearance": 9e-5, "length": 0.02},
            "fluid": {"viscosity": 0.05},
            "operation": {"speed": 300.0, "load": 60.0},
        },
        "n_samples": 32,
        "seed": 3,
        "parameters": {
            "preload": {"distribution": "uniform", "lower": 0.1, "upper": 0.5},
            "wear_depth": {"distribution": "uniform", "lower": 0.0, "upper": 1e-5},
        },
        "evaluator": {"kind": "surrogate", "model": "in-memory"},
        "tracking": {"enabled": False},
        "rotor": {"file": "rotor.toml", "running_speed": 300.0},
    }
    data.update(over)
    return spec_from_dict(data, base_dir=tmp_path)


def _exact_log_decrements(preload: float, speed: float) -> np.ndarray:
    q = BETA0 * (1.0 + preload) * speed
    out = []
    for sign in (1.0, -1.0):
        s = np.roots([MASS, C, K - sign * 1j * q])
        s = s[np.argmax(s.imag)]  # the root with positive frequency
        zeta = -s.real / abs(s)
        out.append(2 * math.pi * zeta / math.sqrt(1 - zeta**2))
    return np.array(out)


#: The shaft (0.3 g, stiffness 1e5 times the bearings') and the disk's 1e-4 kg·m² inertias perturb the
#: cylindrical modes by ~1e-5 relative; the threshold also carries the linear interpolation of the log
#: decrement between analysis speeds 25 rad/s apart (it is linear in Ω to 0.2 % near onset).
LOGDEC_TOL = 1e-3
THRESHOLD_TOL = 5e-3


def test_per_sample_results_match_closed_form(tmp_path):
    spec = _spec(tmp_path)
    result = run_uq(spec, predictor=CrossCoupledBearing())
    rotor = result.rotor
    per = rotor.per_sample
    assert len(per) == 32 and not per["failed"].any()
    preload = result.samples["preload"].to_numpy()
    for j in range(len(per)):
        exact = _exact_log_decrements(preload[j], 300.0).min()
        assert abs(per["min_log_decrement"].iloc[j] - exact) < LOGDEC_TOL * max(1.0, abs(exact))
        onset = C * OMEGA_N / (BETA0 * (1.0 + preload[j]))
        assert abs(per["threshold_speed"].iloc[j] - onset) / onset < THRESHOLD_TOL
    # P(min log dec < 0 at 300 rad/s) = P(onset < 300) = P(preload > c ω_n / (300 β0) − 1).
    p_exact = np.mean(C * OMEGA_N / (BETA0 * (1.0 + preload)) < 300.0)
    probs = {p.name: p for p in rotor.probabilities}
    assert probs["min_log_decrement_negative"].probability == pytest.approx(p_exact, abs=1.5 / 32)
    assert probs["min_log_decrement_negative"].ci[0] <= probs["min_log_decrement_negative"].probability
    # The forward mode sits near ω_n = 408 rad/s: the only critical speed, 300 ± 15 % excludes it.
    crit = per["critical_speed_1"].dropna().to_numpy()
    assert crit.size and np.all(np.abs(crit - OMEGA_N) / OMEGA_N < 0.05)
    assert probs["critical_within_api684_margin"].probability == 0.0
    stats = {s.name: s for s in rotor.statistics}
    assert stats["threshold_speed"].mean == pytest.approx(np.nanmean(per["threshold_speed"]), rel=1e-12)
    assert set(rotor.timings) == {"bearings", "ross", "total"}


def test_report_and_tracking(tmp_path, monkeypatch):
    pytest.importorskip("mlflow")
    from hydrobearing import tracking

    monkeypatch.chdir(tmp_path)
    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    spec = _spec(tmp_path, n_samples=8, tracking={"enabled": True, "experiment": "rotor-uq-test"})
    result = run_uq(spec, predictor=CrossCoupledBearing(), tracking_uri=uri, outdir=tmp_path / "report")
    run = tracking.get_run(result.run_id, tracking_uri=uri)
    assert "rotor.P.min_log_decrement_negative" in run.data.metrics
    assert "rotor.threshold_speed.mean" in run.data.metrics
    arts = set(tracking.list_artifacts(result.run_id, "report", tracking_uri=uri))
    assert {"report/rotor_campbell.png", "report/rotor_statistics.csv", "report/rotor_summary.json"} <= arts
    assert "## Rotor level" in (tmp_path / "report" / "report.md").read_text()


def test_rotor_spec_checks(tmp_path):
    with pytest.raises(InvalidParameterError, match=r"parameters speed cannot be uncertain in a \[rotor\] study"):
        _spec(tmp_path, parameters={"speed": {"distribution": "uniform", "lower": 200.0, "upper": 300.0}})
    with pytest.raises(InvalidParameterError, match=r"rotor\.running_speed must be in \[100, 600\] rad/s; got 700"):
        _spec(tmp_path, rotor={"file": "rotor.toml", "running_speed": 700.0})
    with pytest.raises(InvalidParameterError, match=r"rotor\.file must be an existing rotor file"):
        _spec(tmp_path, rotor={"file": "nope.toml", "running_speed": 300.0})
    with pytest.raises(InvalidParameterError, match=r"unknown key\(s\) in \[rotor\]: speed"):
        _spec(tmp_path, rotor={"file": "rotor.toml", "running_speed": 300.0, "speed": 1})
    with pytest.raises(InvalidParameterError, match=r"rotor\.evaluator must be one of 'surrogate', 'solver'"):
        _spec(tmp_path, rotor={"file": "rotor.toml", "running_speed": 300.0, "evaluator": "ross"})
    with pytest.raises(InvalidParameterError, match=r"rotor\.n_samples must be <= n_samples = 32"):
        _spec(tmp_path, rotor={"file": "rotor.toml", "running_speed": 300.0, "n_samples": 64})


def test_outside_training_box_refused(tmp_path):
    # Analysis speeds up to 1200 rad/s leave the stand-in's box (speed <= 1000).
    wide = _rotor_files(tmp_path, speeds="100:1200:12", name="wide.toml")
    spec = _spec(tmp_path, n_samples=4, rotor={"file": str(wide), "running_speed": 300.0})
    with pytest.raises(InvalidParameterError, match=r"outside the surrogate's training box"):
        run_uq(spec, predictor=CrossCoupledBearing())


def test_st_bearing_element_builds_an_st_rotor():
    """The ROSS export of sampled coefficients: ST_BearingElement → ross.stochastic.ST_Rotor."""
    import ross
    import ross.stochastic as srs

    from hydrobearing.uq import SurrogateEvaluator, ross_export, sample_inputs, st_bearing_element

    spec = spec_from_dict(
        {
            "case": {
                "bearing": {"stator_radius": 0.015, "clearance": 9e-5, "length": 0.02, "wear_depth": 0.0},
                "fluid": {"viscosity": 0.05},
                "operation": {"speed": 300.0, "load": 60.0},
            },
            "n_samples": 8,
            "parameters": {"preload": {"distribution": "uniform", "lower": 0.1, "upper": 0.5}},
            "evaluator": {"kind": "surrogate", "model": "in-memory"},
            "tracking": {"enabled": False},
        }
    )
    speeds = np.array([100.0, 200.0, 300.0, 400.0])
    export = ross_export(SurrogateEvaluator(CrossCoupledBearing(), spec), sample_inputs(spec).iloc[:4], speeds)
    steel = ross.Material(name="st_steel", rho=7850.0, E=2.05e11, Poisson=0.29)
    shaft = [ross.ShaftElement(L=0.1, idl=0.0, odl=0.06, material=steel) for _ in range(4)]
    disk = [ross.DiskElement(n=2, m=2 * MASS, Id=1e-4, Ip=1e-4)]
    bearings = [st_bearing_element(export, n=0), st_bearing_element(export, n=4)]
    rotors = srs.ST_Rotor(shaft, disk, bearings)
    built = list(iter(rotors))
    assert len(built) == 4
    k = np.asarray(built[2].bearing_elements[0].K(speeds[1]))
    assert k[0, 1] == pytest.approx(export.coefficients["kxy"][1, 2], rel=1e-9)


class RecordingBearing(CrossCoupledBearing):
    """The stand-in that keeps every query frame (one per bearing of the rotor)."""

    def __init__(self) -> None:
        self.frames: list[pd.DataFrame] = []

    def predict(self, inputs: pd.DataFrame) -> pd.DataFrame:
        self.frames.append(inputs.copy())
        return super().predict(inputs)


def test_independent_draws_per_bearing(tmp_path):
    """rotor.independent: bearing 1 gets its own preload (a permutation of the samples), wear stays shared."""
    spec = _spec(tmp_path, rotor={"file": "rotor.toml", "running_speed": 300.0, "independent": ["preload"]})
    predictor = RecordingBearing()
    result = run_uq(spec, predictor=predictor)
    per, samples = result.rotor.per_sample, result.samples
    np.testing.assert_array_equal(per["preload_bearing0"], samples["preload"])
    np.testing.assert_array_equal(np.sort(per["preload_bearing1"]), np.sort(samples["preload"]))
    assert np.mean(per["preload_bearing1"].to_numpy() == samples["preload"].to_numpy()) < 0.2
    assert abs(np.corrcoef(per["preload_bearing0"], per["preload_bearing1"])[0, 1]) < 0.5
    # The rotor's two bearing queries (the last two frames before the nominal ones): n samples x 21 speeds each.
    n_speeds = 21
    queries = [f for f in predictor.frames if len(f) == 32 * n_speeds]
    first, second = queries[-2:]
    np.testing.assert_array_equal(first["preload"].to_numpy()[::n_speeds], samples["preload"])
    np.testing.assert_array_equal(second["preload"].to_numpy()[::n_speeds], per["preload_bearing1"])
    np.testing.assert_array_equal(second["wear_depth"].to_numpy()[::n_speeds], samples["wear_depth"])
    # Shared draws reproduce the closed form (test above); independent ones change the answer.
    shared = run_uq(_spec(tmp_path), predictor=CrossCoupledBearing()).rotor.per_sample
    assert not np.allclose(shared["min_log_decrement"], per["min_log_decrement"])
    assert "drawn for each bearing on its own" in " ".join(result.rotor.notes)
    with pytest.raises(InvalidParameterError, match=r"rotor\.independent must name parameters of the study"):
        _spec(tmp_path, rotor={"file": "rotor.toml", "running_speed": 300.0, "independent": ["clearance"]})


def test_lateral_state_matrix_is_rosss():
    """Shaft and disks built once (rotor/model.py): the same eigenvalues as ROSS's own Rotor.A, between the
    coefficient speeds too (ROSS's interpolation), with cross-coupled, unequal bearings."""
    from hydrobearing.rotor import load_rotor
    from hydrobearing.rotor.bearings import fixed_coefficients
    from hydrobearing.rotor.modal import modes_at
    from hydrobearing.rotor.model import build_rotor, rotor_matrices

    # The rig of the examples (steel): the near-rigid stand-in rotor above is too ill-conditioned
    # (E = 2e16 Pa on 1 kg/m³) for two ways of forming M⁻¹K to agree beyond 1e-5.
    spec = load_rotor(Path(hydrobearing.__file__).parent / "examples" / "rig-rotor.toml")
    speeds = spec.analysis.speeds
    k = np.array([[1e6, 4e5], [-6e5, 1.5e6]])
    c = np.array([[2e3, 300.0], [300.0, 3e3]])
    grow = (1.0 + speeds / 600.0)[:, None, None]
    tables = [fixed_coefficients(k * grow, c, speeds), fixed_coefficients(1.7 * k, 0.5 * c * grow, speeds)]
    ross_rotor = build_rotor(spec, tables)
    mine = rotor_matrices(spec).with_bearings(spec, tables)
    assert mine.ndof == 2 * ross_rotor.ndof // 3  # x, y, α, β of x, y, z, α, β, θ
    for speed in (60.0, 250.0, 333.3, 600.0):
        a, b = modes_at(mine, speed, 4), modes_at(ross_rotor, speed, 4)
        np.testing.assert_allclose(a.damped, b.damped, rtol=1e-9)
        np.testing.assert_allclose(a.log_decrement, b.log_decrement, rtol=1e-7, atol=1e-10)
        assert a.whirl == b.whirl
        np.testing.assert_allclose(a.amplitude, b.amplitude, atol=1e-8)


def test_solver_evaluator_matches_the_rotor_command(tmp_path):
    """rotor.evaluator = "solver": each sample's bearings solved with its inputs give what `hydrobearing
    rotor` gives on a case file that holds the same inputs (the same rotor, solved end to end)."""
    from hydrobearing.rotor import analyze_rotor, load_rotor

    case = (
        "[bearing]\ngeometry = 'elliptical'\nstator_radius = 0.015\nclearance = 9e-5\nlength = 0.02\n"
        "preload = {preload}\nwear_depth = {wear}\nwear_angle_deg = 0.0\n[fluid]\nviscosity = 0.05\n"
        "[grid]\nn_theta = 48\nn_z = 12\n[model]\ncavitation = 'gumbel'\n"
    )
    rotor_file = _rotor_files(tmp_path, speeds="200:400:3", name="small.toml")
    rotor_file.write_text(rotor_file.read_text() + "running_speed = 300.0\n")
    spec = _spec(tmp_path, n_samples=2, rotor={"file": "small.toml", "running_speed": 300.0, "evaluator": "solver"})
    (tmp_path / "bearing.toml").write_text(case.format(preload=0.3, wear=0.0))  # after _spec's own
    result = run_uq(spec, predictor=CrossCoupledBearing())
    per = result.rotor.per_sample
    assert result.rotor.evaluator == "solver" and not per["failed"].any()
    for j in range(2):
        row = result.samples.iloc[j]
        (tmp_path / "bearing.toml").write_text(case.format(preload=row["preload"], wear=row["wear_depth"]))
        alone = analyze_rotor(load_rotor(rotor_file), solver=True)
        assert per["min_log_decrement"].iloc[j] == pytest.approx(alone.verdict.running.log_decrement.min(), rel=1e-9)
    # The two samples differ in preload and wear, so their rotors do too.
    assert per["min_log_decrement"].iloc[0] != pytest.approx(per["min_log_decrement"].iloc[1], rel=1e-3)


class WeaklyCoupledBearing(CrossCoupledBearing):
    """The stand-in with a 50× smaller cross-coupling: the forward mode keeps nearly its ζ = c / (2 √(k m))."""

    def predict(self, inputs: pd.DataFrame) -> pd.DataFrame:
        out = super().predict(inputs)
        out["kxy"] /= 50.0
        out["kyx"] /= 50.0
        return out


def test_api684_margin_counts_only_modes_that_amplify(tmp_path):
    """With weak cross-coupling the forward mode crosses 1× near ω_n = 408 rad/s with ζ ≈ c / (2 √(k m)) =
    0.41 (log decrement ≈ 2.8, amplification factor π/δ ≈ 1.1 < 2.5): critically damped in API 684's sense,
    so a running speed of 400 rad/s, within 15 % of it, is no separation-margin breach; with the strong
    coupling the same crossing is lightly damped (near its onset) and is one."""
    spec = _spec(tmp_path, n_samples=8, rotor={"file": "rotor.toml", "running_speed": 400.0})
    weak = run_uq(spec, predictor=WeaklyCoupledBearing()).rotor
    crit = weak.per_sample["critical_speed_1"].to_numpy()
    assert np.all(np.abs(crit - 400.0) <= 0.15 * 400.0)
    zeta = C / (2 * math.sqrt(K * MASS))
    assert math.pi / (2 * math.pi * zeta / math.sqrt(1 - zeta**2)) < 2.5
    assert {p.name: p for p in weak.probabilities}["critical_within_api684_margin"].probability == 0.0
    strong = run_uq(spec, predictor=CrossCoupledBearing()).rotor
    assert strong.per_sample["critical_within_margin"].any()

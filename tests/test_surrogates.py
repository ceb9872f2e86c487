"""Surrogates: scaling, the two regressors against exact references, the BearingSurrogate contract."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hydrobearing.errors import InvalidParameterError, NotFittedError
from hydrobearing.surrogates import BearingSurrogate, load
from hydrobearing.surrogates.config import config_from_dict, load_config
from hydrobearing.surrogates.metrics import score_outputs
from hydrobearing.surrogates.nn import NeuralNetRegressor
from hydrobearing.surrogates.pce import PolynomialChaosRegressor, legendre_table
from hydrobearing.surrogates.scaling import DEFAULT_OUTPUTS, InputScaler, to_dimensional, to_learned
from hydrobearing.surrogates.synthetic import (
    CLEARANCE,
    short_bearing_coefficients,
    short_bearing_eccentricity,
    synthetic_frame,
)

ROOT = Path(__file__).resolve().parents[1]
# Round trips through a division and a multiplication: a few ulps.
ROUNDTRIP_RTOL = 1e-12
# Exact polynomial recovered by least squares on noise-free data: conditioning of a 35-term basis.
EXACT_FIT_TOL = 1e-9
# Ishigami Sobol indices from an order-8 PCE on 1,500 random points: the indices come out within 1e-3
# (truncation of the sin terms plus sampling); 0.01 leaves room for another random draw.
ISHIGAMI_TOL = 0.01
# A smooth 2-D function learned by a small network in 150 epochs: the R² it reaches is about 0.9997.
NN_R2_MIN = 0.999
# The synthetic bearing learned by an order-≤5 PCE on 1,200 samples: every output R² above this.
SYNTHETIC_PCE_R2_MIN = 0.99
# The network computes in float32: kernels that sum in another order differ by a few float32 ulps.
FLOAT32_RTOL = 1e-5
OUTPUTS = (*DEFAULT_OUTPUTS, "min_film")  # ε, φ, the eight coefficients, and h_min


@pytest.fixture(scope="module")
def frame() -> pd.DataFrame:
    return synthetic_frame(1600, seed=3, n_failed=5)


@pytest.fixture(scope="module")
def pce_model(frame) -> BearingSurrogate:
    train, validation = frame.iloc[:1200], frame.iloc[1200:1400]
    return BearingSurrogate("pce", {"orders": [3, 4, 5], "solvers": ["lstsq"]}, outputs=OUTPUTS).fit(train, validation)


@pytest.fixture(scope="module")
def nn_model(frame) -> BearingSurrogate:
    params = {"hidden_layers": [16, 16], "max_epochs": 30, "patience": 10, "device": "cpu"}
    return BearingSurrogate("nn", params, outputs=OUTPUTS).fit(frame.iloc[:400], frame.iloc[400:500])


# ---------------------------------------------------------------------------- the synthetic reference
def test_synthetic_matches_friswell_example():
    # Friswell et al. ex. 5.5.1 (docs/conventions.md): ε = 0.2663, K in MN/m, C in kN·s/m, 4 figures printed.
    eps = short_bearing_eccentricity(525.0, 157.1, 1e-4, radius=0.05, length=0.03, viscosity=0.1)
    assert eps == pytest.approx(0.2663, abs=1e-4)
    k = short_bearing_coefficients(eps, 525.0, 1e-4, 157.1)
    expected = {"kxx": 12.81e6, "kxy": 16.39e6, "kyx": -25.06e6, "kyy": 8.815e6, "cxx": 232.9e3, "cyy": 294.9e3}
    for name, value in expected.items():
        assert k[name] == pytest.approx(value, rel=2e-3), name


# ---------------------------------------------------------------------------- scaling
def test_dimensionless_round_trip_and_definitions(frame):
    ok = frame[frame.status == "ok"]
    speed, load_ = ok["speed"].to_numpy(), ok["load"].to_numpy()
    F = np.full(len(ok), CLEARANCE)
    learned = to_learned({n: ok[n].to_numpy() for n in OUTPUTS}, speed, load_, F, True)
    # K̄ = K F / W and C̄ = C F ω / W (docs/conventions.md), against the columns the dataset carries.
    np.testing.assert_allclose(learned["kxy_bar"], ok["kxy_bar"], rtol=ROUNDTRIP_RTOL)
    np.testing.assert_allclose(learned["cyy_bar"], ok["cyy_bar"], rtol=ROUNDTRIP_RTOL)
    np.testing.assert_allclose(learned["min_film_bar"], ok["min_film"] / CLEARANCE, rtol=ROUNDTRIP_RTOL)
    names = [n if n in ("eccentricity_ratio", "attitude_angle_deg") else f"{n}_bar" for n in OUTPUTS]
    back = to_dimensional(np.column_stack([learned[n] for n in names]), OUTPUTS, speed, load_, F, True)
    np.testing.assert_allclose(back, ok[list(OUTPUTS)].to_numpy(), rtol=ROUNDTRIP_RTOL)


def test_input_scaler_maps_box_to_unit_interval_log_columns_in_log_space():
    X = np.array([[10.0, 0.0], [1000.0, 2.0], [100.0, 1.0]])
    scaler = InputScaler.fit(X, [True, False])
    U = scaler.transform(X)
    np.testing.assert_allclose(U, [[-1, -1], [1, 1], [0, 0]], atol=1e-15)  # 100 is the log mid-point
    assert scaler.outside(np.array([[5.0, 1.0], [50.0, 1.0], [50.0, 2.5]])).tolist() == [True, False, True]


def test_log_scaling_refuses_nonpositive_inputs():
    with pytest.raises(InvalidParameterError, match="must be > 0"):
        InputScaler.fit(np.array([[0.0], [1.0]]), [True])


# ---------------------------------------------------------------------------- PCE
def test_legendre_basis_is_orthonormal_under_the_uniform_measure():
    nodes, weights = np.polynomial.legendre.leggauss(20)
    table = legendre_table(nodes, 8)
    gram = (table * weights / 2) @ table.T  # E[φ_m φ_n] with density 1/2 on [-1, 1]
    np.testing.assert_allclose(gram, np.eye(9), atol=1e-13)


def test_pce_recovers_an_exact_polynomial():
    rng = np.random.default_rng(0)
    X = rng.uniform([0, -2, 5], [1, 2, 6], size=(200, 3))
    y = 1 + 2 * X[:, 0] ** 3 - X[:, 0] * X[:, 1] + 0.5 * X[:, 2] ** 2
    model = PolynomialChaosRegressor(orders=[1, 2, 3, 4], solvers=["lstsq"]).fit(X, y)
    assert model.selected_order_.tolist() in ([3], [4])
    X_new = rng.uniform([0, -2, 5], [1, 2, 6], size=(50, 3))
    expected = 1 + 2 * X_new[:, 0] ** 3 - X_new[:, 0] * X_new[:, 1] + 0.5 * X_new[:, 2] ** 2
    # Inside the box of the *training* rows (the scaler's box); the new points may fall a hair outside.
    np.testing.assert_allclose(model.predict(X_new)[:, 0], expected, atol=EXACT_FIT_TOL * 100)


def test_pce_sobol_indices_of_the_ishigami_function():
    # Ishigami, a = 7, b = 0.1, x_i ~ U(-π, π): closed-form indices (Sobol' & Levitan 1999).
    a, b = 7.0, 0.1
    variance = a**2 / 8 + b * math.pi**4 / 5 + b**2 * math.pi**8 / 18 + 0.5
    v1 = 0.5 * (1 + b * math.pi**4 / 5) ** 2
    v2 = a**2 / 8
    v13 = b**2 * math.pi**8 * (1 / 18 - 1 / 50)
    first = np.array([v1, v2, 0.0]) / variance
    total = np.array([v1 + v13, v2, v13]) / variance
    rng = np.random.default_rng(1)
    X = rng.uniform(-math.pi, math.pi, size=(1500, 3))
    # Pin the box to the distribution's support so the expansion is in exactly U(-π, π).
    X[:2] = [[-math.pi] * 3, [math.pi] * 3]
    y = np.sin(X[:, 0]) + a * np.sin(X[:, 1]) ** 2 + b * X[:, 2] ** 4 * np.sin(X[:, 0])
    model = PolynomialChaosRegressor(orders=[8], solvers=["lstsq"]).fit(X, y)
    s1, st = model.sobol_indices()
    np.testing.assert_allclose(s1[:, 0], first, atol=ISHIGAMI_TOL)
    np.testing.assert_allclose(st[:, 0], total, atol=ISHIGAMI_TOL)
    mean, var = model.moments()
    assert mean[0] == pytest.approx(a / 2, abs=0.05)  # E[y] = a/2
    assert var[0] == pytest.approx(variance, rel=0.02)


def test_pce_sparse_solver_through_chaospy_is_sparse_and_accurate():
    rng = np.random.default_rng(2)
    X = rng.uniform(-1, 1, size=(300, 4))
    y = 3 * X[:, 0] + X[:, 1] ** 2
    model = PolynomialChaosRegressor(orders=[4], solvers=["lasso_lars"]).fit(X, y)
    assert model.selected_solver_ == ["lasso_lars"]
    assert np.count_nonzero(model.coefficients_) < len(model.exponents_) / 4  # 70 terms, ~3 needed
    X_new = rng.uniform(-0.9, 0.9, size=(50, 4))
    np.testing.assert_allclose(model.predict(X_new)[:, 0], 3 * X_new[:, 0] + X_new[:, 1] ** 2, atol=1e-2)


# ---------------------------------------------------------------------------- NN
def _smooth_problem(n: int, seed: int):
    rng = np.random.default_rng(seed)
    X = rng.uniform([1.0, -1.0], [100.0, 1.0], size=(n, 2))
    y = np.column_stack([np.log(X[:, 0]) * X[:, 1], np.cos(X[:, 1]) + 0.01 * X[:, 0]])
    return X, y


def test_nn_learns_a_smooth_function():
    X, y = _smooth_problem(400, 0)
    X_test, y_test = _smooth_problem(200, 1)
    model = NeuralNetRegressor(
        hidden_layers=[32, 32],
        learning_rate=5e-3,
        batch_size=64,
        max_epochs=150,
        patience=50,
        log_features=[0],
        device="cpu",
    )
    model.fit(X, y)
    pred = model.predict(X_test)
    r2 = 1 - np.sum((pred - y_test) ** 2, axis=0) / np.sum((y_test - y_test.mean(axis=0)) ** 2, axis=0)
    assert np.all(r2 > NN_R2_MIN), r2
    assert model.best_epoch_ <= model.n_epochs_


def test_nn_is_reproducible_with_a_seed_and_changes_with_it():
    X, y = _smooth_problem(100, 0)
    params = {"hidden_layers": [8], "max_epochs": 5, "patience": 5, "device": "cpu"}
    a = NeuralNetRegressor(seed=1, **params).fit(X, y).predict(X)
    b = NeuralNetRegressor(seed=1, **params).fit(X, y).predict(X)
    c = NeuralNetRegressor(seed=2, **params).fit(X, y).predict(X)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_nn_early_stopping_keeps_the_best_validation_epoch():
    # Pure-noise targets: the network can only overfit, so the validation loss stops improving early.
    X, _ = _smooth_problem(60, 0)
    y = np.random.default_rng(5).normal(size=(60, 1))
    model = NeuralNetRegressor(hidden_layers=[64, 64], max_epochs=400, patience=20, device="cpu").fit(X, y)
    losses = model.history_["validation_loss"]
    assert model.n_epochs_ < 400  # stopped early
    assert model.n_epochs_ - model.best_epoch_ == 20
    assert model.best_validation_loss_ == min(losses)


# ---------------------------------------------------------------------------- estimator contract
@pytest.mark.parametrize("cls", [NeuralNetRegressor, PolynomialChaosRegressor])
def test_estimator_contract(cls):
    X, y = _smooth_problem(80, 0)
    X_copy, y_copy = X.copy(), y.copy()
    small = {"max_epochs": 3, "device": "cpu"} if cls is NeuralNetRegressor else {"orders": [2]}
    model = cls(**small)
    params = model.get_params()
    with pytest.raises(NotFittedError, match="not fitted"):
        model.predict(X)
    assert model.fit(X, y) is model
    assert model.get_params() == params  # fit stores no learned state in the hyperparameters
    np.testing.assert_array_equal(X, X_copy)
    np.testing.assert_array_equal(y, y_copy)
    first = model.predict(X)
    np.testing.assert_array_equal(model.predict(X), first)  # predict does not change the model
    model.fit(X[:40], y[:40, :1])  # refit forgets the previous fit
    assert model.predict(X).shape == (80, 1)


def test_bad_hyperparameters_are_refused_with_the_range():
    X, y = _smooth_problem(20, 0)
    with pytest.raises(InvalidParameterError, match="learning_rate must be in"):
        NeuralNetRegressor(learning_rate=-1).fit(X, y)
    with pytest.raises(InvalidParameterError, match="activation must be one of"):
        NeuralNetRegressor(activation="sigmoid").fit(X, y)
    with pytest.raises(InvalidParameterError, match="solver must be one of"):
        PolynomialChaosRegressor(solvers=["ridge"]).fit(X, y)
    with pytest.raises(InvalidParameterError, match="X must be finite"):
        PolynomialChaosRegressor().fit(np.full((5, 2), np.nan), np.ones(5))


# ---------------------------------------------------------------------------- BearingSurrogate
def test_pce_surrogate_learns_the_synthetic_bearing_dimensionally(frame, pce_model):
    test = frame.iloc[1400:]
    test = test[test.status == "ok"]
    predicted = pce_model.predict(test)
    assert list(predicted.columns) == [*OUTPUTS, "outside_training_box"]
    assert predicted["outside_training_box"].dtype == bool
    scores = score_outputs(test, predicted, OUTPUTS)
    assert (scores["r2"] > SYNTHETIC_PCE_R2_MIN).all(), scores


def test_predict_takes_arrays_frames_and_single_rows_alike(frame, nn_model):
    rows = frame[list(nn_model.input_names)].iloc[:5]
    by_frame = nn_model.predict(rows)
    by_array = nn_model.predict(rows.to_numpy())
    single = nn_model.predict(rows.to_numpy()[0])
    np.testing.assert_array_equal(by_frame.to_numpy(), by_array.to_numpy())
    # A one-row batch takes another float32 matrix kernel than a five-row one.
    np.testing.assert_allclose(
        single.drop(columns="outside_training_box").to_numpy(float)[0],
        by_array.drop(columns="outside_training_box").to_numpy(float)[0],
        rtol=FLOAT32_RTOL,
    )
    assert list(by_frame.index) == list(rows.index)


def test_rows_outside_the_training_box_are_flagged(nn_model):
    bounds = nn_model.bounds
    assert list(bounds) == ["speed", "load", "preload", "wear_depth"]
    centre = [0.5 * (lo + hi) for lo, hi in bounds.values()]
    above = list(centre)
    above[0] = bounds["speed"][1] * 1.01
    below = list(centre)
    below[1] = bounds["load"][0] * 0.99  # below the box, still a possible load
    flags = nn_model.predict(np.array([centre, above, below]))["outside_training_box"].tolist()
    assert flags == [False, True, True]
    impossible = list(centre)
    impossible[3] = -1e-6  # a negative wear depth has no answer: refused, not flagged
    with pytest.raises(InvalidParameterError, match="wear_depth must be in"):
        nn_model.predict(np.array([impossible]))
    # Deeper than the bore can have (2 × the 90 µm clearance): refused too, not extrapolated (it printed ε 13).
    impossible[3] = 1e-3
    with pytest.raises(
        InvalidParameterError, match=r"^query row 1: wear_depth must be in \[0, 2 × clearance\] = \[0, 0.00018\] m"
    ):
        nn_model.predict(np.array([centre, impossible]))


def test_surrogate_refuses_bad_queries(nn_model):
    with pytest.raises(InvalidParameterError, match="lacks input column"):
        nn_model.predict(pd.DataFrame({"speed": [100.0]}))
    with pytest.raises(InvalidParameterError, match="shape"):
        nn_model.predict(np.ones((2, 3)))
    with pytest.raises(InvalidParameterError, match="finite"):
        nn_model.predict(np.array([[np.nan, 1, 0, 0]]))


def test_surrogate_not_fitted_and_bad_configuration():
    with pytest.raises(NotFittedError):
        BearingSurrogate().predict(np.ones((1, 4)))
    with pytest.raises(NotFittedError):
        BearingSurrogate().bounds  # noqa: B018
    frame = synthetic_frame(20)
    with pytest.raises(InvalidParameterError, match="lacks column"):
        BearingSurrogate("pce", outputs=("no_such_output",)).fit(frame)
    with pytest.raises(InvalidParameterError, match="dimensionless outputs need inputs"):
        BearingSurrogate("pce", inputs=("preload",)).fit(frame)
    frame.attrs = {}
    with pytest.raises(InvalidParameterError, match="need the clearance"):
        BearingSurrogate("pce", {"orders": [1]}).fit(frame)


def test_sobol_indices_frame_from_the_pce_only(pce_model, nn_model):
    table = pce_model.sobol_indices()
    assert set(table.columns) == {"output", "target", "input", "first", "total"}
    assert len(table) == len(OUTPUTS) * 4
    assert (table["total"] >= table["first"] - 1e-12).all()
    sums = table.groupby("output")["first"].sum()
    assert (sums <= 1 + 1e-9).all()
    # The synthetic bearing ignores nothing but depends on load and speed most (the Sommerfeld number).
    ecc = table[table.output == "eccentricity_ratio"].set_index("input")["total"]
    assert ecc["load"] > ecc["wear_depth"]
    with pytest.raises(InvalidParameterError, match="needs a 'pce' surrogate"):
        nn_model.sobol_indices()


@pytest.mark.parametrize("which", ["nn_model", "pce_model"])
def test_save_and_load_round_trip(which, request, tmp_path, frame):
    model = request.getfixturevalue(which)
    model.save(tmp_path / "m")
    loaded = load(tmp_path / "m")
    rows = frame[list(model.input_names)].iloc[:50]
    pd.testing.assert_frame_equal(loaded.predict(rows), model.predict(rows))
    assert loaded.bounds == model.bounds
    assert loaded.input_names == model.input_names and loaded.output_names == model.output_names


# ---------------------------------------------------------------------------- metrics
def test_metrics_against_hand_computed_values():
    true = pd.DataFrame({"a": [0.0, 1.0, 2.0, 3.0]})
    predicted = pd.DataFrame({"a": [0.0, 1.0, 2.0, 4.0]})
    row = score_outputs(true, predicted, ["a"]).loc["a"]
    assert row["r2"] == pytest.approx(1 - 1 / 5)  # Σ(y - ȳ)² = 5
    assert row["nrmse"] == pytest.approx(0.5 / 3)  # RMSE = √(1/4), range 3
    assert row["max_error"] == pytest.approx(1 / 3)
    perfect = score_outputs(true, true, ["a"]).loc["a"]
    assert perfect["r2"] == 1.0 and perfect["nrmse"] == 0.0


# ---------------------------------------------------------------------------- configuration
@pytest.mark.parametrize("path", sorted((ROOT / "training").glob("*.toml")), ids=lambda p: p.name)
def test_shipped_training_configs_are_valid(path):
    config = load_config(path)
    assert config.surrogates


def test_shipped_paper_comparison_configs_cover_both_surrogates_with_4000_training_samples():
    kinds = set()
    for name in ("paper-comparison.toml", "paper-comparison-nn.toml", "paper-comparison-pce.toml"):
        config = load_config(ROOT / "training" / name)
        assert config.split.train_size == 4000
        kinds.update(config.surrogates)
    assert kinds == {"nn", "pce"}


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ({"data": {"dataset": "d"}, "typo": 1}, "unknown key"),
        ({"data": {"dataset": "d", "inputs": ["speed", "rpm"]}}, "data.inputs entry must be one of"),
        ({"data": {"dataset": "d"}, "split": {"validation": 0.5, "test": 0.5}}, "must be < 1"),
        ({"data": {"dataset": "d"}, "nn": {"hidden": [4]}}, r"unknown key\(s\) in \[nn\]"),
        ({"data": {"dataset": "d"}, "pce": {"orders": [-1]}}, "order must be an integer"),
        ({"data": {"dataset": "d"}, "surrogates": ["gp"]}, "surrogates entry must be one of"),
        ({"data": {"dataset": "d", "log_inputs": ["viscosity"]}}, "log_inputs must be among"),
        ({"surrogates": ["nn"]}, r"needs a \[data\] table"),
    ],
)
def test_bad_configs_are_refused_before_any_work(table, message):
    with pytest.raises(InvalidParameterError, match=message):
        config_from_dict(table)


def test_unit_sample_weights_change_nothing_and_zero_weights_free_an_output():
    X, y = _smooth_problem(100, 0)
    params = {"hidden_layers": [8], "max_epochs": 5, "patience": 5, "device": "cpu"}
    plain = NeuralNetRegressor(**params).fit(X, y).predict(X)
    ones = NeuralNetRegressor(**params).fit(X, y, sample_weight=np.ones_like(y)).predict(X)
    np.testing.assert_array_equal(plain, ones)
    # With no weight on the second output only the first one's error is in the loss, which is then smaller.
    weights = np.column_stack([np.ones(len(y)), np.zeros(len(y))])
    free = NeuralNetRegressor(**params).fit(X, y, sample_weight=weights)
    assert free.history_["train_loss"][-1] < NeuralNetRegressor(**params).fit(X, y).history_["train_loss"][-1]
    with pytest.raises(InvalidParameterError, match="sample_weight must be finite"):
        NeuralNetRegressor(**params).fit(X, y, sample_weight=-np.ones_like(y))


def test_dimensional_loss_weighting_is_for_the_network_only(frame):
    with pytest.raises(InvalidParameterError, match="applies to the 'nn' surrogate only"):
        BearingSurrogate("pce", loss_weighting="dimensional").fit(frame)
    params = {"hidden_layers": [8], "max_epochs": 3, "device": "cpu"}
    model = BearingSurrogate("nn", params, loss_weighting="dimensional").fit(frame.iloc[:200])
    assert model.predict(frame.iloc[:3]).shape == (3, 11)  # ε, φ, the 8 coefficients and the flag


def test_dimensional_conversion_does_not_depend_on_the_column_order(frame):
    ok = frame[frame.status == "ok"].iloc[:50]
    speed, load_ = ok["speed"].to_numpy(), ok["load"].to_numpy()
    F = np.full(len(ok), CLEARANCE)
    order = ("kxx", "eccentricity_ratio", "cxx", "kyy", "min_film", "cyy")  # groups not contiguous
    learned = to_learned({n: ok[n].to_numpy() for n in order}, speed, load_, F, True)
    table = np.column_stack(list(learned.values()))
    back = to_dimensional(table, order, speed, load_, F, True, copy=False)
    assert back is table  # scaled in place when asked
    np.testing.assert_allclose(back, ok[list(order)].to_numpy(), rtol=ROUNDTRIP_RTOL)


def test_a_diverging_network_fit_is_an_error_not_a_silent_model():
    from hydrobearing.errors import ConvergenceError

    X, y = _smooth_problem(50, 0)
    with pytest.raises(ConvergenceError, match="diverged"):
        NeuralNetRegressor(learning_rate=1e30, max_epochs=3, device="cpu").fit(X, y * 1e30)


def test_training_box_is_the_dataset_design_box(frame, nn_model):
    """With the dataset's spec in the metadata the box is its design ranges (a design never reaches its
    corners, so the rows' span would refuse e.g. wear_depth = 0); without metadata, the rows' span."""
    from hydrobearing.surrogates.synthetic import DEFAULT_RANGES

    assert nn_model.bounds == {k: (float(lo), float(hi)) for k, (lo, hi) in DEFAULT_RANGES.items()}
    rows = frame.iloc[:400].copy()
    rows.attrs = {"metadata": {"spec": {"base": frame.attrs["metadata"]["spec"]["base"]}}}
    params = {"hidden_layers": [8], "max_epochs": 2, "patience": 1, "device": "cpu"}
    span = BearingSurrogate("nn", params, outputs=OUTPUTS).fit(rows, frame.iloc[400:500]).bounds
    ok = rows[rows["status"] == "ok"]
    assert span["wear_depth"] == (ok["wear_depth"].min(), ok["wear_depth"].max())
    assert span["wear_depth"][0] > DEFAULT_RANGES["wear_depth"][0]

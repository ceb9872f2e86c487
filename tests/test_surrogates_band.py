"""The calibrated band of the general surrogate (``ensemble.band_model``): a · spread + b · size.

Checked on synthetic held-out errors whose true 95 % band is known: errors N(0, (c σ + d)²) per row, so the
exact half-band is 1.96 (c σ + d). The fitted band must find that form, hold its coverage on fresh rows in
every decile of the spread, and be narrower than the spread-only band where the members see little of the
error.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from hydrobearing.errors import ArtifactError
from hydrobearing.surrogates import groups
from hydrobearing.surrogates.ensemble import BAND_LEVEL, Z95, band_model, coverage
from hydrobearing.surrogates.general import GeneralSurrogate, band_size

# Calibration rows: with 4,000 rows a 95th percentile scatters by about sqrt(0.95 · 0.05 / 400) ≈ 1 % per
# decile bin (400 rows each).
N_ROWS = 4000
# The fitted factors against the exact ones (1.96 c and 1.96 d): the width is flat near its minimum, so a
# and b trade against each other by ~10 %.
FACTOR_REL = 0.25
# The mean width against the exact band's: every decile must hold 95 %, and the largest of ten sample 95th
# percentiles (400 rows each, each scattering by about 5 % of the band for normal errors) lies about 7 %
# above the exact one, so the band is a little wider by design, never narrower beyond the overall
# percentile's scatter.
WIDTH_LOW, WIDTH_HIGH = 0.98, 1.15
# Fresh rows' coverage in each decile (400 rows each): 0.95 less about three of its standard errors.
FRESH_COVERAGE = 0.91


def synthetic(rng, n, c, d):
    """Spread σ log-uniform over two decades, size 1, errors N(0, (c σ + d)²)."""
    spread = np.exp(rng.uniform(np.log(1e-4), np.log(1e-2), n))[:, None]
    error = rng.standard_normal((n, 1)) * (c * spread + d)
    return error, spread, np.ones_like(spread)


def deciles(spread):
    edges = np.quantile(spread[:, 0], np.linspace(0, 1, 11)[1:-1])
    return np.searchsorted(edges, spread[:, 0], side="right")


@pytest.mark.parametrize(("c", "d"), [(1.0, 2e-3), (3.0, 0.0), (0.0, 1e-3)])
def test_band_model_finds_the_known_band(c, d):
    rng = np.random.default_rng(1)
    error, spread, size = synthetic(rng, N_ROWS, c, d)
    a, b = band_model(error, spread, size)
    exact = Z95 * (c * spread + d)
    fitted = a * spread + b * size
    assert WIDTH_LOW <= np.mean(fitted) / np.mean(exact) <= WIDTH_HIGH
    if c > 0:
        assert a[0] == pytest.approx(Z95 * c, rel=FACTOR_REL)
    if d > 0:
        assert b[0] == pytest.approx(Z95 * d, rel=FACTOR_REL)
    else:
        assert b[0] <= 0.1 * Z95 * c * np.median(spread)
    # Fresh rows from the same law: the band holds in every decile of the spread.
    fresh_error, fresh_spread, fresh_size = synthetic(np.random.default_rng(2), N_ROWS, c, d)
    half = a * fresh_spread + b * fresh_size
    which = deciles(fresh_spread)
    for k in range(10):
        assert coverage(fresh_error[which == k], half[which == k])[0] >= FRESH_COVERAGE


def test_band_model_is_narrower_than_scaling_the_spread_where_the_members_miss_the_error():
    """Errors mostly unseen by the members (d ≫ c σ): one factor on the spread must be large everywhere."""
    rng = np.random.default_rng(3)
    error, spread, size = synthetic(rng, N_ROWS, 0.5, 3e-3)
    a, b = band_model(error, spread, size)
    scale_only = np.quantile(np.abs(error) / spread, BAND_LEVEL, axis=0)
    assert np.mean(a * spread + b * size) < 0.5 * np.mean(scale_only * spread)
    # and it still holds on the rows: overall and in the widest-spread decile
    half = a * spread + b * size
    assert coverage(error, half)[0] >= BAND_LEVEL - 0.005
    top = deciles(spread) == 9
    assert coverage(error[top], half[top])[0] >= BAND_LEVEL - 0.005


def test_band_size_is_the_matrix_maximum_for_k_and_c():
    mean = np.arange(1.0, 12.0)[None, :] * np.array([[1.0], [-2.0]])
    size = band_size(mean)
    out = groups.OUTPUTS
    k = [out.index(n) for n in groups.STIFFNESS]
    c = [out.index(n) for n in groups.DAMPING]
    assert np.all(size[:, k] == np.array([[6.0], [12.0]]))
    assert np.all(size[:, c] == np.array([[10.0], [20.0]]))
    assert np.all(size[:, out.index("min_film")] == np.array([11.0, 22.0]))
    assert np.all(size[:, [0, 1]] == 1.0)


def test_an_artifact_without_the_offset_scales_the_spread_alone(tmp_path):
    """Artifacts calibrated before the offset existed load with b = 0 (their band as it was calibrated)."""
    from tiny_general import train_tiny

    model = train_tiny(tmp_path, {})
    directory = model.save(tmp_path / "m")
    meta_path = directory / "surrogate.json"
    meta = json.loads(meta_path.read_text())
    del meta["band_offset"]
    meta_path.write_text(json.dumps(meta))
    old = GeneralSurrogate.load(directory)
    assert np.all(old.band_offset_ == 0.0)
    assert np.all(old.band_scale_ == model.band_scale_)
    meta["band_offset"] = [-1.0] * len(groups.OUTPUTS)
    meta_path.write_text(json.dumps(meta))
    with pytest.raises(ArtifactError, match="band_offset"):
        GeneralSurrogate.load(directory)


def test_point_errors_judge_each_term_against_its_matrix_largest_entry():
    """The goal's measure, by hand: K = [[10, −40], [20, 5]] (largest |entry| 40), kxx off by 2 → 0.05; C's
    largest |entry| 8, cyy off by −0.4 → 0.05; ε and φ absolutely."""
    from hydrobearing.surrogates import metrics

    true = pd.DataFrame(
        [{"kxx": 10.0, "kxy": -40.0, "kyx": 20.0, "kyy": 5.0, "cxx": 8.0, "cxy": 1.0, "cyx": 1.0, "cyy": 4.0}]
    ).assign(eccentricity_ratio=0.5, attitude_angle_deg=40.0)
    predicted = true.assign(kxx=12.0, cyy=3.6, eccentricity_ratio=0.51, attitude_angle_deg=39.5)
    e = metrics.point_errors(true, predicted).iloc[0]
    assert e["kxx"] == pytest.approx(0.05) and e["kxy"] == 0.0 and e["k_worst"] == pytest.approx(0.05)
    assert e["cyy"] == pytest.approx(0.05) and e["c_worst"] == pytest.approx(0.05)
    assert e["eccentricity_ratio"] == pytest.approx(0.01) and e["attitude_angle_deg"] == pytest.approx(0.5)
    assert metrics.matrix_scale(np.array([[10.0, -40.0, 20.0, 5.0]])) == pytest.approx([40.0])

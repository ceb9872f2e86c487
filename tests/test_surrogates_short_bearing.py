"""The short-bearing film features of the two-stage general surrogate (surrogates/short_bearing.py).

Checked against what is independent of them: Ocvirk's closed forms for the plain bore (dynamics/analytic.py,
Friswell et al. section 5.5) in the limit of a sharp cavitation switch, and central differences of the film
force for the analytic derivatives on a worn elliptical bore.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydrobearing.dynamics.analytic import short_bearing_attitude, short_bearing_coefficients
from hydrobearing.errors import ArtifactError, InvalidParameterError
from hydrobearing.surrogates import short_bearing


def plain(eps: float) -> np.ndarray:
    phi = math.degrees(short_bearing_attitude(eps))
    one = np.array([1.0])
    return short_bearing.features(eps * one, phi * one, 1e-3 * one, 0 * one, 0 * one, 0 * one)[0]


@pytest.mark.parametrize("eps", [0.2, 0.5, 0.8])
def test_plain_bore_with_a_sharp_switch_is_ocvirk(monkeypatch, eps):
    """At Ocvirk's equilibrium the short film carries the load alone (force angle 0) and its K F / W and
    C F ω / W are the closed forms'. The softplus switch makes them differ by O(δ); 1e-5 leaves quadrature."""
    monkeypatch.setattr(short_bearing, "SOFTNESS", 1e-5)
    f = plain(eps)
    k, c = short_bearing_coefficients(eps, load=1.0, clearance=1.0, speed=1.0)  # K F / W, C F ω / W
    k_norm, c_norm = np.linalg.norm(k), np.linalg.norm(c)
    assert f[10] == pytest.approx(0.0, abs=1e-4)  # sb_force_angle
    assert f[0] == pytest.approx(math.log(k_norm), abs=2e-3)
    np.testing.assert_allclose(f[1:5], k.ravel() / k_norm, atol=2e-3)
    assert f[5] == pytest.approx(math.log(c_norm), abs=2e-3)
    np.testing.assert_allclose(f[6:10], c.ravel() / c_norm, atol=2e-3)


def test_the_shipped_softness_stays_close_to_the_sharp_switch():
    """The smoothing is a small change of the film model, not another one: at ε = 0.5, δ = 0.05 moves the shapes
    by less than 0.1 and the log norms by less than 0.2 from Ocvirk's."""
    f = plain(0.5)
    k, c = short_bearing_coefficients(0.5, load=1.0, clearance=1.0, speed=1.0)
    assert abs(f[0] - math.log(np.linalg.norm(k))) < 0.2
    assert np.abs(f[1:5] - k.ravel() / np.linalg.norm(k)).max() < 0.1
    assert np.abs(f[6:10] - c.ravel() / np.linalg.norm(c)).max() < 0.1


def test_analytic_derivatives_match_central_differences():
    """On a worn elliptical bore (m 0.4, d0/F 0.3, γ 20°), off-centre and off the load line."""
    bore = short_bearing.bore_deviation(np.array([1e-3]), np.array([0.4]), np.array([0.3]), np.array([20.0]))
    slope = short_bearing._slope(bore)
    x, y = np.array([0.25]), np.array([-0.35])
    _, d_force = short_bearing._film_loads(bore, slope, x, y)
    h = 1e-6
    for k, (dx, dy) in enumerate([(h, 0.0), (0.0, h)]):
        plus, _ = short_bearing._film_loads(bore, slope, x + dx, y + dy)
        minus, _ = short_bearing._film_loads(bore, slope, x - dx, y - dy)
        np.testing.assert_allclose(d_force[0, :, k], (plus - minus)[0] / (2 * h), rtol=1e-5)
    # The velocity enters only through the squeeze term: it adds −2 (Ẋ/ω cos θ + Ẏ/ω sin θ) to the slope in the
    # switch and leaves H as it is, so ∂f/∂(Ẋ/ω) is the change of f under a slope shift of −2 cos θ.
    theta = short_bearing._THETA
    for k, shape in ((2, -2.0 * np.cos(theta)), (3, -2.0 * np.sin(theta))):
        plus, _ = short_bearing._film_loads(bore, slope + h * shape, x, y)
        minus, _ = short_bearing._film_loads(bore, slope - h * shape, x, y)
        np.testing.assert_allclose(d_force[0, :, k], (plus - minus)[0] / (2 * h), rtol=1e-5)


def test_features_are_finite_and_bounded_over_the_domain_corners():
    rng = np.random.default_rng(3)
    n = 400
    f = short_bearing.features(
        rng.uniform(0.0, 1.4, n),
        rng.uniform(-20.0, 100.0, n),
        rng.uniform(4.5e-4, 2.75e-3, n),
        rng.choice([0.0, 0.72], n),
        rng.choice([0.0, 0.53], n),
        rng.choice([-33.0, 33.0], n),
    )
    assert np.isfinite(f).all()
    assert np.abs(f[:, [1, 2, 3, 4, 6, 7, 8, 9]]).max() <= 1.0 + 1e-12  # shapes


def test_a_position_through_the_bore_is_taken_where_the_film_is_thinnest_allowed():
    """ε 1.5 straight down into a plain bore is the same as the point on that line where H = MIN_FILM."""

    def down(eps, wear=0.0):  # straight down into a plain bore, d0/F = wear at the bottom
        one = np.array([1.0])
        return short_bearing.features(eps * one, 0 * one, 1e-3 * one, 0 * one, wear * one, 0 * one)

    # The quadrature's nearest angle to the bottom is half a step off it.
    floor = (1 - short_bearing.MIN_FILM) / math.cos(math.pi / short_bearing.N_THETA)
    np.testing.assert_allclose(down(1.5), down(floor), rtol=1e-9)
    # A worn pocket makes room: ε 1.2 under 0.5 F of wear at the bottom is a film, and is taken as it is.
    worn, below = down(1.2, wear=0.5), down(1.19, wear=0.5)
    assert np.abs(worn - below).max() > 1e-3


# ---------------------------------------------------------------------------------------------- the model
@pytest.fixture(scope="module")
def two_stage(tmp_path_factory):
    """``hydrobearing train`` with ``short_bearing = true`` on a tiny general dataset (32 x 8 grid)."""
    from tiny_general import train_tiny

    messages = []
    model = train_tiny(
        tmp_path_factory.mktemp("two_stage"), {"short_bearing": True, "position_members": 2}, messages.append
    )
    assert messages[0].startswith("fitting 2 position members, then 2 members on 20 rows")
    return model


def test_two_stage_model_round_trips(tmp_path, two_stage):
    import pandas as pd

    from hydrobearing.surrogates import load

    assert two_stage.feature_names[-len(short_bearing.FEATURES) :] == short_bearing.FEATURES
    again = load(two_stage.save(tmp_path / "m"))
    q = {"load": np.array([500.0, 2000.0]), "preload": np.array([0.2, 0.6])}
    pd.testing.assert_frame_equal(two_stage.predict(q), again.predict(q))
    assert (tmp_path / "m" / "position" / "ensemble.json").is_file()


def test_two_stage_model_with_other_film_settings_is_refused(tmp_path, two_stage, monkeypatch):
    from hydrobearing.surrogates import load

    path = two_stage.save(tmp_path / "m")
    monkeypatch.setattr(short_bearing, "SOFTNESS", 0.1)
    with pytest.raises(ArtifactError, match="other short-bearing settings"):
        load(path)


def test_config_checks_the_two_stage_keys():
    from hydrobearing.surrogates.config import config_from_dict

    base = {"name": "x", "surrogates": ["ensemble"], "data": {"dataset": "d"}}
    config = config_from_dict({**base, "ensemble": {"short_bearing": True, "position_members": 2}})
    assert config.ensemble["short_bearing"] is True
    with pytest.raises(InvalidParameterError, match=r"ensemble\.short_bearing must be true or false"):
        config_from_dict({**base, "ensemble": {"short_bearing": "yes"}})
    with pytest.raises(InvalidParameterError, match="position_members"):
        config_from_dict({**base, "ensemble": {"position_members": 1}})

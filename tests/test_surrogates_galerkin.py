"""The general surrogate as a correction to the Galerkin film's answer (surrogates/galerkin.py).

The film itself is checked against independent references in test_galerkin_film.py; here: that the features
are the film's equilibrium in the targets' form, that a row whose film fails is never answered silently, and
the model's training, artifact and configuration.
"""

from __future__ import annotations

import numpy as np
import pytest

from hydrobearing.dynamics import galerkin_film, galerkin_terms_batched
from hydrobearing.errors import ArtifactError, InvalidParameterError
from hydrobearing.surrogates import galerkin, groups
from hydrobearing.surrogates.short_bearing import bore_deviation


def features(s, ld, ratio, m, wear, angle) -> np.ndarray:
    return np.array([[np.log(s), ld, np.log(ratio), m, wear, angle]])


def test_answer_is_the_film_equilibrium_in_target_form():
    x = features(0.4, 0.6, 1.5e-3, 0.3, 0.2, 15.0)
    answer, ok = galerkin.answer(x)
    bore = bore_deviation(
        np.array([1.5e-3]), np.array([0.3]), np.array([0.2]), np.array([15.0]), galerkin_film.bore_angles()
    )
    eq = galerkin_film.equilibrium(bore, np.array([0.6]), np.array([0.4]))
    assert ok.all() and answer.shape == (1, len(groups.TARGETS)) == (1, len(galerkin.FEATURES))
    assert answer[0, 0] == pytest.approx(eq.eccentricity_ratio[0])
    assert answer[0, 1] == pytest.approx(eq.attitude_angle_deg[0])
    np.testing.assert_allclose(answer[0, 2:7], groups.size_and_shape(eq.stiffness)[0])
    np.testing.assert_allclose(answer[0, 7:12], groups.size_and_shape(eq.damping)[0])
    assert answer[0, 12] == pytest.approx(eq.min_film[0])


def test_four_terms_answer_the_batched_four_term_film_in_target_form():
    x = np.vstack([features(0.4, 0.6, 1.5e-3, 0.3, 0.2, 15.0), features(0.1, 0.9, 8e-4, 0.6, 0.4, -25.0)])
    answer, ok = galerkin.answer(x, terms=4)
    eq = galerkin_terms_batched.equilibrium(galerkin.bores(x), x[:, 1], np.exp(x[:, 0]), terms=4, stride=2)
    assert ok.all()
    np.testing.assert_allclose(answer[:, 0], eq.eccentricity_ratio)
    np.testing.assert_allclose(answer[:, 1], eq.attitude_angle_deg)
    np.testing.assert_allclose(answer[:, 2:7], groups.size_and_shape(eq.stiffness))
    np.testing.assert_allclose(answer[:, 7:12], groups.size_and_shape(eq.damping))
    # and it is another film than the one term's (the axial shapes move the answer by more than rounding)
    assert np.abs(answer - galerkin.answer(x)[0]).max() > 1e-3


def test_film_settings_refuse_what_the_films_cannot_take():
    assert "terms" not in galerkin.settings("reynolds")  # the one-term artifacts' record, unchanged
    assert galerkin.settings("reynolds", 4) == {
        "n_theta": 180,
        "smoothing": galerkin_terms_batched.SMOOTHING,
        "cavitation": "reynolds",
        "terms": 4,
    }
    with pytest.raises(InvalidParameterError, match="galerkin_terms > 1 needs Reynolds cavitation"):
        galerkin.settings("half_sommerfeld", 4)
    for bad in (0, 9, 2.5, True):
        with pytest.raises(InvalidParameterError, match=r"galerkin_terms must be an integer in 1\.\.8"):
            galerkin.settings("reynolds", bad)


def test_terms_without_the_film_are_refused():
    import pandas as pd

    from hydrobearing.surrogates.general import GeneralSurrogate

    with pytest.raises(InvalidParameterError, match="galerkin_terms needs galerkin_film=True"):
        GeneralSurrogate(2, galerkin_terms=4).fit(pd.DataFrame(), pd.DataFrame(), {})


def test_a_failed_film_gives_nan_rows_not_numbers(monkeypatch):
    def fail(*args, **kwargs):
        raise ArithmeticError("the film's cavitation boundary did not settle")

    monkeypatch.setattr(galerkin_film, "equilibrium", fail)
    answer, ok = galerkin.answer(np.vstack([features(0.4, 0.6, 1e-3, 0, 0, 0)] * 3))
    assert not ok.any() and np.isnan(answer).all()


# ---------------------------------------------------------------------------------------------- the model
@pytest.fixture(scope="module")
def corrected(tmp_path_factory):
    """``hydrobearing train`` with ``galerkin_film = true`` on a tiny general dataset (32 x 8 grid)."""
    from tiny_general import train_tiny

    return train_tiny(tmp_path_factory.mktemp("galerkin"), {"galerkin_film": True})


def test_corrected_model_round_trips(tmp_path, corrected):
    import pandas as pd

    from hydrobearing.surrogates import load

    assert corrected.feature_names == (*groups.FEATURES, *galerkin.FEATURES)
    again = load(corrected.save(tmp_path / "m"))
    q = {"load": np.array([500.0, 2000.0]), "preload": np.array([0.2, 0.6])}
    pd.testing.assert_frame_equal(corrected.predict(q), again.predict(q))
    assert not (tmp_path / "m" / "position").exists()


def test_the_networks_learn_the_correction_to_the_film(corrected):
    """The answer is the film's plus the networks' output: with the networks' output forced to zero the
    answer is the film's own."""
    q = corrected.complete_query({"load": np.array([800.0]), "preload": np.array([0.3])})
    film, _ = galerkin.answer(groups.features(q))
    np.testing.assert_allclose(answer_without_networks(corrected, q), groups.outputs(film[None], q)[0])


def answer_without_networks(model, query) -> np.ndarray:
    """The model's mean answer for a complete query with its networks' output forced to zero."""

    class Zero:
        def predict_members(self, inputs):
            return np.zeros((2, len(inputs), len(groups.TARGETS)))

    real = model.ensemble_
    try:
        model.ensemble_ = Zero()
        return model.mean_and_spread(query)[0]
    finally:
        model.ensemble_ = real


def test_a_row_whose_film_fails_is_flagged_with_nan_outputs(corrected, monkeypatch):
    q = {"load": np.full(2, corrected.defaults["load"])}  # inside the tiny model's domain
    real = galerkin.answer

    def second_fails(x, cavitation="reynolds", terms=1):
        answer, ok = real(x, cavitation, terms)
        answer[1], ok[1] = np.nan, False
        return answer, ok

    monkeypatch.setattr(galerkin, "answer", second_fails)
    out = corrected.predict(q)
    assert out["outside_domain"].tolist() == [False, True]
    assert np.isnan(out.loc[1, list(groups.OUTPUTS)].to_numpy(float)).all()
    assert np.isfinite(out.loc[0, list(groups.OUTPUTS)].to_numpy(float)).all()
    with pytest.raises(InvalidParameterError, match="query row 1: the Galerkin film found no equilibrium"):
        corrected.predict(q, outside="refuse")


def test_corrected_model_with_other_film_settings_is_refused(tmp_path, corrected, monkeypatch):
    from hydrobearing.surrogates import load

    path = corrected.save(tmp_path / "m")
    monkeypatch.setattr(galerkin_film, "SMOOTHING", 0.5)
    with pytest.raises(ArtifactError, match="other Galerkin film settings"):
        load(path)


@pytest.fixture(scope="module")
def four_terms(tmp_path_factory):
    """The same on the four-term film, with one adaptive round picked by a model on the one-term film; the
    axial terms each film call asked for are recorded."""
    from tiny_general import train_tiny

    asked = []
    real = galerkin.answer

    def recording(x, cavitation="reynolds", terms=1):
        asked.append((len(x), terms))
        return real(x, cavitation, terms)

    galerkin.answer = recording
    try:
        model = train_tiny(
            tmp_path_factory.mktemp("four"),
            {"galerkin_film": True, "galerkin_terms": 4},
            adaptive={"rounds": 1, "samples_per_round": 4, "candidates": 12, "galerkin_terms": 1, "max_epochs": 2},
        )
    finally:
        galerkin.answer = real
    return model, asked


def test_four_term_model_is_trained_on_its_film_and_picks_with_the_one_term_film(four_terms):
    model, asked = four_terms
    assert model.galerkin_terms_ == 4
    # the picking model: train and validation rows, then the 12 candidates, on one term; the final on four
    assert (12, 1) in asked and {t for _, t in asked} == {1, 4}
    q = model.complete_query({"load": np.array([800.0, 1500.0]), "preload": np.array([0.3, 0.5])})
    film, _ = galerkin.answer(groups.features(q), "reynolds", 4)
    np.testing.assert_allclose(answer_without_networks(model, q), groups.outputs(film[None], q)[0])


def test_four_term_model_round_trips_and_records_its_film(tmp_path, four_terms, monkeypatch):
    import json

    import pandas as pd

    from hydrobearing.surrogates import load

    model, _ = four_terms
    path = model.save(tmp_path / "m")
    meta = json.loads((path / "surrogate.json").read_text())
    assert meta["galerkin_film"] == galerkin.settings("reynolds", 4)
    again = load(path)
    assert again.galerkin_terms_ == 4
    q = {"load": np.array([500.0, 2000.0]), "preload": np.array([0.2, 0.6])}
    pd.testing.assert_frame_equal(model.predict(q), again.predict(q))
    monkeypatch.setattr(galerkin_terms_batched, "SMOOTHING", 0.1)
    with pytest.raises(ArtifactError, match="other Galerkin film settings"):
        load(path)


def test_config_checks_the_galerkin_key():
    from hydrobearing.surrogates.config import config_from_dict

    base = {"name": "x", "surrogates": ["ensemble"], "data": {"dataset": "d"}}
    assert config_from_dict({**base, "ensemble": {"galerkin_film": True}}).ensemble["galerkin_film"] is True
    with pytest.raises(InvalidParameterError, match=r"ensemble\.galerkin_film must be true or false"):
        config_from_dict({**base, "ensemble": {"galerkin_film": 1}})
    with pytest.raises(InvalidParameterError, match="two forms of the model"):
        config_from_dict({**base, "ensemble": {"galerkin_film": True, "short_bearing": True}})
    four = config_from_dict({**base, "ensemble": {"galerkin_film": True, "galerkin_terms": 4}})
    assert four.ensemble["galerkin_terms"] == 4
    with pytest.raises(InvalidParameterError, match=r"ensemble\.galerkin_terms must be an integer in \[1, 8\]"):
        config_from_dict({**base, "ensemble": {"galerkin_film": True, "galerkin_terms": 9}})
    with pytest.raises(InvalidParameterError, match=r"ensemble\.galerkin_terms needs ensemble\.galerkin_film"):
        config_from_dict({**base, "ensemble": {"galerkin_terms": 4}})
    with pytest.raises(InvalidParameterError, match=r"adaptive\.galerkin_terms must be an integer in \[1, 8\]"):
        config_from_dict({**base, "ensemble": {"galerkin_film": True}, "adaptive": {"galerkin_terms": 0}})
    with pytest.raises(InvalidParameterError, match=r"adaptive\.galerkin_terms needs ensemble\.galerkin_film"):
        config_from_dict({**base, "adaptive": {"galerkin_terms": 1}})

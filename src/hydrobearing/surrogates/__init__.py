"""Surrogates of the bearing solver: a PyTorch network (``nn``) and polynomial chaos (``pce``).

Modules: :mod:`.scaling` (input box, standardization, dimensionless groups), :mod:`.nn` and :mod:`.pce`
(array regressors with the scikit-learn contract), :mod:`.base` (:class:`BearingSurrogate`, the one
interface above them), :mod:`.metrics`, :mod:`.plots`, :mod:`.config` (TOML), :mod:`.train` (the training
job with MLflow tracking), :mod:`.pyfunc` (the MLflow model), :mod:`.synthetic` (closed-form test data);
the general surrogate: :mod:`.groups`, :mod:`.general`, :mod:`.galerkin` (its base answer, the Galerkin
film's), :mod:`.short_bearing` (the two-stage form's features), :mod:`.refine`.

Query a trained surrogate::

    from hydrobearing import surrogates
    model = surrogates.load("models/paper-comparison/nn")        # or "models:/paper-comparison@best"
    out = model.predict(df[list(model.input_names)])              # dimensional + outside_training_box

The general surrogate shipped with the package (any bearing size and oil, with error bars;
docs/surrogates-general.md)::

    model = surrogates.pretrained()
    out = model.predict({"stator_radius": 0.05, "clearance": 75e-6, "length": 0.05, "viscosity": 0.03,
                         "speed": 314.0, "load": 2000.0})             # K, C, ... and K_std, ..., outside_domain
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from ..errors import ArtifactError
from .base import OUTSIDE, BearingSurrogate

__all__ = ["OUTSIDE", "BearingSurrogate", "load", "pretrained"]
#: Where the shipped general surrogate lives inside the package (package data, see pyproject.toml).
PRETRAINED = Path(__file__).parent / "pretrained" / "general"

_URI_SCHEMES = ("models:/", "runs:/", "mlflow-artifacts:", "file:", "s3:", "gs:", "wasbs:", "http:", "https:")


def _find_surrogate_dir(path: Path) -> Path:
    for candidate in (path, path / "artifacts" / "surrogate"):
        if (candidate / "surrogate.json").is_file():
            return candidate
    found = sorted(path.rglob("surrogate.json"))
    if len(found) == 1:
        return found[0].parent
    raise ArtifactError(
        f"{path} holds no hydrobearing surrogate (no surrogate.json, nor an MLflow model with one)"
        if not found
        else f"{path} holds {len(found)} surrogates; name one directory"
    )


def _load_dir(directory: Path):
    from .general import FORMAT as GENERAL_FORMAT
    from .general import GeneralSurrogate

    meta = directory / "surrogate.json"
    try:
        kind = json.loads(meta.read_text(encoding="utf-8")).get("format")
    except (OSError, ValueError, AttributeError):
        kind = None
    if kind == GENERAL_FORMAT:
        return GeneralSurrogate.load(directory)
    return BearingSurrogate.load(directory)


def pretrained():
    """The general surrogate packaged with hydrobearing (:class:`~.general.GeneralSurrogate`).

    Plain and elliptical bores with Dufrane wear, Reynolds cavitation, curved film, over the domain and with the
    accuracy stated in docs/surrogates-general.md; trained by ``hydrobearing generate datasets/general.toml``
    + ``hydrobearing train training/general.toml``.

    Raises
    ------
    ArtifactError
        The package was installed without its model files, or they are corrupt.
    """
    from .general import GeneralSurrogate

    if not (PRETRAINED / "surrogate.json").is_file():
        raise ArtifactError(f"the packaged general surrogate is missing ({PRETRAINED}): reinstall hydrobearing")
    return GeneralSurrogate.load(PRETRAINED)


def load(uri_or_path: str | os.PathLike, tracking_uri: str | None = None):
    """Load a trained surrogate from a directory or an MLflow URI.

    Parameters
    ----------
    uri_or_path : str or path
        A directory written by :meth:`BearingSurrogate.save` (or ``hydrobearing train``), a logged MLflow
        model directory, or an MLflow URI: ``models:/NAME@ALIAS``, ``models:/NAME/VERSION``,
        ``runs:/RUN_ID/model``; ``"pretrained"`` is :func:`pretrained`.
    tracking_uri : str, optional
        Tracking store for MLflow URIs (default ``MLFLOW_TRACKING_URI``, else ``sqlite:///mlflow.db``).

    Returns
    -------
    BearingSurrogate or GeneralSurrogate
        ``predict(inputs)`` → DataFrame of dimensional outputs and ``outside_training_box`` (a general
        surrogate: ``<output>_std`` and ``outside_domain``); also ``input_names``, ``output_names``, ``bounds``.

    Raises
    ------
    ArtifactError
        Nothing usable at that address, or the stored files are corrupt or inconsistent.
    """
    text = os.fspath(uri_or_path)
    path = Path(text)
    if text == "pretrained":
        return pretrained()
    if path.exists():
        return _load_dir(_find_surrogate_dir(path))
    if text.startswith(_URI_SCHEMES):
        from .. import tracking

        return _load_dir(_find_surrogate_dir(tracking.download(text, tracking_uri)))
    raise ArtifactError(f"no surrogate at {text!r}: neither a directory nor an MLflow URI (models:/, runs:/)")

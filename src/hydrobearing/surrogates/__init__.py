"""Surrogates of the bearing solver: a PyTorch network (``nn``) and polynomial chaos (``pce``).

Modules: :mod:`.scaling` (input box, standardization, dimensionless groups), :mod:`.nn` and :mod:`.pce`
(array regressors with the scikit-learn contract), :mod:`.base` (:class:`BearingSurrogate`, the one
interface above them), :mod:`.metrics`, :mod:`.plots`, :mod:`.config` (TOML), :mod:`.train` (the training
job with MLflow tracking), :mod:`.pyfunc` (the MLflow model), :mod:`.synthetic` (closed-form test data).

Query a trained surrogate::

    from hydrobearing import surrogates
    model = surrogates.load("models/paper-comparison/nn")        # or "models:/paper-comparison@best"
    out = model.predict(df[list(model.input_names)])              # dimensional + outside_training_box
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import ArtifactError
from .base import OUTSIDE, BearingSurrogate

__all__ = ["OUTSIDE", "BearingSurrogate", "load"]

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


def load(uri_or_path: str | os.PathLike, tracking_uri: str | None = None) -> BearingSurrogate:
    """Load a trained surrogate from a directory or an MLflow URI.

    Parameters
    ----------
    uri_or_path : str or path
        A directory written by :meth:`BearingSurrogate.save` (or ``hydrobearing train``), a logged MLflow
        model directory, or an MLflow URI: ``models:/NAME@ALIAS``, ``models:/NAME/VERSION``,
        ``runs:/RUN_ID/model``.
    tracking_uri : str, optional
        Tracking store for MLflow URIs (default ``MLFLOW_TRACKING_URI``, else ``sqlite:///mlflow.db``).

    Returns
    -------
    BearingSurrogate
        ``predict(inputs)`` → DataFrame of dimensional outputs and ``outside_training_box``; also
        ``input_names``, ``output_names``, ``bounds``.

    Raises
    ------
    ArtifactError
        Nothing usable at that address, or the stored files are corrupt or inconsistent.
    """
    text = os.fspath(uri_or_path)
    path = Path(text)
    if path.exists():
        return BearingSurrogate.load(_find_surrogate_dir(path))
    if text.startswith(_URI_SCHEMES):
        from .. import tracking

        return BearingSurrogate.load(_find_surrogate_dir(tracking.download(text, tracking_uri)))
    raise ArtifactError(f"no surrogate at {text!r}: neither a directory nor an MLflow URI (models:/, runs:/)")

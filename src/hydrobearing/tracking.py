"""Experiment tracking: the only module of hydrobearing that imports MLflow.

Training runs (``hydrobearing.surrogates``) and UQ studies (``hydrobearing.uq``) record their parameters,
metrics, artifacts and models through these small functions, so the rest of the package never touches the
MLflow API and a change of tracking backend stays in one file.

Tracking store, in order of precedence:

1. the ``tracking_uri`` argument (the CLI's ``--tracking-uri``),
2. the ``MLFLOW_TRACKING_URI`` environment variable,
3. :data:`DEFAULT_TRACKING_URI`, a SQLite file ``mlflow.db`` in the working directory (the embedded
   default: nothing to start; ``mlflow ui --backend-store-uri sqlite:///mlflow.db`` browses it, bound to
   127.0.0.1).

Typical use::

    with tracking.start_run("surrogates", tracking_uri=None, run_name="nn") as run:
        tracking.log_params({"nn": {"hidden": [64, 64]}})       # flattened to "nn.hidden"
        tracking.log_metrics({"test.r2.kxx": 0.9995})
        tracking.log_artifacts(["parity.png"], artifact_path="plots")
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import tempfile
import time
import warnings
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

import mlflow
from mlflow.tracking import MlflowClient

from .errors import ArtifactError, TrackingError

DEFAULT_TRACKING_URI = "sqlite:///mlflow.db"
"""Embedded default store: a SQLite file in the working directory (relative to it, like MLflow's own)."""

# Progress bars on every artifact download clutter the command-line output.
os.environ.setdefault("MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR", "false")
# MLflow retries a failing HTTP request for minutes by default (7 retries with backoff, 120 s timeouts); a
# server that goes away mid-run should fail the run in seconds, not hang it. Users can still override both.
os.environ.setdefault("MLFLOW_HTTP_REQUEST_MAX_RETRIES", "2")
os.environ.setdefault("MLFLOW_HTTP_REQUEST_TIMEOUT", "15")

#: Seconds :func:`check_store` waits for a tracking server to answer before calling it unreachable.
REACH_TIMEOUT_S = 5.0

# MLflow refuses longer parameter values; longer ones (a whole config) go in as artifacts instead.
_MAX_PARAM_LENGTH = 6000


def resolve_tracking_uri(tracking_uri: str | None = None) -> str:
    """Return the tracking URI to use: the argument, else ``MLFLOW_TRACKING_URI``, else the SQLite default."""
    if tracking_uri:
        return str(tracking_uri)
    return os.environ.get("MLFLOW_TRACKING_URI") or DEFAULT_TRACKING_URI


def _configure(tracking_uri: str | None) -> str:
    uri = resolve_tracking_uri(tracking_uri)
    registry = os.environ.get("MLFLOW_REGISTRY_URI") or uri
    saved = {name: os.environ.get(name) for name in ("MLFLOW_TRACKING_URI", "MLFLOW_REGISTRY_URI")}
    mlflow.set_tracking_uri(uri)
    mlflow.set_registry_uri(registry)
    # MLflow also exports these URIs to the environment; undo that, so that a later call without a URI
    # (and any subprocess, e.g. `mlflow models serve`) sees the user's settings, not the last store used.
    for name, value in saved.items():
        if value is None:
            os.environ.pop(name, None)
        else:
            os.environ[name] = value
    return uri


def check_store(tracking_uri: str | None = None, timeout_s: float = REACH_TIMEOUT_S) -> str:
    """Check that the tracking store can be used, before any work is done; returns its URI.

    An HTTP(S) server must answer its ``/health`` endpoint within ``timeout_s`` seconds (any HTTP answer
    counts: a proxy may not route ``/health``); a SQLite store's folder must exist.

    Raises
    ------
    TrackingError
        Naming the URI, the reason and ``--no-tracking``.
    """
    import urllib.error
    import urllib.request

    uri = resolve_tracking_uri(tracking_uri)
    advice = "start it, give another --tracking-uri, or run with --no-tracking"
    if uri.startswith(("http://", "https://")):
        try:
            with urllib.request.urlopen(uri.rstrip("/") + "/health", timeout=timeout_s):
                pass
        except urllib.error.HTTPError:
            pass  # it answered
        except (urllib.error.URLError, OSError, ValueError) as exc:
            reason = getattr(exc, "reason", exc)
            raise TrackingError(
                f"MLflow tracking server {uri} is unreachable ({reason}, waited {timeout_s:g} s); {advice}"
            ) from None
    elif uri.startswith("sqlite:///"):
        folder = Path(uri[len("sqlite:///") :]).resolve().parent
        if not folder.is_dir():
            raise TrackingError(f"MLflow tracking store {uri}: folder {folder} does not exist; {advice}")
    return uri


def check_model_name(name: str, key: str = "tracking.registered_model") -> None:
    """Refuse a registered-model name MLflow would refuse, before anything is trained (names ``key``)."""
    from mlflow.exceptions import MlflowException

    try:
        from mlflow.utils.validation import _validate_model_name
    except ImportError:  # pragma: no cover - a future MLflow moved it: keep its documented rule
        _validate_model_name = None
    if _validate_model_name is None:
        if not name.strip() or "/" in name or ":" in name:
            raise TrackingError(f"{key} must be a non-empty name without '/' or ':'; got {name!r}")
        return
    try:
        _validate_model_name(name)
    except MlflowException as exc:
        raise TrackingError(f"{key} is not a valid MLflow model name: {exc.message}; got {name!r}") from None


def _client(tracking_uri: str | None) -> MlflowClient:
    uri = resolve_tracking_uri(tracking_uri)
    return MlflowClient(tracking_uri=uri, registry_uri=os.environ.get("MLFLOW_REGISTRY_URI") or uri)


def _ensure_experiment(name: str, uri: str) -> None:
    # MLflow puts a SQLite store's artifacts under ./mlruns of whatever the working directory is; keep them
    # beside the database file instead, so that a store named by path is self-contained.
    if not uri.startswith("sqlite:///") or mlflow.get_experiment_by_name(name) is not None:
        return
    database = Path(uri[len("sqlite:///") :]).resolve()
    folder = database.parent / "mlruns" / re.sub(r"[^\w.-]", "_", name)
    try:
        mlflow.create_experiment(name, artifact_location=folder.as_uri())
    except mlflow.exceptions.MlflowException:
        pass  # created meanwhile by another process: use it as it is


@contextlib.contextmanager
def start_run(
    experiment: str,
    tracking_uri: str | None = None,
    *,
    run_name: str | None = None,
    nested: bool = False,
    tags: Mapping[str, str] | None = None,
) -> Iterator[Any]:
    """Open an MLflow run in ``experiment`` (created if missing) and yield it.

    Parameters
    ----------
    experiment : str
        Experiment name.
    tracking_uri : str, optional
        Tracking store; see the module docstring for the default.
    run_name : str, optional
        Display name of the run.
    nested : bool
        Open the run as a child of the active run (one child per surrogate of a training config).
    tags : mapping, optional
        Run tags.

    Yields
    ------
    mlflow.ActiveRun
        The run; ``run.info.run_id`` identifies it. The run ends (status FINISHED, or FAILED on an
        exception) when the block exits.
    """
    if not nested:
        uri = _configure(tracking_uri)
        _ensure_experiment(experiment, uri)
        mlflow.set_experiment(experiment)
    with mlflow.start_run(run_name=run_name, nested=nested, tags=dict(tags or {})) as run:
        yield run


def active_run_id() -> str | None:
    """Return the id of the active run, or None outside a run."""
    run = mlflow.active_run()
    return None if run is None else run.info.run_id


def flatten(mapping: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Flatten nested mappings to dotted keys: ``{"nn": {"hidden": [8]}}`` → ``{"nn.hidden": [8]}``."""
    flat: dict[str, Any] = {}
    for key, value in mapping.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(flatten(value, prefix=f"{name}."))
        else:
            flat[name] = value
    return flat


def _param_text(value: Any) -> str:
    text = value if isinstance(value, str) else json.dumps(value, default=str)
    return text if len(text) <= _MAX_PARAM_LENGTH else text[: _MAX_PARAM_LENGTH - 3] + "..."


def log_params(params: Mapping[str, Any]) -> None:
    """Log parameters of the active run; nested mappings are flattened to dotted names."""
    flat = {k: _param_text(v) for k, v in flatten(params).items()}
    if flat:
        mlflow.log_params(flat)


def log_metrics(metrics: Mapping[str, float], step: int | None = None) -> None:
    """Log metrics of the active run; non-finite values are skipped (MLflow stores them badly)."""
    clean = {k: float(v) for k, v in flatten(metrics).items() if v is not None and math.isfinite(float(v))}
    if clean:
        mlflow.log_metrics(clean, step=step)


def log_series(name: str, values: Iterable[float]) -> None:
    """Log a metric history (one value per step, e.g. a loss per epoch) in batches, not one call per step."""
    from mlflow.entities import Metric

    run_id = active_run_id()
    if run_id is None:
        raise ArtifactError(f"cannot log {name!r}: no active run")
    now = int(time.time() * 1000)
    metrics = [Metric(name, float(v), now, step) for step, v in enumerate(values) if math.isfinite(float(v))]
    client = MlflowClient()
    # The tracking API takes at most 1000 metrics per batch.
    for start in range(0, len(metrics), 1000):
        client.log_batch(run_id, metrics=metrics[start : start + 1000])


def set_tags(tags: Mapping[str, Any]) -> None:
    """Set tags on the active run."""
    mlflow.set_tags({k: str(v) for k, v in tags.items()})


def log_artifacts(paths: str | os.PathLike | Iterable[str | os.PathLike], artifact_path: str | None = None) -> None:
    """Log files or directories (a directory's contents go under ``artifact_path``) to the active run."""
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    for path in map(Path, paths):
        if path.is_dir():
            mlflow.log_artifacts(str(path), artifact_path=artifact_path)
        elif path.is_file():
            mlflow.log_artifact(str(path), artifact_path=artifact_path)
        else:
            raise ArtifactError(f"cannot log artifact {path}: no such file or directory")


def log_dict(data: Mapping[str, Any], filename: str) -> None:
    """Log a mapping as a JSON (``.json``) or YAML (``.yaml``) artifact of the active run."""
    mlflow.log_dict(dict(data), filename)


def log_text(text: str, filename: str) -> None:
    """Log a text artifact of the active run."""
    mlflow.log_text(text, filename)


def log_model_from_code(
    code_path: str | os.PathLike,
    artifacts: Mapping[str, str],
    input_example: Any,
    output_example: Any,
    *,
    name: str = "model",
    registered_model_name: str | None = None,
    pip_requirements: Iterable[str] | None = None,
) -> Any:
    """Log an ``mlflow.pyfunc`` model defined by a script (MLflow "models from code") in the active run.

    The model is rebuilt from ``code_path`` and the files in ``artifacts`` when it is loaded, so nothing
    is pickled: the script must call ``mlflow.models.set_model``.

    Parameters
    ----------
    code_path : path
        Python file defining the model.
    artifacts : mapping
        Name → local file or directory copied into the model (the script reads ``context.artifacts``).
    input_example, output_example : pandas.DataFrame
        Used to infer the model signature; ``input_example`` is stored with the model.
    name : str
        Name of the logged model inside the run.
    registered_model_name : str, optional
        Register the logged model as a new version of this registered model.
    pip_requirements : iterable of str, optional
        Requirements recorded with the model (default: MLflow infers them, slowly).

    Returns
    -------
    mlflow.models.model.ModelInfo
        ``model_uri`` addresses the logged model; ``registered_model_version`` is set when registered.
    """
    signature = mlflow.models.infer_signature(input_example, output_example)
    with warnings.catch_warnings():
        # MLflow suggests type hints on predict(); the explicit signature already describes the data.
        warnings.filterwarnings("ignore", message=".*type hints.*", category=UserWarning)
        return mlflow.pyfunc.log_model(
            name=name,
            python_model=str(code_path),
            artifacts=dict(artifacts),
            signature=signature,
            input_example=input_example,
            registered_model_name=registered_model_name,
            pip_requirements=list(pip_requirements) if pip_requirements is not None else None,
        )


def promote_if_better(
    name: str,
    version: int | str,
    alias: str,
    score: float,
    *,
    score_tag: str = "score",
    higher_is_better: bool = True,
    tracking_uri: str | None = None,
) -> bool:
    """Point ``alias`` of registered model ``name`` to ``version`` if its ``score`` beats the current holder.

    The score is stored as the version tag ``score_tag``, so the comparison survives across runs.

    Returns
    -------
    bool
        True when the alias now points to ``version``.
    """
    client = _client(tracking_uri)
    client.set_model_version_tag(name, str(version), score_tag, repr(float(score)))
    try:
        current = client.get_model_version_by_alias(name, alias)
    except mlflow.exceptions.MlflowException:
        current = None
    if current is not None and str(current.version) != str(version):
        try:
            best = float(current.tags.get(score_tag, "nan"))
        except ValueError:
            best = math.nan
        better = score > best if higher_is_better else score < best
        if math.isfinite(best) and not better:
            return False
    client.set_registered_model_alias(name, alias, str(version))
    return True


def alias_version(name: str, alias: str, tracking_uri: str | None = None) -> str | None:
    """The version of registered model ``name`` that ``alias`` points to, or None."""
    client = _client(tracking_uri)
    try:
        return str(client.get_model_version_by_alias(name, alias).version)
    except mlflow.exceptions.MlflowException:
        return None


def download(uri: str, tracking_uri: str | None = None, dst: str | os.PathLike | None = None) -> Path:
    """Download the artifacts at ``uri`` (``models:/NAME@ALIAS``, ``runs:/ID/PATH``, …) to a local folder.

    Raises
    ------
    ArtifactError
        The URI does not resolve to anything in the tracking store.
    """
    store = _configure(tracking_uri)
    if dst is None:
        dst = tempfile.mkdtemp(prefix="hydrobearing-model-")
    try:
        local = mlflow.artifacts.download_artifacts(artifact_uri=uri, dst_path=str(dst), tracking_uri=store)
    except mlflow.exceptions.MlflowException as exc:
        raise ArtifactError(f"cannot download {uri!r} from tracking store {store!r}: {exc}") from None
    return Path(local)


def get_run(run_id: str, tracking_uri: str | None = None) -> Any:
    """Return the stored run (``.data.params``, ``.data.metrics``, ``.info``) for ``run_id``."""
    return _client(tracking_uri).get_run(run_id)


def list_artifacts(run_id: str, path: str | None = None, tracking_uri: str | None = None) -> list[str]:
    """Return the artifact paths stored under ``path`` of run ``run_id``."""
    return [f.path for f in _client(tracking_uri).list_artifacts(run_id, path)]

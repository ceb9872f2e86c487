"""One surrogate interface over the network and the polynomial chaos: :class:`BearingSurrogate`.

A :class:`BearingSurrogate` learns chosen outputs of a dataset frame (``hydrobearing.datasets.load``
layout) as functions of chosen inputs. By default the coefficients are learned in dimensionless form
(K̄ = K F / W, C̄ = C F ω / W, h_min / F; see :mod:`.scaling`) and returned dimensional, so nothing above
this class cares which regressor (``"nn"`` or ``"pce"``) does the work. Predictions carry a flag for every
row outside the training box: the surrogate never extrapolates silently.

On disk a surrogate is a directory: ``surrogate.json`` (names, box, clearance, regressor kind) and the
regressor's own files (``nn.json`` + ``nn_weights.pt``, or ``pce.json`` + ``pce_arrays.npz``); no pickle.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .._checks import check_choice, check_positive
from ..errors import ArtifactError, InvalidParameterError
from . import _io, basecase
from .scaling import DEFAULT_OUTPUTS, REQUIRED_INPUTS, learned_name, to_dimensional, to_learned
from .validation import check_bores, check_fitted

KINDS = ("nn", "pce")
FORMAT = "hydrobearing.surrogate/1"
META = "surrogate.json"
OUTSIDE = "outside_training_box"
DEFAULT_INPUTS = ("speed", "load", "preload", "wear_depth")
DEFAULT_LOG_INPUTS = ("speed", "load")
LOSS_WEIGHTINGS = ("none", "dimensional")
# Below this many rows predict() assembles its frame column by column (measured faster), above as a block.
_SMALL_BATCH = 256


def _find_key(data: Any, key: str) -> Any:
    # Depth-first search for the first scalar under ``key`` (the spec's base case nests it).
    if isinstance(data, Mapping):
        if key in data and isinstance(data[key], (int, float)) and not isinstance(data[key], bool):
            return data[key]
        for value in data.values():
            found = _find_key(value, key)
            if found is not None:
                return found
    elif isinstance(data, (list, tuple)):
        for value in data:
            found = _find_key(value, key)
            if found is not None:
                return found
    return None


def clearance_from_metadata(metadata: Mapping[str, Any] | None) -> float | None:
    """The base case's clearance F (m) from a dataset's metadata (its spec), or None if absent."""
    if not metadata:
        return None
    spec = metadata.get("spec", metadata)
    base = spec.get("base", spec.get("base_case", spec.get("case", spec))) if isinstance(spec, Mapping) else spec
    value = _find_key(base, "clearance")
    if value is None:
        value = _find_key(metadata, "clearance")
    return None if value is None else float(value)


def design_box_from_metadata(metadata: Mapping[str, Any] | None) -> dict[str, tuple[float, float]]:
    """The design ranges {input: (low, high)} of a dataset's spec (``metadata["spec"]["inputs"]``), or {}."""
    spec = (metadata or {}).get("spec") or {}
    inputs = spec.get("inputs") if isinstance(spec, Mapping) else None
    box = {}
    for name, value in (inputs or {}).items():
        if isinstance(value, (list, tuple)) and len(value) == 2:
            box[name] = (float(value[0]), float(value[1]))
    return box


def _trained_base_case(
    metadata: Mapping[str, Any] | None, inputs: Sequence[str], bounds: Mapping[str, tuple[float, float]]
) -> dict[str, Any] | None:
    """The frozen base case of the training dataset (its spec's ``base``), or None without metadata."""
    spec = (metadata or {}).get("spec")
    if not isinstance(spec, Mapping):
        return None
    box = design_box_from_metadata(metadata)
    varied = {name for name, (low, high) in box.items() if low != high}
    fill = {name: low for name, (low, _) in box.items()}
    fill.update({name: low for name, (low, _) in bounds.items()})
    return basecase.safe_fingerprint(spec.get("base"), fill, set(inputs) | varied)


class BearingSurrogate:
    """Surrogate of the bearing solver: dataset inputs → equilibrium and dynamic coefficients.

    Parameters
    ----------
    kind : {"nn", "pce"}
        Regressor: :class:`~.nn.NeuralNetRegressor` or :class:`~.pce.PolynomialChaosRegressor`.
    params : mapping, optional
        Hyperparameters of the regressor (its constructor arguments, less ``log_features``).
    inputs : sequence of str
        Input columns, in the order of ndarray queries (speed rad/s, load N, preload -, wear_depth m, ...).
    outputs : sequence of str
        Output columns, dimensional names (``kxx`` N/m, ``cxx`` N·s/m, ``min_film`` m, ...).
    dimensionless : bool
        Learn K̄, C̄ and h_min / F instead of K, C, h_min (the dimensional values are returned either way).
    log_inputs : sequence of str
        Inputs scaled in log space (they must be > 0).
    clearance : float, optional
        Radial clearance F (m) of the dimensionless groups when ``clearance`` is not an input; by default
        read from the training frame's ``attrs["metadata"]``.
    loss_weighting : {"none", "dimensional"}
        ``nn`` only. ``dimensional`` weighs each learned K̄ (C̄, h_min/F) error by its factor to the
        dimensional value, so the network minimizes the standardized error of K (C, h_min) itself — what
        the test metrics score — while still learning the smoother dimensionless function.
    """

    def __init__(
        self,
        kind: str = "nn",
        params: Mapping[str, Any] | None = None,
        inputs: Sequence[str] = DEFAULT_INPUTS,
        outputs: Sequence[str] = DEFAULT_OUTPUTS,
        dimensionless: bool = True,
        log_inputs: Sequence[str] = DEFAULT_LOG_INPUTS,
        clearance: float | None = None,
        loss_weighting: str = "none",
    ) -> None:
        self.kind = kind
        self.params = params
        self.inputs = inputs
        self.outputs = outputs
        self.dimensionless = dimensionless
        self.log_inputs = log_inputs
        self.clearance = clearance
        self.loss_weighting = loss_weighting

    # ------------------------------------------------------------------ contract
    @property
    def input_names(self) -> tuple[str, ...]:
        """Input columns, in the order of ndarray queries."""
        return tuple(self.inputs)

    @property
    def output_names(self) -> tuple[str, ...]:
        """Dimensional output columns of :meth:`predict` (before the ``outside_training_box`` flag)."""
        return tuple(self.outputs)

    @property
    def target_names(self) -> tuple[str, ...]:
        """Targets the regressor learns (``kxx_bar`` for ``kxx`` when dimensionless)."""
        return tuple(learned_name(o, self.dimensionless) for o in self.outputs)

    @property
    def bounds(self) -> dict[str, tuple[float, float]]:
        """Training box: input name → (low, high), in the inputs' units."""
        check_fitted(self, "bounds_")
        return dict(self.bounds_)

    def _validate_params(self) -> None:
        check_choice("kind", self.kind, KINDS)
        inputs, outputs = list(self.inputs), list(self.outputs)
        for what, names in (("inputs", inputs), ("outputs", outputs)):
            if not names:
                raise InvalidParameterError(f"{what} must name at least one column; got []")
            if len(set(names)) != len(names):
                raise InvalidParameterError(f"{what} must not repeat a column; got {names}")
        overlap = sorted(set(inputs) & set(outputs))
        if overlap:
            raise InvalidParameterError(f"a column cannot be both input and output; got {overlap}")
        if self.dimensionless:
            missing = [name for name in REQUIRED_INPUTS if name not in inputs]
            if missing:
                raise InvalidParameterError(
                    f"dimensionless outputs need inputs {list(REQUIRED_INPUTS)}; missing {missing}"
                )
        for name in self.log_inputs:
            if name not in inputs:
                raise InvalidParameterError(f"log_inputs must be among inputs {inputs}; got {name!r}")
        if self.clearance is not None:
            check_positive("clearance", self.clearance, unit="m")
        check_choice("loss_weighting", self.loss_weighting, LOSS_WEIGHTINGS)
        if self.loss_weighting != "none" and self.kind != "nn":
            raise InvalidParameterError(
                f"loss_weighting {self.loss_weighting!r} applies to the 'nn' surrogate only; got kind {self.kind!r}"
            )

    def _regressor(self):
        params = dict(self.params or {})
        if "log_features" in params:
            raise InvalidParameterError("give log-scaled inputs by name in log_inputs, not log_features")
        params["log_features"] = [list(self.inputs).index(name) for name in self.log_inputs]
        try:
            if self.kind == "nn":
                from .nn import NeuralNetRegressor

                return NeuralNetRegressor(**params)
            from .pce import PolynomialChaosRegressor

            return PolynomialChaosRegressor(**params)
        except TypeError as exc:
            raise InvalidParameterError(f"bad {self.kind} hyperparameters: {exc}") from None

    def _clearance_for(self, X: np.ndarray, clearance: float | None) -> np.ndarray:
        if "clearance" in self.inputs:
            return X[:, list(self.inputs).index("clearance")]
        return np.full(len(X), np.nan if clearance is None else clearance)

    def _frame_arrays(self, frame: pd.DataFrame, clearance: float | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if not isinstance(frame, pd.DataFrame):
            raise InvalidParameterError(f"fit takes a pandas DataFrame; got {type(frame).__name__}")
        if "status" in frame:
            frame = frame[frame["status"] == "ok"]
        missing = [c for c in (*self.inputs, *self.outputs) if c not in frame.columns]
        if missing:
            raise InvalidParameterError(
                f"training frame lacks column(s) {missing}; it has {sorted(map(str, frame.columns))}"
            )
        X = frame[list(self.inputs)].to_numpy(dtype=float)
        F = self._clearance_for(X, clearance)
        columns = {name: frame[name].to_numpy(dtype=float) for name in self.outputs}
        speed = frame["speed"].to_numpy(dtype=float) if "speed" in frame else np.ones(len(X))
        load = frame["load"].to_numpy(dtype=float) if "load" in frame else np.ones(len(X))
        learned = to_learned(columns, speed, load, F, self.dimensionless)
        y = np.column_stack([learned[name] for name in self.target_names])
        return X, y, np.column_stack([columns[name] for name in self.outputs])

    def fit(
        self, frame: pd.DataFrame, validation: pd.DataFrame | None = None, progress: Any = None
    ) -> BearingSurrogate:
        """Learn the outputs from the ``status == "ok"`` rows of ``frame``.

        Parameters
        ----------
        frame : pandas.DataFrame
            Training rows with the input and output columns (datasets layout).
        validation : pandas.DataFrame, optional
            Rows for early stopping (nn) or order selection (pce); by default a seeded hold-out of
            ``frame``.
        progress : TrainingProgress, optional
            Told about each epoch of the network's fit (display only; the PCE has no epochs).
        """
        self._validate_params()
        clearance = self.clearance
        if clearance is None and "clearance" not in self.inputs and self.dimensionless:
            clearance = clearance_from_metadata(frame.attrs.get("metadata"))
            if clearance is None:
                raise InvalidParameterError(
                    "the dimensionless groups need the clearance: give clearance=F (m), add 'clearance' "
                    "to the inputs, or train on a frame whose attrs['metadata'] has the base case"
                )
        X, y, y_dim = self._frame_arrays(frame, clearance)
        X_val = y_val = y_dim_val = None
        if validation is not None:
            X_val, y_val, y_dim_val = self._frame_arrays(validation, clearance)
        regressor = self._regressor()
        if self.loss_weighting == "dimensional":
            # w = (dimensional / learned)² · (σ_learned / σ_dimensional)²: w · (Δz)² = (ΔK / σ_K)².
            ratio = np.std(y, axis=0) / np.where(np.std(y_dim, axis=0) > 0, np.std(y_dim, axis=0), 1.0)

            def weights(learned: np.ndarray, dimensional: np.ndarray) -> np.ndarray:
                with np.errstate(divide="ignore", invalid="ignore"):
                    factor = np.where(learned != 0, dimensional / learned, 0.0)
                # Where the learned value is 0 the factor is unknown: use the column's mean factor.
                mean = np.nanmean(np.where(factor != 0, np.abs(factor), np.nan), axis=0)
                factor = np.where(factor != 0, np.abs(factor), mean)
                return (factor * ratio) ** 2

            w = weights(y, y_dim)
            w_val = None if y_val is None else weights(y_val, y_dim_val)
            extra = {"progress": progress} if progress is not None and self.kind == "nn" else {}
            regressor.fit(X, y, X_val, y_val, sample_weight=w, sample_weight_val=w_val, **extra)
        else:
            extra = {"progress": progress} if progress is not None and self.kind == "nn" else {}
            regressor.fit(X, y, X_val, y_val, **extra)
        # The training box is the dataset's design box where the metadata has it (a sample design never
        # reaches its corners exactly, so the rows' span would refuse e.g. wear_depth = 0 inside the design),
        # widened to the rows' span, which is all a frame without metadata offers.
        low, high = X.min(axis=0), X.max(axis=0)
        box = design_box_from_metadata(frame.attrs.get("metadata"))
        for k, name in enumerate(self.inputs):
            if name in box:
                low[k], high[k] = min(low[k], box[name][0]), max(high[k], box[name][1])
        self.estimator_ = regressor
        self.clearance_ = None if clearance is None else float(clearance)
        self.bounds_ = {name: (float(lo), float(hi)) for name, lo, hi in zip(self.inputs, low, high, strict=True)}
        self.n_train_ = len(X)
        self.base_case_ = _trained_base_case(frame.attrs.get("metadata"), self.inputs, self.bounds_)
        return self

    def base_case_mismatch(self, case: Mapping[str, Any]) -> list[str]:
        """What in ``case`` (case tables) differs from the bearing this surrogate was trained on.

        Only what the surrogate cannot represent is compared: every key of the training base case that is
        neither one of its inputs nor an input its dataset varied (the bore kind, the clearance unless it
        is an input, viscosity, radius, length, grooves, grid, model options, load direction, ...).

        Returns
        -------
        list of str
            ``"bearing.clearance: trained 9e-05, given 0.0002"`` per difference; empty when the surrogate
            represents ``case``.

        Raises
        ------
        InvalidParameterError
            ``case`` is not a valid case, or the surrogate records no training base case (trained on a
            frame without dataset metadata), so it cannot tell.
        """
        check_fitted(self, "estimator_")
        trained = getattr(self, "base_case_", None)
        if trained is None:
            raise InvalidParameterError(
                "this surrogate records no training base case (it was fitted on a frame without dataset "
                "metadata), so it cannot say whether it represents another bearing"
            )
        fill = {name: low for name, (low, _) in self.bounds_.items()}
        return basecase.differences(trained, basecase.fingerprint(case, fill))

    def _query_array(self, inputs: Any) -> tuple[np.ndarray, Any]:
        if isinstance(inputs, pd.DataFrame):
            missing = [c for c in self.inputs if c not in inputs.columns]
            if missing:
                raise InvalidParameterError(f"query lacks input column(s) {missing}; need {list(self.inputs)}")
            names = list(self.inputs)
            if list(inputs.columns) == names:
                return inputs.to_numpy(dtype=float), inputs.index  # one block already: no copy per column
            # Column by column is several times faster than a column selection for small batches.
            return np.column_stack([inputs[name].to_numpy(dtype=float) for name in names]), inputs.index
        if isinstance(inputs, Mapping):
            return self._query_array(pd.DataFrame({k: np.atleast_1d(v) for k, v in inputs.items()}))
        X = np.asarray(inputs, dtype=float)
        if X.ndim == 1:
            X = X[None, :]
        if X.ndim != 2 or X.shape[1] != len(self.inputs):
            raise InvalidParameterError(
                f"query array must have shape (n, {len(self.inputs)}) with columns {list(self.inputs)}; "
                f"got {np.shape(inputs)}"
            )
        return X, None

    def predict(self, inputs: Any) -> pd.DataFrame:
        """Dimensional outputs for a batch of inputs.

        Parameters
        ----------
        inputs : pandas.DataFrame, mapping or array_like, shape (n, n_inputs) or (n_inputs,)
            Queries; a DataFrame (or mapping) by column name, an array in :attr:`input_names` order.

        Returns
        -------
        pandas.DataFrame
            One column per :attr:`output_names` entry (ε, φ in degrees, K in N/m, C in N·s/m, h_min in m)
            and the bool column ``outside_training_box``; the query's index when it was a DataFrame.
        """
        check_fitted(self, "estimator_")
        X, index = self._query_array(inputs)
        if not np.all(np.isfinite(X)):
            raise InvalidParameterError("query inputs must be finite; got NaN or inf")
        self._check_domain(X)
        learned = self.estimator_.predict(X)
        idx = {name: i for i, name in enumerate(self.inputs)}
        speed = X[:, idx["speed"]] if "speed" in idx else np.ones(len(X))
        load = X[:, idx["load"]] if "load" in idx else np.ones(len(X))
        F = self._clearance_for(X, self.clearance_)
        values = to_dimensional(learned, self.outputs, speed, load, F, self.dimensionless, copy=False)
        low = np.array([self.bounds_[n][0] for n in self.inputs])
        high = np.array([self.bounds_[n][1] for n in self.inputs])
        outside = ~np.all((X >= low) & (X <= high), axis=1)
        if len(X) <= _SMALL_BATCH:
            # pandas builds a frame from a dict of columns fastest for a few rows ...
            data = {name: values[:, j] for j, name in enumerate(self.outputs)}
            data[OUTSIDE] = outside
            return pd.DataFrame(data, index=index)
        # ... and wraps a 2-D block without copying it for many.
        frame = pd.DataFrame(values, columns=list(self.outputs), index=index, copy=False)
        frame[OUTSIDE] = outside
        return frame

    def _check_domain(self, X: np.ndarray) -> None:
        # An impossible input (speed -300 rad/s, load 0 N) has no answer: refuse it rather than return NaN.
        from ..names import INPUTS

        for k, name in enumerate(self.inputs):
            column = X[:, k]
            if name in INPUTS:
                spec = INPUTS[name]
                low, high, closed = spec.range
                lo_ok = column >= low if closed in ("both", "left") else column > low
                hi_ok = column <= high if closed in ("both", "right") else column < high
                bad = ~(lo_ok & hi_ok)
                if bad.any():
                    spec.check(float(column[bad][0]))  # raises, naming the input and its range in its unit
            if name in self.log_inputs and np.any(column <= 0):
                raise InvalidParameterError(f"{name} must be > 0 (it is scaled in log space); got {column.min():g}")
        if "wear_depth" in self.inputs:
            # A wear the bore cannot have (over 2 × clearance) has no answer either; the radius is the one
            # bearing's, which the query does not give (so no radius rule here).
            clearance = self._clearance_for(X, self.clearance_)
            if not np.isnan(clearance).any():
                check_bores(np.inf, clearance, X[:, list(self.inputs).index("wear_depth")])

    def sobol_indices(self) -> pd.DataFrame:
        """First-order and total Sobol indices of each learned target, from the PCE coefficients.

        Returns
        -------
        pandas.DataFrame
            Columns ``output`` (dimensional name), ``target`` (learned name, e.g. ``kxx_bar``), ``input``,
            ``first``, ``total``; inputs uniform over the training box (log-uniform for ``log_inputs``).

        Raises
        ------
        InvalidParameterError
            The surrogate is a network (its indices need sampling, e.g. ``hydrobearing.uq``).
        """
        check_fitted(self, "estimator_")
        if self.kind != "pce":
            raise InvalidParameterError(f"sobol_indices needs a 'pce' surrogate; this one is {self.kind!r}")
        first, total = self.estimator_.sobol_indices()
        rows = [
            {"output": out, "target": tgt, "input": inp, "first": first[i, j], "total": total[i, j]}
            for j, (out, tgt) in enumerate(zip(self.outputs, self.target_names, strict=True))
            for i, inp in enumerate(self.inputs)
        ]
        return pd.DataFrame(rows)

    # ------------------------------------------------------------------ artifacts
    def to_dict(self) -> dict[str, Any]:
        """The JSON description written to ``surrogate.json``."""
        check_fitted(self, "estimator_")
        from .. import __version__

        return {
            "format": FORMAT,
            "kind": self.kind,
            "params": self.estimator_.get_params(),
            "inputs": list(self.inputs),
            "outputs": list(self.outputs),
            "targets": list(self.target_names),
            "dimensionless": bool(self.dimensionless),
            "log_inputs": list(self.log_inputs),
            "clearance": self.clearance_,
            "loss_weighting": self.loss_weighting,
            "bounds": {k: list(v) for k, v in self.bounds_.items()},
            "n_train": int(self.n_train_),
            "base_case": getattr(self, "base_case_", None),
            "hydrobearing_version": __version__,
        }

    def save(self, directory: str | os.PathLike) -> Path:
        """Write the surrogate into ``directory`` (created) and return its path."""
        check_fitted(self, "estimator_")
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        self.estimator_.save(directory)
        _io.write_json(directory / META, self.to_dict())
        _io.write_manifest(directory)  # last: it covers every file above
        return directory

    @classmethod
    def load(cls, directory: str | os.PathLike) -> BearingSurrogate:
        """Read a surrogate written by :meth:`save`; a corrupt or mismatched one raises ArtifactError."""
        directory = Path(directory)
        # Before anything is read: a changed clearance, box or scaler would load as a valid, wrong model.
        _io.verify_manifest(directory, (META,))
        meta = _io.read_json(directory / META, FORMAT)
        try:
            kind = check_choice("kind", meta["kind"], KINDS)
            params = dict(meta["params"])
            params.pop("log_features", None)
            model = cls(
                kind=kind,
                params=params,
                inputs=tuple(meta["inputs"]),
                outputs=tuple(meta["outputs"]),
                dimensionless=bool(meta["dimensionless"]),
                log_inputs=tuple(meta["log_inputs"]),
                clearance=meta["clearance"],
                loss_weighting=meta.get("loss_weighting", "none"),
            )
            model._validate_params()
            bounds = {k: (float(v[0]), float(v[1])) for k, v in meta["bounds"].items()}
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise ArtifactError(f"{directory / META} is malformed: {exc}") from None
        if set(bounds) != set(model.inputs):
            raise ArtifactError(f"{directory / META}: bounds name {list(bounds)}, inputs {list(model.inputs)}")
        if (
            model.dimensionless
            and "clearance" not in model.inputs
            and not (isinstance(meta["clearance"], (int, float)) and math.isfinite(meta["clearance"]))
        ):
            raise ArtifactError(f"{directory / META}: a dimensionless surrogate needs its clearance")
        if meta.get("targets") not in (None, list(model.target_names)):
            raise ArtifactError(f"{directory / META}: targets {meta.get('targets')} do not match the outputs")
        if kind == "nn":
            from .nn import NeuralNetRegressor

            estimator = NeuralNetRegressor.load(directory)
        else:
            from .pce import PolynomialChaosRegressor

            estimator = PolynomialChaosRegressor.load(directory)
        if estimator.n_features_in_ != len(model.inputs) or estimator.n_outputs_ != len(model.outputs):
            raise ArtifactError(
                f"regressor in {directory} has {estimator.n_features_in_} inputs and {estimator.n_outputs_} "
                f"outputs; {META} names {len(model.inputs)} and {len(model.outputs)}"
            )
        model.estimator_ = estimator
        model.clearance_ = None if meta["clearance"] is None else float(meta["clearance"])
        model.bounds_ = {name: bounds[name] for name in model.inputs}
        model.n_train_ = int(meta.get("n_train", 0))
        model.base_case_ = meta.get("base_case")
        return model

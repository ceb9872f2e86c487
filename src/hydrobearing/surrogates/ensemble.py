"""Deep ensemble: several networks from different seeds; their spread is the prediction's uncertainty.

Lakshminarayanan et al., *Simple and scalable predictive uncertainty estimation using deep ensembles*, NeurIPS
2017: members that differ only in initialization and batch order disagree where the data do not pin the
function down, which is where they are wrong. The spread is calibrated afterwards on held-out rows
(:func:`band_scale`), so that the stated 95 % band holds 95 % of the errors there.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import check_int
from ..errors import ArtifactError
from . import _io
from .validation import check_fitted

FORMAT = "hydrobearing.ensemble/1"
META = "ensemble.json"
#: The calibrated band is the 95 % one (z = 1.96 for a normal error; the scale below makes it hold as observed).
BAND_LEVEL = 0.95
Z95 = 1.959963984540054


class EnsembleRegressor:
    """``members`` :class:`~.nn.NeuralNetRegressor` fits, seeds ``seed``, ``seed + 1``, ...

    Parameters
    ----------
    members : int
        Number of networks.
    params : mapping
        :class:`~.nn.NeuralNetRegressor` arguments shared by the members (``seed`` is set per member).
    seed : int
        Seed of the first member.
    workers : int
        Processes that fit members side by side (1: one after the other in this process). A member depends
        only on its seed, so the ensemble is the same for any number of workers.
    """

    def __init__(
        self, members: int = 5, params: Mapping[str, Any] | None = None, seed: int = 0, workers: int = 1
    ) -> None:
        self.members = members
        self.params = params
        self.seed = seed
        self.workers = workers

    def _validate_params(self) -> None:
        check_int("members", self.members, 2)
        check_int("seed", self.seed, 0)
        check_int("workers", self.workers, 1)
        from .nn import NeuralNetRegressor

        NeuralNetRegressor(**{**dict(self.params or {}), "seed": 0})._validate_params()

    def fit(self, X: np.ndarray, y: np.ndarray, X_val: np.ndarray, y_val: np.ndarray, progress=None):
        """Fit every member on (X, y), early-stopping each on (X_val, y_val); returns self."""
        self._validate_params()
        jobs = [
            ({**dict(self.params or {}), "seed": int(self.seed) + k}, X, y, X_val, y_val) for k in range(self.members)
        ]
        if self.workers == 1:
            fitted = []
            for k, job in enumerate(jobs):
                fitted.append(_fit_member(job))
                if progress is not None:
                    progress(k + 1, self.members, fitted[-1])
        else:
            from concurrent.futures import as_completed

            from ..runtime.executor import open_executor

            pool = open_executor(min(self.workers, self.members))
            try:
                futures = {pool.executor.submit(_fit_member, job): k for k, job in enumerate(jobs)}
                fitted = [None] * len(jobs)
                # Told as each member finishes (a fit takes minutes), kept in seed order.
                for done, future in enumerate(as_completed(futures), start=1):
                    fitted[futures[future]] = future.result()
                    if progress is not None:
                        progress(done, self.members, fitted[futures[future]])
            finally:
                pool.close()
        self.members_ = fitted
        self.n_features_in_ = fitted[0].n_features_in_
        self.n_outputs_ = fitted[0].n_outputs_
        return self

    def predict_members(self, X: np.ndarray) -> np.ndarray:
        """Every member's prediction, shape (members, n, n_outputs)."""
        check_fitted(self, "members_")
        return np.stack([m.predict(X) for m in self.members_])

    def get_params(self) -> dict[str, Any]:
        # workers is how the fit ran, not what the model is: it is not saved.
        return {"members": int(self.members), "params": dict(self.params or {}), "seed": int(self.seed)}

    def save(self, directory: str | os.PathLike) -> None:
        """Members in ``member-<k>/`` (nn.json + weights), the list in ``ensemble.json``."""
        check_fitted(self, "members_")
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        for k, member in enumerate(self.members_):
            member.save(directory / f"member-{k}")
        _io.write_json(directory / META, {"format": FORMAT, **self.get_params(), "n_members": len(self.members_)})

    @classmethod
    def load(cls, directory: str | os.PathLike) -> EnsembleRegressor:
        from .nn import NeuralNetRegressor

        directory = Path(directory)
        meta = _io.read_json(directory / META, FORMAT)
        try:
            model = cls(int(meta["members"]), dict(meta["params"]), int(meta["seed"]))
            n = int(meta["n_members"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ArtifactError(f"{directory / META} is malformed: {exc}") from None
        members = [NeuralNetRegressor.load(directory / f"member-{k}") for k in range(n)]
        shapes = {(m.n_features_in_, m.n_outputs_) for m in members}
        if len(shapes) != 1:
            raise ArtifactError(f"ensemble members in {directory} disagree on their shapes: {sorted(shapes)}")
        model.members_ = members
        model.n_features_in_, model.n_outputs_ = shapes.pop()
        return model


def _fit_member(job: tuple) -> Any:
    """One member's fit (a module-level function, so that a worker process can run it)."""
    from .nn import NeuralNetRegressor

    params, X, y, X_val, y_val = job
    return NeuralNetRegressor(**params).fit(X, y, X_val, y_val)


def mean_and_spread(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean and standard deviation over the members' axis 0 (ddof = 1: a handful of members)."""
    return values.mean(axis=0), values.std(axis=0, ddof=1)


def band_scale(error: np.ndarray, spread: np.ndarray, floor: np.ndarray) -> np.ndarray:
    """Per column, the factor s with |error| ≤ s · spread for 95 % of the rows (held-out rows).

    ``floor`` (per column, the column's unit) keeps a vanishing spread from making the ratio blow up.
    """
    ratio = np.abs(error) / np.maximum(spread, floor)
    return np.quantile(ratio, BAND_LEVEL, axis=0)


def coverage(error: np.ndarray, half_width: np.ndarray) -> np.ndarray:
    """Share of rows per column whose |error| lies inside the band ± half_width."""
    return np.mean(np.abs(error) <= half_width, axis=0)

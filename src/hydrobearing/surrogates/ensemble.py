"""Deep ensemble: several networks from different seeds; their spread is the prediction's uncertainty.

Lakshminarayanan et al., *Simple and scalable predictive uncertainty estimation using deep ensembles*, NeurIPS
2017: members that differ only in initialization and batch order disagree where the data do not pin the
function down, which is where they are wrong. The spread is calibrated afterwards on held-out rows
(:func:`band_model`: a part that grows with the spread and one the members cannot see), so that the stated 95 %
band holds 95 % of the errors there, in every decile of the spread.
"""

from __future__ import annotations

import os
import time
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
        self.fit_cpu_seconds_ = float(sum(m.fit_cpu_seconds_ for m in fitted))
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
    start = time.process_time()
    member = NeuralNetRegressor(**params).fit(X, y, X_val, y_val)
    # The CPU of this process alone (its torch threads included): fits run in worker processes, whose CPU
    # the parent's clock does not see, and the training budget is counted in CPU seconds.
    member.fit_cpu_seconds_ = time.process_time() - start
    return member


def mean_and_spread(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean and standard deviation over the members' axis 0 (ddof = 1: a handful of members)."""
    return values.mean(axis=0), values.std(axis=0, ddof=1)


#: Bins of the relative spread whose coverage each must hold (:func:`band_model`).
BAND_BINS = 10


def band_model(
    error: np.ndarray, spread: np.ndarray, size: np.ndarray, bins: int = BAND_BINS
) -> tuple[np.ndarray, np.ndarray]:
    """Per column, the band half-width a · spread + b · size that holds 95 % of held-out errors in every bin of
    relative spread, and is narrowest on average.

    Why not the spread alone, scaled (as before: a the 95th percentile of |error| / spread, b = 0): where the
    networks learn a small correction to a physical film (:mod:`.galerkin`), their members agree closely almost
    everywhere, and what error remains is mostly the film's and the data's, not the members' disagreement. One
    factor on the spread then has to be large (6–22 on the main job's ensemble) to cover it, and every point
    with some disagreement gets a band several times its error (on the main job's UQ samples: bands of 2 %
    where the errors were 0.3 %). The affine form states the error the members cannot see (b, in units of
    ``size``: a matrix's largest entry) beside the part that grows with their disagreement (a), and holding the
    coverage in each decile of spread / size keeps the band honest where the members disagree most, which is
    where the largest errors are (the rows a re-solve by band width must catch).

    Parameters
    ----------
    error, spread, size : ndarray, shape (n, k)
        Held-out errors, the members' spread (floored) and each row's size of the output (both bands' unit).
    bins : int
        Equal-count bins of spread / size; each must hold the coverage.

    Returns
    -------
    a, b : ndarray, shape (k,)
    """
    error, spread, size = (np.asarray(v, dtype=float) for v in (error, spread, size))
    ratio = np.abs(error) / spread
    a_out, b_out = np.zeros(error.shape[1]), np.zeros(error.shape[1])
    for j in range(error.shape[1]):
        e, s = np.abs(error[:, j]) / size[:, j], spread[:, j] / size[:, j]
        edges = np.quantile(s, np.linspace(0.0, 1.0, bins + 1)[1:-1])
        which = np.searchsorted(edges, s, side="right")
        in_bin = [which == k for k in range(bins) if np.any(which == k)]
        best = (np.inf, 0.0, 0.0)
        # The spread's factor from none to beyond the scale-only band's; b covers what is left.
        for a in np.concatenate([[0.0], np.quantile(ratio[:, j], BAND_LEVEL) * np.geomspace(1e-3, 3.0, 71)]):
            left = e - a * s
            b = max(0.0, np.quantile(left, BAND_LEVEL), *(np.quantile(left[k], BAND_LEVEL) for k in in_bin))
            width = float(np.mean(a * s + b))
            if width < best[0]:
                best = (width, a, b)
        a_out[j], b_out[j] = best[1], best[2]
    return a_out, b_out


def coverage(error: np.ndarray, half_width: np.ndarray) -> np.ndarray:
    """Share of rows per column whose |error| lies inside the band ± half_width."""
    return np.mean(np.abs(error) <= half_width, axis=0)

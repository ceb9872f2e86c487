"""The general surrogate: one model over the dimensionless groups, for any bearing size and oil, with error bars.

:class:`GeneralSurrogate` learns the targets of :mod:`.groups` (ε, φ, ln‖K̄‖, K̄/‖K̄‖, ln‖C̄‖, C̄/‖C̄‖,
h_min/F) over the features (ln S, L/D, ln F/R, m, d0/F, γ) with a deep ensemble (:mod:`.ensemble`). A query
is dimensional — the columns of :data:`~.groups.QUERY_COLUMNS`, missing ones taken from the training base
case — and so is the answer: ε, φ (deg), K (N/m), C (N·s/m), h_min (m), each with ``<name>_std``, the
calibrated standard uncertainty (± 1.96 ``_std`` is the 95 % band, calibrated on held-out rows), and
``outside_domain``: a query whose groups leave the trained domain is flagged (default) or refused.

With ``short_bearing=True`` it learns in two stages: a first ensemble places the journal (ε, φ) from the groups,
and the answer's networks also see the short-bearing film of the real bore at that place
(:mod:`.short_bearing`), which carries where the bore's shape turns K and C.

With ``galerkin_film=True`` (the shipped model) the answer is the Galerkin film's (:mod:`.galerkin`: the
film's own equilibrium and K, C; one axial term about 1.6 ms a row, ``galerkin_terms=4`` as shipped about
7 ms) plus the networks' correction: they learn the solver's targets minus the film's, from the groups and
the film's answer.

On disk: ``surrogate.json`` (format ``hydrobearing.general-surrogate/1``: domain, defaults, band scales and offsets,
training record, the film's settings), ``ensemble/`` (the members' JSON and torch weights, loaded
``weights_only``) and, for the two-stage model, ``position/`` (the first stage, the same way); no pickle.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .._checks import check_choice, check_int
from ..dynamics import galerkin_film
from ..errors import ArtifactError, InvalidParameterError
from ..names import GROUPS, INPUTS
from . import _io, galerkin, groups, metrics, short_bearing
from .ensemble import Z95, EnsembleRegressor, band_model, mean_and_spread
from .validation import check_bores, check_fitted

FORMAT = "hydrobearing.general-surrogate/1"
META = "surrogate.json"
OUTSIDE_DOMAIN = "outside_domain"
OUTSIDE_MODES = ("flag", "refuse")
#: How each group is formed, for the message that refuses a query outside the domain.
_GROUP_TEXT = {
    "sommerfeld": GROUPS["sommerfeld_number"].formula,
    "length_to_diameter": GROUPS["length_to_diameter"].formula,
    "clearance_ratio": GROUPS["clearance_ratio"].formula,
    "preload": "preload m",
    "wear_ratio": GROUPS["wear_ratio"].formula,
    "wear_angle_deg": "wear angle γ (deg)",
}
# The band-scale floor per output: a spread below this fraction of the output's typical size on the
# calibration rows is treated as this size (a vanishing spread must not make the calibration ratio infinite).
_SPREAD_FLOOR_FRACTION = 1e-6


def query_from_rows(frame: pd.DataFrame, base: Mapping[str, Any]) -> pd.DataFrame:
    """The dimensional query columns of dataset rows: each row's inputs put into the base case.

    Parameters
    ----------
    frame : DataFrame
        Rows in the datasets layout (input columns by their dataset names, derived ones included).
    base : mapping
        The dataset's base case (``metadata["spec"]["base"]``).
    """
    from ..datasets.evaluate import case_for_sample
    from ..datasets.spec import DERIVED_INPUTS, INPUT_PATHS

    names = [c for c in frame.columns if c in INPUT_PATHS or c in DERIVED_INPUTS]
    values = frame[names].to_numpy(dtype=float)
    rows = []
    for row in values:
        case = case_for_sample(base, dict(zip(names, row, strict=True)))
        b, f, o = case.get("bearing", {}), case.get("fluid", {}), case.get("operation", {})
        rows.append(
            (
                b.get("stator_radius", math.nan),
                b.get("clearance", math.nan),
                b.get("length", math.nan),
                f.get("viscosity", math.nan),
                o.get("speed", math.nan),
                o.get("load", math.nan),
                b.get("preload", 0.0),
                b.get("wear_depth", 0.0),
                b.get("wear_angle_deg", 0.0),
            )
        )
    return pd.DataFrame(rows, columns=list(groups.QUERY_COLUMNS), index=frame.index, dtype=float)


def _design_box_groups(metadata: Mapping[str, Any] | None) -> dict[str, tuple[float, float]]:
    """The bounding box, in the groups, of the dataset spec's design box: the groups of its corners.

    Every group is monotonic in each input (S = μωLR³/(πWF²), L/D, F/R, m, d0/F, γ), so the corners hold each
    group's extremes. Where the spec samples groups directly (the general dataset) this is that box; where it
    samples one bearing's speed, load, preload and wear (the main job's), it is the box those reach.
    """
    import itertools

    spec = (metadata or {}).get("spec") or {}
    inputs, base = spec.get("inputs") or {}, spec.get("base")
    ranges = {k: v for k, v in inputs.items() if isinstance(v, (list, tuple)) and len(v) == 2}
    if not ranges or not isinstance(base, Mapping):
        return {}
    fixed = {k: float(v) for k, v in inputs.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}
    names = list(ranges)
    corners = pd.DataFrame(
        [dict(zip(names, corner, strict=True)) | fixed for corner in itertools.product(*ranges.values())],
        dtype=float,
    )
    g = groups.groups(query_from_rows(corners, base))
    return {n: (float(g[n].min()), float(g[n].max())) for n in groups.GROUPS if np.all(np.isfinite(g[n]))}


def base_of(frame: pd.DataFrame) -> dict[str, Any]:
    """The base case stored in a dataset frame's metadata (``attrs["metadata"]["spec"]["base"]``)."""
    spec = (frame.attrs.get("metadata") or {}).get("spec") or {}
    base = spec.get("base") if isinstance(spec, Mapping) else None
    if not isinstance(base, Mapping):
        raise InvalidParameterError("the training frame has no base case in attrs['metadata']['spec']['base']")
    return dict(base)


class GeneralSurrogate:
    """Deep-ensemble surrogate over the dimensionless groups (see the module docstring).

    Parameters
    ----------
    members : int
        Networks in the ensemble (≥ 2: the spread needs two).
    params : mapping, optional
        :class:`~.nn.NeuralNetRegressor` arguments (less ``seed``, ``log_features``).
    seed : int
        Seed of the first member.
    domain : mapping, optional
        Trained domain, group → (low, high) in :data:`~.groups.GROUPS` (S, L/D, F/R, m, d0/F, γ deg); by
        default the training rows' span. Queries outside it are flagged or refused.
    workers : int
        Processes that fit the members side by side (the same model for any number).
    short_bearing : bool
        Two stages: ``position_members`` networks (seeds from ``seed + 1000``) learn ε and φ first, and the
        answer's networks also get the :mod:`.short_bearing` features at the position they predict.
    position_members : int
        Networks of the first stage (≥ 2).
    galerkin_film : bool
        Learn the correction to the :mod:`.galerkin` film's answer (not with ``short_bearing``).
    galerkin_terms : int
        That film's axial terms: 1 (the one-term film), or 2..8 (the smoothed n-term film, Reynolds cavitation).
    """

    def __init__(
        self,
        members: int = 5,
        params: Mapping[str, Any] | None = None,
        seed: int = 0,
        domain: Mapping[str, tuple[float, float]] | None = None,
        workers: int = 1,
        short_bearing: bool = False,
        position_members: int = 3,
        galerkin_film: bool = False,
        galerkin_terms: int = 1,
    ) -> None:
        self.members = members
        self.params = params
        self.seed = seed
        self.domain = domain
        self.workers = workers
        self.short_bearing = short_bearing
        self.position_members = position_members
        self.galerkin_film = galerkin_film
        self.galerkin_terms = galerkin_terms

    # ------------------------------------------------------------------ contract
    @property
    def input_names(self) -> tuple[str, ...]:
        """Dimensional query columns (any subset; missing ones default to :attr:`defaults`)."""
        return groups.QUERY_COLUMNS

    @property
    def output_names(self) -> tuple[str, ...]:
        return groups.OUTPUTS

    @property
    def feature_names(self) -> tuple[str, ...]:
        """The networks' inputs: the groups' features, and the short-bearing or Galerkin film's ones."""
        if getattr(self, "position_", None) is not None:
            return (*groups.FEATURES, *short_bearing.FEATURES)
        if getattr(self, "galerkin_", False):
            return (*groups.FEATURES, *galerkin.FEATURES)
        return groups.FEATURES

    def _stages(self, X: np.ndarray) -> tuple[np.ndarray | None, np.ndarray, np.ndarray | None]:
        """From the groups' features X: the position stage's member predictions (None but in two stages), the
        answer networks' inputs, and the base answer their targets are relative to (None but with the
        Galerkin film: its answer, NaN where it failed). In two stages the short film at the position's member
        mean joins the inputs; with the Galerkin film, the film's answer."""
        if self.position_ is not None:
            position = self.position_.predict_members(X)
            return position, _with_short_bearing(X, position.mean(axis=0)), None
        if self.galerkin_:
            base, _ = galerkin.answer(X, self.galerkin_cavitation_, self.galerkin_terms_)
            return None, np.column_stack([X, base]), base
        return None, X, None

    def _learned(self, stages: tuple) -> np.ndarray:
        """The answer networks' learned targets, shape (members, n, 13), from :meth:`_stages`' result, the
        Galerkin film's answer added back where it is the base."""
        _, inputs, base = stages
        learned = self.ensemble_.predict_members(inputs)
        return learned if base is None else learned + base

    def _mean_and_spread(self, X: np.ndarray, full: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
        """Members' mean and spread of each dimensional output, from the groups' features X of a complete query."""
        return self._combine(self._stages(X), full)

    def _combine(self, stages: tuple, full: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
        """Members' mean and spread of each dimensional output from :meth:`_stages`' result for a complete query.

        The two-stage model answers ε and φ from its position stage: networks that learn the position alone
        place it better than the answer networks do (150 hidden points: max |Δε| 0.0041 against 0.0073, max
        |Δφ| 0.84° against 2.21°, docs/surrogates-general.md).
        """
        position = stages[0]
        mean, spread = mean_and_spread(groups.outputs(self._learned(stages), full))
        if position is not None:
            mean[:, :2], spread[:, :2] = mean_and_spread(position)
        return mean, spread

    def mean_and_spread(self, query: Any) -> tuple[np.ndarray, np.ndarray]:
        """The members' mean and (uncalibrated) standard deviation of each of :data:`~.groups.OUTPUTS`, shape
        (n, 11) each, in the outputs' units, for a query (completed from :attr:`defaults`)."""
        check_fitted(self, "ensemble_")
        full = self.complete_query(query)
        return self._mean_and_spread(groups.features(full), full)

    @property
    def bounds(self) -> dict[str, tuple[float, float]]:
        """The trained domain in the groups, group → (low, high)."""
        check_fitted(self, "domain_")
        return dict(self.domain_)

    @property
    def defaults(self) -> dict[str, float]:
        """Query values used for missing columns (the training base case), in the columns' units."""
        check_fitted(self, "defaults_")
        return dict(self.defaults_)

    def _check_domain(self, domain: Mapping[str, Any]) -> dict[str, tuple[float, float]]:
        unknown = sorted(set(domain) - set(groups.GROUPS))
        if unknown:
            raise InvalidParameterError(f"domain names unknown group(s) {unknown}; valid: {list(groups.GROUPS)}")
        result = {}
        for name, value in domain.items():
            try:
                low, high = (float(v) for v in value)
            except (TypeError, ValueError):
                raise InvalidParameterError(f"domain.{name} must be [low, high]; got {value!r}") from None
            if not low <= high:
                raise InvalidParameterError(f"domain.{name} must have low <= high; got [{low}, {high}]")
            result[name] = (low, high)
        return result

    def fit(
        self,
        frame: pd.DataFrame,
        validation: pd.DataFrame,
        base: Mapping[str, Any] | None = None,
        progress=None,
    ) -> GeneralSurrogate:
        """Learn from dataset rows (``status == "ok"``), early-stop and calibrate on ``validation``.

        Parameters
        ----------
        frame, validation : DataFrame
            Dataset rows (datasets layout) with :data:`~.groups.OUTPUTS` columns.
        base : mapping, optional
            The dataset's base case; by default ``frame.attrs["metadata"]["spec"]["base"]``.
        progress : callable, optional
            Called as ``progress(k, members, member)`` after each member's fit.
        """
        if not self.galerkin_film and self.galerkin_terms != 1:
            raise InvalidParameterError("galerkin_terms needs galerkin_film=True (the film those terms are of)")
        base = base_of(frame) if base is None else dict(base)
        frame = frame[frame["status"] == "ok"] if "status" in frame else frame
        validation = validation[validation["status"] == "ok"] if "status" in validation else validation
        if len(frame) < 10 or len(validation) < 10:
            raise InvalidParameterError(
                f"need at least 10 training and 10 validation rows; got {len(frame)} and {len(validation)}"
            )
        query, query_val = query_from_rows(frame, base), query_from_rows(validation, base)
        X, X_val = groups.features(query), groups.features(query_val)
        y, y_val = groups.targets(frame, query), groups.targets(validation, query_val)
        span = groups.groups(query)
        domain = {n: (float(span[n].min()), float(span[n].max())) for n in groups.GROUPS}
        # A sample design never reaches the corners of its box (preload 0, say): the span is widened to the
        # dataset's design box, in the groups.
        for name, (low, high) in _design_box_groups(frame.attrs.get("metadata")).items():
            domain[name] = (min(domain[name][0], low), max(domain[name][1], high))
        if self.domain is not None:
            asked = self._check_domain(self.domain)
            for name, (low, high) in asked.items():
                if low < domain[name][0] * (1 - 1e-9) - 1e-12 or high > domain[name][1] * (1 + 1e-9) + 1e-12:
                    raise InvalidParameterError(
                        f"domain.{name} [{low:g}, {high:g}] reaches beyond the training rows' span "
                        f"[{domain[name][0]:g}, {domain[name][1]:g}]: the surrogate would extrapolate"
                    )
            domain.update(asked)
        params = {k: v for k, v in dict(self.params or {}).items() if k not in ("seed", "log_features")}
        self.position_ = None
        self.galerkin_ = bool(self.galerkin_film)
        if self.galerkin_ and self.short_bearing:
            raise InvalidParameterError("short_bearing and galerkin_film are two forms of the model: choose one")
        self.film_failed_ = 0
        self.galerkin_cavitation_ = galerkin.data_cavitation(base)
        self.galerkin_terms_ = self.galerkin_terms
        if self.galerkin_ and self.galerkin_cavitation_ not in galerkin_film.CAVITATION:
            raise InvalidParameterError(
                f"galerkin_film models {list(galerkin_film.CAVITATION)} cavitation; the rows were solved with "
                f"{self.galerkin_cavitation_!r}"
            )
        if self.galerkin_:
            galerkin.settings(self.galerkin_cavitation_, self.galerkin_terms_)  # refuses terms it cannot take
        if self.short_bearing:
            # The first stage learns the position alone; its predictions, not the rows' true positions, place
            # the short film for training too, so that the networks learn from what a query will give them.
            self.position_ = EnsembleRegressor(
                check_int("position_members", self.position_members, 2), params, self.seed + 1000, self.workers
            ).fit(X, y[:, :2], X_val, y_val[:, :2], progress=progress)
        # Once each, for the fit and the band calibration (the film or the position stage costs per row).
        stages, stages_val = self._stages(X), self._stages(X_val)
        if self.galerkin_:
            # The film's answer is each row's base; a row whose film fails cannot be learnt relative to it.
            keep, keep_val = np.isfinite(stages[2]).all(axis=1), np.isfinite(stages_val[2]).all(axis=1)
            self.film_failed_ = int((~keep).sum() + (~keep_val).sum())
            y, y_val = y[keep] - stages[2][keep], y_val[keep_val] - stages_val[2][keep_val]
            stages = (None, stages[1][keep], stages[2][keep])
            stages_val = (None, stages_val[1][keep_val], stages_val[2][keep_val])
            query_val = query_val[keep_val]
            validation = validation[keep_val]
        ensemble = EnsembleRegressor(self.members, params, self.seed, self.workers).fit(
            stages[1], y, stages_val[1], y_val, progress=progress
        )
        self.ensemble_ = ensemble
        # CPU s of the members' fits, in whichever processes ran them (the position stage's too).
        self.fit_cpu_seconds_ = ensemble.fit_cpu_seconds_ + (
            self.position_.fit_cpu_seconds_ if self.position_ is not None else 0.0
        )
        self.domain_ = domain
        # The case the rows were solved in (grid, film, cavitation, fixed inputs): what a re-solve of a query
        # needs (:mod:`.refine`).
        self.base_case_ = base
        self.defaults_ = {n: float(np.median(query[n])) for n in groups.QUERY_COLUMNS}
        # Calibrate the spread on the validation rows, in the dimensional outputs.
        mean, spread = self._combine(stages_val, query_val)
        true = np.column_stack([validation[n].to_numpy(dtype=float) for n in groups.OUTPUTS])
        floor = _SPREAD_FLOOR_FRACTION * np.maximum(np.median(np.abs(true), axis=0), 1e-300)
        self.band_scale_, self.band_offset_ = band_model(mean - true, np.maximum(spread, floor), band_size(mean))
        self.spread_floor_ = floor
        self.n_train_ = len(y)
        self.n_calibration_ = len(X_val)
        return self

    # ------------------------------------------------------------------ queries
    def complete_query(self, query: Any) -> pd.DataFrame:
        """The query as a frame of all :data:`~.groups.QUERY_COLUMNS`, missing ones from :attr:`defaults`.

        Raises
        ------
        InvalidParameterError
            An unknown column, a value outside its own valid range (named, with the range and unit), or a
            bore that cannot be built: a clearance not below the stator radius, a wear depth over 2 × clearance.
        """
        check_fitted(self, "defaults_")
        if isinstance(query, Mapping):
            query = pd.DataFrame({k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in query.items()})
        if not isinstance(query, pd.DataFrame):
            raise InvalidParameterError(
                f"query must be a DataFrame or a mapping of columns; got {type(query).__name__}"
            )
        unknown = [c for c in query.columns if c not in groups.QUERY_COLUMNS]
        if unknown:
            raise InvalidParameterError(f"query has unknown column(s) {unknown}; valid: {list(groups.QUERY_COLUMNS)}")
        full = pd.DataFrame(index=query.index)
        for name in groups.QUERY_COLUMNS:
            if name in query:
                values = query[name].to_numpy(dtype=float)
                low, high, closed = INPUTS[name].range
                bad = ~np.isfinite(values) | (values < low) | (values > high)
                bad |= (values == low) & (closed in ("neither", "right"))
                bad |= (values == high) & (closed in ("neither", "left"))
                if np.any(bad):
                    INPUTS[name].check(float(values[np.flatnonzero(bad)[0]]))
                full[name] = values
            else:
                full[name] = self.defaults_[name]
        check_bores(full["stator_radius"].to_numpy(), full["clearance"].to_numpy(), full["wear_depth"].to_numpy())
        return full

    def outside(self, query: pd.DataFrame) -> np.ndarray:
        """Bool per row of a complete query: some group outside the trained domain."""
        check_fitted(self, "domain_")
        g = groups.groups(query)
        out = np.zeros(len(g), dtype=bool)
        for name, (low, high) in self.domain_.items():
            v = g[name].to_numpy()
            out |= (v < low) | (v > high)
        return out

    def _refuse(self, query: pd.DataFrame, outside: np.ndarray) -> None:
        g = groups.groups(query)
        row = int(np.flatnonzero(outside)[0])
        for name, (low, high) in self.domain_.items():
            v = float(g[name].iloc[row])
            if not low <= v <= high:
                raise InvalidParameterError(
                    f"query row {row}: {_GROUP_TEXT[name]} = {v:.4g} is outside the trained domain "
                    f"[{low:.4g}, {high:.4g}] ({int(outside.sum())} row(s) outside); pass outside='flag' to "
                    "get a flagged extrapolation"
                )

    def predict(self, query: Any, outside: str = "flag") -> pd.DataFrame:
        """Dimensional outputs with calibrated uncertainties.

        Parameters
        ----------
        query : DataFrame or mapping
            Any of :data:`~.groups.QUERY_COLUMNS` (stator_radius m, clearance m, length m, viscosity Pa·s,
            speed rad/s, load N, preload -, wear_depth m, wear_angle_deg deg); missing ones default to
            :attr:`defaults`.
        outside : {"flag", "refuse"}
            A row outside the trained domain: flagged in ``outside_domain`` (and predicted), or refused
            with InvalidParameterError.

        Returns
        -------
        DataFrame
            :data:`~.groups.OUTPUTS` (ε -, φ deg, K N/m, C N·s/m, h_min m), ``<output>_std`` (calibrated
            standard uncertainty, same unit; ± 1.96 × it is the 95 % band) and ``outside_domain``.
        """
        check_fitted(self, "ensemble_")
        check_choice("outside", outside, OUTSIDE_MODES)
        full = self.complete_query(query)
        flags = self.outside(full)
        if outside == "refuse" and flags.any():
            self._refuse(full, flags)
        mean, spread = self._mean_and_spread(groups.features(full), full)
        # A row whose Galerkin film failed has no answer (NaN): a query the model cannot represent.
        failed = ~np.isfinite(mean).all(axis=1)
        if outside == "refuse" and failed.any():
            raise InvalidParameterError(
                f"query row {int(np.flatnonzero(failed)[0])}: the Galerkin film found no equilibrium there "
                f"({int(failed.sum())} row(s)); pass outside='flag' to get them flagged with NaN outputs"
            )
        flags = flags | failed
        std = self._half_band(mean, spread) / Z95
        data: dict[str, Any] = {name: mean[:, j] for j, name in enumerate(groups.OUTPUTS)}
        data.update({f"{name}_std": std[:, j] for j, name in enumerate(groups.OUTPUTS)})
        data[OUTSIDE_DOMAIN] = flags
        return pd.DataFrame(data, index=full.index)

    def _half_band(self, mean: np.ndarray, spread: np.ndarray) -> np.ndarray:
        """The calibrated 95 % half-band of each output (its unit): a part that grows with the members' spread
        and one in units of the output's size (:func:`band_size`), :func:`~.ensemble.band_model`."""
        return self.band_scale_ * np.maximum(spread, self.spread_floor_) + self.band_offset_ * band_size(mean)

    def predict_members(self, query: Any) -> np.ndarray:
        """Each answer network's dimensional outputs, shape (members, n, 11), for a (completed) query (the
        two-stage model answers ε and φ from its position stage instead: :meth:`mean_and_spread`)."""
        check_fitted(self, "ensemble_")
        full = self.complete_query(query)
        return groups.outputs(self._learned(self._stages(groups.features(full))), full)

    # ------------------------------------------------------------------ artifacts
    def to_dict(self) -> dict[str, Any]:
        check_fitted(self, "ensemble_")
        from .. import __version__

        return {
            "format": FORMAT,
            "kind": "ensemble",
            "features": list(self.feature_names),
            "targets": list(groups.TARGETS),
            "outputs": list(groups.OUTPUTS),
            "query_columns": list(groups.QUERY_COLUMNS),
            "domain": {k: list(v) for k, v in self.domain_.items()},
            "defaults": self.defaults_,
            "band_scale": self.band_scale_.tolist(),
            "spread_floor": self.spread_floor_.tolist(),
            "band_offset": self.band_offset_.tolist(),
            "n_train": int(self.n_train_),
            "n_calibration": int(self.n_calibration_),
            "base_case": getattr(self, "base_case_", None),
            "hyperparameters": {"members": int(self.members), "params": dict(self.params or {}), "seed": self.seed},
            # The short film's settings: a model reads its features back only with the same ones.
            "short_bearing": None
            if self.position_ is None
            else {
                "position_members": len(self.position_.members_),
                "softness": short_bearing.SOFTNESS,
                "n_theta": short_bearing.N_THETA,
            },
            # The Galerkin film's settings, likewise.
            "galerkin_film": galerkin.settings(self.galerkin_cavitation_, self.galerkin_terms_)
            if self.galerkin_
            else None,
            "film_failed": int(self.film_failed_),
            "hydrobearing_version": __version__,
        }

    def save(self, directory: str | os.PathLike, extra: Mapping[str, Any] | None = None) -> Path:
        """Write ``surrogate.json`` (with ``extra`` under ``"record"``) and ``ensemble/``; return the path."""
        check_fitted(self, "ensemble_")
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        self.ensemble_.save(directory / "ensemble")
        if self.position_ is not None:
            self.position_.save(directory / "position")
        meta = self.to_dict()
        if extra:
            meta["record"] = dict(extra)
        _io.write_json(directory / META, meta)
        return directory

    @classmethod
    def load(cls, directory: str | os.PathLike) -> GeneralSurrogate:
        """Read a surrogate written by :meth:`save`; anything inconsistent raises ArtifactError."""
        directory = Path(directory)
        meta = _io.read_json(directory / META, FORMAT)
        try:
            film = meta.get("short_bearing")
            two_stage = film is not None
            if two_stage and (film["softness"], film["n_theta"]) != (short_bearing.SOFTNESS, short_bearing.N_THETA):
                raise ArtifactError(f"{directory / META} was written with other short-bearing settings")
            gf = meta.get("galerkin_film")
            cavitation = None if gf is None else dict(gf).get("cavitation")
            terms = 1 if gf is None else dict(gf).get("terms", 1)  # one-term artifacts do not record it
            if gf is not None and dict(gf) != galerkin.settings(cavitation, terms):
                raise ArtifactError(f"{directory / META} was written with other Galerkin film settings")
            if gf is not None and two_stage:
                raise ArtifactError(f"{directory / META} names both the short film and the Galerkin film")
            extra = short_bearing.FEATURES if two_stage else galerkin.FEATURES if gf is not None else ()
            features = (*groups.FEATURES, *extra)
            if (
                list(meta["features"]) != list(features)
                or list(meta["targets"]) != list(groups.TARGETS)
                or list(meta["outputs"]) != list(groups.OUTPUTS)
            ):
                raise ArtifactError(f"{directory / META} was written for other features, targets or outputs")
            hyper = meta["hyperparameters"]
            model = cls(
                int(hyper["members"]),
                dict(hyper["params"]),
                int(hyper["seed"]),
                short_bearing=two_stage,
                galerkin_film=gf is not None,
                galerkin_terms=terms,
            )
            domain = model._check_domain(meta["domain"])
            defaults = {n: float(meta["defaults"][n]) for n in groups.QUERY_COLUMNS}
            scale = np.asarray(meta["band_scale"], dtype=float)
            floor = np.asarray(meta["spread_floor"], dtype=float)
            # Artifacts calibrated before the band had its offset scaled the spread alone.
            offset = np.asarray(meta.get("band_offset", np.zeros(len(groups.OUTPUTS))), dtype=float)
        except (KeyError, TypeError, ValueError, InvalidParameterError) as exc:
            raise ArtifactError(f"{directory / META} is malformed: {exc}") from None
        if scale.shape != (len(groups.OUTPUTS),) or floor.shape != scale.shape or offset.shape != scale.shape:
            raise ArtifactError(
                f"{directory / META}: band_scale, spread_floor and band_offset need {len(groups.OUTPUTS)} values"
            )
        if not (np.all(np.isfinite(scale) & (scale >= 0)) and np.all(np.isfinite(offset) & (offset >= 0))):
            raise ArtifactError(f"{directory / META}: band_scale and band_offset must be finite and >= 0")
        ensemble = EnsembleRegressor.load(directory / "ensemble")
        if (ensemble.n_features_in_, ensemble.n_outputs_) != (len(features), len(groups.TARGETS)):
            raise ArtifactError(f"ensemble in {directory} has the wrong shape for the groups")
        model.position_ = None
        model.galerkin_ = gf is not None
        model.galerkin_cavitation_ = cavitation
        model.galerkin_terms_ = terms
        if two_stage:
            position = EnsembleRegressor.load(directory / "position")
            if (position.n_features_in_, position.n_outputs_) != (len(groups.FEATURES), 2):
                raise ArtifactError(f"position ensemble in {directory} has the wrong shape for the groups")
            model.position_ = position
            model.position_members = len(position.members_)
        model.ensemble_ = ensemble
        model.domain_ = domain
        model.defaults_ = defaults
        model.band_scale_ = scale
        model.spread_floor_ = floor
        model.band_offset_ = offset
        model.n_train_ = int(meta.get("n_train", 0))
        model.film_failed_ = int(meta.get("film_failed", 0))
        model.n_calibration_ = int(meta.get("n_calibration", 0))
        model.record_ = dict(meta.get("record", {}))
        base = meta.get("base_case")  # absent in artifacts written before it was kept
        if base is not None and not isinstance(base, Mapping):
            raise ArtifactError(f"{directory / META}: base_case must be a table; got {type(base).__name__}")
        model.base_case_ = None if base is None else dict(base)
        return model


def band_size(mean: np.ndarray) -> np.ndarray:
    """Per row and output (:data:`~.groups.OUTPUTS`, shape (n, 11)), the size its error is judged against: a K or
    C term's the largest |entry| of its matrix (the accuracy goal's measure), h_min's its own |value|, and 1 for
    ε and φ (judged absolutely, - and deg)."""
    size = np.ones_like(mean)
    for names in (groups.STIFFNESS, groups.DAMPING):
        idx = [groups.OUTPUTS.index(n) for n in names]
        size[:, idx] = metrics.matrix_scale(mean[:, idx])[:, None]
    h = groups.OUTPUTS.index("min_film")
    size[:, h] = np.abs(mean[:, h])
    return size


def _with_short_bearing(X: np.ndarray, position: np.ndarray) -> np.ndarray:
    """The groups' features X (:data:`~.groups.FEATURES` order) with the short film's at ``position`` (ε, φ deg)."""
    extra = short_bearing.features(position[:, 0], position[:, 1], np.exp(X[:, 2]), X[:, 3], X[:, 4], X[:, 5])
    return np.column_stack([X, extra])

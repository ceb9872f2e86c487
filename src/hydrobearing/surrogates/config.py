"""Training configuration: TOML → :class:`TrainingConfig`, refused before any work if anything is off.

Layout (every table optional except ``[data]``; see ``training/*.toml``)::

    name = "paper-comparison"          # run and model names
    surrogates = ["nn", "pce"]         # which to train; the best is registered
    output_dir = "models/paper-comparison"

    [data]
    dataset = "data/paper-comparison"  # a directory written by `hydrobearing generate`
    inputs = ["speed", "load", "preload", "wear_depth"]
    outputs = ["eccentricity_ratio", "attitude_angle_deg", "kxx", ..., "cyy", "min_film"]
    dimensionless = true               # learn K̄, C̄, h_min/F; predictions are dimensional either way
    log_inputs = ["speed", "load"]     # scaled in log space (network; PCE expansion variables)
    # clearance = 9e-5                 # F (m), when the dataset metadata lacks it

    [split]                            # seeded: same seed, same rows
    validation = 0.1                   # fractions of the usable rows
    test = 0.2
    train_size = 4000                  # optional cap on the training rows (the rest stay unused)
    seed = 0

    [nn]                               # NeuralNetRegressor arguments, and loss_weighting
    [pce]                              # PolynomialChaosRegressor arguments

    [ensemble]                         # "ensemble" in surrogates: the general surrogate (groups + deep ensemble)
    members = 5                        # networks; [nn] gives their shared hyperparameters, unless
    network = {optimizer = "lbfgs", ...}   # ... this table does (needed beside an "nn" of its own)
    seed = 0
    workers = 2                        # processes fitting members side by side (same model for any number)
    domain = {sommerfeld = [0.03, 3.0], ...}    # trained domain in the groups (default: the rows' span)
    short_bearing = true               # two stages: position first, then the short film's K, C as features
    position_members = 3               # networks of the first stage
    galerkin_film = true               # or: learn the correction to the Galerkin film's answer
    galerkin_terms = 4                 # that film's axial terms (default 1; 2..8: Reynolds cavitation only)

    [adaptive]                         # ensemble only: rounds of samples where the members disagree most
    rounds = 2
    samples_per_round = 200
    candidates = 20000                 # LHS candidates over the dataset's box, scored by the ensemble spread
    seed = 1
    workers = 1
    members = 2                        # the models that only pick samples (all but the last): members and
    max_epochs = 40                    # epoch cap (default: the ensemble's own)
    galerkin_terms = 1                 # and base film's axial terms (default: the ensemble's own)
    criterion = "disagreement_or_error"   # or "disagreement" (default): also where the nearest solved row's
                                          # error is large
    stop_at_goal = true                # no more rounds once a round's model meets the accuracy goal on the
                                       # validation rows (default false: every round runs)

    [learning_curve]
    sizes = [100, 250, 500, 1000, 2000, 4000]   # empty: no learning curve
    max_epochs = 1000                           # network epochs cap for the curve's fits

    [tracking]
    enabled = true
    experiment = "surrogates"
    registered_model = "paper-comparison"      # empty string: do not register
    alias = "best"

Relative paths are taken from the working directory.
"""

from __future__ import annotations

import dataclasses
import inspect
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import check_bool, check_choice, check_int, check_keys, check_range
from ..errors import InvalidParameterError
from ..fileio.toml import in_file, read_toml
from .base import DEFAULT_INPUTS, DEFAULT_LOG_INPUTS, KINDS
from .scaling import DEFAULT_OUTPUTS, INPUTS


def _tuple_of_str(where: str, value: Any) -> tuple[str, ...]:
    if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
        raise InvalidParameterError(f"{where} must be a list of strings; got {value!r}")
    return tuple(value)


@dataclass(frozen=True)
class DataConfig:
    dataset: str
    inputs: tuple[str, ...] = DEFAULT_INPUTS
    outputs: tuple[str, ...] = DEFAULT_OUTPUTS
    dimensionless: bool = True
    log_inputs: tuple[str, ...] = DEFAULT_LOG_INPUTS
    clearance: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.dataset, str) or not self.dataset:
            raise InvalidParameterError(f"data.dataset must name a dataset directory; got {self.dataset!r}")
        for name in self.inputs:
            check_choice("data.inputs entry", name, INPUTS)
        check_bool("data.dimensionless", self.dimensionless)
        for name in self.log_inputs:
            if name not in self.inputs:
                raise InvalidParameterError(f"data.log_inputs must be among data.inputs; got {name!r}")
        if self.clearance is not None:
            check_range("data.clearance", self.clearance, 0.0, 1.0, unit="m", closed="neither")


@dataclass(frozen=True)
class SplitConfig:
    validation: float = 0.1
    test: float = 0.2
    train_size: int | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        check_range("split.validation", self.validation, 0.0, 1.0, closed="neither")
        check_range("split.test", self.test, 0.0, 1.0, closed="neither")
        if self.validation + self.test >= 1.0:
            raise InvalidParameterError(
                f"split.validation + split.test must be < 1; got {self.validation} + {self.test}"
            )
        if self.train_size is not None:
            check_int("split.train_size", self.train_size, 2)
        check_int("split.seed", self.seed, 0)


@dataclass(frozen=True)
class LearningCurveConfig:
    sizes: tuple[int, ...] = ()
    max_epochs: int | None = None

    def __post_init__(self) -> None:
        for s in self.sizes:
            check_int("learning_curve.sizes entry", s, 10)
        if self.max_epochs is not None:
            check_int("learning_curve.max_epochs", self.max_epochs, 1)


#: What scores an adaptive round's candidates (docs/surrogates-general.md, "Adaptive sampling").
ADAPTIVE_CRITERIA = ("disagreement", "disagreement_or_error")


@dataclass(frozen=True)
class AdaptiveConfig:
    """Adaptive sampling rounds of the general surrogate (none by default)."""

    rounds: int = 0
    samples_per_round: int = 200
    candidates: int = 20000
    seed: int = 1
    workers: int = 1
    # The models that only pick the next round's samples (all but the last): their members and epoch cap
    # (default: the ensemble's own). Their spread needs only to find where the members disagree.
    members: int | None = None
    max_epochs: int | None = None
    # ... and the axial terms of their Galerkin base film (default: the ensemble's galerkin_terms): the one-term
    # film scores the candidates at a quarter of the four-term film's cost.
    galerkin_terms: int | None = None
    # What scores a candidate (ADAPTIVE_CRITERIA): the members' disagreement there, or the larger of that
    # and the error the picking model makes at the nearest row already solved (train or validation).
    criterion: str = "disagreement"
    # Stop adding rounds once a round's model meets the accuracy goal (metrics.GOAL) on the validation rows:
    # rounds x samples_per_round is then a sample budget, spent only as far as the goal needs.
    stop_at_goal: bool = False

    def __post_init__(self) -> None:
        check_int("adaptive.rounds", self.rounds, 0, 100)
        check_bool("adaptive.stop_at_goal", self.stop_at_goal)
        check_choice("adaptive.criterion", self.criterion, ADAPTIVE_CRITERIA)
        if self.members is not None:
            check_int("adaptive.members", self.members, 2)
        if self.max_epochs is not None:
            check_int("adaptive.max_epochs", self.max_epochs, 1)
        if self.galerkin_terms is not None:
            check_int("adaptive.galerkin_terms", self.galerkin_terms, 1, 8)
        check_int("adaptive.samples_per_round", self.samples_per_round, 1)
        check_int("adaptive.candidates", self.candidates, 1)
        check_int("adaptive.seed", self.seed, 0)
        check_int("adaptive.workers", self.workers, 1)
        if self.rounds and self.candidates < self.samples_per_round:
            raise InvalidParameterError(
                f"adaptive.candidates must be >= adaptive.samples_per_round; got {self.candidates} < "
                f"{self.samples_per_round}"
            )


_ENSEMBLE_KEYS = {
    "members",
    "seed",
    "domain",
    "network",
    "workers",
    "short_bearing",
    "position_members",
    "galerkin_film",
    "galerkin_terms",
}
#: Surrogate kinds a training config can list: the array surrogates, and the general ensemble.
CONFIG_KINDS = (*KINDS, "ensemble")


@dataclass(frozen=True)
class TrackingConfig:
    enabled: bool = True
    experiment: str = "surrogates"
    registered_model: str = ""
    alias: str = "best"

    def __post_init__(self) -> None:
        check_bool("tracking.enabled", self.enabled)
        if not isinstance(self.experiment, str) or not self.experiment:
            raise InvalidParameterError(f"tracking.experiment must be a non-empty string; got {self.experiment!r}")
        if not isinstance(self.alias, str) or not self.alias or not self.alias.replace("_", "").isalnum():
            raise InvalidParameterError(f"tracking.alias must be letters, digits or _; got {self.alias!r}")


@dataclass(frozen=True)
class TrainingConfig:
    """A whole training job; build it with :func:`load_config` or :func:`config_from_dict`."""

    data: DataConfig
    name: str = "surrogates"
    surrogates: tuple[str, ...] = ("nn", "pce")
    output_dir: str = "models"
    split: SplitConfig = field(default_factory=SplitConfig)
    nn: Mapping[str, Any] = field(default_factory=dict)
    pce: Mapping[str, Any] = field(default_factory=dict)
    learning_curve: LearningCurveConfig = field(default_factory=LearningCurveConfig)
    tracking: TrackingConfig = field(default_factory=TrackingConfig)
    ensemble: Mapping[str, Any] = field(default_factory=dict)
    adaptive: AdaptiveConfig = field(default_factory=AdaptiveConfig)

    def __post_init__(self) -> None:
        if not self.surrogates:
            raise InvalidParameterError("surrogates must list at least one of 'nn', 'pce', 'ensemble'; got []")
        for kind in self.surrogates:
            check_choice("surrogates entry", kind, CONFIG_KINDS)
        check_keys("[ensemble]", self.ensemble, _ENSEMBLE_KEYS)
        if "members" in self.ensemble:
            check_int("ensemble.members", self.ensemble["members"], 2)
        if "seed" in self.ensemble:
            check_int("ensemble.seed", self.ensemble["seed"], 0)
        if "workers" in self.ensemble:
            check_int("ensemble.workers", self.ensemble["workers"], 1)
        if "short_bearing" in self.ensemble:
            check_bool("ensemble.short_bearing", self.ensemble["short_bearing"])
        if "position_members" in self.ensemble:
            check_int("ensemble.position_members", self.ensemble["position_members"], 2)
        if "galerkin_film" in self.ensemble:
            check_bool("ensemble.galerkin_film", self.ensemble["galerkin_film"])
        if "galerkin_terms" in self.ensemble:
            check_int("ensemble.galerkin_terms", self.ensemble["galerkin_terms"], 1, 8)
            if not self.ensemble.get("galerkin_film"):
                raise InvalidParameterError("ensemble.galerkin_terms needs ensemble.galerkin_film = true")
        if self.adaptive.galerkin_terms is not None and not self.ensemble.get("galerkin_film"):
            raise InvalidParameterError("adaptive.galerkin_terms needs ensemble.galerkin_film = true")
        if self.ensemble.get("galerkin_film") and self.ensemble.get("short_bearing"):
            raise InvalidParameterError(
                "ensemble.short_bearing and ensemble.galerkin_film are two forms of the model: set one"
            )
        if "network" in self.ensemble and not isinstance(self.ensemble["network"], Mapping):
            raise InvalidParameterError(f"ensemble.network must be a table; got {self.ensemble['network']!r}")
        if self.adaptive.rounds and "ensemble" not in self.surrogates:
            raise InvalidParameterError(
                "[adaptive] rounds need 'ensemble' in surrogates (its spread picks the samples)"
            )
        if len(set(self.surrogates)) != len(self.surrogates):
            raise InvalidParameterError(f"surrogates must not repeat; got {list(self.surrogates)}")
        if not isinstance(self.name, str) or not self.name:
            raise InvalidParameterError(f"name must be a non-empty string; got {self.name!r}")
        # Hyperparameters are checked against the regressors' signatures now, not after loading data.
        from .nn import NeuralNetRegressor
        from .pce import PolynomialChaosRegressor

        for table, cls in (("nn", NeuralNetRegressor), ("pce", PolynomialChaosRegressor)):
            allowed = set(inspect.signature(cls).parameters) - {"log_features"}
            if table == "nn":
                allowed.add("loss_weighting")
            check_keys(f"[{table}]", getattr(self, table), allowed)
            params = {k: v for k, v in getattr(self, table).items() if k != "loss_weighting"}
            if "loss_weighting" in getattr(self, table):
                check_choice("nn.loss_weighting", self.nn["loss_weighting"], ("none", "dimensional"))
            try:
                cls(**params)._validate_params()
            except TypeError as exc:
                raise InvalidParameterError(f"[{table}]: {exc}") from None
        if "network" in self.ensemble:
            network = dict(self.ensemble["network"])
            check_keys(
                "[ensemble.network]",
                network,
                set(inspect.signature(NeuralNetRegressor).parameters) - {"log_features", "seed"},
            )
            try:
                NeuralNetRegressor(**network)._validate_params()
            except TypeError as exc:
                raise InvalidParameterError(f"[ensemble.network]: {exc}") from None

    @property
    def ensemble_network(self) -> dict[str, Any]:
        """The ensemble members' NeuralNetRegressor arguments: ``[ensemble] network``, else ``[nn]`` (less its
        ``loss_weighting``, which is the ``nn`` surrogate's)."""
        if "network" in self.ensemble:
            return dict(self.ensemble["network"])
        return {k: v for k, v in self.nn.items() if k != "loss_weighting"}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (what is logged and stored next to the models)."""

        def plain(value: Any) -> Any:
            if isinstance(value, tuple):
                return [plain(v) for v in value]
            if isinstance(value, Mapping):
                return {k: plain(v) for k, v in value.items()}
            return value

        return plain(dataclasses.asdict(self))


_TOP_KEYS = {f.name for f in dataclasses.fields(TrainingConfig)}


def _sub(cls: type, where: str, table: Any) -> Any:
    if not isinstance(table, Mapping):
        raise InvalidParameterError(f"[{where}] must be a table; got {table!r}")
    check_keys(f"[{where}]", table, {f.name for f in dataclasses.fields(cls)})
    values = dict(table)
    for f in dataclasses.fields(cls):
        if f.name in values and isinstance(values[f.name], list):
            values[f.name] = tuple(values[f.name])
    return cls(**values)


def config_from_dict(data: Mapping[str, Any]) -> TrainingConfig:
    """Build a :class:`TrainingConfig` from a parsed TOML mapping; unknown keys are refused."""
    check_keys("training config", data, _TOP_KEYS)
    if "data" not in data:
        raise InvalidParameterError("training config needs a [data] table with the dataset directory")
    values: dict[str, Any] = {}
    data_table = dict(data["data"]) if isinstance(data["data"], Mapping) else data["data"]
    if isinstance(data_table, dict):
        for key in ("inputs", "outputs", "log_inputs"):
            if key in data_table:
                data_table[key] = _tuple_of_str(f"data.{key}", data_table[key])
    values["data"] = _sub(DataConfig, "data", data_table)
    values["split"] = _sub(SplitConfig, "split", data.get("split", {}))
    values["learning_curve"] = _sub(LearningCurveConfig, "learning_curve", data.get("learning_curve", {}))
    values["tracking"] = _sub(TrackingConfig, "tracking", data.get("tracking", {}))
    values["adaptive"] = _sub(AdaptiveConfig, "adaptive", data.get("adaptive", {}))
    for table in ("nn", "pce", "ensemble"):
        if not isinstance(data.get(table, {}), Mapping):
            raise InvalidParameterError(f"[{table}] must be a table; got {data[table]!r}")
        values[table] = dict(data.get(table, {}))
    if "surrogates" in data:
        values["surrogates"] = _tuple_of_str("surrogates", data["surrogates"])
    for key in ("name", "output_dir"):
        if key in data:
            if not isinstance(data[key], str):
                raise InvalidParameterError(f"{key} must be a string; got {data[key]!r}")
            values[key] = data[key]
    return TrainingConfig(**values)


def load_config(path: str | os.PathLike) -> TrainingConfig:
    """Read a TOML training configuration."""
    path = Path(path)
    with in_file(path):
        return config_from_dict(read_toml(path, "training config"))


def split_indices(n: int, split: SplitConfig) -> dict[str, np.ndarray]:
    """Seeded train / validation / test positions of ``n`` rows (validation and test first, then train)."""
    order = np.random.default_rng(split.seed).permutation(n)
    n_test = max(1, round(split.test * n))
    n_val = max(1, round(split.validation * n))
    if n - n_test - n_val < 2:
        raise InvalidParameterError(
            f"{n} usable rows leave fewer than 2 training rows after the validation and test splits"
        )
    test, val, train = order[:n_test], order[n_test : n_test + n_val], order[n_test + n_val :]
    if split.train_size is not None:
        if split.train_size > len(train):
            raise InvalidParameterError(
                f"split.train_size is {split.train_size} but only {len(train)} rows remain for training"
            )
        train = train[: split.train_size]
    return {"train": np.sort(train), "validation": np.sort(val), "test": np.sort(test)}

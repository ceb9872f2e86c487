"""The ``[rotor]`` table of a UQ spec: which rotor the sampled bearings go into, and at what running speed.

::

    [rotor]
    file = "../src/hydrobearing/examples/rig-rotor.toml"   # rotor file, relative to the UQ spec
    running_speed = 261.8        # rad/s: min log decrement here; API 684 margin around it
    evaluator = "surrogate"      # surrogate (default with a surrogate [evaluator]) | solver
    n_samples = 1024             # the first samples of the study that go through the rotor (default: all)
    independent = ["clearance"]  # inputs drawn for each bearing on its own (default: none)

Every hydrodynamic bearing of the rotor takes the sample's values of the uncertain inputs and the load of
its case, or the rotor's weight share; ``speed`` and ``load`` are set by the rotor, so they cannot be
uncertain parameters of a rotor study. By default every bearing shares the sample's values (one draw per
machine: one oil temperature, one batch of shells). An input named in ``independent`` is drawn for each
bearing on its own — a clearance or preload machined separately per bearing: bearing 0 takes the sample's
value, bearing k ≥ 1 the value of the same input in a random permutation of the study's samples (seeded
from ``seed``), so each bearing keeps the input's sampled distribution and the bearings are independent
of one another (exactly for Monte Carlo samples; for Sobol' or LHS designs the pairing across bearings is
random, the marginals stay the design's).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._checks import check_choice, check_int, check_keys, check_positive, check_range
from ..errors import InvalidParameterError

ROTOR_KEYS = ("file", "running_speed", "evaluator", "n_samples", "independent")
ROTOR_EVALUATORS = ("surrogate", "solver")
#: Inputs the rotor sets itself (the analysis speeds, the weight share or the case's load).
ROTOR_SET_INPUTS = ("speed", "load")


@dataclass(frozen=True)
class RotorStudySpec:
    """A validated ``[rotor]`` table: rotor file (resolved), running speed rad/s, bearing evaluator, samples."""

    file: Path
    running_speed: float
    evaluator: str | None = None
    n_samples: int | None = None
    independent: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if isinstance(self.running_speed, bool) or not isinstance(self.running_speed, (int, float)):
            raise InvalidParameterError(
                f"rotor.running_speed must be a finite number (rad/s); got {self.running_speed!r}"
            )
        check_positive("rotor.running_speed", self.running_speed, unit="rad/s")
        if self.evaluator is not None:
            check_choice("rotor.evaluator", self.evaluator, ROTOR_EVALUATORS)
        if self.n_samples is not None:
            check_int("rotor.n_samples", self.n_samples, 2)
        if isinstance(self.independent, str) or not all(isinstance(n, str) for n in self.independent):
            raise InvalidParameterError(
                f"rotor.independent must be a list of parameter names; got {self.independent!r}"
            )
        object.__setattr__(self, "independent", tuple(self.independent))

    def rotor(self) -> Any:
        """The rotor file as a :class:`~hydrobearing.rotor.RotorSpec`, with this running speed."""
        import dataclasses

        from ..rotor import load_rotor

        spec = load_rotor(self.file)
        speeds = spec.analysis.speeds
        check_range("rotor.running_speed", self.running_speed, float(speeds[0]), float(speeds[-1]), unit="rad/s")
        analysis = dataclasses.replace(spec.analysis, running_speed=float(self.running_speed))
        return dataclasses.replace(spec, analysis=analysis)


def rotor_study_from_table(table: Any, base_dir: str | Path | None) -> RotorStudySpec:
    """Validate the ``[rotor]`` table; the rotor file is read now so a bad file is refused before any work."""
    if not isinstance(table, Mapping):
        raise InvalidParameterError(f"[rotor] must be a table; got {type(table).__name__}")
    check_keys("[rotor]", table, ROTOR_KEYS)
    for key in ("file", "running_speed"):
        if key not in table:
            raise InvalidParameterError(f"rotor.{key} is required")
    if not isinstance(table["file"], str) or not table["file"].strip():
        raise InvalidParameterError(f"rotor.file must be a path to a rotor TOML file; got {table['file']!r}")
    path = Path(table["file"])
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    if not path.is_file():
        raise InvalidParameterError(f"rotor.file must be an existing rotor file; got {str(path)!r}")
    study = RotorStudySpec(
        file=path,
        running_speed=table["running_speed"],
        evaluator=table.get("evaluator"),
        n_samples=table.get("n_samples"),
        independent=table.get("independent", ()),
    )
    study.rotor()
    return study

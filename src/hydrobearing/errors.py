"""Exceptions raised by hydrobearing.

Every error the package raises on purpose derives from :class:`HydrobearingError`, and also from the
builtin a caller would naturally catch (``ValueError`` for bad input), so both ``except
HydrobearingError`` and ``except ValueError`` work.
"""

from __future__ import annotations


class HydrobearingError(Exception):
    """Base class of every error raised on purpose by hydrobearing."""


class InvalidParameterError(HydrobearingError, ValueError):
    """A parameter is out of its valid range, of the wrong kind, or not finite."""


class ContactError(HydrobearingError, ValueError):
    """The rotor touches or crosses the stator: the film thickness is <= 0 somewhere."""


class LoadCapacityError(HydrobearingError, ValueError):
    """The film cannot carry the requested load at this speed (no equilibrium inside the film)."""


class ConvergenceError(HydrobearingError, RuntimeError):
    """An iteration that must converge for the result to mean anything did not."""


class NotFittedError(HydrobearingError, ValueError, AttributeError):
    """A surrogate was used before ``fit`` (or ``load``)."""


class ArtifactError(HydrobearingError, ValueError):
    """A stored artifact (dataset, model) is corrupt, incomplete or does not match what was asked."""


class DatasetError(HydrobearingError, ValueError):
    """A dataset directory cannot be used as asked (different spec, locked, missing)."""


class TrackingError(HydrobearingError, RuntimeError):
    """The experiment-tracking store (MLflow) cannot be used: unreachable, or it refuses a name."""


class StudyError(HydrobearingError, RuntimeError):
    """A study produced no result at all (every sample failed): its statistics would be empty."""

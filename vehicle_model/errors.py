"""The project's exception hierarchy.

Every error a user can cause derives from :class:`FtlError`, so the CLI can
turn it into a one-line message and a non-zero exit instead of a traceback.
It lives in ``vehicle_model`` because that package sits at the bottom of the
import graph; ``followers`` and ``eval`` re-export it.
"""

from __future__ import annotations


class FtlError(Exception):
    """Base class of every error raised on purpose by follow-the-leader."""


class ConfigError(FtlError, ValueError):
    """A parameter, scenario file or option has a bad key or value."""


class CommandError(FtlError, ValueError):
    """A command handed to the world is out of range or not finite."""


class FollowerError(FtlError, RuntimeError):
    """A follower broke its contract (for example it returned NaN)."""


class FollowerCheckError(FtlError, AssertionError):
    """``check_follower`` found a follower that does not conform."""


class ObservationError(FtlError, TypeError):
    """A follower was handed something that is not an observation of its declared sensors."""


class DataFileError(FtlError, ValueError):
    """A data file (drive log, trajectory, network, manifest) is missing, corrupt or of another kind."""


class TrainingError(FtlError, RuntimeError):
    """Training cannot go on (for example the loss diverged)."""


class ExportError(FtlError, RuntimeError):
    """An exported model does not reproduce the original within tolerance."""


class SchedulerError(FtlError, ConnectionError):
    """A compute cluster (the Dask scheduler) cannot be reached or used."""


class LinkError(FtlError, ConnectionError):
    """A link to the car (serial port, camera, control session) cannot be opened or answers garbage."""


class MissingExtraError(FtlError, ImportError):
    """A library of an optional extra (``pip install 'follow-the-leader[EXTRA]'``) is not installed."""

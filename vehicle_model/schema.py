"""The one schema layer of the project's YAML files (scenarios, sweep specs, the car's calibration).

Every reader checks its document with these few rules, so every message has
one shape: the file, the key path, the value, and what is allowed, e.g.
``my.yaml: walk.legs[0].speed must be > 0, got -1.2``.  A ``where`` argument
is that prefix (``"my.yaml: walk.legs[0].speed"``).
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any, Collection

import yaml

from vehicle_model.errors import ConfigError

#: Names of scenarios and sweeps: lower-case letters, digits and '-'.
NAME_PATTERN = re.compile(r"^[a-z0-9][a-z0-9-]*$")


#: libyaml's safe loader where PyYAML was built with it (7x faster on a suite's walks), else the pure one.
SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def parse_yaml(text: str) -> Any:
    """``yaml.safe_load`` through :data:`SAFE_LOADER` (the same documents, the same errors' type)."""
    return yaml.load(text, Loader=SAFE_LOADER)  # noqa: S506 - a safe loader


def read_yaml(path: str | Path, what: str) -> Any:
    """The parsed content of a YAML file.

    Parameters
    ----------
    path
        The file.
    what
        Its role, named in the message (``"scenario file"``, ``"sweep spec"``).

    Raises
    ------
    ConfigError
        For a missing file or malformed YAML, naming the file.
    """
    try:
        return parse_yaml(Path(path).read_text())
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such {what}") from None
    except OSError as err:
        raise ConfigError(f"{path}: cannot read the {what} ({err.strerror})") from None
    except yaml.YAMLError as err:
        raise ConfigError(f"{path}: not valid YAML ({err})") from None


def mapping(value: Any, where: str, *, required: Collection[str] = (),
            optional: Collection[str] = ()) -> dict[str, Any]:
    """Check that ``value`` is a mapping with exactly the allowed keys and every required one.

    Raises
    ------
    ConfigError
        Naming the first unknown key (with the allowed ones) or the first missing key.
    """
    if not isinstance(value, dict):
        raise ConfigError(f"{where}: expected a mapping, got {value!r}")
    allowed = set(required) | set(optional)
    unknown = sorted(set(value) - allowed, key=str)
    if unknown:
        raise ConfigError(f"{where}: unknown key {unknown[0]!r} (allowed: {', '.join(sorted(allowed))})")
    missing = sorted(set(required) - set(value))
    if missing:
        raise ConfigError(f"{where}: missing required key {missing[0]!r}")
    return value


def number(value: Any, where: str, *, positive: bool = False, non_negative: bool = False,
           low: float | None = None, high: float | None = None) -> float:
    """A finite number (not a bool), optionally > 0, >= 0 or within ``[low, high]``.

    Raises
    ------
    ConfigError
        ``"<where> must be ..., got <value>"``.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{where} must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise ConfigError(f"{where} must be > 0, got {value!r}")
    if non_negative and value < 0:
        raise ConfigError(f"{where} must be >= 0, got {value!r}")
    if (low is not None and value < low) or (high is not None and value > high):
        raise ConfigError(f"{where} must be in [{low:g}, {high:g}], got {value!r}")
    return float(value)


def integer(value: Any, where: str, *, minimum: int | None = None) -> int:
    """An integer (not a bool), optionally >= ``minimum``.

    Raises
    ------
    ConfigError
        ``"<where> must be an integer ..., got <value>"``.
    """
    if isinstance(value, bool) or not isinstance(value, int) or (minimum is not None and value < minimum):
        bound = "" if minimum is None else f" >= {minimum}"
        raise ConfigError(f"{where} must be an integer{bound}, got {value!r}")
    return value


def name(value: Any, where: str) -> str:
    """A name by :data:`NAME_PATTERN`.

    Raises
    ------
    ConfigError
        ``"<where> must be lower-case letters, digits and '-', got <value>"``.
    """
    if not isinstance(value, str) or not NAME_PATTERN.match(value):
        raise ConfigError(f"{where} must be lower-case letters, digits and '-', got {value!r}")
    return value


def point(value: Any, where: str) -> tuple[float, float]:
    """A pair ``[x, y]`` of finite numbers, m.

    Raises
    ------
    ConfigError
        ``"<where> must be a pair [x, y] in m, got <value>"``.
    """
    if not (isinstance(value, (list, tuple)) and len(value) == 2):
        raise ConfigError(f"{where} must be a pair [x, y] in m, got {value!r}")
    return number(value[0], f"{where}[0]"), number(value[1], f"{where}[1]")


def non_empty_list(value: Any, where: str, what: str) -> list[Any]:
    """A non-empty list.

    Raises
    ------
    ConfigError
        ``"<where> must be a non-empty list of <what>"``.
    """
    if not isinstance(value, list) or not value:
        raise ConfigError(f"{where} must be a non-empty list of {what}")
    return value

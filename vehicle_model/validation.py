"""Field checks shared by the frozen parameter dataclasses.

Each helper raises :class:`~vehicle_model.errors.ConfigError` naming the
dataclass, the field and the offending value.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Iterable, Mapping, TypeVar

from vehicle_model.errors import ConfigError

T = TypeVar("T")


def _where(obj: object, name: str) -> str:
    return f"{type(obj).__name__}.{name}"


def require_finite(obj: object, *names: str) -> None:
    """Every named field is a finite real number."""
    for name in names:
        value = getattr(obj, name)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{_where(obj, name)} must be a number, got {value!r}")
        if not math.isfinite(value):
            raise ConfigError(f"{_where(obj, name)} must be finite, got {value!r}")


def require_positive(obj: object, *names: str) -> None:
    """Every named field is a finite number strictly above zero."""
    require_finite(obj, *names)
    for name in names:
        value = getattr(obj, name)
        if value <= 0:
            raise ConfigError(f"{_where(obj, name)} must be > 0, got {value!r}")


def require_non_negative(obj: object, *names: str) -> None:
    """Every named field is a finite number at or above zero."""
    require_finite(obj, *names)
    for name in names:
        value = getattr(obj, name)
        if value < 0:
            raise ConfigError(f"{_where(obj, name)} must be >= 0, got {value!r}")


def require_in_range(obj: object, name: str, low: float, high: float) -> None:
    """The named field lies in the closed interval ``[low, high]``."""
    require_finite(obj, name)
    value = getattr(obj, name)
    if not low <= value <= high:
        raise ConfigError(f"{_where(obj, name)} must be in [{low}, {high}], got {value!r}")


def require_choice(obj: object, name: str, choices: Iterable[str]) -> None:
    """The named field is one of ``choices``."""
    choices = tuple(choices)
    value = getattr(obj, name)
    if value not in choices:
        raise ConfigError(f"{_where(obj, name)} must be one of {list(choices)}, got {value!r}")


def replace_strict(obj: T, overrides: Mapping[str, Any], where: str) -> T:
    """``dataclasses.replace`` that rejects unknown keys by name and descends into nested dataclasses.

    A mapping given for a field whose current value is itself a dataclass
    replaces fields of that value (recursively), so a YAML section such as
    ``tracker: {gate_sigma: 4}`` changes one field of the nested parameters.

    Parameters
    ----------
    obj
        A dataclass instance.
    overrides
        Field names and new values.
    where
        Where the overrides came from (a file name and section), used in
        error messages.
    """
    if not isinstance(overrides, Mapping):
        raise ConfigError(f"{where}: expected a mapping of field names, got {overrides!r}")
    known = {f.name for f in dataclasses.fields(obj) if f.init}  # type: ignore[arg-type]
    unknown = sorted(set(overrides) - known)
    if unknown:
        raise ConfigError(
            f"{where}: unknown key {unknown[0]!r} (known keys: {', '.join(sorted(known))})"
        )
    values = dict(overrides)
    for name, value in overrides.items():
        current = getattr(obj, name)
        if isinstance(value, Mapping) and dataclasses.is_dataclass(current) and not isinstance(current, type):
            values[name] = replace_strict(current, value, f"{where}.{name}")
    try:
        return dataclasses.replace(obj, **values)  # type: ignore[type-var]
    except ConfigError as err:
        raise ConfigError(f"{where}: {err}") from None

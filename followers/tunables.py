"""Tunables: the search range and scale of every gain and threshold a follower exposes to tuning.

A settings dataclass declares its own next to its fields::

    TUNABLES: ClassVar[dict[str, Tunable]] = {"kp_rc_per_m": Tunable(5.0, 80.0, log=True)}

with dotted names for fields of nested settings (``"tracker.gate_chi2"``).
:func:`tunables` merges the declarations along the class hierarchy (a
subclass may narrow or add), so a plugin's settings are tuned the same way
as the built-ins'.  The privileged experts declare none: they are not tuned.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from vehicle_model.errors import ConfigError


@dataclass(frozen=True)
class Tunable:
    """A search range ``[low, high]`` on a linear or log scale, real or integer."""

    low: float
    high: float
    log: bool = False
    integer: bool = False

    def __post_init__(self) -> None:
        if not self.low < self.high or (self.log and self.low <= 0):
            raise ConfigError(f"Tunable range must have low < high (and low > 0 on a log scale), "
                              f"got [{self.low}, {self.high}]")


def tunables(settings_type: type) -> dict[str, Tunable]:
    """Every tunable a settings class declares or inherits (dotted field name -> range).

    Raises
    ------
    ConfigError
        For a declared name that is not a field of the settings (or of the nested settings it names).
    """
    out: dict[str, Tunable] = {}
    for klass in reversed(settings_type.__mro__):
        out.update(klass.__dict__.get("TUNABLES", {}))
    defaults = settings_type()
    for name in out:
        value = defaults
        for part in name.split("."):
            if not (dataclasses.is_dataclass(value) and part in {f.name for f in dataclasses.fields(value)}):
                raise ConfigError(f"{settings_type.__name__}.TUNABLES names {name!r}, which is not a field")
            value = getattr(value, part)
    return out


def nested_params(flat: dict[str, Any]) -> dict[str, Any]:
    """``{"problem.w_view": 2.0}`` -> ``{"problem": {"w_view": 2.0}}`` (the form sweep ``params`` take)."""
    out: dict[str, Any] = {}
    for name, value in flat.items():
        *path, leaf = name.split(".")
        here = out
        for part in path:
            here = here.setdefault(part, {})
        here[leaf] = value
    return out


def default_values(settings_type: type, names: list[str]) -> dict[str, Any]:
    """The default of each dotted field of ``settings_type``."""
    out = {}
    for name in names:
        value: Any = settings_type()
        for part in name.split("."):
            value = getattr(value, part)
        out[name] = value
    return out

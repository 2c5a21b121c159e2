"""Registry of followers by versioned string id (Gymnasium's ``register``/``make``).

Entries hold ``"module:Class"`` strings, so listing followers imports none
of them: torch and casadi load only when a follower that needs them is made.
Changing a follower's tuned defaults means registering a new version.
"""

from __future__ import annotations

import importlib
import inspect
import re
from dataclasses import dataclass, field
from typing import Any, Mapping

from vehicle_model.errors import ConfigError

ID_PATTERN = re.compile(r"^[a-z][a-z0-9-]*-v\d+$")


@dataclass(frozen=True)
class FollowerSpec:
    """One registered follower.

    Attributes
    ----------
    id
        Versioned id, ``name-vN``.
    entry_point
        ``"package.module:ClassName"``.
    description
        One line for ``ftl list``.
    kwargs
        Constructor arguments this version fixes.
    """

    id: str
    entry_point: str
    description: str
    kwargs: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not ID_PATTERN.match(self.id):
            raise ConfigError(f"follower id {self.id!r} must look like 'name-v1'")
        if ":" not in self.entry_point:
            raise ConfigError(f"entry point {self.entry_point!r} of {self.id} must be 'module:Class'")

    def load(self) -> type:
        """Import and return the follower class."""
        module_name, _, attr = self.entry_point.partition(":")
        return getattr(importlib.import_module(module_name), attr)


_REGISTRY: dict[str, FollowerSpec] = {}


def register(spec: FollowerSpec) -> None:
    """Add a follower; an id can be registered once."""
    if spec.id in _REGISTRY:
        raise ConfigError(f"follower {spec.id!r} is already registered")
    _REGISTRY[spec.id] = spec


def registered() -> list[FollowerSpec]:
    """Every registered follower, sorted by id."""
    return [_REGISTRY[k] for k in sorted(_REGISTRY)]


def spec(follower_id: str) -> FollowerSpec:
    """The registry entry of ``follower_id``."""
    try:
        return _REGISTRY[follower_id]
    except KeyError:
        raise ConfigError(f"unknown follower {follower_id!r} "
                          f"(registered: {', '.join(sorted(_REGISTRY))})") from None


def make(follower_id: str, **overrides: Any):
    """Build the follower registered as ``follower_id``.

    Parameters
    ----------
    follower_id
        Versioned id, e.g. ``"expert-v1"``.
    **overrides
        Constructor arguments replacing the registered ones.

    Raises
    ------
    ConfigError
        For an unknown id or an argument the follower does not take.
    """
    entry = spec(follower_id)
    cls = entry.load()
    accepted = _accepted_arguments(cls)
    unknown = sorted(set(overrides) - accepted)
    if unknown:
        raise ConfigError(f"{follower_id}: unknown parameter {unknown[0]!r} "
                          f"(accepted: {', '.join(sorted(accepted))})")
    follower = cls(**{**entry.kwargs, **overrides})
    follower.id = follower_id
    return follower


def parameters(follower_id: str) -> set[str]:
    """Constructor parameters the follower registered as ``follower_id`` accepts (imports its module)."""
    return _accepted_arguments(spec(follower_id).load())


def _accepted_arguments(cls: type) -> set[str]:
    names: set[str] = set()
    for klass in cls.__mro__:
        init = klass.__dict__.get("__init__")
        if init is None:
            continue
        params = inspect.signature(init).parameters.values()
        names |= {p.name for p in params if p.name != "self" and p.kind is not p.VAR_KEYWORD
                  and p.kind is not p.VAR_POSITIONAL}
        if not any(p.kind is p.VAR_KEYWORD for p in params):
            break
    return names


for _builtin in (
    FollowerSpec("expert-v1", "followers.expert:ExpertFollower",
                 "privileged human-like RC driver that records demonstrations (reads the true state)"),
    FollowerSpec("pursuit-kf-v1", "followers.pursuit:PursuitFollower",
                 "Kalman-tracked pure pursuit along the pedestrian's path, LQR distance keeping"),
    FollowerSpec("pid-gap-v1", "followers.pid_gap:PidGapFollower",
                 "PID distance keeper (1 m gap) with proportional bearing steering (Baarath et al. 2017)",
                 {"target_gap_m": 1.0}),
    FollowerSpec("l-psi-v1", "followers.l_psi:LPsiFollower",
                 "separation-bearing formation control (Desai et al. 2001; Das et al. 2002) on a car"),
    FollowerSpec("klancar-v1", "followers.klancar:KlancarFollower",
                 "reference on a fitted leader path + Kanayama tracking law (Klancar et al. 2009)"),
    FollowerSpec("mpc-v1", "followers.mpc:MpcFollower",
                 "casadi MPC on the simulator's kinematic bicycle, 2 s horizon, tracker forecast"),
    FollowerSpec("dnn-hierarchy-v1", "followers.dnn.follower:DnnHierarchyFollower",
                 "the paper's hierarchy: MCN gate + CNN-LSTM RN on stereo frames, sweep search (shipped compact weights)"),
):
    register(_builtin)

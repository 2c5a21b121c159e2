"""Registry of followers by versioned string id (Gymnasium's ``register``/``make``).

Entries hold ``"module:Class"`` strings, so listing followers imports none
of them: torch and casadi load only when a follower that needs them is made.
Changing a follower's tuned defaults means registering a new version.

Plugins: a package registers its own followers, without editing this
repository, through the ``ftl.followers`` entry-point group; each entry's
name is the follower's id and its value the ``module:Class`` to build::

    [project.entry-points."ftl.followers"]
    my-follower-v1 = "my_package.follower:MyFollower"

``ftl list``, ``ftl run`` and sweeps then find ``my-follower-v1``.  A class
can also be named directly, unregistered, as ``"my_package.follower:MyFollower"``
wherever an id is accepted.
"""

from __future__ import annotations

import difflib
import importlib
import importlib.metadata
import logging
import re
from dataclasses import dataclass, field
from typing import Any, Mapping

from followers.contract import BaseFollower, Follower, FollowerSettings, resolve_settings
from vehicle_model.errors import ConfigError
from vehicle_model.params import ActuatorParams

ID_PATTERN = re.compile(r"^[a-z][a-z0-9-]*-v\d+$")
ENTRY_POINT_GROUP = "ftl.followers"
#: Constructor keywords that are the car's calibration, not tunables (never part of the settings).
CALIBRATION_KEYWORDS = frozenset({"vehicle", "actuators", "camera", "sensor_model"})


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
        Settings this version fixes (fields of the class's ``settings_type``).
    source
        ``"built-in"``, or the distribution of a plugin.
    """

    id: str
    entry_point: str
    description: str
    kwargs: Mapping[str, Any] = field(default_factory=dict)
    source: str = "built-in"

    def __post_init__(self) -> None:
        if not ID_PATTERN.match(self.id):
            raise ConfigError(f"follower id {self.id!r} must look like 'name-v1'")
        if ":" not in self.entry_point:
            raise ConfigError(f"entry point {self.entry_point!r} of {self.id} must be 'module:Class'")

    def load(self) -> type:
        """Import and return the follower class.

        Raises
        ------
        ConfigError
            If the module or the class cannot be found.
        """
        module_name, _, attr = self.entry_point.partition(":")
        try:
            return getattr(importlib.import_module(module_name), attr)
        except (ImportError, AttributeError) as err:
            raise ConfigError(f"{self.id}: cannot load {self.entry_point!r} ({err})") from None


LOG = logging.getLogger(__name__)
_REGISTRY: dict[str, FollowerSpec] = {}
_plugins_loaded = False


def register(spec: FollowerSpec) -> None:
    """Add a follower; an id can be registered once."""
    if spec.id in _REGISTRY:
        raise ConfigError(f"follower {spec.id!r} is already registered")
    _REGISTRY[spec.id] = spec


def _load_plugins() -> None:
    """Register the followers of installed packages' ``ftl.followers`` entry points (once).

    A plugin whose class cannot be imported, or that reuses a registered id,
    is skipped with one warning line naming its distribution; the others load.
    """
    global _plugins_loaded
    if _plugins_loaded:
        return
    _plugins_loaded = True
    for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        dist = ep.dist.name if ep.dist is not None else "an unknown distribution"
        try:
            plugin = FollowerSpec(ep.name, ep.value, f"plugin from {dist}", source=dist)
            if plugin.id in _REGISTRY:
                raise ConfigError(f"its id is already registered by {_REGISTRY[plugin.id].source}")
            ep.load()
        except Exception as err:  # noqa: BLE001 - whatever a third party's import raises, skip it and say so
            LOG.warning("ftl: skipping the follower plugin %r of %s: %s: %s", ep.name, dist, type(err).__name__,
                        str(err).splitlines()[0] if str(err) else "")
            continue
        register(plugin)


def registered() -> list[FollowerSpec]:
    """Every registered follower (built-in and plugins), sorted by id."""
    _load_plugins()
    return [_REGISTRY[k] for k in sorted(_REGISTRY)]


def newest() -> list[FollowerSpec]:
    """The newest version of each registered family (``pursuit-kf-v2`` over ``pursuit-kf-v1``), sorted by id.

    A family is an id without its ``-vN``: ``mpc-st-v1`` is a family apart from ``mpc-v3``.
    """
    best: dict[str, FollowerSpec] = {}
    for entry in registered():
        family, _, version = entry.id.rpartition("-v")
        if family not in best or int(version) > int(best[family].id.rpartition("-v")[2]):
            best[family] = entry
    return sorted(best.values(), key=lambda e: e.id)


def spec(follower_id: str) -> FollowerSpec:
    """The registry entry of ``follower_id``, or an unregistered one for a ``"module:Class"`` reference.

    Raises
    ------
    ConfigError
        For an unknown id, with the closest registered ids.
    """
    _load_plugins()
    if follower_id in _REGISTRY:
        return _REGISTRY[follower_id]
    if ":" in follower_id:
        return _class_spec(follower_id)
    close = difflib.get_close_matches(follower_id, list(_REGISTRY), n=3, cutoff=0.8)
    hint = f"did you mean {' or '.join(repr(c) for c in close)}? " if close else ""
    raise ConfigError(f"unknown follower {follower_id!r} ({hint}registered: {', '.join(sorted(_REGISTRY))}; "
                      f"or 'module:Class')")


def _class_spec(reference: str) -> FollowerSpec:
    """A spec for a class named ``module:Class``.

    Its id is the class's ``id`` attribute when that is a versioned id, else ``unregistered-v0``.
    """
    probe = FollowerSpec("unregistered-v0", reference, f"unregistered class {reference}", source=reference)
    cls = probe.load()
    if not isinstance(cls, type):
        raise ConfigError(f"{reference} is a {type(cls).__name__}, not a follower class")
    own = getattr(cls, "id", None)
    if isinstance(own, str) and ID_PATTERN.match(own):
        return FollowerSpec(own, reference, f"unregistered class {reference}", source=reference)
    return probe


def check_params(follower_id: str, params: Mapping[str, Any]) -> FollowerSettings | None:
    """Validate parameter overrides by value, without building the follower.

    Parameters
    ----------
    follower_id
        Registered id or ``"module:Class"``.
    params
        Settings fields to replace (a mapping for a nested dataclass field
        replaces fields of it), as a sweep's ``params:`` gives them.

    Returns
    -------
    FollowerSettings or None
        The settings the follower would be built with (None for a follower
        class without ``settings_type``, whose keywords go to it unchecked).

    Raises
    ------
    ConfigError
        Naming the follower, the key and the value.
    """
    entry = spec(follower_id)
    return _settings(entry, entry.load(), params, follower_id)


def _settings(entry: FollowerSpec, cls: type, params: Mapping[str, Any], where: str) -> FollowerSettings | None:
    """The registered settings of ``entry`` with ``params`` applied; errors start with ``where``."""
    kind = getattr(cls, "settings_type", None)
    if kind is None:
        return None
    calibration = sorted(set(params) & CALIBRATION_KEYWORDS)
    if calibration:
        raise ConfigError(f"{where}: {calibration[0]!r} is the car's calibration, not a parameter")
    return resolve_settings(kind, None, merged_params(entry.kwargs, params), where)


def merged_params(registered: Mapping[str, Any], given: Mapping[str, Any]) -> dict[str, Any]:
    """A spec's registered parameters with ``given`` on top; a mapping given for a mapping merges into it.

    So ``supervisor={"throttle_window": 1}`` on ``dnn-hierarchy-v2`` changes that one
    field and keeps the release's other supervisor settings.
    """
    out = dict(registered)
    for key, value in given.items():
        base = out.get(key)
        out[key] = merged_params(base, value) if isinstance(base, Mapping) and isinstance(value, Mapping) else value
    return out


def make(follower_id: str, **overrides: Any) -> Follower:
    """Build the follower registered as ``follower_id``.

    Parameters
    ----------
    follower_id
        Versioned id, e.g. ``"expert-v1"``, or ``"module:Class"``.
    **overrides
        Settings fields replacing the registered ones, and the calibration
        keywords ``vehicle``, ``actuators``, ``camera``, ``sensor_model``.

    Raises
    ------
    ConfigError
        For an unknown id, an unknown parameter or a bad value.
    """
    entry = spec(follower_id)
    cls = entry.load()
    calibration = {k: v for k, v in overrides.items() if k in CALIBRATION_KEYWORDS}
    params = {k: v for k, v in overrides.items() if k not in CALIBRATION_KEYWORDS}
    if isinstance(cls, type) and issubclass(cls, BaseFollower):
        return cls(_settings(entry, cls, params, follower_id), spec=entry, **calibration)
    try:
        follower = cls(**{**entry.kwargs, **overrides})
    except TypeError as err:
        raise ConfigError(f"{entry.entry_point} cannot be built with {sorted(overrides) or 'no parameters'} "
                          f"({err})") from None
    if not isinstance(follower, Follower):
        raise ConfigError(f"{entry.entry_point} is not a follower (it lacks the Follower protocol's "
                          "act, reset and attributes)")
    if getattr(follower, "id", None) != entry.id and entry.id != "unregistered-v0":
        raise ConfigError(f"{entry.entry_point} was registered as {entry.id!r} but calls itself "
                          f"{getattr(follower, 'id', None)!r}")
    return follower


#: The multi-person tracker's descriptor scales on detector v2's descriptors: about three times the simulated
#: detector's noise (per component, median |error| 0.04-0.07 against 0.02 on the people protocol's test split,
#: followers/vision/weights/MODEL_CARD-v2.md), so its sigma, gate and re-identification distance are three
#: times the simulated-detector defaults (0.05, 0.35, 0.07).
#: dnn-hierarchy-v2's two supervisor departures (followers/dnn/supervisor.py): a brake request bypasses the
#: throttle average, and a pedestrian lost while braking is waited for up to 3 s.
V2_SUPERVISOR: dict[str, Any] = {"brake_below_rc": ActuatorParams().throttle_deadband_rc, "hold_after_brake_s": 3.0}
VISION_V2_PEOPLE = {"descriptor_sigma": 0.15, "descriptor_gate": 1.0, "reid_distance": 0.2}

for _builtin in (
    FollowerSpec("expert-v1", "followers.expert:ExpertFollower",
                 "privileged human-like RC driver that records demonstrations (reads the true state)"),
    FollowerSpec("expert-v2", "followers.expert:ExpertV2Follower",
                 "privileged demonstrator made to be imitated: no delay, path pursuit that keeps the "
                 "pedestrian in view, gap PD throttle (reads the true state)"),
    FollowerSpec("expert-v3", "followers.expert_v3:ExpertV3Follower",
                 "privileged demonstrator that keeps the leader in view first (line-of-sight steering), "
                 "yields to anyone in its way and knows the leader among others (reads the true state)"),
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
    FollowerSpec("mpc-v2", "followers.ocp.follower:MpcV2Follower",
                 "mpc-v1's problem stage by stage: real-time iterations with HPIPM, compiled derivatives"),
    FollowerSpec("mpc-st-v1", "followers.ocp.follower:SingleTrackMpcFollower",
                 "mpc-v2 predicting with the simulator's dynamic single-track model (tyre slip, load transfer)"),
    FollowerSpec("dnn-hierarchy-v1", "followers.dnn.follower:DnnHierarchyFollower",
                 "the paper's hierarchy: MCN gate + CNN-LSTM RN on stereo frames, sweep search "
                 "(shipped compact weights)"),
    FollowerSpec("dnn-hierarchy-v2", "followers.dnn.follower:DnnHierarchyFollower",
                 "the paper's hierarchy retrained to drive: extended protocol with expert-v2, signed brake "
                 "labels, DAgger; a brake bypasses the throttle average and a pedestrian lost while braking is "
                 "waited for, not swept at",
                 {"release": "v2", "supervisor": dict(V2_SUPERVISOR)}),
    FollowerSpec("pursuit-kf-vision-v1", "followers.vision.follower:PursuitVisionFollower",
                 "pursuit-kf-v1 seeing through the camera: the learned stereo detector (shipped weights) feeds "
                 "its tracker, with the detector's predicted noise"),
    FollowerSpec("mpc-vision-v1", "followers.vision.follower:MpcVisionFollower",
                 "mpc-v1 on the learned stereo detector's detections from the camera"),
    FollowerSpec("l-psi-vision-v1", "followers.vision.follower:LPsiVisionFollower",
                 "l-psi-v1 on the learned stereo detector's detections from the camera"),
    FollowerSpec("pursuit-kf-v2", "followers.leader_followers:PursuitV2Follower",
                 "pursuit-kf-v1 keeping the leader among other people: multi-person tracker with appearance "
                 "re-identification, follows a hidden leader's prediction, holds for someone in the way"),
    FollowerSpec("pid-gap-v2", "followers.leader_followers:PidGapV2Follower",
                 "pid-gap-v1 keeping the leader among others (multi-person tracker, holds for someone in the way)",
                 {"target_gap_m": 1.0}),
    FollowerSpec("l-psi-v2", "followers.leader_followers:LPsiV2Follower",
                 "l-psi-v1 keeping the leader among others (multi-person tracker, holds for someone in the way)"),
    FollowerSpec("klancar-v2", "followers.leader_followers:KlancarV2Follower",
                 "klancar-v1 keeping the leader among others (multi-person tracker, holds for someone in the way)"),
    FollowerSpec("mpc-v3", "followers.leader_followers:MpcV3Follower",
                 "mpc-v2 keeping the leader among others (multi-person tracker, holds for someone in the way), "
                 "iteration-capped: the same commands on any load",
                 {"problem": {"timing": "iterations"}}),
    FollowerSpec("pursuit-kf-vision-v2", "followers.vision.follower:PursuitVisionV2Follower",
                 "pursuit-kf-v2 seeing through the camera: detector v2 (shipped weights) reports every person with "
                 "an appearance descriptor from the pixels, the multi-person tracker keeps the leader",
                 {"people": VISION_V2_PEOPLE}),
    FollowerSpec("mpc-vision-v2", "followers.vision.follower:MpcVisionV2Follower",
                 "mpc-v3 on detector v2's people from the camera (iteration-capped)",
                 {"problem": {"timing": "iterations"}, "people": VISION_V2_PEOPLE}),
    FollowerSpec("l-psi-vision-v2", "followers.vision.follower:LPsiVisionV2Follower",
                 "l-psi-v2 on detector v2's people from the camera", {"people": VISION_V2_PEOPLE}),
    FollowerSpec("dnn-hierarchy-v3", "followers.dnn.follower:DnnHierarchyFollower",
                 "the paper's hierarchy (v2's supervisor) trained on expert-v3 over the procedural tune-v2/train "
                 "walks with other people in the scene, DAgger, each round chosen by paired closed-loop tests "
                 "on tune-v2/val; whole-frame RN input (the leader gate lost its ablation)",
                 {"release": "v3", "supervisor": dict(V2_SUPERVISOR)}),
):
    register(_builtin)

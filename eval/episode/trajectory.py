"""The typed record of one episode, and its npz file format.

One row per control step k: the true state at t_k, what the follower
observed, the command it returned and how long it took.  The file holds the
arrays and, as JSON, the configuration that produced them, so metrics and
plots can be recomputed from the file alone.

Schema 2 adds the other people in the scene: :data:`OTHER_COLUMNS`, each
``(N, M)`` for ``M`` others (stored as ``others_<name>``), and their
appearance ids in the JSON.  Schema 3 adds the safety filter under the
follower (``safety``: its mode in the JSON, and with a filter on
:data:`SAFETY_COLUMNS`, stored as ``safety_<name>``: what it did each step
and what was executed; the ``cmd_*`` columns stay the follower's own).
Schema-1 and -2 files still read, as scenes with no others and no filter.
"""

from __future__ import annotations

import dataclasses
import json
import math
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vehicle_model.atomic import atomic_path
from vehicle_model.camera import StereoCamera
from vehicle_model.errors import ConfigError, DataFileError
from vehicle_model.params import ActuatorParams, VehicleParams
from vehicle_model.scene import Clutter
from vehicle_model.sensors import SensorParams
from vehicle_model.world import Pose, WorldConfig

SCHEMA_VERSION = 3
#: Schemas this version reads.
READS_SCHEMAS = (1, 2, 3)

#: Per-step arrays, their dtype and unit.
COLUMNS: dict[str, tuple[str, str]] = {
    "t_s": ("f8", "s"),
    "vehicle_x": ("f8", "m"), "vehicle_y": ("f8", "m"), "vehicle_yaw": ("f8", "rad"),
    "vehicle_speed": ("f8", "m/s"), "vehicle_yaw_rate": ("f8", "rad/s"),
    "steer_rad": ("f8", "rad (wheel angle)"), "accel_mps2": ("f8", "m/s^2"),
    "ped_x": ("f8", "m"), "ped_y": ("f8", "m"), "ped_heading": ("f8", "rad"),
    "ped_speed": ("f8", "m/s"), "ped_present": ("?", "bool"),
    # the detection the follower used: the world's detector's, or a camera follower's own
    "detected": ("?", "bool"), "det_range_m": ("f8", "m (NaN: none)"),
    "det_bearing_rad": ("f8", "rad (NaN: none)"),
    "odom_speed": ("f8", "m/s"), "odom_yaw_rate": ("f8", "rad/s"),
    "cmd_steering": ("f8", "RC [-100, 100]"), "cmd_throttle": ("f8", "RC [0, 100]"),
    "cmd_estop": ("?", "bool"), "compute_s": ("f8", "s"), "mode": ("i2", "index into modes"),
}
#: Per-step arrays of the safety filter (:mod:`followers.safety.ttc`) where one ran: dtype and unit.
SAFETY_COLUMNS: dict[str, tuple[str, str]] = {
    "action": ("i1", "index into followers.safety.ttc.ACTIONS (0: the follower's command passed)"),
    "reason": ("i1", "index into followers.safety.ttc.REASONS"),
    "ttc_s": ("f8", "s (NaN: no intervention)"),
    "throttle": ("f8", "RC [0, 100] executed"), "estop": ("?", "bool executed"),
}
#: Per-step, per-person arrays of the other people, ``(N, M)``: dtype and unit.
OTHER_COLUMNS: dict[str, tuple[str, str]] = {
    "x": ("f8", "m"), "y": ("f8", "m"), "heading": ("f8", "rad"), "speed": ("f8", "m/s"),
    "present": ("?", "bool"),
}


@dataclass(frozen=True, eq=False)
class Trajectory:
    """One episode, column-wise (python-control's ``TimeResponseData`` in spirit).

    Attributes
    ----------
    columns
        Every array of :data:`COLUMNS`, each of shape ``(N,)``.
    follower_id, scenario_id, seed
        What ran.
    modes
        Names of the follower's modes (``mode`` indexes into them).
    target_gap_m
        The follower's target camera-to-pedestrian distance, m.
    success_kind
        The scenario's definition of success.
    pedestrian_id
        ``"A"`` or ``"B"``.
    config
        The world's parameters.
    clutter
        The scene's static objects (poles, cones, walls), drawn by the episode plot.
    other_ids
        The other people's appearance ids, one per person.
    others
        Every array of :data:`OTHER_COLUMNS`, each ``(N, len(other_ids))``
        (empty: no others).
    safety_mode
        The safety filter under the follower: ``none`` or ``ttc``.
    safety
        With a filter, every array of :data:`SAFETY_COLUMNS`, each ``(N,)`` (empty: none ran).
    """

    columns: dict[str, np.ndarray]
    follower_id: str
    scenario_id: str
    seed: int
    modes: tuple[str, ...]
    target_gap_m: float
    success_kind: str
    pedestrian_id: str
    config: WorldConfig = field(default_factory=WorldConfig)
    clutter: tuple[Clutter, ...] = ()
    other_ids: tuple[str, ...] = ()
    others: dict[str, np.ndarray] = field(default_factory=dict)
    safety_mode: str = "none"
    safety: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        missing = sorted(set(COLUMNS) - set(self.columns))
        if missing:
            raise ConfigError(f"trajectory lacks column {missing[0]!r}")
        lengths = {len(v) for v in self.columns.values()}
        if len(lengths) > 1:
            raise ConfigError(f"trajectory columns differ in length: {sorted(lengths)}")
        n, m = len(self.columns["t_s"]), len(self.other_ids)
        if not self.others and m == 0:
            object.__setattr__(self, "others", {name: np.zeros((n, 0), dtype=dtype)
                                                for name, (dtype, _) in OTHER_COLUMNS.items()})
        for name in OTHER_COLUMNS:
            shape = np.shape(self.others[name]) if name in self.others else None
            if shape != (n, m):
                raise ConfigError(f"trajectory's others[{name!r}] has shape {shape}, expected {(n, m)}")
        wanted = set(SAFETY_COLUMNS) if self.safety_mode != "none" else set()
        if set(self.safety) != wanted or any(np.shape(v) != (n,) for v in self.safety.values()):
            raise ConfigError(f"trajectory's safety arrays {sorted(self.safety)} do not match its safety mode "
                              f"{self.safety_mode!r} (each of shape {(n,)})")

    def __getattr__(self, name: str) -> np.ndarray:
        columns = self.__dict__.get("columns", {})
        if name in columns:
            return columns[name]
        raise AttributeError(f"Trajectory has no attribute or column {name!r}")

    def __len__(self) -> int:
        return len(self.columns["t_s"])

    @property
    def dt_s(self) -> float:
        """Control period, s."""
        return self.config.control_period_s

    @property
    def mode_names(self) -> list[str]:
        """The mode of each step, by name."""
        return [self.modes[i] for i in self.columns["mode"]]

    def meta(self) -> dict[str, Any]:
        """Everything but the arrays, JSON-ready."""
        return {
            "schema_version": SCHEMA_VERSION, "follower_id": self.follower_id,
            "scenario_id": self.scenario_id, "seed": self.seed, "modes": list(self.modes),
            "target_gap_m": self.target_gap_m, "success_kind": self.success_kind,
            "pedestrian_id": self.pedestrian_id, "config": config_to_dict(self.config),
            "clutter": [dataclasses.asdict(c) for c in self.clutter], "other_ids": list(self.other_ids),
            "safety_mode": self.safety_mode,
        }

    def save(self, path: str | Path) -> Path:
        """Write ``path`` (npz) atomically: a reader never sees half a file."""
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:
            arrays = {**self.columns, **{f"others_{name}": values for name, values in self.others.items()},
                      **{f"safety_{name}": values for name, values in self.safety.items()}}
            np.savez_compressed(fh, meta_json=np.array(json.dumps(self.meta())), **arrays)  # type: ignore[arg-type]
        return Path(path)

    @classmethod
    def load(cls, path: str | Path) -> "Trajectory":
        """Read a file written by :meth:`save`.

        Raises
        ------
        ConfigError
            Naming the file when it is missing, not a trajectory or corrupted.
        """
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as data:
                meta = json.loads(str(data["meta_json"]))
                columns = {name: data[name] for name in COLUMNS}
                others = ({name: data[f"others_{name}"] for name in OTHER_COLUMNS}
                          if meta.get("schema_version", 1) >= 2 else {})
                safety_mode = meta.get("safety_mode", "none")
                safety = ({name: data[f"safety_{name}"] for name in SAFETY_COLUMNS} if safety_mode != "none" else {})
        except FileNotFoundError:
            raise DataFileError(f"{path}: no such trajectory file") from None
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as err:
            raise DataFileError(f"{path}: not a readable trajectory file ({err})") from None
        if meta.get("schema_version") not in READS_SCHEMAS:
            raise DataFileError(f"{path}: trajectory schema {meta.get('schema_version')!r}, "
                                f"this version reads {', '.join(map(str, READS_SCHEMAS))}")
        return cls(columns, meta["follower_id"], meta["scenario_id"], int(meta["seed"]),
                   tuple(meta["modes"]), float(meta["target_gap_m"]), meta["success_kind"],
                   meta["pedestrian_id"], config_from_dict(meta["config"]),
                   tuple(Clutter(**{**c, "rgb": tuple(c["rgb"])}) for c in meta.get("clutter", ())),
                   tuple(meta.get("other_ids", ())), others, safety_mode, safety)


def config_to_dict(config: WorldConfig) -> dict[str, Any]:
    """A :class:`WorldConfig` as plain JSON-ready data (infinities as strings)."""
    def clean(value: Any) -> Any:
        if isinstance(value, float) and not math.isfinite(value):
            return str(value)
        if isinstance(value, dict):
            return {k: clean(v) for k, v in value.items()}
        return value
    return clean(dataclasses.asdict(config))


def config_from_dict(data: dict[str, Any]) -> WorldConfig:
    """Inverse of :func:`config_to_dict`."""
    sensors = dict(data["sensors"])
    sensors["camera"] = StereoCamera(**sensors["camera"])
    return WorldConfig(
        vehicle=VehicleParams(**data["vehicle"]), actuators=ActuatorParams(**data["actuators"]),
        sensors=SensorParams(**sensors), start=Pose(**data["start"]),
        control_rate_hz=data["control_rate_hz"], physics_max_step_s=data["physics_max_step_s"])

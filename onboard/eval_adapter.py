"""The one module of the onboard runtime that uses evaluation code (``eval``).

Everything else in :mod:`onboard` imports ``followers`` and ``vehicle_model``
only (the layout test enforces it); what the runtime needs from ``eval`` comes
through here:

* :func:`scenario_world`: the simulated car's world, built from a scenario id;
* :class:`ReplaySource`: a recorded HDF5 drive log played back at its rate;
* :func:`trajectory_from_run` and :func:`summary`: an onboard run as the
  project's :class:`~eval.episode.trajectory.Trajectory`, and its JSON summary.
  The conversion reads only the run's records (the MCAP log's topics, or the
  same records kept in memory), so ``ftl import-onboard RUN.mcap`` and the
  summary printed at the end of the run give the same metrics.  It needs
  ground truth (``/truth``), which only the simulated car has;
* :func:`metrics_without_truth`: a real car's run (no ground truth): every
  metric that needs the truth is NaN, and named so; those of the follower's
  own commands and compute times are measured.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any, TypeVar, cast

import numpy as np

from eval.episode.metrics import METRICS, compute_metrics, count_over, onsets, percentile_ms, rate_rms
from eval.episode.scenarios import get_scenario
from eval.episode.trajectory import COLUMNS, OTHER_COLUMNS, Trajectory
from onboard.aggregates import Series
from onboard.records import (
    CommandRecord,
    FollowerCommandRecord,
    LinkRecord,
    MetaRecord,
    ModeRecord,
    ObservationRecord,
    Record,
    SafetyEvent,
    TruthRecord,
)
from onboard.runtime import MODES, Onboard
from onboard.sensor_stream import SensorMessage
from vehicle_model.errors import DataFileError, LinkError
from vehicle_model.pedestrian import PedestrianState
from vehicle_model.render import RenderSettings
from vehicle_model.sensors import Detection, Observation, Odometry, Truth, VehicleTruth
from vehicle_model.world import World

RecordT = TypeVar("RecordT", bound=Record)


def scenario_world(scenario_id: str, height_px: int, width_px: int) -> World:
    """The world of scenario ``scenario_id`` with a camera of ``height_px`` x ``width_px`` frames."""
    scenario = get_scenario(scenario_id)
    return scenario.make_world(renderer=scenario.renderer(RenderSettings(height_px=height_px, width_px=width_px)))


def _by_tick(records: list[RecordT]) -> dict[int, RecordT]:
    return {r.tick: r for r in records}


def metrics_without_truth(topics: dict[str, list[Record]]) -> tuple[dict[str, Any], list[str]]:
    """Every metric of a run with no ground truth, and the names of those that are NaN for want of it.

    Measured with the trajectory metrics' own definitions: the steering rate of the command sent
    (``/command``), the e-stop whether the follower's own command asked for one, the compute times and
    deadline misses the follower's (``/follower/command``), the safety filter's interventions and brakes
    from ``/events/safety`` (runs of ticks, as in a trajectory).

    Raises
    ------
    DataFileError
        If the run has no metadata (not an onboard run).
    """
    if not topics.get(MetaRecord.TOPIC):
        raise DataFileError("the run log has no /meta record (not an onboard run?)")
    period = 1.0 / cast(MetaRecord, topics[MetaRecord.TOPIC][0]).rate_hz
    sent = cast(list[CommandRecord], topics.get(CommandRecord.TOPIC, []))
    own = cast(list[FollowerCommandRecord], topics.get(FollowerCommandRecord.TOPIC, []))
    compute = np.array([c.compute_s for c in own])
    acted = {e.tick: e.action for e in cast(list[SafetyEvent], topics.get(SafetyEvent.TOPIC, []))
             if e.action in ("limit", "brake")}
    ticks = range(min(acted, default=0), max(acted, default=-1) + 1)
    measured: dict[str, Any] = {
        "steering_rate_rms": rate_rms(np.array([c.steering for c in sent]), period),
        "emergency_stop": any(c.emergency_stop for c in own),
        "compute_ms_p50": percentile_ms(compute, 50), "compute_ms_p99": percentile_ms(compute, 99),
        "deadline_misses": count_over(compute, period),
        "safety_interventions": onsets(np.array([k in acted for k in ticks])),
        "safety_brakes": onsets(np.array([acted.get(k) == "brake" for k in ticks])),
    }
    missing = [name for name in METRICS if name not in measured]
    return {name: measured.get(name, math.nan) for name in METRICS}, missing


def trajectory_from_run(topics: dict[str, list[Record]]) -> Trajectory:
    """The run as a trajectory: one row per tick that brought a new observation with ground truth.

    Raises
    ------
    DataFileError
        If the run has no metadata or no ground truth (a real car's run).
    """
    if not topics.get(MetaRecord.TOPIC):
        raise DataFileError("the run log has no /meta record (not an onboard run?)")
    if not topics.get(TruthRecord.TOPIC):
        raise DataFileError("the run log has no ground truth (/truth): only runs on the simulated car convert "
                            "to a trajectory")
    meta = cast(MetaRecord, topics[MetaRecord.TOPIC][0])
    if not meta.scenario:
        raise DataFileError("the run log names no scenario (a real car's run, or a camera of another process): "
                            "only runs on the simulated car convert to a trajectory")
    truth = _by_tick(cast(list[TruthRecord], topics[TruthRecord.TOPIC]))
    obs = _by_tick(cast(list[ObservationRecord], topics[ObservationRecord.TOPIC]))
    sent = _by_tick(cast(list[CommandRecord], topics[CommandRecord.TOPIC]))
    modes = _by_tick(cast(list[ModeRecord], topics[ModeRecord.TOPIC]))
    compute = _by_tick(cast(list[FollowerCommandRecord], topics.get(FollowerCommandRecord.TOPIC, [])))
    ticks = sorted(set(truth) & set(obs) & set(sent))
    rows = {name: np.zeros(len(ticks), dtype=dtype) for name, (dtype, _) in COLUMNS.items()}
    for i, k in enumerate(ticks):
        car, ped, o, c = truth[k].vehicle, truth[k].pedestrian, obs[k], sent[k]
        for name, value in (
            ("t_s", o.sim_t_s), ("vehicle_x", car.x), ("vehicle_y", car.y), ("vehicle_yaw", car.yaw),
            ("vehicle_speed", car.speed), ("vehicle_yaw_rate", car.yaw_rate), ("steer_rad", car.steer_rad),
            ("ped_x", ped.x), ("ped_y", ped.y), ("ped_heading", ped.heading), ("ped_speed", ped.speed),
            ("ped_present", ped.present), ("detected", o.detected), ("det_range_m", o.range_m),
            ("det_bearing_rad", o.bearing_rad), ("odom_speed", o.speed_mps),
            ("odom_yaw_rate", o.yaw_rate_radps), ("cmd_steering", c.steering),
            ("cmd_throttle", c.throttle), ("cmd_estop", c.emergency_stop),
            ("compute_s", compute[k].compute_s if k in compute else 0.0),
            ("mode", MODES.index(modes[k].mode) if k in modes else MODES.index("idle")),
        ):
            rows[name][i] = value
    # the car's acceleration is not streamed: the derivative of its true speed
    if len(ticks) > 1:
        rows["accel_mps2"] = np.gradient(rows["vehicle_speed"], rows["t_s"])
    followers = list(dict.fromkeys(m.follower for m in modes.values()))
    scenario = get_scenario(meta.scenario)
    world = scenario.make_world()
    world.reset(meta.seed)
    other_ids = tuple(p.pedestrian_id for p in world.other_plans)
    others = {name: np.zeros((len(ticks), len(other_ids)), dtype=dtype) for name, (dtype, _) in OTHER_COLUMNS.items()}
    for i, k in enumerate(ticks):  # a log of before schema 4 has no others: they read as absent
        for j, person in enumerate(truth[k].others[:len(other_ids)]):
            for name in OTHER_COLUMNS:
                others[name][i, j] = getattr(person, name)
    return Trajectory(rows, ">".join(followers), scenario.id, meta.seed, MODES,
                      meta.target_gap_m, scenario.success, world.plan.pedestrian_id, world.config,
                      tuple(scenario.clutter), other_ids, others)


def summary(onboard: Onboard) -> dict[str, Any]:
    """The run's JSON summary: loop, swaps, safety, link and (on the simulated car) the scenario's metrics.

    The scenario's metrics need the run's records (``keep_records``) and a scenario (a real car has none).
    """
    stats, rate = onboard.stats, onboard.rate
    latest = onboard.latest.get(LinkRecord.TOPIC)
    link = latest.to_json() if latest is not None else {}

    def quantiles(series: Series) -> dict[str, float]:
        return {"p50": round(series.percentile_ms(50), 3), "p99": round(series.percentile_ms(99), 3)}

    out: dict[str, Any] = {
        "steps": stats.steps,
        "deadline_misses": rate.deadline_misses,
        "loop_jitter_ms_p50": round(rate.jitter_s.percentile_ms(50), 3),
        "loop_jitter_ms_p99": round(rate.jitter_s.percentile_ms(99), 3),
        "stage_ms": {name: quantiles(series) for name, series in stats.stage_s.items()},
        "frame_to_link_ms": {f: quantiles(series) for f, series in stats.frame_to_link_s.items()},
        "swaps": list(stats.swaps),
        "swaps_refused": list(stats.refused),
        "swaps_abandoned": list(stats.abandoned),
        "max_command_step_rc": {"steering": round(stats.max_step[0], 3), "throttle": round(stats.max_step[1], 3)},
        "watchdog_trips": list(stats.trips),
        "event_counts": dict(stats.counts),
        "link_frames_sent": link.get("frames_sent", 0),
        "link_frames_rejected": {"by_host": link.get("frames_rejected", 0),
                                 "by_board": link.get("board_frames_rejected", 0)},
        "link_resyncs": link.get("resyncs", 0),
        "board_resets": link.get("board_resets", 0),
        "arm_failures": link.get("arm_failures", 0),
        "board_state": link.get("board_state", "unknown"),
        "log_dropped": dict(getattr(onboard.log, "dropped", {})),
    }
    if onboard.scenario and onboard.memory.get(TruthRecord.TOPIC):
        metrics = compute_metrics(trajectory_from_run(onboard.memory))
        out.update({key: metrics[key] for key in ("success", "collisions", "distance_error_rms_m")})
    return out


class ReplaySource:
    """A drive log played back at its own rate: its frames, odometry and (noise-free) detections.

    Odometry is the logged speed and the yaw rate of the logged poses;
    detections are the logged pedestrian's range and bearing through the
    log's camera geometry on the frames its visibility label marks in view
    (the recorder's own geometry); the truth is the logged poses.
    """

    def __init__(self, path: str | Path) -> None:
        from eval.learning.drive_log import read_drive_log  # h5py: imported when a log is replayed

        self.log = read_drive_log(path)
        if len(self.log) == 0:
            raise LinkError(f"{path}: the drive log holds no frames")
        self._period = 1.0 / self.log.meta.control_rate_hz
        s = self.log.series
        pose, ped = s["vehicle_pose"], s["pedestrian_pose"]
        self._yaw_rate = np.gradient(np.unwrap(pose[:, 2]), s["t_s"]) if len(pose) > 1 else np.zeros(1)
        fwd, left = self.log.camera.relative(pose[:, 0], pose[:, 1], pose[:, 2], ped[:, 0], ped[:, 1])
        self._range_m, self._bearing_rad = self.log.camera.range_bearing(fwd, left)
        self._start: float | None = None
        self._next = 0

    @property
    def finished(self) -> bool:
        """Every frame played."""
        return self._next >= len(self.log)

    def _message(self, i: int) -> SensorMessage:
        s = self.log.series
        x, y, yaw = (float(v) for v in s["vehicle_pose"][i])
        px, py, heading = (float(v) for v in s["pedestrian_pose"][i])
        present, t_s = bool(s["pedestrian_present"][i]), float(s["t_s"][i])
        detection = None
        if s["pedestrian_visible"][i]:
            detection = Detection(float(self._range_m[i]), float(self._bearing_rad[i]), t_s)
        speed = float(s["vehicle_speed"][i])
        truth = Truth(VehicleTruth(x, y, yaw, speed, float(self._yaw_rate[i]), math.nan),
                      PedestrianState(px, py, heading, math.nan, present))
        obs = Observation(t_s, Odometry(speed, float(self._yaw_rate[i])), detection, self.log.frames[i], truth)
        return SensorMessage(i, obs, (0, 0, 0, 0))

    def poll(self) -> SensorMessage | None:
        """The frame due now (frames skipped if the loop fell behind), or None."""
        now = time.monotonic()
        if self._start is None:
            self._start = now
        due = min(int((now - self._start) / self._period), len(self.log) - 1)
        if due < self._next:
            return None
        self._next = due + 1
        return self._message(due)

    def close(self) -> None:
        """Nothing to release."""

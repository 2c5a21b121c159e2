"""An onboard run as the project's :class:`~eval.episode.trajectory.Trajectory`, and its JSON summary.

The conversion reads only the run's records (the MCAP log's topics, or the
same records kept in memory), so ``ftl import-onboard RUN.mcap`` and the
summary printed at the end of the run give the same metrics.  It needs
ground truth (``/truth``), which only the simulated car has.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from eval.episode.metrics import compute_metrics
from eval.episode.trajectory import COLUMNS, Trajectory
from eval.onboard.runtime import MODES, Stats, percentile_ms
from vehicle_model.errors import DataFileError


def _by_tick(messages: list[dict[str, Any]]) -> dict[int, dict[str, Any]]:
    return {int(m["tick"]): m for m in messages}


def trajectory_from_run(topics: dict[str, list[dict[str, Any]]]) -> Trajectory:
    """The run as a trajectory: one row per tick that brought a new observation with ground truth.

    Raises
    ------
    DataFileError
        If the run has no metadata or no ground truth (a real car's run).
    """
    from eval.episode.scenarios import get_scenario

    if not topics.get("/meta"):
        raise DataFileError("the run log has no /meta record (not an onboard run?)")
    if not topics.get("/truth"):
        raise DataFileError("the run log has no ground truth (/truth): only runs on the simulated car convert "
                            "to a trajectory")
    meta = topics["/meta"][0]
    truth, obs = _by_tick(topics["/truth"]), _by_tick(topics["/observation"])
    sent, modes = _by_tick(topics["/command"]), _by_tick(topics["/mode"])
    compute = _by_tick(topics.get("/follower/command", []))
    ticks = sorted(set(truth) & set(obs) & set(sent))
    rows = {name: np.zeros(len(ticks), dtype=dtype) for name, (dtype, _) in COLUMNS.items()}
    for i, k in enumerate(ticks):
        car, ped, o, c = truth[k]["vehicle"], truth[k]["pedestrian"], obs[k], sent[k]
        for name, value in (
            ("t_s", o["sim_t_s"]), ("vehicle_x", car["x"]), ("vehicle_y", car["y"]), ("vehicle_yaw", car["yaw"]),
            ("vehicle_speed", car["speed"]), ("vehicle_yaw_rate", car["yaw_rate"]), ("steer_rad", car["steer_rad"]),
            ("ped_x", ped["x"]), ("ped_y", ped["y"]), ("ped_heading", ped["heading"]), ("ped_speed", ped["speed"]),
            ("ped_present", ped["present"]), ("detected", o["detected"]), ("det_range_m", o["range_m"]),
            ("det_bearing_rad", o["bearing_rad"]), ("odom_speed", o["speed_mps"]),
            ("odom_yaw_rate", o["yaw_rate_radps"]), ("cmd_steering", c["steering"]),
            ("cmd_throttle", c["throttle"]), ("cmd_estop", c["emergency_stop"]),
            ("compute_s", compute[k]["compute_s"] if k in compute else 0.0),
            ("mode", MODES.index(modes[k]["mode"]) if k in modes else MODES.index("idle")),
        ):
            rows[name][i] = value
    # the car's acceleration is not streamed: the derivative of its true speed
    if len(ticks) > 1:
        rows["accel_mps2"] = np.gradient(rows["vehicle_speed"], rows["t_s"])
    followers = list(dict.fromkeys(m["follower"] for m in topics["/mode"]))
    scenario = get_scenario(meta["scenario"])
    world = scenario.make_world()
    world.reset(int(meta["seed"]))
    return Trajectory(rows, ">".join(followers), scenario.id, int(meta["seed"]), MODES,
                      float(meta["target_gap_m"]), scenario.success, world.plan.pedestrian_id, world.config)


def summary(stats: Stats, topics: dict[str, list[dict[str, Any]]], deadline_misses: int,
            jitter_s: list[float]) -> dict[str, Any]:
    """The run's JSON summary: loop, swaps, safety, link and (on the simulated car) the scenario's metrics."""
    sent = np.array(stats.sent) if stats.sent else np.zeros((1, 2))
    steps = np.abs(np.diff(sent, axis=0)) if len(sent) > 1 else np.zeros((1, 2))
    link = topics["/link"][-1] if topics.get("/link") else {}
    out: dict[str, Any] = {
        "steps": stats.steps,
        "deadline_misses": deadline_misses,
        "loop_jitter_ms_p50": round(percentile_ms(jitter_s, 50), 3),
        "loop_jitter_ms_p99": round(percentile_ms(jitter_s, 99), 3),
        "stage_ms": {name: {"p50": round(percentile_ms(v, 50), 3), "p99": round(percentile_ms(v, 99), 3)}
                     for name, v in stats.stage_s.items()},
        "frame_to_link_ms": {f: {"p50": round(percentile_ms(v, 50), 3), "p99": round(percentile_ms(v, 99), 3)}
                             for f, v in stats.frame_to_link_s.items()},
        "swaps": stats.swaps,
        "swaps_refused": stats.refused,
        "max_command_step_rc": {"steering": round(float(steps[:, 0].max()), 3),
                                "throttle": round(float(steps[:, 1].max()), 3)},
        "watchdog_trips": stats.trips,
        "link_frames_sent": link.get("frames_sent", 0),
        "link_frames_rejected": {"by_host": link.get("frames_rejected", 0),
                                 "by_board": link.get("board_frames_rejected", 0)},
        "board_state": link.get("board_state", "unknown"),
    }
    if topics.get("/truth"):
        metrics = compute_metrics(trajectory_from_run(topics))
        out.update({key: metrics[key] for key in ("success", "collisions", "distance_error_rms_m")})
    return out

"""The follower contract, the registry and check_follower, over every registered follower."""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import followers
from followers.check import check_attributes, check_command_range, check_determinism, random_observation
from followers.contract import BaseFollower, FollowerSettings
from vehicle_model.camera import StereoCamera
from vehicle_model.errors import ConfigError, FollowerCheckError, FollowerError, ObservationError
from vehicle_model.pedestrian import PedestrianState
from vehicle_model.sensors import Detection, Observation, Odometry, Sensor, Truth, VehicleTruth

FOLLOWER_IDS = [s.id for s in followers.registered()]


def test_the_registry_is_not_empty():
    assert "expert-v1" in FOLLOWER_IDS


def without_wall_clock(follower_id: str) -> dict:
    """The overrides that take a wall-clock deadline out of a follower's law (mpc-v1 and the MPCs built on it).

    A solve slower than ``deadline_s`` is discarded, so under load the same observations can give other
    commands: the determinism check is run on the law itself, with no deadline (the wall-clock deadline's
    own removal from results is the benchmark issue's).
    """
    problem = getattr(followers.make(follower_id).settings, "problem", None)
    return {"problem": {"deadline_s": 1e9}} if hasattr(problem, "deadline_s") else {}


@pytest.mark.parametrize("follower_id", FOLLOWER_IDS)
def test_every_registered_follower_passes_check_follower(follower_id):
    checks = [name for name in followers.CHECKS if name != "determinism"]
    followers.check_follower(followers.make(follower_id), checks=checks)
    followers.check_follower(followers.make(follower_id, **without_wall_clock(follower_id)), checks=["determinism"])


finite = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False)
angle = st.floats(min_value=-4.0, max_value=4.0, allow_nan=False)


@st.composite
def observations(draw, sensors: frozenset[Sensor], frame_hw: tuple[int, int] | None = None):
    t = draw(st.floats(min_value=0.0, max_value=600.0))
    odometry = Odometry(draw(finite), draw(finite))
    detection = None
    if Sensor.DETECTOR in sensors and draw(st.booleans()):
        detection = Detection(draw(st.floats(min_value=0.0, max_value=100.0)), draw(angle), t - draw(
            st.floats(min_value=0.0, max_value=1.0)))
    truth = None
    if Sensor.PRIVILEGED_TRUTH in sensors:
        truth = Truth(VehicleTruth(draw(finite), draw(finite), draw(angle), draw(st.floats(0.0, 5.0)),
                                   draw(finite), draw(st.floats(-0.6, 0.6))),
                      PedestrianState(draw(finite), draw(finite), draw(angle), draw(st.floats(0.0, 3.0)),
                                      draw(st.booleans())))
    frame = None
    if Sensor.STEREO_CAMERA in sensors:
        seed = draw(st.integers(0, 2**32 - 1))
        frame = np.random.default_rng(seed).integers(0, 256, (6, *frame_hw), dtype=np.uint8)
    return Observation(t, odometry, detection, frame, truth)


@pytest.mark.parametrize("follower_id", [pytest.param(f, marks=pytest.mark.slow) if f == "mpc-v1" else f
                                         for f in FOLLOWER_IDS])
@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_commands_are_finite_and_in_range_for_any_observation(follower_id, data):
    follower = followers.make(follower_id)
    follower.reset(data.draw(st.integers(0, 2**32 - 1)))
    settings = follower.render_settings
    frame_hw = (settings.height_px, settings.width_px) if settings else None
    for obs in data.draw(st.lists(observations(frozenset(follower.sensors), frame_hw), min_size=1, max_size=12)):
        cmd = follower.act(obs)
        assert math.isfinite(cmd.steering) and -100 <= cmd.steering <= 100
        assert math.isfinite(cmd.throttle) and 0 <= cmd.throttle <= 100
        assert follower.mode in follower.modes


@dataclass(frozen=True)
class WildSettings(FollowerSettings):
    steering: float = 0.0
    throttle: float = 0.0


class Wild(BaseFollower):
    """Returns whatever it is told to, to test the base class."""

    settings_type = WildSettings

    def _act(self, obs):
        return followers.Command(self.settings.steering, self.settings.throttle)


def obs_now() -> Observation:
    return Observation(0.0, Odometry(0.0, 0.0))


def test_base_follower_clips_out_of_range_commands():
    cmd = Wild(steering=250.0, throttle=-4.0).act(obs_now())
    assert (cmd.steering, cmd.throttle) == (100.0, 0.0)


def test_base_follower_refuses_nan_and_bad_observations():
    with pytest.raises(FollowerError, match="non-finite command"):
        Wild(steering=math.nan).act(obs_now())
    with pytest.raises(ObservationError, match="needs an Observation"):
        Wild().act({"t": 0})


def test_privileged_follower_without_truth_is_an_error():
    with pytest.raises(ObservationError, match="privileged truth"):
        followers.make("expert-v1").act(obs_now())


class Restless(Wild):
    """Ignores its seed: not deterministic."""

    _calls: ClassVar[list[int]] = [0]

    def _act(self, obs):
        self._calls[0] += 1
        return followers.Command(float(self._calls[0] % 7), 10.0)


class RawOutOfRange:
    """Satisfies the protocol without BaseFollower and returns out-of-range throttle."""

    id, sensors, modes, mode, target_gap_m = "raw-v1", frozenset({Sensor.ODOMETRY}), ("go",), "go", 1.5
    control_rate_hz, render_settings, deterministic = 15.0, None, True

    def reset(self, seed):
        pass

    def act(self, obs):
        return followers.Command(0.0, 120.0)


def test_check_follower_catches_nondeterminism_and_range_breaches():
    with pytest.raises(FollowerCheckError, match="same seed"):
        followers.check_follower(Restless())
    with pytest.raises(FollowerCheckError, match=r"throttle 120.0 is not finite in \[0, 100\]"):
        followers.check_follower(RawOutOfRange())
    with pytest.raises(FollowerCheckError, match="does not satisfy the Follower protocol"):
        followers.check_follower(object())


def test_the_range_check_sees_the_strategy_before_the_clip():
    clipped = Wild(steering=250.0).act(obs_now())
    assert clipped.steering == 100.0  # act() clips ...
    with pytest.raises(FollowerCheckError, match=r"steering 250.0 is not finite in \[-100, 100\]"):
        check_command_range(Wild(steering=250.0))  # ... but the check reads _act's own command
    check_command_range(Wild(steering=99.0, throttle=5.0))


def test_checks_run_one_by_one_and_a_random_follower_can_say_so():
    restless = Restless()
    check_attributes(restless)
    with pytest.raises(FollowerCheckError, match="same seed"):
        check_determinism(restless)

    class Dice(Restless):
        deterministic = False

    followers.check_follower(Dice())  # the determinism check is skipped
    with pytest.raises(FollowerCheckError, match="unknown check 'speed'"):
        followers.check_follower(Dice(), checks=["speed"])


def test_registry_errors_name_the_id_and_the_parameter():
    with pytest.raises(ConfigError, match=r"unknown follower 'nope-v1' \(registered: .*expert-v1"):
        followers.make("nope-v1")
    with pytest.raises(ConfigError, match=r"did you mean 'pursuit-kf-v1' or 'pursuit-kf-v2'\?"):
        followers.make("pursuit-kv-v1")
    with pytest.raises(ConfigError, match=r"expert-v1: unknown key 'reaction_dealy_s' \(known keys: .*reaction_del"):
        followers.make("expert-v1", reaction_dealy_s=0.1)
    with pytest.raises(ConfigError, match=r"pid-gap-v1: PidGapSettings.kp_rc_per_m must be >= 0, got -1"):
        followers.make("pid-gap-v1", kp_rc_per_m=-1)
    with pytest.raises(ConfigError, match=r"mpc-v1.problem: MpcSettings.horizon_steps must be > 0"):
        followers.check_params("mpc-v1", {"problem": {"horizon_steps": 0}})
    with pytest.raises(ConfigError, match=r"must look like 'name-v1'"):
        followers.FollowerSpec("Bad_Name", "x:y", "")
    assert followers.make("expert-v1", target_gap_m=2.0).target_gap_m == 2.0


def test_make_attaches_the_spec_and_freezes_the_settings():
    pid = followers.make("pid-gap-v1", kp_rc_per_m=25.0)
    assert pid.id == "pid-gap-v1" and pid.spec is followers.spec("pid-gap-v1")
    assert pid.settings.kp_rc_per_m == 25.0 and pid.target_gap_m == 1.0  # the registered version's gap
    with pytest.raises(AttributeError):
        pid.settings.kp_rc_per_m = 1.0
    nested = followers.check_params("pursuit-kf-v1", {"tracker": {"gate_chi2": 13.8}})
    assert nested.tracker.gate_chi2 == 13.8 and nested.tracker.lost_after_s == 1.0


def test_a_class_can_be_named_without_registering_it():
    follower = followers.make("followers.pid_gap:PidGapFollower", kp_rc_per_m=12.0)
    assert follower.settings.kp_rc_per_m == 12.0 and follower.target_gap_m == followers.DEFAULT_TARGET_GAP_M
    with pytest.raises(ConfigError, match="cannot load 'followers.pid_gap:Nobody'"):
        followers.make("followers.pid_gap:Nobody")


PLUGIN = """
import dataclasses
import followers
from followers.contract import FollowerSettings


@dataclasses.dataclass(frozen=True)
class CreepSettings(FollowerSettings):
    throttle_rc: float = 12.0


class Creep(followers.BaseFollower):
    \"\"\"Creeps straight ahead.\"\"\"

    settings_type = CreepSettings

    def _act(self, obs):
        return followers.Command(0.0, self.settings.throttle_rc)
"""


def plugin_env(tmp_path: Path) -> dict[str, str]:
    """A package with an ``ftl.followers`` entry point, found by importlib.metadata on PYTHONPATH."""
    (tmp_path / "creep_plugin.py").write_text(textwrap.dedent(PLUGIN))
    info = tmp_path / "creep_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: creep-plugin\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[ftl.followers]\ncreep-v1 = creep_plugin:Creep\n")
    import os
    return {**os.environ, "PYTHONPATH": str(tmp_path)}


def test_a_plugin_package_registers_followers_that_the_cli_finds(tmp_path):
    env = plugin_env(tmp_path)
    listed = subprocess.run([sys.executable, "-m", "ftl", "list", "--json"], capture_output=True, text=True,
                            env=env, check=True)
    assert "creep-v1" in listed.stdout and "plugin from creep-plugin" in listed.stdout
    run = subprocess.run([sys.executable, "-m", "ftl", "run", "--follower", "creep-v1", "--scenario", "vanish",
                          "--json", "--out", str(tmp_path / "runs")], capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "runs" / "creep-v1__vanish-v1__seed0.npz").exists()
    code = ("import followers; f = followers.make('creep-v1', throttle_rc=5.0); followers.check_follower(f); "
            "print(f.id, f.settings.throttle_rc)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.split() == ["creep-v1", "5.0"]


def test_importing_followers_imports_neither_torch_nor_casadi():
    code = ("import sys, followers; followers.registered(); "
            "print(sorted(m for m in ('torch', 'casadi', 'numba') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_random_observations_respect_the_declared_sensors():
    rng = np.random.default_rng(0)
    cam = StereoCamera().scaled(32, 16)
    obs = random_observation(rng, 1.0, frozenset({Sensor.ODOMETRY, Sensor.STEREO_CAMERA}), cam)
    assert obs.detection is None and obs.truth is None
    assert obs.stereo_frame.shape == (6, 16, 32) and obs.stereo_frame.dtype == np.uint8


def test_a_nested_override_changes_one_field_and_keeps_the_releases_others():
    settings = followers.check_params("dnn-hierarchy-v2", {"supervisor": {"throttle_window": 1}})
    assert settings.supervisor.throttle_window == 1
    assert settings.supervisor.brake_below_rc == 2.0 and settings.supervisor.hold_after_brake_s == 3.0
    assert followers.check_params("dnn-hierarchy-v1", {}).supervisor.brake_below_rc is None

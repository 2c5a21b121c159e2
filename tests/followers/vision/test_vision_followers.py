"""The ``*-vision-v1`` followers: their twins' controllers on the camera detector, in closed loop."""

from __future__ import annotations

import numpy as np
import pytest

import followers
from eval.episode.metrics import compute_metrics
from eval.episode.runner import run_episode
from eval.episode.scenarios import get_scenario
from followers.vision import TWINS
from vehicle_model.sensors import Sensor


@pytest.mark.parametrize("vision, twin", list(TWINS.items()))
def test_a_vision_follower_is_its_twin_reading_the_camera(vision, twin):
    v, t = followers.make(vision), followers.make(twin)
    assert frozenset(v.sensors) == {Sensor.ODOMETRY, Sensor.STEREO_CAMERA}
    assert Sensor.DETECTOR in t.sensors and v.modes == t.modes
    twin_fields = set(type(t.settings).__dataclass_fields__)
    assert twin_fields <= set(type(v.settings).__dataclass_fields__)
    assert (v.render_settings.height_px, v.render_settings.width_px) == v.detector.input_hw
    tuned = followers.make(vision, target_gap_m=2.0, in_view_threshold=0.7)
    assert tuned.target_gap_m == 2.0 and tuned.settings.in_view_threshold == 0.7


def test_pursuit_on_the_camera_follows_a_lap():
    trajectory = run_episode(followers.make("pursuit-kf-vision-v1"), get_scenario("lap-ccw-12"), 0)
    metrics = compute_metrics(trajectory)
    assert metrics["success"] and metrics["collisions"] == 0
    assert trajectory.detected.mean() > 0.8


def test_an_empty_scene_gives_no_detection_so_the_follower_never_tracks():
    trajectory = run_episode(followers.make("pursuit-kf-vision-v1"), get_scenario("empty"), 0)
    assert not trajectory.detected.any()
    assert "track" not in set(trajectory.mode_names)
    assert np.all(trajectory.cmd_throttle <= 100)


def test_a_batch_whose_act_refuses_an_observation_leaves_no_verdict_behind():
    from types import SimpleNamespace

    from vehicle_model.errors import ConfigError, ObservationError
    from vehicle_model.sensors import Observation, Odometry

    follower = followers.make("pursuit-kf-vision-v1")
    follower.reset(0)
    h, w = follower.detector.input_hw
    frame = np.zeros((6, h, w), np.uint8)
    impostor = SimpleNamespace(stereo_frame=frame, t_s=0.0)  # passes the batch's frame check, not act()'s
    with pytest.raises(ObservationError, match="needs an Observation"):
        type(follower).act_batch([follower], [impostor])
    assert follower._detected is None
    with pytest.raises(ConfigError, match="1 followers but 2 observations"):
        type(follower).act_batch([follower], [impostor, impostor])
    other = followers.make("pursuit-kf-vision-v1", in_view_threshold=0.7)
    with pytest.raises(ConfigError, match="one configuration"):
        type(follower).act_batch([follower, other], [impostor, impostor])
    # the next tick detects on its own frame
    command = follower.act(Observation(0.0, Odometry(0.0, 0.0), None, frame, None))
    assert np.isfinite(command.steering)


# -- the *-vision-v2 followers: multi-person versions on detector v2 ------------------------------------------------

def test_a_vision_v2_follower_hands_its_tracker_every_person_detector_v2_decodes():
    from followers.vision.people_detector import decode_people, people_detections
    from vehicle_model.sensors import Observation, Odometry

    follower = followers.make("pursuit-kf-vision-v2")
    follower.reset(0)
    scenario = get_scenario("lap-ccw-12")
    world = scenario.make_world(renderer=scenario.renderer(follower.render_settings))
    obs = world.reset(0, follower.sensors)
    raw = follower.detector.raw(obs.stereo_frame[None])[0]
    s = follower.settings
    expected = people_detections(decode_people(raw, s.in_view_threshold), obs.t_s, s.max_relative_range_sigma,
                                 s.max_bearing_sigma_rad)
    follower.act(obs)
    assert expected, "the leader stands in front of the car at the start"
    assert follower.detection == expected[0] and follower.detection.descriptor is not None
    assert isinstance(obs, Observation) and isinstance(obs.odometry, Odometry)


def test_vision_v2_followers_batched_give_the_commands_of_one_at_a_time():
    scenario = get_scenario("lap-ccw-12")
    group = [followers.make("l-psi-vision-v2") for _ in range(3)]
    alone = [followers.make("l-psi-vision-v2") for _ in range(3)]
    worlds = []
    for k, (a, b) in enumerate(zip(group, alone)):
        a.reset(k)
        b.reset(k)
        world = scenario.make_world(renderer=scenario.renderer(a.render_settings))
        worlds.append((world, world.reset(k, a.sensors)))
    for _ in range(5):
        observations = [obs for _, obs in worlds]
        batched = type(group[0]).act_batch(group, observations)
        single = [f.act(obs) for f, obs in zip(alone, observations)]
        assert batched == single
        worlds = [(w, w.step(c, group[0].sensors)) for (w, _), c in zip(worlds, batched)]


def test_pursuit_on_detector_v2_follows_a_lap():
    trajectory = run_episode(followers.make("pursuit-kf-vision-v2"), get_scenario("lap-ccw-12"), 0)
    metrics = compute_metrics(trajectory)
    assert metrics["success"] and metrics["collisions"] == 0
    assert trajectory.detected.mean() > 0.8

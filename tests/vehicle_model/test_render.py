"""The stereo renderer: geometry against the pinhole model, determinism, conditions."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from vehicle_model.camera import StereoCamera
from vehicle_model.pedestrian import PedestrianState, WalkPlan
from vehicle_model.render import FrameSpec, RenderSettings, StereoRenderer, eye_frames
from vehicle_model.scene import Clutter
from vehicle_model.sensors import Sensor
from vehicle_model.world import World, WorldConfig

QUIET = RenderSettings(height_px=96, width_px=160, noise_std_dn=0.0, exposure_std=0.0)
AWAY = PedestrianState(0.0, 0.0, 0.0, 0.0, False)


def mask(renderer: StereoRenderer, spec: FrameSpec) -> np.ndarray:
    """(2, H, W): where the frame differs from the same frame without the pedestrian."""
    with_ped = renderer.render([spec])[0].astype(int)
    without = renderer.render([dataclasses.replace(spec, pedestrian=AWAY)])[0].astype(int)
    diff = np.abs(with_ped - without)
    return np.stack([diff[:3].sum(axis=0) > 0, diff[3:].sum(axis=0) > 0])


def centroid_u(m: np.ndarray) -> float:
    return float(np.nonzero(m)[1].mean())


@pytest.mark.parametrize("forward, left", [(3.0, 0.0), (4.0, 0.8), (2.5, -0.6), (6.0, 1.5)])
def test_a_pole_projects_where_the_pinhole_model_says_with_disparity_f_b_over_z(forward, left):
    renderer = StereoRenderer(settings=QUIET, clutter=[Clutter("pole", forward, left, 1.0, 0.03)])
    cam = renderer.camera
    empty = StereoRenderer(settings=QUIET)
    spec = FrameSpec(0.0, 0.0, 0.0, AWAY)
    diff = np.abs(renderer.render([spec])[0].astype(int) - empty.render([spec])[0].astype(int))
    row = int(round(cam.project(forward - cam.forward_offset_m, left, 0.5, "left")[1]))
    cols = [np.nonzero(diff[3 * e:3 * e + 3, row].sum(axis=0))[0] for e in (0, 1)]
    u_left, _, depth = cam.project(forward - cam.forward_offset_m, left, 0.5, "left")
    u_right, _, _ = cam.project(forward - cam.forward_offset_m, left, 0.5, "right")
    assert cols[0].mean() + 0.5 == pytest.approx(u_left, abs=1.0)
    assert cols[1].mean() + 0.5 == pytest.approx(u_right, abs=1.0)
    assert cols[0].mean() - cols[1].mean() == pytest.approx(cam.fx_px * cam.baseline_m / depth, abs=1.0)


def test_the_pedestrian_appears_where_its_position_projects():
    renderer = StereoRenderer(settings=QUIET)
    cam = renderer.camera
    ped = PedestrianState(3.5, 0.4, math.pi, 0.0, True)  # facing the car, standing
    m = mask(renderer, FrameSpec(0.0, 0.0, 0.0, ped))
    for eye, name in ((0, "left"), (1, "right")):
        u, v_hip, _ = cam.project(3.5 - cam.forward_offset_m, 0.4, 0.9, name)
        assert centroid_u(m[eye]) + 0.5 == pytest.approx(u, abs=1.5)
        rows = np.nonzero(m[eye])[0]
        _, v_head, _ = cam.project(3.5 - cam.forward_offset_m, 0.4, 1.8, name)
        _, v_feet, _ = cam.project(3.5 - cam.forward_offset_m, 0.4, 0.0, name)
        assert rows.min() == pytest.approx(v_head, abs=2.0) and rows.max() == pytest.approx(v_feet, abs=2.0)
    depth = 3.5 - cam.forward_offset_m
    assert centroid_u(m[0]) - centroid_u(m[1]) == pytest.approx(cam.fx_px * cam.baseline_m / depth, abs=1.0)


@pytest.mark.parametrize("x, y", [(-3.0, 0.0), (2.0, 6.0), (1.0, -4.0)])
def test_a_pedestrian_outside_the_field_of_view_leaves_no_pixels(x, y):
    renderer = StereoRenderer(settings=RenderSettings(height_px=64, width_px=128))
    spec = FrameSpec(0.0, 0.0, 0.0, PedestrianState(x, y, 0.0, 1.0, True, 0.3), seed=5)
    away = dataclasses.replace(spec, pedestrian=AWAY)
    np.testing.assert_array_equal(renderer.render([spec]), renderer.render([away]))


def test_same_seed_same_image_bit_for_bit_and_batches_equal_singles():
    def make() -> StereoRenderer:
        return StereoRenderer(settings=RenderSettings(colour_jitter_std=0.1),
                              clutter=[Clutter("cone", 4.0, 1.0, 0.5, 0.2, rgb=(240, 120, 20)),
                                       Clutter("wall", 7.0, -3.0, 2.0, x1=7.0, y1=3.0)])

    renderer = make()
    specs = [FrameSpec(0.1 * i, 0.0, 0.05 * i, PedestrianState(3.0, 0.2 * i, 0.0, 1.2, True, 0.4 * i), "AB"[i % 2],
                       0.02 * i, seed=i) for i in range(5)]
    batch = renderer.render(specs)
    assert batch.shape == (5, 6, 64, 128) and batch.dtype == np.uint8
    np.testing.assert_array_equal(batch, renderer.render(specs))
    for i, spec in enumerate(specs):
        np.testing.assert_array_equal(batch[i], renderer.render([spec])[0])
        # a renderer that has kept nothing from other batch sizes and haze levels draws the same frame
        np.testing.assert_array_equal(batch[i], make().render([spec])[0])
    other = renderer.render([dataclasses.replace(specs[0], seed=99)])[0]
    assert np.any(other != batch[0])


def test_haze_pulls_the_pedestrian_toward_the_haze_colour():
    renderer = StereoRenderer(settings=QUIET)
    spec = FrameSpec(0.0, 0.0, 0.0, PedestrianState(6.0, 0.0, 0.0, 0.0, True))
    m = mask(renderer, spec)[0]
    clear = renderer.render([spec])[0][:3, m].astype(float)
    hazy = renderer.render([dataclasses.replace(spec, haze_extinction_per_m=0.2)])[0][:3, m].astype(float)
    haze = np.array(QUIET.haze_rgb)[:, None]
    assert np.abs(hazy - haze).mean() < 0.5 * np.abs(clear - haze).mean()


def test_legs_move_as_the_pedestrian_walks_and_a_looks_unlike_b():
    renderer = StereoRenderer(settings=QUIET)
    ped = PedestrianState(3.0, 0.0, math.pi / 2, 1.2, True, 0.0)  # walking across, seen from the side
    first = mask(renderer, FrameSpec(0.0, 0.0, 0.0, ped))
    later = mask(renderer, FrameSpec(0.0, 0.0, 0.0, dataclasses.replace(ped, distance_m=0.35)))
    assert np.any(first != later)
    def redness(pedestrian_id: str) -> tuple[float, int]:
        spec = FrameSpec(0.0, 0.0, 0.0, ped, pedestrian_id)
        own = mask(renderer, spec)[0]
        pixels = renderer.render([spec])[0][:3, own].astype(float)
        return float((pixels[0] - pixels[1]).mean()), int(np.nonzero(own)[0].min())

    red_a, top_a = redness("A")
    red_b, top_b = redness("B")
    assert red_a > red_b + 30  # A's red shirt against B's green jacket
    assert top_a < top_b  # and A is taller


def test_the_world_renders_for_followers_that_declare_the_camera():
    renderer = StereoRenderer(StereoCamera())
    world = World(WorldConfig(), WalkPlan.from_legs((3.0, 0.0), []), renderer)
    obs = world.reset(4, (Sensor.ODOMETRY, Sensor.STEREO_CAMERA))
    assert obs.stereo_frame.shape == (6, 64, 128) and obs.stereo_frame.dtype == np.uint8
    again = World(WorldConfig(), WalkPlan.from_legs((3.0, 0.0), []), renderer).reset(4, (Sensor.STEREO_CAMERA,))
    np.testing.assert_array_equal(obs.stereo_frame, again.stereo_frame)


def test_eye_frames_of_integer_poses_keep_the_camera_height():
    camera = StereoCamera()
    eyes_int, axes_int = eye_frames(camera, np.array([1, 2]), np.array([0, -3]), np.array([0, 1]))
    eyes, axes = eye_frames(camera, np.array([1.0, 2.0]), np.array([0.0, -3.0]), np.array([0.0, 1.0]))
    assert np.allclose(eyes_int[..., 2], camera.height_m)
    assert np.array_equal(eyes_int, eyes) and np.array_equal(axes_int, axes)

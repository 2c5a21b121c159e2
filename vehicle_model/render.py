"""Headless stereo renderer: the 6-channel image the learned follower sees.

A ray-caster of analytic shapes (:mod:`vehicle_model.render_kernel`, compiled
with numba): a tiled ground plane, a sky gradient, the scenario's clutter
(poles, cones, walls) and the articulated people (the leader and any
others, depth-tested so that one hides another), lit by a sun and an
ambient term, seen through haze (the extinction coefficient is the
detector's, :attr:`SensorParams.haze_extinction_per_m`, so one number makes
both sensors see the same smoke), with per-frame exposure, optional colour
jitter and pixel noise.  The camera is the spine's
:class:`~vehicle_model.camera.StereoCamera`, scaled to the output
resolution; output frames are ``(6, H, W)`` uint8, left RGB then right RGB.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from vehicle_model.camera import StereoCamera
from vehicle_model.errors import ConfigError
from vehicle_model.pedestrian import PedestrianState, appearance
from vehicle_model.render_kernel import NOISE_BANK_SCALE, ray_table, render_kernel
from vehicle_model.scene import Clutter, pedestrian_capsules
from vehicle_model.validation import require_in_range, require_non_negative, require_positive

#: Distance at which the sky is hazed, m.
SKY_DISTANCE_M = 60.0
#: Resolution presets, (height, width) in px.  ``small`` is the default for CPU training.
PRESETS: dict[str, tuple[int, int]] = {"small": (64, 128), "medium": (96, 160), "large": (188, 336),
                                       "native": (376, 672)}


@dataclass(frozen=True)
class RenderSettings:
    """How frames are drawn.

    Attributes
    ----------
    height_px, width_px
        Output resolution, px (see :data:`PRESETS`).
    sun_azimuth_rad, sun_elevation_rad
        Direction of the sun, rad.
    ambient
        Share of the light that is ambient (0-1).
    haze_rgb
        Colour of haze or smoke.
    exposure_std
        Standard deviation of the per-frame log exposure gain.
    colour_jitter_std
        Standard deviation of a per-frame, per-channel log gain (0: off).
    noise_std_dn
        Pixel noise standard deviation, DN (0-255 scale).
    """

    height_px: int = 64
    width_px: int = 128
    sun_azimuth_rad: float = 0.8
    sun_elevation_rad: float = 0.9
    ambient: float = 0.45
    haze_rgb: tuple[float, float, float] = (190.0, 190.0, 195.0)
    exposure_std: float = 0.05
    colour_jitter_std: float = 0.0
    noise_std_dn: float = 2.0

    def __post_init__(self) -> None:
        require_positive(self, "height_px", "width_px")
        require_in_range(self, "ambient", 0.0, 1.0)
        require_non_negative(self, "exposure_std", "colour_jitter_std", "noise_std_dn")

    @classmethod
    def preset(cls, name: str, **changes) -> "RenderSettings":
        """Settings at a named resolution."""
        if name not in PRESETS:
            raise ConfigError(f"unknown resolution preset {name!r} (known: {', '.join(PRESETS)})")
        h, w = PRESETS[name]
        return cls(height_px=h, width_px=w, **changes)

    @property
    def sun(self) -> np.ndarray:
        """Unit vector toward the sun."""
        ce = math.cos(self.sun_elevation_rad)
        return np.array([ce * math.cos(self.sun_azimuth_rad), ce * math.sin(self.sun_azimuth_rad),
                         math.sin(self.sun_elevation_rad)])


@dataclass(frozen=True)
class FrameSpec:
    """What one frame shows: the vehicle pose, the people and the conditions.

    Attributes
    ----------
    x, y, yaw
        Vehicle pose (centre of mass), m and rad.
    pedestrian
        The pedestrian's state (``present`` false: not drawn).
    pedestrian_id
        The leader's appearance (a key of :data:`~vehicle_model.pedestrian.APPEARANCES`).
    haze_extinction_per_m
        Haze of this frame, 1/m.
    seed
        Seed of this frame's exposure and noise.
    others
        The other people: ``(state, appearance id)`` each.
    """

    x: float
    y: float
    yaw: float
    pedestrian: PedestrianState
    pedestrian_id: str = "A"
    haze_extinction_per_m: float = 0.0
    seed: int = 0
    others: tuple[tuple[PedestrianState, str], ...] = ()


def eye_frames(camera: StereoCamera, x: np.ndarray, y: np.ndarray, yaw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eye positions (n, 2, 3) and optical axes (n, 3, 3) of the stereo pair on vehicle poses.

    Rows of the axes: image right, image down, optical axis (world directions).
    """
    x, y, yaw = (np.atleast_1d(np.asarray(v, dtype=float)) for v in (x, y, yaw))
    c, s, zeros = np.cos(yaw), np.sin(yaw), np.zeros_like(yaw)
    fwd, left = np.stack([c, s, zeros], axis=1), np.stack([-s, c, zeros], axis=1)
    up = np.array([0.0, 0.0, 1.0])
    cp, sp = math.cos(camera.pitch_rad), math.sin(camera.pitch_rad)
    optical, down = cp * fwd + sp * up, sp * fwd - cp * up
    mx, my = camera.mount_position(x, y, yaw)
    mount = np.stack([mx, my, np.full(x.shape, camera.height_m)], axis=1)
    half = camera.baseline_m / 2.0
    return (np.stack([mount + half * left, mount - half * left], axis=1),
            np.stack([-left, down, optical], axis=1))


def noise_bank(height: int, width: int, megabytes: float = 8.0) -> np.ndarray:
    """A fixed bank of int8 noise images (standard normal times the bank scale), at most ``megabytes``."""
    entries = int(max(4, min(64, megabytes * 2**20 // (height * width * 3))))
    rng = np.random.default_rng(20211011)
    return np.clip(np.round(rng.standard_normal((entries, height, width, 3)) * NOISE_BANK_SCALE),
                   -127, 127).astype(np.int8)


def frame_normals(seeds: np.ndarray, count: int) -> np.ndarray:
    """``count`` standard normal draws per frame seed, (n, count), from each seed alone.

    A vectorised splitmix64 hash of (seed, index) feeds a Box-Muller transform,
    so a frame's draws depend on its seed only, not on the batch around it.
    """
    mask = np.uint64(0xFFFFFFFFFFFFFFFF)
    with np.errstate(over="ignore"):
        x = (seeds.astype(np.uint64)[:, None] * np.uint64(0x9E3779B97F4A7C15)
             + np.arange(1, 2 * count + 1, dtype=np.uint64)[None, :] * np.uint64(0xD1B54A32D192ED03)) & mask
        x = (x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        x = (x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        x = x ^ (x >> np.uint64(31))
    uniform = ((x >> np.uint64(11)).astype(np.float64) + 0.5) / 2.0 ** 53
    u1, u2 = uniform[:, :count], uniform[:, count:]
    return np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * np.pi * u2)


def _clutter_arrays(clutter: Sequence[Clutter]) -> tuple[np.ndarray, ...]:
    poles = [(c.x, c.y, 0.0, c.x, c.y, c.height_m, c.radius_m) for c in clutter if c.kind == "pole"]
    pole_rgb = [c.rgb for c in clutter if c.kind == "pole"]
    cones = [(c.x, c.y, c.radius_m, c.height_m) for c in clutter if c.kind == "cone"]
    cone_rgb = [c.rgb for c in clutter if c.kind == "cone"]
    walls = [(c.x, c.y, c.x1, c.y1, c.height_m) for c in clutter if c.kind == "wall"]
    wall_rgb = [c.rgb for c in clutter if c.kind == "wall"]

    def arr(rows, width):
        return np.array(rows, dtype=np.float64).reshape(-1, width)

    return arr(poles, 7), arr(pole_rgb, 3), arr(cones, 4), arr(cone_rgb, 3), arr(walls, 5), arr(wall_rgb, 3)


class StereoRenderer:
    """Renders stereo frames of the world with a fixed camera, settings and clutter.

    Parameters
    ----------
    camera
        The stereo camera (at any resolution; it is scaled to the output).
    settings
        Resolution, lighting, noise.
    clutter
        Static objects of the scene.
    """

    def __init__(self, camera: StereoCamera | None = None, settings: RenderSettings | None = None,
                 clutter: Sequence[Clutter] = ()) -> None:
        self.settings = settings or RenderSettings()
        self.camera = (camera or StereoCamera()).scaled(self.settings.width_px, self.settings.height_px)
        self.clutter = tuple(clutter)
        self._static = _clutter_arrays(self.clutter)
        cx, cy = self.camera.principal_point
        self._rays = ray_table(self.settings.height_px, self.settings.width_px, self.camera.fx_px,
                               self.camera.fy_px, cx, cy)
        # world z of each pixel's ray depends on the pitch only: the ground distance is per pixel
        _, axes = eye_frames(self.camera, np.zeros(1), np.zeros(1), np.zeros(1))
        dz = self._rays @ axes[0][:, 2]
        self._background_distance = np.where(dz < -1e-6, -self.camera.height_m / np.minimum(dz, -1e-6),
                                             SKY_DISTANCE_M)
        self._noise_bank = noise_bank(self.settings.height_px, self.settings.width_px)
        # per-call constants, computed once: the haze transmittance of each extinction level seen, and the
        # static shapes repeated for a batch size (a closed loop renders batches of one size, frame after frame)
        self._transmit: dict[bytes, np.ndarray] = {}
        self._static_batches: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}
        self._sun = np.array(self.settings.sun)
        self._haze_rgb = np.array(self.settings.haze_rgb, dtype=np.float64)

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(6, H, W)`` of one frame."""
        return 6, self.settings.height_px, self.settings.width_px

    def render(self, frames: Sequence[FrameSpec]) -> np.ndarray:
        """Render a batch: ``(len(frames), 6, H, W)`` uint8, deterministic in the specs."""
        n, st = len(frames), self.settings
        poles, pole_rgb = self._static[:2]
        n_ped, n_static = 9, 9 + len(poles)
        # the leader's capsules, the poles, then each other person's (padding rows have radius 0)
        people = [[(f.pedestrian, f.pedestrian_id), *f.others] for f in frames]
        slots = max((len(p) for p in people), default=1)
        caps = np.zeros((n, n_static + n_ped * (slots - 1), 7))
        caps_rgb = np.zeros(caps.shape[:2] + (3,))
        caps[:, n_ped:n_static], caps_rgb[:, n_ped:n_static] = poles, pole_rgb
        for slot in range(slots):
            rows = [i for i, p in enumerate(people) if len(p) > slot and p[slot][0].present]
            if not rows:
                continue
            start = 0 if slot == 0 else n_static + n_ped * (slot - 1)
            caps[rows, start:start + n_ped], caps_rgb[rows, start:start + n_ped] = pedestrian_capsules(
                [people[i][slot][0] for i in rows], [appearance(people[i][slot][1]) for i in rows])
        eyes, axes = eye_frames(self.camera, np.array([f.x for f in frames]), np.array([f.y for f in frames]),
                                np.array([f.yaw for f in frames]))
        haze = np.array([f.haze_extinction_per_m for f in frames], dtype=np.float64)
        levels, haze_index = np.unique(haze, return_inverse=True)
        seeds = np.array([f.seed for f in frames], dtype=np.uint64)
        # per-frame exposure and colour gains: deterministic in the frame's seed
        draws = frame_normals(seeds, 4)
        gain = np.exp(st.exposure_std * draws[:, :1] + st.colour_jitter_std * draws[:, 1:])
        gain = np.tile(gain, 2)
        out = np.empty((n, *self.shape), dtype=np.uint8)
        cx, cy = self.camera.principal_point
        cones, cone_rgb, walls, wall_rgb = self._static_batch(n)
        render_kernel(eyes, axes, self._rays, self.camera.fx_px, self.camera.fy_px, cx, cy, caps, caps_rgb,
                      cones, cone_rgb, walls, wall_rgb, haze, self._background_transmit(levels),
                      haze_index.astype(np.int64), self._haze_rgb, self._sun, st.ambient, gain, st.noise_std_dn,
                      self._noise_bank, seeds, out)
        return out

    def _background_transmit(self, levels: np.ndarray) -> np.ndarray:
        """``(K, H, W)`` haze transmittance of the ground or sky behind each pixel, per extinction level."""
        key = levels.tobytes()
        table = self._transmit.get(key)
        if table is None:
            if len(self._transmit) > 32:
                self._transmit.clear()
            table = self._transmit[key] = np.exp(-levels[:, None, None] * self._background_distance[None])
        return table

    def _static_batch(self, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Cones, their colours, walls and theirs, repeated for ``n`` frames (the kernel's layout)."""
        batch = self._static_batches.get(n)
        if batch is None:
            _, _, cones, cone_rgb, walls, wall_rgb = self._static
            if len(self._static_batches) > 8:
                self._static_batches.clear()
            cones, cone_rgb, walls, wall_rgb = (np.ascontiguousarray(np.broadcast_to(a, (n, *a.shape)))
                                                for a in (cones, cone_rgb, walls, wall_rgb))
            batch = self._static_batches[n] = (cones, cone_rgb, walls, wall_rgb)
        return batch

    def frame_of(self, world) -> FrameSpec:
        """The :class:`FrameSpec` of a :class:`~vehicle_model.world.World`'s current state."""
        car = world.vehicle_truth()
        return FrameSpec(car.x, car.y, car.yaw, world.pedestrian, world.plan.pedestrian_id,
                         world.config.sensors.haze_extinction_per_m,
                         seed=int(world.seed) * 1_000_003 + world.steps,
                         others=tuple(zip(world.others, (p.pedestrian_id for p in world.other_plans))))

    def __call__(self, world) -> np.ndarray:
        """One ``(6, H, W)`` frame of the world now (the World's renderer hook)."""
        return self.render([self.frame_of(world)])[0]


def stereo_pair(frame: np.ndarray) -> np.ndarray:
    """A ``(6, H, W)`` frame as one ``(H, 2W + 2, 3)`` image, left beside right (for plots and GIFs)."""
    left, right = frame[:3].transpose(1, 2, 0), frame[3:].transpose(1, 2, 0)
    gap = np.full((left.shape[0], 2, 3), 255, np.uint8)
    return np.concatenate([left, gap, right], axis=1)

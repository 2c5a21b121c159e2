"""Geometry of the ZED-like stereo camera on the vehicle.

The detector model of the sensors and the renderer of the camera frames both
read this one description.  Frames: the vehicle frame has x forward, y left,
z up, origin at the centre of mass on the ground; the camera rig's mount
point sits ``forward_offset_m`` ahead of it at ``height_m``, with the left
eye ``baseline_m / 2`` to the left and the right eye as far to the right.
The optical frame of each eye has z along the optical axis, x to the right
of the image and y down.

Defaults (assumed, not measured): ZED at its 672 x 376 (VGA) mode, 340 px
focal length (about 89 deg horizontal field of view), baseline 0.12 m as the
ZED's data sheet gives it, mounted 0.35 m high at the front of the car,
pitched up 0.15 rad so that a walking pedestrian fills the upper image
at the target gap and stays in view down to the minimum depth of 0.5 m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

from vehicle_model.backend import Ops, ops_for
from vehicle_model.errors import ConfigError
from vehicle_model.validation import require_finite, require_positive

EYES = ("left", "right")


@dataclass(frozen=True)
class StereoCamera:
    """Intrinsics and mounting of the stereo camera.

    Attributes
    ----------
    width_px, height_px
        Image size, px.
    fx_px, fy_px
        Focal lengths, px.
    cx_px, cy_px
        Principal point, px; ``None`` puts it at the image centre.
    baseline_m
        Distance between the two eyes, m.
    forward_offset_m
        Mount point ahead of the centre of mass, m.
    height_m
        Mount height above the ground, m.
    pitch_rad
        Tilt of the optical axes, rad; positive looks up.
    min_range_m, max_range_m
        Depth interval in which the stereo detector reports the pedestrian, m.
    """

    width_px: int = 672
    height_px: int = 376
    fx_px: float = 340.0
    fy_px: float = 340.0
    cx_px: float | None = None
    cy_px: float | None = None
    baseline_m: float = 0.12
    forward_offset_m: float = 0.30
    height_m: float = 0.35
    pitch_rad: float = 0.15
    min_range_m: float = 0.5
    max_range_m: float = 10.0

    def __post_init__(self) -> None:
        require_positive(self, "width_px", "height_px", "fx_px", "fy_px", "baseline_m",
                         "height_m", "min_range_m", "max_range_m")
        require_finite(self, "forward_offset_m", "pitch_rad")
        if self.max_range_m <= self.min_range_m:
            raise ConfigError(f"StereoCamera.max_range_m must be > min_range_m "
                              f"({self.min_range_m}), got {self.max_range_m!r}")
        if abs(self.pitch_rad) >= math.pi / 2:
            raise ConfigError(f"StereoCamera.pitch_rad must be within +-pi/2, got {self.pitch_rad!r}")

    @property
    def principal_point(self) -> tuple[float, float]:
        """``(cx, cy)`` in px."""
        cx = self.width_px / 2.0 if self.cx_px is None else self.cx_px
        cy = self.height_px / 2.0 if self.cy_px is None else self.cy_px
        return cx, cy

    @property
    def hfov_rad(self) -> float:
        """Horizontal field of view, rad."""
        return 2.0 * math.atan(self.width_px / (2.0 * self.fx_px))

    @property
    def vfov_rad(self) -> float:
        """Vertical field of view, rad."""
        return 2.0 * math.atan(self.height_px / (2.0 * self.fy_px))

    def scaled(self, width_px: int, height_px: int) -> "StereoCamera":
        """The same camera at another resolution (intrinsics scaled with it)."""
        sx, sy = width_px / self.width_px, height_px / self.height_px
        cx, cy = self.principal_point
        return replace(self, width_px=width_px, height_px=height_px, fx_px=self.fx_px * sx,
                       fy_px=self.fy_px * sy, cx_px=cx * sx, cy_px=cy * sy)

    def mount_position(self, x: Any, y: Any, yaw: Any, ops: Ops | None = None) -> tuple[Any, Any]:
        """World position of the mount point for a vehicle at ``(x, y, yaw)``, m."""
        ops = ops or ops_for(x, yaw)
        return (x + self.forward_offset_m * ops.cos(yaw), y + self.forward_offset_m * ops.sin(yaw))

    def relative(self, x: Any, y: Any, yaw: Any, px: Any, py: Any,
                 ops: Ops | None = None) -> tuple[Any, Any]:
        """A world point ``(px, py)`` in the mount's frame: ``(forward, left)``, m."""
        ops = ops or ops_for(x, px, yaw)
        mx, my = self.mount_position(x, y, yaw, ops)
        dx, dy = px - mx, py - my
        c, s = ops.cos(yaw), ops.sin(yaw)
        return (c * dx + s * dy, -s * dx + c * dy)

    @staticmethod
    def range_bearing(forward: Any, left: Any, ops: Ops | None = None) -> tuple[Any, Any]:
        """Horizontal range (m) and bearing (rad, positive left) of a point in the mount frame."""
        ops = ops or ops_for(forward, left)
        return ops.sqrt(forward * forward + left * left), ops.atan2(left, forward)

    def in_view(self, forward: Any, left: Any, point_height_m: Any,
                ops: Ops | None = None) -> Any:
        """Whether a point is inside both fields of view and the detector's depth range.

        Works elementwise on arrays (returns a boolean array) and on floats.
        """
        ops = ops or ops_for(forward, left)
        rng, bearing = self.range_bearing(forward, left, ops)
        elevation = ops.atan2(point_height_m - self.height_m, ops.fmax(forward, 1e-9)) - self.pitch_rad
        half_h, half_v = self.hfov_rad / 2.0, self.vfov_rad / 2.0
        return ((forward > 0) & (rng >= self.min_range_m) & (rng <= self.max_range_m)
                & (abs(bearing) <= half_h) & (abs(elevation) <= half_v))

    def project(self, forward: Any, left: Any, up: Any, eye: str,
                ops: Ops | None = None) -> tuple[Any, Any, Any]:
        """Pinhole projection of a point given in the vehicle-mount frame.

        Parameters
        ----------
        forward, left, up
            Point relative to the mount point's ground projection: ahead, to
            the left, above the ground, m.
        eye
            ``"left"`` or ``"right"``.

        Returns
        -------
        tuple
            ``(u, v, depth)``: pixel column, pixel row (px) and depth along the
            optical axis (m).  Points with depth <= 0 are behind the eye.
        """
        if eye not in EYES:
            raise ConfigError(f"eye must be one of {list(EYES)}, got {eye!r}")
        ops = ops or ops_for(forward, left, up)
        lateral = left - (self.baseline_m / 2.0 if eye == "left" else -self.baseline_m / 2.0)
        rise = up - self.height_m
        cp, sp = math.cos(self.pitch_rad), math.sin(self.pitch_rad)
        depth = forward * cp + rise * sp
        down = -(rise * cp - forward * sp)
        cx, cy = self.principal_point
        return cx + self.fx_px * (-lateral) / depth, cy + self.fy_px * down / depth, depth

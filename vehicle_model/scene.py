"""Static clutter a scenario places in the world, and the pedestrian's articulated figure.

The renderer draws three kinds of analytic shape: capsules (a segment with
a radius; a sphere when both ends coincide), upright cones and upright wall
panels.  Poles are capsules.  The pedestrian is nine capsules (legs, arms,
torso, neck-less head with hair) whose legs and arms swing with the
distance walked.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from vehicle_model.errors import ConfigError
from vehicle_model.pedestrian import Appearance, PedestrianState
from vehicle_model.validation import require_finite, require_positive

CLUTTER_KINDS = ("pole", "cone", "wall")
STRIDE_M = 1.4  # distance per full gait cycle


@dataclass(frozen=True)
class Clutter:
    """One static object.

    Attributes
    ----------
    kind
        ``"pole"``, ``"cone"`` or ``"wall"``.
    x, y
        Position (pole, cone) or one end of the wall, m.
    x1, y1
        Other end of the wall, m (ignored otherwise).
    height_m
        Height, m.
    radius_m
        Pole radius or cone base radius, m (ignored for walls).
    rgb
        Colour, 0-255.
    """

    kind: str
    x: float
    y: float
    height_m: float
    radius_m: float = 0.05
    x1: float = 0.0
    y1: float = 0.0
    rgb: tuple[int, int, int] = (200, 200, 200)

    def __post_init__(self) -> None:
        if self.kind not in CLUTTER_KINDS:
            raise ConfigError(f"Clutter.kind must be one of {list(CLUTTER_KINDS)}, got {self.kind!r}")
        require_finite(self, "x", "y", "x1", "y1")
        require_positive(self, "height_m", "radius_m")
        if len(self.rgb) != 3 or not all(0 <= c <= 255 for c in self.rgb):
            raise ConfigError(f"Clutter.rgb must be three values in [0, 255], got {self.rgb!r}")


def pedestrian_capsules(states: Sequence[PedestrianState],
                        looks: Sequence[Appearance]) -> tuple[np.ndarray, np.ndarray]:
    """The pedestrians' figures as capsules in world coordinates, for many frames at once.

    Parameters
    ----------
    states
        One pedestrian state per frame.
    looks
        The appearance drawn in each frame.

    Returns
    -------
    tuple
        ``(capsules (n, 9, 7), colours (n, 9, 3))``: each capsule is
        ``(ax, ay, az, bx, by, bz, radius)`` in m, colours 0-255.
    """
    n = len(states)
    x = np.array([p.x for p in states])
    y = np.array([p.y for p in states])
    heading = np.array([p.heading for p in states])
    speed = np.array([p.speed for p in states])
    walked = np.array([p.distance_m for p in states])
    h = np.array([a.height_m for a in looks])[:, None]
    shoulders = np.array([a.shoulder_width_m for a in looks])[:, None]
    zeros = np.zeros(n)
    fwd = np.stack([np.cos(heading), np.sin(heading), zeros], axis=1)
    side = np.stack([-np.sin(heading), np.cos(heading), zeros], axis=1)
    up = np.array([0.0, 0.0, 1.0])
    base = np.stack([x, y, zeros], axis=1)
    swing = (np.minimum(speed / 1.2, 1.0) * np.sin(2.0 * np.pi * walked / STRIDE_M))[:, None]
    hip_z, shoulder_z, leg, head_r = 0.52 * h, 0.81 * h, 0.50 * h, 0.065 * h
    scale = h / 1.7
    caps = np.zeros((n, 9, 7))
    k = 0
    for sign in (1.0, -1.0):  # legs swing in opposition, each arm against its leg
        hip = base + side * sign * 0.055 * h + up * hip_z
        angle = 0.4 * swing * sign
        foot = hip + leg * (np.sin(angle) * fwd - np.cos(angle) * up) + 0.05 * up
        caps[:, k, :3], caps[:, k, 3:6], caps[:, k, 6] = hip, foot, (0.06 * scale)[:, 0]
        shoulder = base + side * sign * (shoulders / 2 - 0.05) + up * shoulder_z
        arm = -0.35 * swing * sign
        hand = shoulder + 0.36 * h * (np.sin(arm) * fwd - np.cos(arm) * up)
        caps[:, k + 1, :3], caps[:, k + 1, 3:6], caps[:, k + 1, 6] = shoulder, hand, (0.04 * scale)[:, 0]
        k += 2
    head = base + up * 0.93 * h
    hair = head + up * 0.25 * head_r - 0.15 * head_r * fwd
    for a, b, r in ((base + up * (hip_z + 0.02 * h), base + up * shoulder_z, 0.12 * scale + 0.03),  # torso
                    (base + up * 0.47 * h, base + up * (hip_z + 0.04 * h), 0.13 * scale),             # hips
                    (head, head, head_r), (hair, hair, 0.93 * head_r),                              # head, hair
                    (base + up * shoulder_z, head - up * head_r, 0.035 * scale)):                  # neck
        caps[:, k, :3], caps[:, k, 3:6], caps[:, k, 6] = a, b, r[:, 0]
        k += 1
    order = ("trousers_rgb", "shirt_rgb", "trousers_rgb", "shirt_rgb", "shirt_rgb", "trousers_rgb",
             "skin_rgb", "hair_rgb", "skin_rgb")
    colours = np.array([[getattr(a, part) for part in order] for a in looks], dtype=np.float64)
    return caps, colours

"""Which people the camera sees: ray-cast visibility among people and clutter.

A person counts as visible when at least :data:`VISIBLE_FRACTION` of the
sample points on their body are inside the camera's view and depth range
and the straight line from the camera to the point passes through no other
body and no clutter.  The sample points form a grid on the body's
silhouette as the camera sees it: :data:`SAMPLE_HEIGHTS` (shares of the
person's height) times :data:`SAMPLE_ACROSS` (shares of half the shoulder
width, across the line of sight).

For occlusion a person is an upright cylinder of half their shoulder width
and their height, a pole an upright cylinder, a cone an upright cylinder of
half its base radius (its mean width) and its height, and a wall a vertical
panel.  The renderer draws the same scene with finer shapes; this is the
sensor model's geometry, not an image.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from vehicle_model.camera import StereoCamera
from vehicle_model.pedestrian import Appearance, PedestrianState
from vehicle_model.scene import Clutter

#: Share of a person's sample points that must be seen for the person to count as visible.
VISIBLE_FRACTION = 0.3
#: Heights of the sample points, as shares of the person's height.
SAMPLE_HEIGHTS = (0.1, 0.3, 0.5, 0.7, 0.9)
#: Offsets of the sample points across the line of sight, as shares of half the shoulder width.
SAMPLE_ACROSS = (-0.8, -0.4, 0.0, 0.4, 0.8)


def _cylinders(people: Sequence[tuple[PedestrianState, Appearance]], clutter: Sequence[Clutter]) -> np.ndarray:
    """``(K, 5)`` upright cylinders ``(x, y, radius, height, person index or -1)``."""
    rows = [(p.x, p.y, a.shoulder_width_m / 2.0, a.height_m, i) for i, (p, a) in enumerate(people) if p.present]
    rows += [(c.x, c.y, c.radius_m if c.kind == "pole" else c.radius_m / 2.0, c.height_m, -1)
             for c in clutter if c.kind != "wall"]
    return np.array(rows, dtype=float).reshape(-1, 5)


def _walls(clutter: Sequence[Clutter]) -> np.ndarray:
    """``(W, 5)`` wall panels ``(x0, y0, x1, y1, height)``."""
    return np.array([(c.x, c.y, c.x1, c.y1, c.height_m) for c in clutter if c.kind == "wall"],
                    dtype=float).reshape(-1, 5)


def sample_points(camera: StereoCamera, mount_x: float, mount_y: float, person: PedestrianState,
                  look: Appearance) -> np.ndarray:
    """``(S, 3)`` world points on the person's silhouette seen from the mount, m."""
    dx, dy = person.x - mount_x, person.y - mount_y
    norm = float(np.hypot(dx, dy)) or 1.0
    across = np.array([-dy / norm, dx / norm])
    half = look.shoulder_width_m / 2.0
    offsets = np.array(SAMPLE_ACROSS) * half
    heights = np.array(SAMPLE_HEIGHTS) * look.height_m
    xy = np.array([person.x, person.y])[None, :] + offsets[:, None] * across[None, :]
    return np.array([(x, y, z) for z in heights for x, y in xy])


def _blocked_by_cylinders(eye: np.ndarray, points: np.ndarray, cylinders: np.ndarray) -> np.ndarray:
    """Per point: the segment eye -> point passes through one of the cylinders before the point."""
    if len(cylinders) == 0:
        return np.zeros(len(points), dtype=bool)
    d = points[:, None, :2] - eye[None, None, :2]                  # (S, 1, 2) horizontal direction
    m = eye[None, None, :2] - cylinders[None, :, :2]                # (1, K, 2) eye relative to each axis
    a = (d * d).sum(-1)                                             # (S, 1)
    b = 2.0 * (d * m).sum(-1)                                       # (S, K)
    c = (m * m).sum(-1) - cylinders[None, :, 2] ** 2                # (1, K)
    disc = b * b - 4.0 * a * c
    root = np.sqrt(np.maximum(disc, 0.0))
    t0 = (-b - root) / (2.0 * a)
    t1 = (-b + root) / (2.0 * a)
    lo, hi = np.maximum(t0, 0.0), np.minimum(t1, 1.0 - 1e-9)       # the part of the segment inside, before the point
    # the ray's height is linear in t: its lowest point over [lo, hi] is at one end
    z0, dz = eye[2], points[:, 2:3] - eye[2]
    lowest = np.minimum(z0 + lo * dz, z0 + hi * dz)
    return ((disc > 0.0) & (lo < hi) & (lowest <= cylinders[None, :, 3])).any(axis=1)


def _blocked_by_walls(eye: np.ndarray, points: np.ndarray, walls: np.ndarray) -> np.ndarray:
    """Per point: the segment eye -> point crosses a wall panel below its top before the point."""
    if len(walls) == 0:
        return np.zeros(len(points), dtype=bool)
    d = points[:, None, :2] - eye[None, None, :2]                  # (S, 1, 2)
    e = walls[None, :, 2:4] - walls[None, :, 0:2]                   # (1, W, 2)
    w0 = walls[None, :, 0:2] - eye[None, None, :2]                  # (1, W, 2)
    den = d[..., 0] * e[..., 1] - d[..., 1] * e[..., 0]             # cross(d, e)
    safe = np.where(np.abs(den) > 1e-12, den, 1.0)
    t = (w0[..., 0] * e[..., 1] - w0[..., 1] * e[..., 0]) / safe    # along the segment eye -> point
    s = (w0[..., 0] * d[..., 1] - w0[..., 1] * d[..., 0]) / safe    # along the wall
    z = eye[2] + t * (points[:, 2:3] - eye[2])
    return ((np.abs(den) > 1e-12) & (t > 0.0) & (t < 1.0) & (s >= 0.0) & (s <= 1.0)
            & (z <= walls[None, :, 4])).any(axis=1)


def visible_fractions(camera: StereoCamera, x: float, y: float, yaw: float,
                      people: Sequence[tuple[PedestrianState, Appearance]],
                      clutter: Sequence[Clutter] = ()) -> np.ndarray:
    """Share of each person's sample points the camera sees (0 for someone not present).

    Parameters
    ----------
    camera
        The stereo camera (its mount, height, fields of view and depth range).
    x, y, yaw
        Vehicle pose, m and rad.
    people
        Everyone in the scene: ``(state, appearance)``.
    clutter
        The scene's static objects.
    """
    mx, my = camera.mount_position(x, y, yaw)
    eye = np.array([mx, my, camera.height_m])
    cylinders, walls = _cylinders(people, clutter), _walls(clutter)
    out = np.zeros(len(people))
    for i, (person, look) in enumerate(people):
        if not person.present:
            continue
        points = sample_points(camera, mx, my, person, look)
        fwd, left = camera.relative(x, y, yaw, points[:, 0], points[:, 1])
        seen = camera.in_view(fwd, left, points[:, 2])
        others = cylinders[cylinders[:, 4] != i]
        seen &= ~_blocked_by_cylinders(eye, points, others) & ~_blocked_by_walls(eye, points, walls)
        out[i] = seen.mean()
    return out


def visible(camera: StereoCamera, x: float, y: float, yaw: float,
            people: Sequence[tuple[PedestrianState, Appearance]], clutter: Sequence[Clutter] = ()) -> np.ndarray:
    """Per person: at least :data:`VISIBLE_FRACTION` of the body is seen."""
    return visible_fractions(camera, x, y, yaw, people, clutter) >= VISIBLE_FRACTION


def leader_fractions(camera: StereoCamera, car: tuple[np.ndarray, np.ndarray, np.ndarray],
                     leader: tuple[np.ndarray, np.ndarray], leader_look: Appearance,
                     others: tuple[np.ndarray, np.ndarray, np.ndarray], other_looks: Sequence[Appearance],
                     steps: Sequence[int] | np.ndarray, clutter: Sequence[Clutter] = ()) -> np.ndarray:
    """The leader's visible fraction at each of ``steps`` of an episode given step by step.

    Parameters
    ----------
    camera
        The stereo camera.
    car
        ``(x, y, yaw)`` of the vehicle per step, m and rad, each ``(N,)``.
    leader
        ``(x, y)`` of the leader per step, m (present at every step asked for).
    leader_look, other_looks
        Appearances of the leader and of each other person.
    others
        ``(x, y, present)`` of the other people, each ``(N, M)``.
    steps
        Which steps to ray-cast.
    clutter
        The scene's static objects (none: people alone hide the leader).
    """
    (cx, cy, cyaw), (lx, ly), (ox, oy, op) = car, leader, others
    out = np.zeros(len(steps))
    for n, step in enumerate(steps):
        k = int(step)
        people = [(PedestrianState(lx[k], ly[k], 0.0, 0.0, True), leader_look)]
        people += [(PedestrianState(ox[k, j], oy[k, j], 0.0, 0.0, bool(op[k, j])), look)
                   for j, look in enumerate(other_looks)]
        out[n] = visible_fractions(camera, cx[k], cy[k], cyaw[k], people, clutter)[0]
    return out

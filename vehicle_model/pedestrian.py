"""The walking pedestrian: appearance, scripted walk plans and their playback.

A walk is a piecewise-linear path in the world frame with a speed per leg
and optional pauses (a :class:`WalkPlan`).  Playback is exact: at time t the
pedestrian is at the linear interpolation of the knots, so any control rate
samples the same path.  A plan may also say when the pedestrian leaves the
scene for good (``vanish_at_s``): from then on nothing can see it.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np

from vehicle_model.errors import ConfigError
from vehicle_model.validation import require_finite, require_non_negative, require_positive


@dataclass(frozen=True)
class Appearance:
    """What the camera sees of a pedestrian (sizes in m, colours as RGB 0-255)."""

    id: str
    height_m: float
    shoulder_width_m: float
    shirt_rgb: tuple[int, int, int]
    trousers_rgb: tuple[int, int, int]
    skin_rgb: tuple[int, int, int]
    hair_rgb: tuple[int, int, int]
    body_radius_m: float = 0.25

    def __post_init__(self) -> None:
        require_positive(self, "height_m", "shoulder_width_m", "body_radius_m")

    @property
    def detection_height_m(self) -> float:
        """Height of the point the detector must see (upper thigh, 0.4 of the height), m.

        Low enough that a pedestrian is seen down to the stereo camera's
        minimum range: a person detector still finds the legs and hips when
        the head and shoulders have left the top of the image.
        """
        return 0.4 * self.height_m

    @property
    def descriptor(self) -> tuple[float, ...]:
        """What a re-identification model would see of this person, without noise.

        Shirt and trousers RGB scaled to 0-1, then half the height in m: seven
        numbers on comparable scales.  A look-alike's lies close to its
        original's (e.g. ``A-lookalike`` within 0.1 of ``A``).
        """
        return (*(c / 255.0 for c in self.shirt_rgb), *(c / 255.0 for c in self.trousers_rgb), self.height_m / 2.0)


APPEARANCES: dict[str, Appearance] = {
    "A": Appearance("A", 1.80, 0.46, (200, 40, 40), (40, 60, 140), (224, 172, 140), (60, 40, 20)),
    "B": Appearance("B", 1.62, 0.40, (40, 150, 70), (30, 30, 30), (150, 100, 70), (20, 20, 20)),
    # bystanders: other clothes and heights
    "C": Appearance("C", 1.92, 0.50, (40, 90, 200), (120, 110, 100), (120, 80, 55), (30, 25, 20)),
    "D": Appearance("D", 1.55, 0.38, (235, 200, 50), (70, 70, 75), (230, 185, 155), (150, 90, 40)),
    "E": Appearance("E", 1.72, 0.44, (140, 140, 145), (25, 35, 60), (190, 140, 105), (90, 90, 90)),
    "F": Appearance("F", 1.25, 0.32, (230, 110, 170), (60, 110, 170), (215, 165, 130), (110, 60, 20)),
    # look-alikes of the two leaders: near their clothes and height, not equal
    "A-lookalike": Appearance("A-lookalike", 1.77, 0.45, (185, 50, 45), (45, 55, 125), (215, 165, 130),
                              (50, 35, 20)),
    "B-lookalike": Appearance("B-lookalike", 1.65, 0.41, (50, 140, 75), (35, 35, 40), (160, 110, 80),
                              (25, 20, 20)),
}
#: The looks the v1 scenarios and suites draw leaders from (frozen: the suites' digests depend on it).
LEADER_APPEARANCES_V1 = ("A", "B")


#: Prefix of a generated appearance: ``gen-<seed>`` is drawn from its seed (:func:`generated_appearance`).
GENERATED_PREFIX = "gen-"
#: Suffix of a look-alike: ``<id>~<seed>`` is the look-alike of ``<id>`` drawn from its seed (:func:`lookalike`).
LOOKALIKE_MARK = "~"
#: Heights a generated person is drawn from (uniform), m; their shoulders are this share of the height.
GENERATED_HEIGHT_M = (1.2, 2.0)
SHOULDER_SHARE = 0.255
#: Skin tones a generated person is drawn from, RGB 0-255.
SKIN_TONES = ((224, 172, 140), (190, 140, 105), (150, 100, 70), (120, 80, 55), (230, 185, 155))
#: Largest change of each colour channel (0-255) and of the height (m) from a person to their look-alike.
LOOKALIKE_COLOUR_STEP = 20
LOOKALIKE_HEIGHT_STEP_M = 0.05


def _seeded(text: str, what: str) -> int:
    if not text.isdigit():
        raise ConfigError(f"unknown pedestrian {what!r}: a generated id is gen-<seed> and a look-alike "
                          f"<id>~<seed>, seeds >= 0 (known: {sorted(APPEARANCES)})")
    return int(text)


def generated_appearance(seed: int) -> Appearance:
    """A person drawn from ``seed``: shirt and trousers uniform over RGB, height uniform in :data:`GENERATED_HEIGHT_M`.

    The same seed always gives the same person (``gen-<seed>``): a drive log
    or scenario names them by id and every reader re-draws them.  Training
    and evaluation sets take their people from disjoint seed ranges, so an
    evaluation can hold people nobody trained on.
    """
    rng = np.random.default_rng([seed, 0x9E0])
    height = float(rng.uniform(*GENERATED_HEIGHT_M))
    shirt, trousers = (tuple(int(c) for c in rng.integers(0, 256, 3)) for _ in range(2))
    skin = SKIN_TONES[int(rng.integers(len(SKIN_TONES)))]
    hair = tuple(int(c) for c in rng.integers(10, 120, 3))
    return Appearance(f"{GENERATED_PREFIX}{seed}", round(height, 3), round(SHOULDER_SHARE * height, 3),
                      shirt, trousers, skin, hair)  # type: ignore[arg-type]


def lookalike(of: Appearance, seed: int) -> Appearance:
    """A look-alike of ``of`` drawn from ``seed``: every colour channel and the height moved a little, never equal.

    Each shirt and trouser channel moves by 6 to :data:`LOOKALIKE_COLOUR_STEP`
    (0-255, clipped) and the height by 0.02 to
    :data:`LOOKALIKE_HEIGHT_STEP_M` m, each with a random sign: the
    descriptor (:attr:`Appearance.descriptor`) lies within about 0.1 of the
    original's, as the named look-alikes' do.
    """
    rng = np.random.default_rng([seed, 0x10A])

    def moved(rgb: tuple[int, int, int]) -> tuple[int, int, int]:
        steps = rng.integers(6, LOOKALIKE_COLOUR_STEP + 1, 3) * rng.choice([-1, 1], 3)
        out = np.array(rgb) + steps
        out = np.where((out < 0) | (out > 255), np.array(rgb) - steps, out)  # move the other way at the ends
        return tuple(int(c) for c in out)  # type: ignore[return-value]

    height = of.height_m + float(rng.uniform(0.02, LOOKALIKE_HEIGHT_STEP_M)) * float(rng.choice([-1.0, 1.0]))
    return dataclasses.replace(of, id=f"{of.id}{LOOKALIKE_MARK}{seed}", height_m=round(height, 3),
                               shoulder_width_m=round(of.shoulder_width_m * height / of.height_m, 3),
                               shirt_rgb=moved(of.shirt_rgb), trousers_rgb=moved(of.trousers_rgb))


@functools.lru_cache(maxsize=4096)
def appearance(pedestrian_id: str) -> Appearance:
    """The appearance named ``pedestrian_id``.

    ``"A"``, ``"C"``, ``"A-lookalike"``, ... (:data:`APPEARANCES`), a
    generated person ``"gen-<seed>"`` (:func:`generated_appearance`), or a
    look-alike of any of these ``"<id>~<seed>"`` (:func:`lookalike`; marks
    chain: ``"gen-7~1~2"``).

    Raises
    ------
    ConfigError
        Naming an id that is none of these.
    """
    if pedestrian_id in APPEARANCES:
        return APPEARANCES[pedestrian_id]
    base, mark, seed = pedestrian_id.rpartition(LOOKALIKE_MARK)
    if mark:
        return lookalike(appearance(base), _seeded(seed, pedestrian_id))
    if pedestrian_id.startswith(GENERATED_PREFIX):
        return generated_appearance(_seeded(pedestrian_id[len(GENERATED_PREFIX):], pedestrian_id))
    raise ConfigError(f"unknown pedestrian {pedestrian_id!r} (known: {sorted(APPEARANCES)}, gen-<seed>, "
                      "<id>~<seed>)")


@dataclass(frozen=True)
class Waypoint:
    """Walk in a straight line to ``(x, y)`` (m) at ``speed_mps`` (m/s, > 0)."""

    x: float
    y: float
    speed_mps: float

    def __post_init__(self) -> None:
        require_finite(self, "x", "y")
        require_positive(self, "speed_mps")


@dataclass(frozen=True)
class Pause:
    """Stand still for ``duration_s`` (s, >= 0)."""

    duration_s: float

    def __post_init__(self) -> None:
        require_non_negative(self, "duration_s")


Leg = Waypoint | Pause


def _append_point(columns: tuple[list[float], ...], values: tuple[float, ...]) -> None:
    for column, value in zip(columns, values):
        column.append(value)


@dataclass(frozen=True, eq=False)
class WalkPlan:
    """Knots of a piecewise-linear walk.

    Attributes
    ----------
    times_s, xs_m, ys_m
        Arrays ``(K,)``: when the pedestrian is at each knot.
    headings_rad, speeds_mps
        Arrays ``(K,)``: heading and speed on the segment that starts at each
        knot (the last entry holds after the walk ends).
    vanish_at_s
        Time the pedestrian leaves the scene for good (``inf``: never), s.
    pedestrian_id
        ``"A"`` or ``"B"``.
    """

    times_s: np.ndarray
    xs_m: np.ndarray
    ys_m: np.ndarray
    headings_rad: np.ndarray
    speeds_mps: np.ndarray
    vanish_at_s: float = math.inf
    pedestrian_id: str = "A"

    @classmethod
    def from_legs(cls, start: tuple[float, float], legs: Iterable[Leg], *,
                  start_heading_rad: float = 0.0, speed_scale: float = 1.0,
                  start_delay_s: float = 0.0, vanish_at_s: float = math.inf,
                  pedestrian_id: str = "A") -> "WalkPlan":
        """Build a plan from a start point and a sequence of legs.

        Parameters
        ----------
        start
            Start position ``(x, y)``, m.
        legs
            :class:`Waypoint` and :class:`Pause` items in order.
        start_heading_rad
            Heading while standing before the first move, rad.
        speed_scale
            Factor applied to every leg's speed (a sweep condition).
        start_delay_s
            Standing time before the first leg, s.
        """
        if not (math.isfinite(speed_scale) and speed_scale > 0):
            raise ConfigError(f"speed_scale must be > 0, got {speed_scale!r}")
        appearance(pedestrian_id)
        t, x, y, heading = 0.0, float(start[0]), float(start[1]), float(start_heading_rad)
        times, xs, ys, headings, speeds = [t], [x], [y], [heading], [0.0]
        if start_delay_s > 0:
            t += start_delay_s
            _append_point((times, xs, ys, headings, speeds), (t, x, y, heading, 0.0))
        for leg in legs:
            if isinstance(leg, Pause):
                if leg.duration_s == 0:
                    continue
                t += leg.duration_s
                speeds[-1], headings[-1] = 0.0, heading
            elif isinstance(leg, Waypoint):
                dist = math.hypot(leg.x - x, leg.y - y)
                if dist == 0:
                    continue
                speed = leg.speed_mps * speed_scale
                heading = math.atan2(leg.y - y, leg.x - x)
                speeds[-1], headings[-1] = speed, heading
                t += dist / speed
                x, y = float(leg.x), float(leg.y)
            else:
                raise ConfigError(f"a walk leg must be a Waypoint or a Pause, got {leg!r}")
            _append_point((times, xs, ys, headings, speeds), (t, x, y, heading, 0.0))
        return cls(np.array(times), np.array(xs), np.array(ys), np.array(headings),
                   np.array(speeds), float(vanish_at_s), pedestrian_id)

    @property
    def duration_s(self) -> float:
        """Time at which the last leg ends, s."""
        return float(self.times_s[-1])

    @property
    def appearance(self) -> Appearance:
        """The pedestrian's look."""
        return appearance(self.pedestrian_id)


@dataclass(frozen=True)
class PedestrianState:
    """Pedestrian at one instant.

    Position (m), heading (rad), speed (m/s), presence, and the distance
    walked so far (m; it drives the gait of the rendered figure).
    """

    x: float
    y: float
    heading: float
    speed: float
    present: bool
    distance_m: float = 0.0


class Walker:
    """Plays a :class:`WalkPlan` back for one world, for times that never decrease."""

    def __init__(self, plan: WalkPlan) -> None:
        self.plan = plan
        self._times = plan.times_s.tolist()
        self._xs, self._ys = plan.xs_m.tolist(), plan.ys_m.tolist()
        self._headings, self._speeds = plan.headings_rad.tolist(), plan.speeds_mps.tolist()
        self._walked = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(plan.xs_m), np.diff(plan.ys_m)))]).tolist()
        self._k = 0

    def at(self, t: float) -> PedestrianState:
        """State at time ``t`` (s); ``t`` must not go back in time between calls."""
        times, k, last = self._times, self._k, len(self._times) - 1
        while k < last and t >= times[k + 1]:
            k += 1
        self._k = k
        present = t < self.plan.vanish_at_s
        if k == last:
            return PedestrianState(self._xs[k], self._ys[k], self._headings[k], 0.0, present, self._walked[k])
        frac = (t - times[k]) / (times[k + 1] - times[k])
        x = self._xs[k] + frac * (self._xs[k + 1] - self._xs[k])
        y = self._ys[k] + frac * (self._ys[k + 1] - self._ys[k])
        walked = self._walked[k] + frac * (self._walked[k + 1] - self._walked[k])
        return PedestrianState(x, y, self._headings[k], self._speeds[k], present, walked)


class BatchWalker:
    """Plays many walk plans back at once: arrays of shape ``(n,)`` per quantity."""

    def __init__(self, plans: Sequence[WalkPlan]) -> None:
        n = len(plans)
        width = max(len(p.times_s) for p in plans)
        self.times = np.full((n, width + 1), np.inf)
        self.xs = np.zeros((n, width + 1))
        self.ys = np.zeros((n, width + 1))
        self.headings = np.zeros((n, width + 1))
        self.speeds = np.zeros((n, width + 1))
        self.last = np.array([len(p.times_s) - 1 for p in plans])
        for i, p in enumerate(plans):
            k = len(p.times_s)
            self.times[i, :k] = p.times_s
            for dest, src in ((self.xs, p.xs_m), (self.ys, p.ys_m), (self.headings, p.headings_rad)):
                dest[i, :k], dest[i, k:] = src, src[-1]
            self.speeds[i, :k] = p.speeds_mps
        self.vanish_at = np.array([p.vanish_at_s for p in plans])
        self.rows = np.arange(n)
        self.k = np.zeros(n, dtype=np.int64)

    def at(self, t: float) -> tuple[np.ndarray, ...]:
        """``(x, y, heading, speed, present)`` arrays at time ``t`` (s), never going back."""
        rows, k = self.rows, self.k
        while True:
            move = t >= self.times[rows, k + 1]
            if not move.any():
                break
            k += move
        t0, t1 = self.times[rows, k], self.times[rows, k + 1]
        ended = k >= self.last
        span = np.where(ended, 1.0, t1 - t0)
        frac = np.where(ended, 0.0, (t - t0) / span)
        x0, y0 = self.xs[rows, k], self.ys[rows, k]
        x = x0 + frac * (self.xs[rows, k + 1] - x0)
        y = y0 + frac * (self.ys[rows, k + 1] - y0)
        speed = np.where(ended, 0.0, self.speeds[rows, k])
        return x, y, self.headings[rows, k], speed, t < self.vanish_at

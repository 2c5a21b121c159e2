"""The onboard runtime: the 15 Hz loop that senses, runs the follower, muxes, shapes and sends.

One tick (all stages timed):

1. *sense*: the newest observation from the source (camera, simulated car, replay), its odometry
   replaced by the board's wheel encoder's where the calibration declares one (:mod:`onboard.odometry`);
2. *act*: the active follower's worker process answers it (waited for up to
   ``act_budget`` of the period; a command older than
   ``max_command_age_ticks`` counts as missing); a shadow follower, if a swap
   is under way, computes too, its command only logged;
3. *safety/mux/shape*: the follower's command through the TTC brake (its own
   detector-v2 worker: :mod:`onboard.safety`; ``safety="none"`` to measure
   without it, said in the log), then e-stop > teleop > follower, each with
   its timeout, then the slew limiter; the watchdog trips on a follower that raises, returns
   non-finite commands or misses ``watchdog_misses`` deadlines in a row;
4. *send*: one framed command to the board, its telemetry read back.

The host trusts the board's telemetry, not its own intent: while the board
is not driving (``disarmed``: power-on, reset, a latched failsafe or
e-stop, an arm not yet confirmed) or its telemetry is stale (``link-lost``)
the runtime says so in its mode, and the slew limiter starts from rest once
the board reports it does not drive, never from what the runtime last meant
to send; while telemetry is stale it holds its course.  (Frames lost for
less than the board's failsafe time still let the next applied one move
that many ticks' slew: the telemetry's lag on a loaded link cannot be told
from a loss, so the runtime does not re-base on it.)  With a link
that auto-arms (the simulated car) the runtime arms the board at start; on a
real car the operator arms it (:meth:`Onboard.release`).

One operator at a time: a teleop client claims the car (``operator``
request, ``claim``); while its heartbeat is fresh another's claim is refused
and teleop or heartbeats from any other client are ignored (counted); a
claim whose heartbeat was lost for ``deadman_s`` lapses (its deadman has
tripped by then).  Heartbeats and teleop that name no client (``ftl estop``
era scripts) count only while nobody holds the claim.

A swap builds the new follower in its own process off the loop, primes it
with the recent observations, runs it in shadow for ``shadow_ticks`` and hands
over at a tick boundary; a follower that fails to build, raises or returns
non-finite commands in shadow is refused and the running one keeps driving.
Swaps asked for during a swap wait in a queue (``max_queued_swaps``) and
start in turn; one still building or shadowing when the run ends is reported
``abandoned``.

Who owns what in :class:`Onboard`: the loop's thread (the caller of
:meth:`Onboard.run`) owns every field and is the only one to read or write
them, but for three doors other threads use through methods: zenoh's
callback threads call :meth:`Onboard.submit_request` (a queue the loop
drains at the start of a tick, answering through the given callback),
:meth:`Onboard.heartbeat` and :meth:`Onboard.teleop` (each one assignment of
an immutable value, read by the loop; they read :attr:`Onboard.operator`,
which only the loop writes); sinks are added with
:meth:`Onboard.add_sink` before :meth:`Onboard.run` and are then called on
the loop's thread with each :class:`~onboard.records.Record`.  The
followers live in their worker processes (:mod:`onboard.worker`) and reach
the loop only as typed messages over a pipe.
"""

from __future__ import annotations

import collections
import dataclasses
import math
import threading
from dataclasses import dataclass, field
from typing import Any, Callable

from onboard.aggregates import Series
from onboard.calibration import Calibration
from onboard.clock import MONOTONIC, Clock
from onboard.link import SerialLink
from onboard.log_queue import QueuedLog
from onboard.mux import NEUTRAL, CommandMux, SlewLimiter
from onboard.odometry import WheelOdometry
from onboard.rate import Ratekeeper
from onboard.records import (
    CameraFrameRecord,
    CommandRecord,
    EstopEvent,
    FollowerCommandRecord,
    LinkRecord,
    MetaRecord,
    ModeRecord,
    ObservationRecord,
    Record,
    SafetyEvent,
    SceneRecord,
    ShadowRecord,
    SwapEvent,
    TimingRecord,
    TruthRecord,
    WatchdogEvent,
)
from onboard.runlog import RunLog
from onboard.safety import OnboardSafety
from onboard.scene import compress_left_eye, people_of
from onboard.sources import ObservationSource
from onboard.worker import FollowerProcess, FollowerWorker, Result, WorkerFactory
from vehicle_model.actuators import Command
from vehicle_model.errors import ConfigError, FtlError
from vehicle_model.sensors import Observation, Odometry

#: The runtime's modes: who drives, or why nobody does (``disarmed``: the board waits for an ARM; ``link-lost``:
#: its telemetry is stale).
MODES = ("follow", "teleop", "estop", "fallback", "idle", "disarmed", "link-lost")


@dataclass(frozen=True)
class OnboardSettings:
    """How the runtime runs.

    Attributes
    ----------
    car
        The car's name (zenoh key expressions ``ftl/<car>/...``).
    rate_hz
        Loop rate, Hz (the followers' control rate).
    shadow_ticks
        Ticks a new follower runs in shadow before it takes over.
    prime_ticks
        Recent observations a new follower is primed with (its tracker, its frame window).
    act_budget
        Share of the period the loop waits for the follower's command.
    max_command_age_ticks
        A follower command older than this many ticks counts as missing.
    watchdog_misses
        Deadlines in a row a follower may miss before the watchdog trips.
    deadman_s
        An attached operator's heartbeat lost this long stops the car, s.
    seed
        Seeds the followers.
    worker_threads
        Threads per follower worker (numba, torch, BLAS, onnxruntime).
    max_queued_swaps
        Swap requests that may wait while a swap is under way (more are refused).
    log_images
        Log and serve the camera's left eye (JPEG) where a log or a live view takes it.
    safety
        The safety filter under the follower: ``ttc`` (the default) or ``none``.
    safety_max_age_ticks
        Detections of the filter older than this many ticks make it stale: it brakes.
    """

    car: str = "sim"
    rate_hz: float = 15.0
    shadow_ticks: int = 15
    prime_ticks: int = 15
    act_budget: float = 0.6
    max_command_age_ticks: int = 2
    watchdog_misses: int = 3
    deadman_s: float = 0.5
    seed: int = 0
    worker_threads: int = 1
    max_queued_swaps: int = 8
    log_images: bool = True
    safety: str = "ttc"
    safety_max_age_ticks: int = 3

    def __post_init__(self) -> None:
        for name in ("rate_hz", "shadow_ticks", "prime_ticks", "watchdog_misses", "deadman_s", "max_queued_swaps"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"onboard: {name} must be positive, got {getattr(self, name)!r}")
        if not 0.0 < self.act_budget < 1.0:
            raise ConfigError(f"onboard: act_budget must be in (0, 1), got {self.act_budget!r}")
        if self.safety not in ("none", "ttc"):
            raise ConfigError(f"onboard: safety must be none or ttc, got {self.safety!r}")


class StopAndHold:
    """The default safe follower: neutral steering, zero throttle (the ESC brakes), always."""

    id = "stop-and-hold"
    modes = ("stop",)
    mode = "stop"

    def act(self, obs: Observation) -> Command:
        """Brake."""
        return Command(0.0, 0.0)


@dataclass
class Swap:
    """A swap under way."""

    to: str
    worker: FollowerWorker
    requested_tick: int
    requested_at: float
    phase: str = "building"
    shadow_done: int = 0


#: Events kept per kind in :class:`Stats` (the newest; the counts keep counting).
MAX_EVENTS = 1000


@dataclass
class Stats:
    """What the run measured, in memory that does not grow with the run's length.

    Attributes
    ----------
    steps
        Ticks run.
    stage_s
        Each stage's durations, s (streaming quantiles).
    frame_to_link_s
        Per follower, the time from a tick's start to its command on the link, s.
    max_step
        The largest tick-to-tick change of the command sent: steering and throttle, RC.
    swaps, refused, trips, abandoned
        The newest ``MAX_EVENTS`` handovers, refused swaps, watchdog trips and swaps the run's end cut
        short; ``counts`` counts every one.
    """

    steps: int = 0
    stage_s: dict[str, Series] = field(default_factory=lambda: {s: Series() for s in
                                                                 ("sense", "act", "mux", "send", "tick")})
    frame_to_link_s: dict[str, Series] = field(default_factory=dict)
    max_step: list[float] = field(default_factory=lambda: [0.0, 0.0])
    last_sent: tuple[float, float] | None = None
    swaps: collections.deque[dict[str, Any]] = field(default_factory=lambda: collections.deque(maxlen=MAX_EVENTS))
    refused: collections.deque[dict[str, Any]] = field(default_factory=lambda: collections.deque(maxlen=MAX_EVENTS))
    trips: collections.deque[dict[str, Any]] = field(default_factory=lambda: collections.deque(maxlen=MAX_EVENTS))
    abandoned: collections.deque[dict[str, Any]] = field(
        default_factory=lambda: collections.deque(maxlen=MAX_EVENTS))
    counts: collections.Counter[str] = field(default_factory=collections.Counter)

    def event(self, kind: str, record: dict[str, Any]) -> None:
        """Keep one event of ``kind`` (``swaps``, ``refused``, ``trips``, ``abandoned``) and count it."""
        getattr(self, kind).append(record)
        self.counts[kind] += 1

    def sent(self, steering: float, throttle: float) -> None:
        """The command sent this tick (RC): keeps the largest step."""
        if self.last_sent is not None:
            self.max_step[0] = max(self.max_step[0], abs(steering - self.last_sent[0]))
            self.max_step[1] = max(self.max_step[1], abs(throttle - self.last_sent[1]))
        self.last_sent = (steering, throttle)


class Onboard:
    """The runtime of one car.

    Parameters
    ----------
    source
        Where observations come from.
    link
        The board.
    follower_id, params
        The follower to start with.
    calibration
        The car's calibration (slew limits).
    settings
        Loop settings.
    log
        The run's MCAP log (None: no log): a :class:`~onboard.runlog.RunLog`, or one behind its own thread
        (:class:`~onboard.log_queue.QueuedLog`, as ``ftl onboard`` runs it).
    meta
        What the run is about, logged first (``scenario`` for a simulated car).
    frame_size
        ``(height, width)`` of the camera's frames, px; a follower that reads
        frames of another size is refused (None: not checked).
    safe_follower
        What drives after a watchdog trip (default :class:`StopAndHold`);
        it runs in the loop's process and must be fast.
    clock
        The clock of the loop, its deadlines, the swap phases, the watchdog
        and the deadman (default: the monotonic clock; tests use a
        :class:`~onboard.clock.FakeClock`).
    worker_factory
        How a follower's worker is built (default :class:`FollowerProcess`;
        :class:`~onboard.worker.InProcessWorker` on a fake clock).
    keep_records
        Keep every record in :attr:`memory` (the simulated car's run summary converts them into a
        trajectory; tests read them).  It grows with the run: a real car keeps only :attr:`latest`.
    """

    def __init__(self, source: ObservationSource, link: SerialLink, follower_id: str, *,
                 params: dict[str, Any] | None = None, calibration: Calibration | None = None,
                 settings: OnboardSettings | None = None, log: RunLog | QueuedLog | None = None,
                 safe_follower: Any = None, meta: dict[str, Any] | None = None,
                 frame_size: tuple[int, int] | None = None, clock: Clock = MONOTONIC,
                 worker_factory: WorkerFactory = FollowerProcess, keep_records: bool = False) -> None:
        self.source, self.link, self.log = source, link, log
        self.clock, self.worker_factory = clock, worker_factory
        unknown = sorted(set(meta or {}) - {"scenario"})
        if unknown:
            raise ConfigError(f"Onboard meta: unknown key(s) {unknown} (it holds the simulated car's 'scenario')")
        self.scenario = str((meta or {}).get("scenario", ""))
        self.frame_size = frame_size
        self.settings = settings or OnboardSettings()
        self.calibration = calibration or link.calibration
        self.period_s = 1.0 / self.settings.rate_hz
        self.mux = CommandMux()
        self.slew = SlewLimiter(self.calibration, self.period_s)
        #: The board's encoder odometry (None: the calibration declares no encoder; the source's is used).
        self.odometry = WheelOdometry(self.calibration) if self.calibration.encoder_m_per_edge is not None else None
        self.safe = safe_follower or StopAndHold()
        self.history: collections.deque[Observation] = collections.deque(maxlen=self.settings.prime_ticks)
        self.stats = Stats()
        self.swap: Swap | None = None
        self.queued_swaps: collections.deque[tuple[str, dict[str, Any]]] = collections.deque()
        self.tick_mode = "idle"
        self.requests: collections.deque[tuple[str, dict[str, Any], Callable[[dict[str, Any]], None]]] = \
            collections.deque()
        #: Every record goes to each sink ``sink(record)``: the MCAP log, zenoh, the run's memory (add with
        #: :meth:`add_sink`).
        self.sinks: list[Callable[[Record], None]] = [] if log is None else [log.write]
        #: Whether a sink takes camera frames (the log, a live view: an object with ``wants_images``).
        self.images = log is not None
        #: The newest record of each topic.
        self.latest: dict[str, Record] = {}
        self.sinks.append(lambda record: self.latest.__setitem__(record.TOPIC, record))
        #: Every record by topic, if ``keep_records``.
        self.memory: dict[str, list[Record]] = collections.defaultdict(list)
        if keep_records:  # not the camera's frames: they would grow it by a frame a tick
            self.sinks.append(lambda record: None if isinstance(record, CameraFrameRecord) else
                              self.memory[record.TOPIC].append(record))
        self._estop_seen: str | None = None
        self.heartbeat_at: float | None = None
        #: The teleop client holding the car (None: nobody); written on the loop's thread only.
        self.operator: str | None = None
        self._misses = 0
        #: The TTC brake under the follower (None: ``safety="none"``).
        self.safety = OnboardSafety(self.settings.safety_max_age_ticks) if self.settings.safety == "ttc" else None
        #: The active follower's worker; None after a watchdog trip (the safe follower drives: ``fallback``).
        try:
            self.active: FollowerWorker | None = self._build(follower_id, params or {})
        except BaseException:
            if self.safety is not None:
                self.safety.close()
            raise
        self.active_id = follower_id
        self.k = 0
        self.t0 = self.clock.now()

    # -- followers -------------------------------------------------------
    def _build(self, follower_id: str, params: dict[str, Any]) -> FollowerWorker:
        """Build the first follower (blocking: the loop has not started)."""
        worker = self.worker_factory(follower_id, params, self.settings.seed, self.settings.worker_threads, self.clock)
        deadline = self.clock.now() + 120.0
        while worker.info is None and worker.error is None and self.clock.now() < deadline:
            worker.poll(0.1)
        try:
            if worker.info is None:
                raise ConfigError(f"follower {follower_id!r} failed to build: {worker.error or 'timed out'}")
            self._check_compatible(worker)
        except ConfigError:
            worker.stop()
            raise
        return worker

    def _check_compatible(self, worker: FollowerWorker) -> None:
        info = worker.info
        assert info is not None
        if not math.isclose(info.control_rate_hz, self.settings.rate_hz):
            raise ConfigError(f"{info.id} runs at {info.control_rate_hz} Hz, the loop at {self.settings.rate_hz} Hz")
        if info.frame_size is not None and self.frame_size is not None and info.frame_size != self.frame_size:
            raise ConfigError(f"{info.id} reads {info.frame_size[0]}x{info.frame_size[1]} frames, the camera gives "
                              f"{self.frame_size[0]}x{self.frame_size[1]}")

    def request_swap(self, to: str, params: dict[str, Any] | None = None) -> str:
        """Start a swap to follower ``to``, or queue it behind the one under way; ``started`` or ``queued``.

        Raises
        ------
        ConfigError
            For an unknown follower, or when ``max_queued_swaps`` swaps already wait.
        """
        from followers.registry import spec

        spec(to)  # an unknown id raises here, naming the known ones
        if self.swap is not None:
            if len(self.queued_swaps) >= self.settings.max_queued_swaps:
                raise ConfigError(f"a swap to {self.swap.to} is in progress ({self.swap.phase}) and "
                                  f"{len(self.queued_swaps)} more wait; try again when they end")
            self.queued_swaps.append((to, dict(params or {})))
            self._emit(SwapEvent, event="queued", to=to, reason=f"behind {self.swap.to}")
            return "queued"
        self._start_swap(to, params or {})
        return "started"

    def _start_swap(self, to: str, params: dict[str, Any]) -> None:
        worker = self.worker_factory(to, params, self.settings.seed, self.settings.worker_threads, self.clock)
        self.swap = Swap(to, worker, self.k, self.clock.now())
        self._emit(SwapEvent, event="requested", to=to, reason="")

    def _next_swap(self) -> None:
        """The swap under way ended: start the next queued one."""
        self.swap = None
        if self.queued_swaps:
            self._start_swap(*self.queued_swaps.popleft())

    def _refuse(self, reason: str) -> None:
        swap = self.swap
        assert swap is not None
        self.stats.event("refused", {"t_s": round(self._t(), 3), "to": swap.to, "reason": reason})
        self._emit(SwapEvent, event="refused", to=swap.to, reason=reason)
        self._stop_later(swap.worker)
        self._next_swap()

    def _advance_swap(self, k: int, obs: Observation | None) -> None:
        swap = self.swap
        if swap is None:
            return
        worker = swap.worker
        worker.poll(0)
        if swap.phase == "handover":
            return
        if worker.error is not None:
            self._refuse(worker.error.splitlines()[0])
            return
        if swap.phase == "building":
            if worker.info is None:
                return
            try:
                self._check_compatible(worker)
            except ConfigError as err:
                self._refuse(str(err))
                return
            if self.history and worker.submit(k, list(self.history)):
                swap.phase = "shadow"
            return
        for result in worker.take_results():
            if result.k > swap.requested_tick:
                swap.shadow_done += 1
                self._emit(ShadowRecord, follower=swap.to, steering=result.command.steering,
                            throttle=result.command.throttle, mode=result.mode)
        if swap.shadow_done >= self.settings.shadow_ticks:
            swap.phase = "handover"  # at the end of this tick: the next tick's command is the new follower's
        elif obs is not None:
            worker.submit(k, [obs])

    def _hand_over(self, k: int) -> None:
        swap = self.swap
        assert swap is not None
        old, old_id = self.active, self.active_id
        self.active, self.active_id = swap.worker, swap.to
        self.active.clear_results()
        self._misses = 0
        if old is not None:
            self._stop_later(old)
        record = {"t_s": round(self._t(), 3), "from": old_id, "to": swap.to,
                  "shadow_ticks": swap.shadow_done, "handover_tick": k + 1,
                  "warmup_s": round(self.clock.now() - swap.requested_at, 3)}
        self.stats.event("swaps", record)
        self._emit(SwapEvent, event="handover", to=swap.to, reason="")
        self._next_swap()

    @staticmethod
    def _stop_later(worker: FollowerWorker) -> None:
        threading.Thread(target=worker.stop, daemon=True).start()

    def _trip(self, cause: str) -> None:
        follower = self.active_id
        self.stats.event("trips", {"t_s": round(self._t(), 3), "tick": self.k, "follower": follower, "cause": cause})
        self._emit(WatchdogEvent, follower=follower, cause=cause, fallback=self.safe.id)
        if self.active is not None:
            self._stop_later(self.active)
        self.active, self.active_id = None, self.safe.id
        self.mux.clear("follower")

    # -- operator --------------------------------------------------------
    def estop(self, cause: str) -> None:
        """Latch the e-stop."""
        self.mux.estop(cause)

    def release(self) -> None:
        """Release the e-stop and arm the board (retried until its telemetry confirms it; the mode says)."""
        self.mux.release()
        self.link.arm()

    def add_sink(self, sink: Callable[[Record], None]) -> None:
        """Have ``sink(record)`` called with every record from now on (on the loop's thread)."""
        self.sinks.append(sink)
        self.images |= bool(getattr(sink, "wants_images", False))

    def submit_request(self, kind: str, body: dict[str, Any], answer: Callable[[dict[str, Any]], None]) -> None:
        """Queue a control request (``swap``, ``estop``, ``status``) for the loop; ``answer`` gets its reply.

        Safe from any thread: the loop takes it at the start of its next tick.
        """
        self.requests.append((kind, body, answer))

    def _from_operator(self, client: str | None) -> bool:
        """Whether a heartbeat or teleop message of ``client`` counts (the claim's holder, or anyone if none)."""
        operator = self.operator
        if operator is None or client == operator:
            return True
        self.stats.counts["ignored_operator_messages"] += 1
        return False

    def heartbeat(self, client: str | None = None) -> None:
        """The operator's heartbeat arrived (the deadman is armed from the first one)."""
        if self._from_operator(client):
            self.heartbeat_at = self.clock.now()

    def teleop(self, command: Command, client: str | None = None) -> None:
        """A teleop command (wins over the follower while fresh)."""
        if self._from_operator(client):
            self.mux.set("teleop", command, self.clock.now())

    def _operator_request(self, body: dict[str, Any]) -> dict[str, Any]:
        """``claim`` the car for teleop client ``body["client"]``, or ``leave`` it."""
        client, action = body.get("client"), body.get("action")
        if not isinstance(client, str) or not client:
            raise ConfigError("operator: the request names no client")
        if action == "leave":
            if self.operator == client:
                self.operator = None  # its deadman stays armed: it trips deadman_s after the last heartbeat
            return {"ok": True, "operator": self.operator}
        if action != "claim":
            raise ConfigError(f"operator: unknown action {action!r} (claim or leave)")
        lapsed = self.heartbeat_at is None or self.clock.now() - self.heartbeat_at > self.settings.deadman_s
        if self.operator not in (None, client) and not lapsed:
            raise ConfigError(f"another teleop client ({self.operator}) is connected to car {self.settings.car!r}; "
                              "close it first")
        self.operator = client
        self.heartbeat_at = self.clock.now()  # the claim arms its deadman: heartbeats must follow
        return {"ok": True, "operator": client}

    def status(self) -> dict[str, Any]:
        """What the car is doing now."""
        s = self.link.stats
        age = None if self.link.telemetry_at is None else round(self.clock.now() - self.link.telemetry_at, 3)
        observation = self.latest.get(ObservationRecord.TOPIC)
        return {"car": self.settings.car, "tick": self.k, "mode": self.tick_mode, "follower": self.active_id,
                "swap": None if self.swap is None else {"to": self.swap.to, "phase": self.swap.phase},
                "queued_swaps": [to for to, _ in self.queued_swaps],
                "estop": self.mux.estop_cause, "board_state": s.board_state, "arm_pending": self.link.arm_pending,
                "deadline_misses": self.rate.deadline_misses if hasattr(self, "rate") else 0,
                "operator": self.operator,
                "speed_mps": observation.speed_mps if isinstance(observation, ObservationRecord) else None,
                "link": {"telemetry_age_s": age, "frames_rejected": s.frames_rejected,
                         "board_frames_rejected": s.board_frames_rejected,
                         "board_ms_since_valid": s.board_ms_since_valid, "resyncs": s.resyncs,
                         "board_resets": s.board_resets, "arm_failures": s.arm_failures}}

    def _serve_requests(self) -> None:
        while self.requests:
            kind, body, answer = self.requests.popleft()
            try:
                if kind == "swap":
                    state = self.request_swap(str(body.get("to")), body.get("params") or {})
                    answer({"ok": True, "swap": {"to": body.get("to"), "requested_tick": self.k, "state": state}})
                elif kind == "estop":
                    if body.get("action", "stop") == "release":
                        self.release()
                    else:
                        self.estop(str(body.get("cause", "operator")))
                    answer({"ok": True, "estop": self.mux.estop_cause, "arm_pending": self.link.arm_pending})
                elif kind == "operator":
                    answer(self._operator_request(body))
                else:
                    answer({"ok": True, **self.status()})
            except FtlError as err:
                answer({"ok": False, "error": str(err)})

    # -- the loop --------------------------------------------------------
    def _t(self) -> float:
        return self.clock.now() - self.t0

    def _emit(self, record_type: type[Record], **fields: Any) -> None:
        """Send one record of this tick to every sink (the MCAP log, zenoh, the live view, the run's memory)."""
        record = record_type(tick=self.k, t_s=self._t(), **fields)
        for sink in self.sinks:
            sink(record)

    def _act(self, k: int, obs: Observation | None, tick_start: float) -> tuple[Result | None, str]:
        """The active follower's command for this tick, or None; and the follower mode."""
        if self.active is None:  # fallback: the safe follower runs here
            command = self.safe.act(obs) if obs is not None else Command(0.0, 0.0)
            return Result(k, command, self.safe.mode, 0.0), self.safe.mode
        worker = self.active
        worker.poll(0)
        submitted = obs is not None and worker.submit(k, [obs])
        if submitted or worker.in_flight is not None:
            waited = worker.wait_result(worker.in_flight if worker.in_flight is not None else k,
                                        tick_start + self.settings.act_budget * self.period_s)
            if waited is None and worker.error is None:
                self._misses += 1
            elif waited is not None:
                self._misses = 0
        if worker.error is not None:
            self._trip(f"raised: {worker.error.splitlines()[0]}")
            return self._act(k, obs, tick_start)
        if self._misses >= self.settings.watchdog_misses:
            self._trip(f"missed {self._misses} deadlines in a row")
            return self._act(k, obs, tick_start)
        latest = worker.latest()
        if latest is None or k - latest.k > self.settings.max_command_age_ticks:
            return None, latest.mode if latest else "none"
        return latest, latest.mode

    def tick(self, k: int) -> None:
        """One tick of the loop."""
        self.k = k
        tick_start = self.clock.now()
        self._serve_requests()
        message = self.source.poll()
        obs = message.observation if message is not None else None
        if message is not None and obs is not None and self.odometry is not None:
            telemetry = self.link.telemetry
            # the newest telemetry (its age shows in the mode: link-lost past STALE_S); none yet: standing
            odometry = self.odometry.update(telemetry) if telemetry is not None else Odometry(0.0, 0.0)
            obs = dataclasses.replace(obs, odometry=odometry)
            message = dataclasses.replace(message, observation=obs)
        if obs is not None:
            self.history.append(obs)
        t_sense = self.clock.now()
        result, follower_mode = self._act(k, obs, tick_start)
        self._advance_swap(k, obs)
        braking = False
        if result is not None and self.safety is not None:
            filtered, decision = self.safety.step(k, obs, result.command)
            braking = decision is not None and decision.action == "brake"
            if decision is not None:
                self.stats.counts["safety_" + decision.action] += 1
                self._emit(SafetyEvent, action=decision.action, reason=decision.reason, cause=decision.cause,
                           ttc_s=decision.ttc_s, forward_m=decision.forward_m)
            result = dataclasses.replace(result, command=filtered)
        t_act = self.clock.now()
        if result is not None:
            self.mux.set("follower", result.command, t_act)
        if self.heartbeat_at is not None and t_act - self.heartbeat_at > self.settings.deadman_s:
            self.mux.estop("deadman: operator heartbeat lost")
        command, source = self.mux.output(t_act)
        if self.mux.estop_cause != self._estop_seen:
            cause = self.mux.estop_cause
            self._emit(EstopEvent, event="latched" if cause is not None else "released",
                       cause=cause if cause is not None else (self._estop_seen or ""))
            self._estop_seen = cause
        board = self.link.board_state
        if board in ("disarmed", "failsafe", "estop", "unknown"):
            self.slew.last = NEUTRAL  # the board puts out neutral (or brakes): a command starts from rest
        if self.link.arming and not command.emergency_stop:
            command = Command(command.steering, 0.0)  # the link holds the ESC at neutral: slew from there
        shaped = self.slew(command)
        if source == "estop":
            mode = "estop"
        elif board == "stale":
            mode = "link-lost"
        elif board != "running":
            mode = "disarmed"
        elif source == "teleop":
            mode = "teleop"
        elif self.active is None:
            mode = "fallback"
        else:
            mode = "follow" if source == "follower" else "idle"
        self.tick_mode = mode
        t_mux = self.clock.now()
        # the safety filter's brake: the ESC's brake pulse, unlatched, while the follower's (filtered) command is out
        steering_us, throttle_us, flags = self.link.send(shaped, brake=braking and source == "follower")
        self.link.poll()
        t_send = self.clock.now()
        self._record(k, message, result, follower_mode, source, shaped, (steering_us, throttle_us, flags), mode,
                     (tick_start, t_sense, t_act, t_mux, t_send))
        if self.swap is not None and self.swap.phase == "handover":
            started = self.clock.now()
            self._hand_over(k)
            self.stats.swaps[-1]["handover_ms"] = round((self.clock.now() - started) * 1e3, 3)

    def _record(self, k: int, message: Any, result: Result | None, follower_mode: str, source: str,
                shaped: Command, pulses: tuple[int, int, int], mode: str, times: tuple[float, ...]) -> None:
        start, t_sense, t_act, t_mux, t_send = times
        st = self.stats
        st.steps += 1
        for name, a, b in (("sense", start, t_sense), ("act", t_sense, t_act), ("mux", t_act, t_mux),
                           ("send", t_mux, t_send), ("tick", start, t_send)):
            st.stage_s[name].add(b - a)
        if message is not None and source == "follower":
            if self.active_id not in st.frame_to_link_s:
                st.frame_to_link_s[self.active_id] = Series()
            st.frame_to_link_s[self.active_id].add(t_send - start)
        st.sent(shaped.steering, shaped.throttle)
        obs = message.observation if message is not None else None
        self._emit(ModeRecord, mode=mode, follower=self.active_id, follower_mode=follower_mode)
        if result is not None:
            self._emit(FollowerCommandRecord, follower=self.active_id, steering=result.command.steering,
                        throttle=result.command.throttle, emergency_stop=result.command.emergency_stop,
                        mode=result.mode, compute_s=result.compute_s, age_ticks=k - result.k)
        self._emit(CommandRecord, source=source, steering=shaped.steering, throttle=shaped.throttle,
                    emergency_stop=shaped.emergency_stop, steering_us=pulses[0], throttle_us=pulses[1],
                    flags=pulses[2])
        self._emit(TimingRecord, sense_s=t_sense - start, act_s=t_act - t_sense, mux_s=t_mux - t_act,
                    send_s=t_send - t_mux, jitter_s=self.rate.jitter_s.last if self.rate.jitter_s.count else 0.0,
                    frame_to_link_s=t_send - start)
        ls = self.link.stats
        self._emit(LinkRecord, frames_sent=ls.frames_sent, frames_received=ls.frames_received,
                    frames_rejected=ls.frames_rejected, board_frames_ok=ls.board_frames_ok,
                    board_frames_rejected=ls.board_frames_rejected,
                    board_ms_since_valid=ls.board_ms_since_valid, board_state=ls.board_state, board_seq=ls.board_seq,
                    seq_sent=self.link.seq, applied_steering_us=ls.applied_steering_us,
                    applied_throttle_us=ls.applied_throttle_us, resyncs=ls.resyncs, board_resets=ls.board_resets,
                    arm_failures=ls.arm_failures, odo_edges=ls.odo_edges, odo_period_us=ls.odo_period_us)
        if obs is not None:
            det = obs.detection
            self._emit(ObservationRecord, car_step=message.k, sim_t_s=obs.t_s, speed_mps=obs.odometry.speed_mps,
                        yaw_rate_radps=obs.odometry.yaw_rate_radps, detected=det is not None,
                        range_m=det.range_m if det else math.nan, bearing_rad=det.bearing_rad if det else math.nan,
                        frame=obs.stereo_frame is not None,
                        odometry="source" if self.odometry is None else "encoder",
                        distance_m=math.nan if self.odometry is None else self.odometry.distance_m)
            if obs.truth is not None:
                self._emit(TruthRecord, vehicle=obs.truth.vehicle, pedestrian=obs.truth.pedestrian,
                           others=obs.truth.others)
            self._emit(SceneRecord, people=people_of(obs), track=result.track if result is not None else ())
            if self.images and self.settings.log_images and obs.stereo_frame is not None:
                self._emit(CameraFrameRecord, data=compress_left_eye(obs.stereo_frame), format="jpeg")
        if self.log is not None:
            self.log.end_tick()

    def run(self, duration_s: float | None = None, swaps_at: list[tuple[float, str]] | None = None,
            should_stop: Callable[[], bool] | None = None) -> Stats:
        """Run the loop for ``duration_s`` (None: until ``should_stop`` or the source ends).

        ``swaps_at`` schedules swaps ``(t_s, follower_id)`` as if an operator asked for them.
        """
        pending = sorted(swaps_at or [])
        self.rate = Ratekeeper(self.settings.rate_hz, self.clock)
        self.t0 = self.rate.start
        if self.link.auto_arm:
            self.link.arm()
        info = self.active.info if self.active is not None else None
        self._emit(MetaRecord, car=self.settings.car, rate_hz=self.settings.rate_hz, seed=self.settings.seed,
                   target_gap_m=info.target_gap_m if info else float("nan"), scenario=self.scenario,
                   safety=self.settings.safety)
        if self.safety is None:
            self._emit(SafetyEvent, action="off", reason="off", cause="--safety none: no TTC brake under the "
                       "follower (measuring without it)", ttc_s=float("nan"), forward_m=float("nan"))
        k = 0
        try:
            while True:
                self.tick(k)
                if pending and self._t() >= pending[0][0]:
                    to = pending.pop(0)[1]
                    self.submit_request("swap", {"to": to}, self._scheduled_answer(to))
                if (duration_s is not None and self._t() >= duration_s) or self.source.finished or \
                        (should_stop is not None and should_stop()):
                    break
                k = self.rate.wait()
        finally:
            self.shutdown()
        return self.stats

    def _scheduled_answer(self, to: str) -> Callable[[dict[str, Any]], None]:
        def answer(reply: dict[str, Any]) -> None:
            if not reply["ok"]:
                self.stats.event("refused", {"t_s": round(self._t(), 3), "to": to, "reason": reply["error"]})
        return answer

    def shutdown(self) -> None:
        """Brake, report the swaps the end cut short, stop the followers' workers."""
        try:
            self.link.send(Command(0.0, 0.0))
        except FtlError:
            pass
        cut = ([(self.swap.to, self.swap.phase)] if self.swap is not None else []) + \
            [(to, "queued") for to, _ in self.queued_swaps]
        for to, phase in cut:
            self.stats.event("abandoned", {"t_s": round(self._t(), 3), "to": to, "phase": phase})
            self._emit(SwapEvent, event="abandoned", to=to, reason=f"the run ended while it was {phase}")
        self.queued_swaps.clear()
        for worker in (self.active, self.swap.worker if self.swap else None):
            if worker is not None:
                worker.stop()
        self.active, self.swap = None, None
        if self.safety is not None:
            self.safety.close()

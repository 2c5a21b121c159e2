"""``ftl teleop``: the operator's terminal for one car (Textual), driving it by keys and holding its deadman."""

from __future__ import annotations

import argparse
from typing import Any

from ftl.render import Output

KEYS = {"up": "forward", "w": "forward", "down": "stop", "s": "stop", "left": "left", "a": "left",
        "right": "right", "d": "right", "plus": "faster", "equals_sign": "faster", "minus": "slower", "m": "manual"}
HELP = ("arrows / WASD drive (a key's command fades 0.3 s after its last event) | +/- throttle level | "
        "m manual (the follower held off) | space e-stop | R re-arm the board | q quit (the car e-stops)")


def _status_lines(session: Any) -> list[str]:
    view, (steering, throttle), level = session.snapshot()
    s, link = view.status, view.status.get("link") or {}
    speed = s.get("speed_mps")
    lines = [
        f"car      {s.get('car', '?')}   operator {s.get('operator') or '-'} (this is {session.id})",
        f"mode     {s.get('mode', '?')}   follower {s.get('follower', '?')}",
        f"e-stop   {s.get('estop') or 'released'}",
        f"board    {s.get('board_state', '?')}   arm pending {s.get('arm_pending', '?')}",
        f"link     telemetry age {link.get('telemetry_age_s', '?')} s   rejected host/board "
        f"{link.get('frames_rejected', '?')}/{link.get('board_frames_rejected', '?')}   resyncs "
        f"{link.get('resyncs', '?')}   board resets {link.get('board_resets', '?')}",
        f"speed    {'?' if speed is None else f'{speed:.2f}'} m/s   deadline misses {s.get('deadline_misses', '?')}",
        f"sending  steering {steering:+.0f} RC   throttle {throttle:.0f} RC   (throttle key: {level:.0f} RC)   "
        f"{'MANUAL: the follower is held off' if session.manual else 'the follower drives between keys'}",
    ]
    if view.status_error:
        lines.append(f"STATUS   {view.status_error}")
    if view.note:
        lines.append(f"note     {view.note}")
    return lines


def run_app(session: Any) -> None:
    """Run the terminal UI until the operator quits (the caller closes ``session``)."""
    from textual.app import App, ComposeResult
    from textual.widgets import Static

    class TeleopApp(App[None]):
        CSS = "#status { padding: 1 2; } #help { dock: bottom; padding: 0 2; }"

        def compose(self) -> ComposeResult:
            yield Static(id="status")
            yield Static(HELP, id="help")

        def on_mount(self) -> None:
            self.set_interval(0.1, self.refresh_status)
            self.refresh_status()

        def refresh_status(self) -> None:
            self.query_one("#status", Static).update("\n".join(_status_lines(session)))

        def on_key(self, event: Any) -> None:
            key = event.key
            if key in KEYS:
                session.key(KEYS[key])
            elif key == "space":
                session.estop()
            elif event.character == "R":
                session.arm()
            elif key in ("q", "ctrl+c"):
                self.exit()
            else:
                return
            event.stop()

    TeleopApp().run()


def cmd_teleop(args: argparse.Namespace, out: Output) -> int:
    """Drive a running car from this terminal, holding its deadman while open."""
    from onboard.teleop import TeleopSession

    session = TeleopSession(args.car, args.connect, steering_rc=args.steering, throttle_rc=args.throttle,
                            manual=args.manual)
    try:
        run_app(session)
    finally:
        session.close()
    return 0


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Add ``ftl teleop``."""
    from onboard.control import DEFAULT_ENDPOINT

    p = sub.add_parser("teleop", help="drive a running car from the terminal (holds its deadman while open)")
    p.add_argument("--car", default="sim")
    p.add_argument("--connect", default=DEFAULT_ENDPOINT, help=f"the car's zenoh endpoint ({DEFAULT_ENDPOINT})")
    p.add_argument("--steering", type=float, default=60.0, help="a steering key's command, RC (default 60)")
    p.add_argument("--throttle", type=float, default=20.0, help="the throttle key's command, RC (default 20)")
    p.add_argument("--manual", action="store_true",
                   help="start manual: teleop (zero without a key) all the time, the follower held off (key m)")
    p.set_defaults(handler=cmd_teleop)

"""Pin every released follower id's settings, so a change to a released id cannot pass unseen.

``python -m tools.snapshot_settings`` adds the ids that are not pinned yet to
``tests/data/released-settings.json`` (their resolved settings, flattened to
dotted keys, and a fingerprint of their commands on the conformance check's
random observations, :func:`followers.check.command_trace`, taken with the
follower's ``clock_free_overrides`` where it names them, so that a deadline
cannot make the fingerprint depend on the machine's load); ``--repin ID``
re-pins one id after a change that was meant (say why in the commit).
``tests/test_released_settings.py`` then fails when a pinned field's value or
default changes or disappears, and lets a new field through only when the
id's commands are still the pinned ones (its default reproduces the
released behaviour).
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import math
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
SNAPSHOT = ROOT / "tests" / "data" / "released-settings.json"
#: Decimals of the commands in the fingerprint (RC units): above floating-point noise between machines.
TRACE_DECIMALS = 3


def flat_settings(value: Any, prefix: str = "") -> dict[str, Any]:
    """A settings dataclass as ``{"field.subfield": json_value}``."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        out: dict[str, Any] = {}
        for f in dataclasses.fields(value):
            out.update(flat_settings(getattr(value, f.name), f"{prefix}{f.name}."))
        return out
    if isinstance(value, float) and not math.isfinite(value):
        value = repr(value)
    elif isinstance(value, tuple):
        value = [flat_settings(v, "")[""] if not dataclasses.is_dataclass(v) else flat_settings(v) for v in value]
    elif isinstance(value, dict):
        value = {k: flat_settings(v, "")[""] for k, v in value.items()}
    return {prefix.rstrip(".") or "": value}


def trace_fingerprint(trace: list[tuple[float, float, bool, str]]) -> str:
    """SHA-256 of a command trace rounded to :data:`TRACE_DECIMALS`."""
    rounded = [[round(s, TRACE_DECIMALS) + 0.0, round(t, TRACE_DECIMALS) + 0.0, bool(e), m] for s, t, e, m in trace]
    return hashlib.sha256(json.dumps(rounded).encode()).hexdigest()


def released(follower_id: str) -> dict[str, Any]:
    """What is pinned of ``follower_id``: its flattened settings and its command fingerprint."""
    import followers
    from followers.check import command_trace

    follower = followers.make(follower_id)
    # a follower whose commands depend on wall time (an MPC's deadline) is fingerprinted with the overrides
    # it names that take the clock out of its decisions; its released settings are still pinned as they are
    steady = followers.make(follower_id, **getattr(follower, "clock_free_overrides", {}))
    return {"settings": flat_settings(follower.settings),
            "trace_sha256": trace_fingerprint(command_trace(steady))}


def differences(pinned: dict[str, Any], current_settings: dict[str, Any]) -> tuple[list[str], list[str]]:
    """``(broken, added)``: pinned fields changed or gone, and fields that are new."""
    broken = [f"{key}: released {value!r}, now {current_settings[key]!r}" if key in current_settings
              else f"{key}: released {value!r}, now gone" for key, value in pinned["settings"].items()
              if current_settings.get(key, object()) != value]
    added = sorted(set(current_settings) - set(pinned["settings"]))
    return broken, added


def builtin_ids() -> list[str]:
    """Every id the project itself registers (plugins are not pinned here)."""
    import followers

    return [s.id for s in followers.registered() if s.source == "built-in"]


def main(argv: list[str] | None = None) -> int:
    """Pin the unpinned ids (or re-pin those named)."""
    parser = argparse.ArgumentParser(prog="python -m tools.snapshot_settings", description=__doc__.splitlines()[0])
    parser.add_argument("--repin", action="append", default=[], metavar="ID", help="re-pin this id (repeatable)")
    args = parser.parse_args(argv)
    snapshot = json.loads(SNAPSHOT.read_text()) if SNAPSHOT.exists() else {}
    todo = [i for i in builtin_ids() if i not in snapshot or i in args.repin]
    for follower_id in todo:
        snapshot[follower_id] = released(follower_id)
        print(f"pinned {follower_id}")
    SNAPSHOT.parent.mkdir(parents=True, exist_ok=True)
    SNAPSHOT.write_text(json.dumps(dict(sorted(snapshot.items())), indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

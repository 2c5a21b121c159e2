"""The onboard loop on the simulated car: jitter, deadline misses across live swaps, frame-to-link latency.

Four real-time runs on random-walk through the pty link: a soak of
``--soak-s`` seconds with ``--swaps`` swaps among the classical followers,
a run of ``--dnn-s`` seconds that swaps between the DNN releases and a
classical follower, the soak's followers again for ``--view-s`` seconds
with the MCAP log behind its queue, the camera's frames logged and the live
Foxglove view serving them (the target: jitter p99 <= 1 ms at 15 Hz), and
that once more with the TTC brake under the follower (detector v2 in its
worker: the runtime's default); the first three without it.  Run:
``python -m benchmarks.onboard_loop`` (about 17 minutes).
"""

from __future__ import annotations

import argparse
import itertools
import tempfile
from pathlib import Path

from benchmarks.results import write_section
from onboard.calibration import Calibration
from onboard.link import SerialLink
from onboard.live_view import FoxgloveView
from onboard.log_queue import QueuedLog
from onboard.runlog import RunLog
from onboard.runtime import Onboard, OnboardSettings
from onboard.simcar import SimCar
from onboard.sources import SimCameraSource

CLASSICAL = ("pursuit-kf-v1", "mpc-v1", "l-psi-v1", "pid-gap-v1")
DNN = ("dnn-hierarchy-v2", "pursuit-kf-v1", "dnn-hierarchy-v1")


def drive(followers: tuple[str, ...], duration_s: float, swaps: int, view: bool = False,
          safety: str = "none") -> dict:
    every = duration_s / (swaps + 1)
    cycle = itertools.cycle(followers[1:] + followers[:1])
    plan = [(every * (i + 1), next(cycle)) for i in range(swaps)]
    with SimCar("random-walk", 0) as car, tempfile.TemporaryDirectory() as folder:
        link = SerialLink(car.serial_port, Calibration(), auto_arm=True)
        source = SimCameraSource(car.socket_path)
        log = QueuedLog(RunLog(Path(folder) / "run.mcap"), min_free_bytes=0) if view else None
        onboard = Onboard(source, link, followers[0], settings=OnboardSettings(safety=safety),
                          meta={"scenario": "random-walk"}, log=log)
        live = FoxgloveView(port=0) if view else None
        if live is not None:
            onboard.add_sink(live)
        stats = onboard.run(duration_s, plan)
        if log is not None:
            log.close()
        if live is not None:
            live.close()
        link.close()
        source.close()
    rate = onboard.rate
    handover = [s["warmup_s"] for s in stats.swaps]
    return {"steps": stats.steps, "misses": rate.deadline_misses, "swaps": len(stats.swaps),
            "refused": len(stats.refused), "trips": len(stats.trips),
            "jitter_p50": rate.jitter_s.percentile_ms(50), "jitter_p99": rate.jitter_s.percentile_ms(99),
            "latency": {f: (v.percentile_ms(50), v.percentile_ms(99)) for f, v in stats.frame_to_link_s.items()},
            "warmup_s_max": max(handover) if handover else float("nan")}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--soak-s", type=float, default=600.0)
    parser.add_argument("--swaps", type=int, default=20)
    parser.add_argument("--dnn-s", type=float, default=120.0)
    parser.add_argument("--dnn-swaps", type=int, default=6)
    parser.add_argument("--view-s", type=float, default=120.0)
    args = parser.parse_args()
    view_swaps = max(int(args.swaps * args.view_s / args.soak_s), 1)
    rows = [("classical soak", drive(CLASSICAL, args.soak_s, args.swaps)),
            ("with the DNN", drive(DNN, args.dnn_s, args.dnn_swaps)),
            ("classical, log + images + live view", drive(CLASSICAL, args.view_s, view_swaps, view=True)),
            ("the same + TTC brake", drive(CLASSICAL, args.view_s, view_swaps, view=True, safety="ttc"))]
    lines = ["| run | ticks | swaps (refused) | deadline misses | jitter p50 / p99 ms | watchdog trips | "
             "longest warm-up s |", "|---|---:|---:|---:|---:|---:|---:|"]
    latency = ["| run | follower | frame-to-link p50 ms | p99 ms |", "|---|---|---:|---:|"]
    for name, r in rows:
        share = 100.0 * r["misses"] / max(r["steps"] + r["misses"], 1)
        lines.append(f"| {name} | {r['steps']} | {r['swaps']} ({r['refused']}) | {r['misses']} ({share:.2f}%) | "
                     f"{r['jitter_p50']:.2f} / {r['jitter_p99']:.2f} | {r['trips']} | {r['warmup_s_max']:.2f} |")
        latency += [f"| {name} | {f} | {p50:.2f} | {p99:.2f} |" for f, (p50, p99) in r["latency"].items()]
    body = "\n".join(lines) + "\n\n" + "\n".join(latency) + (
        "\n\nReal time at 15 Hz on random-walk, the simulated car in its own process behind the pty link, each "
        "follower in a worker process. Jitter: a tick's wake-up after its absolute deadline. Frame-to-link: from "
        "the tick's start (the newest camera frame taken) to the command written to the link. The handover itself "
        "happens at one tick boundary; warm-up is request to handover (build, priming, 15 shadow ticks). The last "
        "run logs every record to MCAP through the queued writer, compresses and logs the camera's 64x128 left eye "
        "each tick and serves everything on foxglove-sdk's WebSocket server (no client connected); the first two "
        "log nothing. The last adds the TTC brake (detector v2 on every frame in its own process, the brake in "
        "the loop); the first three run without it.")
    print(body)
    write_section("Onboard loop", f"python -m benchmarks.onboard_loop --soak-s {args.soak_s:g} --swaps {args.swaps} "
                  f"--dnn-s {args.dnn_s:g} --dnn-swaps {args.dnn_swaps} --view-s {args.view_s:g}", body)


if __name__ == "__main__":
    main()

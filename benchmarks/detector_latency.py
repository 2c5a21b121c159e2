"""Latency of the stereo detectors per frame on one thread (onnxruntime), beside the MCN's, in the same run.

Also one ``act`` of ``pursuit-kf-vision-v1`` (detector + tracker + pursuit law) beside ``pursuit-kf-v1``'s
(tracker + law on the simulated detector), and detector v2 with ``pursuit-kf-vision-v2``'s act (every
person decoded, the multi-person tracker). Target (issue 12): detector <= 1 ms median on one thread.

Run: ``python -m benchmarks.detector_latency [--steps 500]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import followers
from benchmarks.results import write_section
from followers.dnn.backends import OnnxHierarchy
from followers.dnn.shipped import shipped_onnx
from followers.vision.detector import load_detector
from followers.vision.people_detector import load_people_detector
from vehicle_model.sensors import Detection, Observation, Odometry


def times_ms(fn, frames: np.ndarray, steps: int) -> np.ndarray:
    out = []
    for k in range(steps + 20):
        start = time.perf_counter()
        fn(k, frames[k % len(frames)])
        out.append(time.perf_counter() - start)
    return np.array(out[20:]) * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=500)
    args = parser.parse_args()
    frames = np.random.default_rng(0).integers(0, 256, (32, 6, 64, 128), dtype=np.uint8)
    detector = load_detector("shipped", threads=1)
    people = load_people_detector("shipped", threads=1)
    mcn = OnnxHierarchy(shipped_onnx("v2"), threads=1)
    vision, twin = followers.make("pursuit-kf-vision-v1"), followers.make("pursuit-kf-v1")
    vision_v2 = followers.make("pursuit-kf-vision-v2")
    for follower in (vision, twin, vision_v2):
        follower.reset(0)
    cases = {
        "detector (onnxruntime, 1 thread)": lambda k, f: detector.detect(f[None]),
        "detector v2 with decoding (onnxruntime, 1 thread)": lambda k, f: people.detect_people(f[None], 0.5),
        "MCN (onnxruntime, 1 thread)": lambda k, f: mcn._classify(f[None]),
        "pursuit-kf-vision-v1 act": lambda k, f: vision.act(Observation(k / 15, Odometry(0.5, 0.0), None, f)),
        "pursuit-kf-vision-v2 act": lambda k, f: vision_v2.act(Observation(k / 15, Odometry(0.5, 0.0), None, f)),
        "pursuit-kf-v1 act": lambda k, f: twin.act(Observation(k / 15, Odometry(0.5, 0.0),
                                                               Detection(2.0, 0.1, k / 15))),
    }
    rows = ["| what | median ms | p99 ms |", "|---|---:|---:|"]
    medians = {}
    for name, fn in cases.items():
        t = times_ms(fn, frames, args.steps)
        medians[name] = float(np.median(t))
        rows.append(f"| {name} | {np.median(t):.3f} | {np.percentile(t, 99):.3f} |")
        print(rows[-1], flush=True)
    ratio = medians["detector (onnxruntime, 1 thread)"] / medians["MCN (onnxruntime, 1 thread)"]
    v1, v2 = "detector (onnxruntime, 1 thread)", "detector v2 with decoding (onnxruntime, 1 thread)"
    ratio_v2 = medians[v2] / medians[v1]
    body = "\n".join(rows) + (f"\n\nThe detector takes {ratio:.2f}x the MCN's time per frame, detector v2 with its "
                              f"decoding {ratio_v2:.2f}x detector v1's (medians of {args.steps} random frames in the "
                              "same run; target: detector <= 1 ms).")
    print(body)
    write_section("Stereo detector latency", f"python -m benchmarks.detector_latency --steps {args.steps}", body)


if __name__ == "__main__":
    main()

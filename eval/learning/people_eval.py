"""Offline evaluation of detector v2 (``ftl evaluate --detector`` on a detector-v2 file).

On every frame of a split (the people protocol's, :mod:`eval.learning.people_data`,
or closed-loop laps recorded with every person's visibility)
the network's people are matched to the people the frame shows
(:func:`match_people`: one-to-one, gated in bearing and log range).  A
person counts as *shown* when the ray-cast share of their body the camera
sees reaches :data:`~vehicle_model.visibility.VISIBLE_FRACTION` and their
detection point lies in the image; a person seen less is *partly* shown, and
a detection matched to them is neither right nor wrong.

Figures: recall (shown people found) and precision (detections that are
somebody), the share of frames read exactly (every shown person found and
no false detection: v1's in-view accuracy for several people), false
detections on the person-like poles, the range and bearing errors of the
found people (median range error at 1-4 m), the calibration of their
predicted standard deviations (share within 1 sigma), the descriptor's
error, and the leader picked out among look-alikes: each log's leader
descriptor is *captured* as the mean of the network's descriptors of the
leader on the first :data:`CAPTURE_FRAMES` frames where the leader is the
only person found (as a tracker captures it at the start), and on every
frame where the leader and a look-alike of theirs are both found the
detection nearest the capture must be the leader.  The test split's
generated people and look-alikes come from appearance seeds the train split
never draws (:data:`eval.learning.people_data.TEST_APPEARANCE_SEEDS`).

Each headline figure comes with a 95% interval from a bootstrap over logs
(:func:`log_bootstrap_intervals`): frames of one log share a scene and its
people, so logs, not frames, are the independent draws.  The interval is what
a model card quotes and what a re-run of its commands must land in.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Callable

import numpy as np
from scipy.optimize import linear_sum_assignment

from eval.learning.drive_log import read_drive_log
from eval.learning.people_data import DATASET as PEOPLE
from eval.learning.people_data import log_people, scene_of_log
from eval.learning.samples import DETECTOR, manifest_logs
from eval.tables import markdown_table
from followers.vision.people_config import PeopleDetectorConfig
from followers.vision.people_detector import PersonOutput, decode_people
from followers.vision.people_labels import person_points
from vehicle_model.atomic import atomic_write_text
from vehicle_model.pedestrian import LOOKALIKE_MARK
from vehicle_model.visibility import VISIBLE_FRACTION

#: Gates of a match: bearing (rad) and log range.
GATE_BEARING_RAD, GATE_LOG_RANGE = 0.1, 0.3
#: Frames whose lone leader the capture averages.
CAPTURE_FRAMES = 5
#: Range bins of the report, m.
RANGE_BINS_M = (0.5, 1.0, 2.0, 4.0, 6.0, 10.0)
#: The issue's targets (exact frames stand for v1's in-view accuracy).
TARGETS: dict[str, Any] = {"exact_frames": 0.99, "median_range_error_pct_1_4m": 5.0, "within_1sigma": (0.62, 0.74),
                           "leader_picked": 0.95}
BATCH = 128
#: Resamples of the bootstrap over logs behind each headline figure's interval.
RESAMPLES = 2000
#: The headline figures given with a 95% interval (``intervals`` in the JSON).
INTERVAL_FIGURES = ("recall", "leader_recall", "precision", "exact_frames", "median_range_error_pct_1_4m",
                    "within_1sigma_range", "within_1sigma_bearing", "leader_picked")

RawDetector = Callable[[np.ndarray], np.ndarray]


def match_people(truth_range: np.ndarray, truth_bearing: np.ndarray, found: list[PersonOutput]
                 ) -> list[tuple[int, int]]:
    """One-to-one ``(person, detection)`` pairs minimising the gated bearing and log-range distance."""
    if len(truth_range) == 0 or not found:
        return []
    pr = np.log([q.range_m for q in found])
    pb = np.array([q.bearing_rad for q in found])
    db = np.abs(truth_bearing[:, None] - pb[None, :]) / GATE_BEARING_RAD
    dr = np.abs(np.log(truth_range)[:, None] - pr[None, :]) / GATE_LOG_RANGE
    cost = np.where((db < 1.0) & (dr < 1.0), db + dr, 1e6)
    rows, cols = linear_sum_assignment(cost)
    return [(int(r), int(c)) for r, c in zip(rows, cols) if cost[r, c] < 1e6]


def log_records(raw: RawDetector, config: PeopleDetectorConfig, path: Path, split: str, threshold: float,
                people_protocol: bool) -> dict[str, list]:
    """Per-person and per-frame records of one log (its person-like poles known for the people protocol's).

    ``person``: one record per shown person and frame, in frame order (who,
    whether the leader or a look-alike of theirs, found or not, and for a
    found one the errors and the network's descriptor); ``frame``: counts
    per frame; ``pick``: per frame with the leader and a look-alike both
    found, whether the descriptor nearest the captured one was the leader's.
    """
    log = read_drive_log(path)
    xy, looks, fraction = log_people(log)
    pose = log.series["vehicle_pose"]
    rng_m, bearing, column = person_points(log.camera, pose, xy, looks)
    width = config.input_hw[1]
    in_image = np.isfinite(column) & (column >= 0) & (column < width)
    shown = (fraction >= VISIBLE_FRACTION) & in_image
    partly = (fraction > 0) & ~shown
    decoys = scene_of_log(log.meta.seed, split)[2] if people_protocol else ()
    poles = np.array([(c.x, c.y) for c in decoys]).reshape(-1, 2)
    pole_range, pole_bearing, _ = person_points(log.camera, pose, np.broadcast_to(poles, (len(pose), *poles.shape)),
                                                [looks[0]] * len(poles))
    found = [decode_people(r, threshold) for start in range(0, len(log), BATCH)
             for r in np.asarray(raw(log.frames[start:start + BATCH]))]
    lookalikes = [j for j, look in enumerate(looks) if look.id.startswith(looks[0].id + LOOKALIKE_MARK)]
    out: dict[str, list] = {"person": [], "frame": [], "pick": []}
    capture: list[np.ndarray] = []
    pending: list[tuple[int, dict[int, int]]] = []
    for n in range(len(log)):
        candidates = np.flatnonzero(shown[n] | partly[n])
        pairs = match_people(rng_m[n, candidates], bearing[n, candidates], found[n])
        by_person = {int(candidates[r]): c for r, c in pairs}
        for p in np.flatnonzero(shown[n]):
            c = by_person.get(int(p))
            q = found[n][c] if c is not None else None
            record: dict[str, Any] = {"range_m": float(rng_m[n, p]), "found": q is not None, "person": int(p),
                                      "leader": p == 0, "lookalike": int(p) in lookalikes}
            if q is not None:
                errors = np.subtract(q.descriptor, looks[p].descriptor)
                record.update(range_error=q.range_m - float(rng_m[n, p]),
                              bearing_error=q.bearing_rad - float(bearing[n, p]), range_sigma=q.range_sigma_m,
                              bearing_sigma=q.bearing_sigma_rad, descriptor=q.descriptor,
                              descriptor_errors=errors, descriptor_error=float(np.abs(errors).max()))
            out["person"].append(record)
        matched = set(by_person.values())
        false = [c for c in range(len(found[n])) if c not in matched]
        on_pole = sum(1 for c in false if len(poles) and bool(np.any(
            (np.abs(pole_bearing[n] - found[n][c].bearing_rad) < GATE_BEARING_RAD)
            & (np.abs(np.log(pole_range[n]) - np.log(found[n][c].range_m)) < GATE_LOG_RANGE))))
        true_found = sum(1 for p, c in by_person.items() if shown[n, p])
        out["frame"].append({"shown": int(shown[n].sum()), "found": true_found, "false": len(false),
                             "false_on_poles": on_pole, "exact": true_found == int(shown[n].sum()) and not false})
        if 0 in by_person and shown[n, 0]:
            if len(by_person) == 1 and int(shown[n].sum()) == 1 and len(capture) < CAPTURE_FRAMES:
                capture.append(np.array(found[n][by_person[0]].descriptor))
            twins = {j: by_person[j] for j in lookalikes if j in by_person and shown[n, j]}
            if twins:
                pending.append((n, {0: by_person[0], **twins}))
    if capture:
        ref = np.mean(capture, axis=0)
        for n, who in pending:
            distance = {p: float(np.linalg.norm(np.array(found[n][c].descriptor) - ref)) for p, c in who.items()}
            out["pick"].append(min(distance, key=lambda p: distance[p]) == 0)
    return out


def _median(values: list[float]) -> float:
    return float(np.median(values)) if values else float("nan")


def score_people(rows: dict[str, list]) -> dict[str, Any]:
    """Every figure of the evaluation from the pooled records of :func:`log_records`."""
    people, frames = rows["person"], rows["frame"]
    found = [p for p in people if p["found"]]
    shown = sum(f["shown"] for f in frames)
    detections = sum(f["found"] + f["false"] for f in frames)

    def within(rows_: list[dict], error: str, sigma: str) -> float:
        return float(np.mean([abs(r[error]) <= r[sigma] for r in rows_])) if rows_ else float("nan")

    near = [p for p in found if 1.0 <= p["range_m"] < 4.0]
    bins = []
    for lo, hi in zip(RANGE_BINS_M[:-1], RANGE_BINS_M[1:]):
        inside = [p for p in people if lo <= p["range_m"] < hi]
        hit = [p for p in inside if p["found"]]
        bins.append({"range_m": [lo, hi], "people": len(inside),
                     "recall": len(hit) / len(inside) if inside else float("nan"),
                     "range_error_pct": _median([100 * abs(p["range_error"]) / p["range_m"] for p in hit]),
                     "bearing_error_rad": _median([abs(p["bearing_error"]) for p in hit]),
                     "within_1sigma_range": within(hit, "range_error", "range_sigma"),
                     "within_1sigma_bearing": within(hit, "bearing_error", "bearing_sigma")})
    leader = [p for p in people if p["leader"]]
    return {
        "frames": len(frames), "people_shown": shown, "detections": detections,
        "recall": len(found) / shown if shown else float("nan"),
        "leader_recall": float(np.mean([p["found"] for p in leader])) if leader else float("nan"),
        "precision": (detections - sum(f["false"] for f in frames)) / detections if detections else float("nan"),
        "exact_frames": float(np.mean([f["exact"] for f in frames])) if frames else float("nan"),
        "false_per_frame": float(np.mean([f["false"] for f in frames])) if frames else float("nan"),
        "false_on_poles": int(sum(f["false_on_poles"] for f in frames)),
        "median_range_error_pct_1_4m": _median([100 * abs(p["range_error"]) / p["range_m"] for p in near]),
        "median_bearing_error_rad": _median([abs(p["bearing_error"]) for p in found]),
        "within_1sigma_range": within(found, "range_error", "range_sigma"),
        "within_1sigma_bearing": within(found, "bearing_error", "bearing_sigma"),
        "median_descriptor_error": _median([p["descriptor_error"] for p in found]),
        "leader_pick_frames": len(rows["pick"]),
        "leader_picked": float(np.mean(rows["pick"])) if rows["pick"] else float("nan"),
        "by_range": bins,
    }


def _log_counts(rows: dict[str, list]) -> tuple[np.ndarray, np.ndarray]:
    """One log's numerators and denominators of the ratio figures, and its range errors (%) at 1-4 m."""
    people, frames, pick = rows["person"], rows["frame"], rows["pick"]
    found = [p for p in people if p["found"]]
    detections = sum(f["found"] + f["false"] for f in frames)
    false = sum(f["false"] for f in frames)
    counts = np.array([
        len(found), len(people),                                                          # recall
        sum(p["found"] for p in people if p["leader"]), sum(p["leader"] for p in people),  # leader recall
        detections - false, detections,                                                   # precision
        sum(f["exact"] for f in frames), len(frames),                                     # exact frames
        sum(abs(p["range_error"]) <= p["range_sigma"] for p in found), len(found),        # within 1 sigma, range
        sum(abs(p["bearing_error"]) <= p["bearing_sigma"] for p in found), len(found),    # ... bearing
        sum(pick), len(pick)], dtype=np.float64)                                          # leader picked
    near = np.array([100 * abs(p["range_error"]) / p["range_m"] for p in found if 1.0 <= p["range_m"] < 4.0])
    return counts, near


def log_bootstrap_intervals(per_log: list[dict[str, list]], resamples: int = RESAMPLES, seed: int = 0,
                            confidence: float = 0.95) -> dict[str, list[float]]:
    """95% percentile intervals of the headline figures, resampling whole logs with replacement.

    Parameters
    ----------
    per_log
        :func:`log_records` of each log.
    resamples
        Bootstrap resamples.
    seed
        Seed of the resampling (the intervals are reproducible).
    confidence
        Coverage of each interval.

    Returns
    -------
    dict
        ``figure -> [low, high]`` for each of :data:`INTERVAL_FIGURES`, in the figure's unit (fractions,
        the range error in %); NaN where a resample leaves a figure undefined in every draw.
    """
    if not per_log:
        return {name: [float("nan"), float("nan")] for name in INTERVAL_FIGURES}
    summaries = [_log_counts(rows) for rows in per_log]
    counts = np.stack([c for c, _ in summaries])
    weights = np.random.default_rng(seed).multinomial(len(per_log), np.full(len(per_log), 1 / len(per_log)),
                                                      size=resamples).astype(np.float64)
    totals = weights @ counts
    with np.errstate(invalid="ignore", divide="ignore"):
        ratios = totals[:, 0::2] / totals[:, 1::2]
    near = np.concatenate([n for _, n in summaries])
    owner = np.concatenate([np.full(len(n), k) for k, (_, n) in enumerate(summaries)]).astype(int)
    order = np.argsort(near)
    medians = np.full(resamples, np.nan)
    for b in range(resamples if len(near) else 0):
        cumulative = np.cumsum(weights[b, owner[order]])  # the weighted (lower) median of the resample
        if cumulative[-1] > 0:
            medians[b] = near[order][np.searchsorted(cumulative, cumulative[-1] / 2)]
    tail = 100 * (1 - confidence) / 2
    columns = {"recall": ratios[:, 0], "leader_recall": ratios[:, 1], "precision": ratios[:, 2],
               "exact_frames": ratios[:, 3], "median_range_error_pct_1_4m": medians,
               "within_1sigma_range": ratios[:, 4], "within_1sigma_bearing": ratios[:, 5],
               "leader_picked": ratios[:, 6]}
    out = {}
    for name in INTERVAL_FIGURES:
        values = columns[name][np.isfinite(columns[name])]
        out[name] = ([float(v) for v in np.percentile(values, [tail, 100 - tail])] if len(values)
                     else [float("nan"), float("nan")])
    return out


def evaluate_people_detector(raw: RawDetector, config: PeopleDetectorConfig, data: str | Path, out: str | Path,
                             threshold: float = 0.5, split: str = "test") -> tuple[dict, list[Path]]:
    """Score detector v2 on every log of a split; writes ``people-eval.md`` and ``people-eval.json``.

    The logs must carry ``visible_fraction``: the people protocol's, or
    closed-loop recordings (``ftl record --protocol tune-v2``, whose test
    split is expert-v3's laps); false detections on person-like poles are
    counted on the people protocol's logs, whose poles are known.
    """
    per_log = [log_records(raw, config, Path(data) / entry["file"], split, threshold,
                           entry.get("dataset") == PEOPLE) for entry in manifest_logs(data, DETECTOR, split)]
    rows = {key: [value for log in per_log for value in log[key]] for key in ("person", "frame", "pick")}
    result = {"threshold": threshold, "split": split, "data": str(data), "logs": len(per_log),
              **score_people(rows), "intervals": log_bootstrap_intervals(per_log)}
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "people-eval.json", json.dumps(result, indent=2) + "\n")
    atomic_write_text(out / "people-eval.md", report_markdown(result))
    return result, [out / "people-eval.md", out / "people-eval.json"]


def report_markdown(r: dict) -> str:
    """The evaluation as Markdown: a headline (each figure with its 95% interval over logs), then by true range."""
    intervals = r.get("intervals", {})

    def fig(name: str, digits: int, bold: bool = False, scale: float = 100.0) -> str:
        value = f"{scale * r[name]:.{digits}f}%"
        lo, hi = intervals.get(name, (float("nan"), float("nan")))
        ci = f" [{scale * lo:.{digits}f}, {scale * hi:.{digits}f}]" if np.isfinite(lo) else ""
        return (f"**{value}**" if bold else value) + ci

    head = (f"{r['frames']:,} frames in {r.get('logs', '?')} logs, {r['people_shown']:,} people shown (95% "
            f"intervals over logs in brackets): recall {fig('recall', 2, True)} (the leader "
            f"{fig('leader_recall', 2)}), precision {fig('precision', 2)}, frames read exactly "
            f"{fig('exact_frames', 2, True)}, {r['false_per_frame']:.3f} false detections per frame "
            f"({r['false_on_poles']} on person-like poles); median range error at 1-4 m "
            f"{fig('median_range_error_pct_1_4m', 1, True, 1.0)}, median bearing error "
            f"{r['median_bearing_error_rad']:.4f} rad; within 1σ: range {fig('within_1sigma_range', 1)}, "
            f"bearing {fig('within_1sigma_bearing', 1)}; median descriptor error "
            f"{r['median_descriptor_error']:.3f}; " + (
                f"leader picked among look-alikes on {fig('leader_picked', 1, True)} of "
                f"{r['leader_pick_frames']:,} frames." if r["leader_pick_frames"]
                else "no frame shows the leader beside a look-alike."))
    table = markdown_table([["true range [m]", "people", "recall", "range error median", "bearing error median [rad]",
                             "within 1σ range / bearing"]]
                           + [[f"{b['range_m'][0]:g}-{b['range_m'][1]:g}", str(b["people"]),
                             f"{100 * b['recall']:.1f}%", f"{b['range_error_pct']:.1f}%",
                             f"{b['bearing_error_rad']:.4f}",
                             f"{100 * b['within_1sigma_range']:.0f}% / {100 * b['within_1sigma_bearing']:.0f}%"]
                            for b in r["by_range"]])
    return (f"# Detector v2 on the {r['split']} split of {r['data']} (threshold {r['threshold']})\n\n"
            f"## Headline\n\n{head}\n\n## By true range\n\n{table}\n")

"""Descriptor noise of a detector-v2 export on a people-protocol split (``python -m tools.detector_descriptor_stats``).

Prints the per-component and L2 errors of the matched people's descriptors,
and how far apart six-frame means lie for the same leader and for the
leader against a look-alike: the figures behind the ``*-vision-v2``
followers' descriptor scales and the model card's shortfall.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from eval.learning.people_data import DATASET as PEOPLE
from eval.learning.people_eval import log_records
from eval.learning.samples import manifest_logs
from followers.vision.people_detector import PeopleCameraDetector

#: Frames a descriptor mean is taken over (the tracker's re-identification needs six hits).
MEAN_FRAMES = 6


def main(argv: list[str] | None = None) -> int:
    """Print the descriptor figures of ``argv``'s detector on its data folder's split."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("detector", help="a detector-v2 export folder")
    parser.add_argument("data", help="a folder of ftl record --protocol people")
    parser.add_argument("--split", default="test")
    parser.add_argument("--threshold", type=float, default=0.5)
    args = parser.parse_args(argv)
    det = PeopleCameraDetector(args.detector)
    data = Path(args.data)
    component: list[np.ndarray] = []
    l2: list[float] = []
    same: list[float] = []
    twin: list[float] = []
    for entry in manifest_logs(data, PEOPLE, args.split):
        rows = log_records(det.raw, det.config, data / entry["file"], args.split, args.threshold, True)
        found = [r for r in rows["person"] if r["found"]]
        component += [np.abs(r["descriptor_errors"]) for r in found]
        l2 += [float(np.linalg.norm(r["descriptor_errors"])) for r in found]
        leader = [np.array(r["descriptor"]) for r in found if r["leader"]]
        if len(leader) >= 2 * MEAN_FRAMES:
            first = np.mean(leader[:MEAN_FRAMES], axis=0)
            same.append(float(np.linalg.norm(first - np.mean(leader[MEAN_FRAMES:2 * MEAN_FRAMES], axis=0))))
            for who in sorted({r["person"] for r in found if r["lookalike"]}):
                theirs = [np.array(r["descriptor"]) for r in found if r["person"] == who]
                if len(theirs) >= MEAN_FRAMES:
                    twin.append(float(np.linalg.norm(first - np.mean(theirs[:MEAN_FRAMES], axis=0))))
    if not component:
        raise SystemExit(f"{data}: the detector matched nobody in the {args.split} split")
    errors = np.array(component)
    print("per-component |error| median", np.round(np.median(errors, axis=0), 3),
          "p90", np.round(np.percentile(errors, 90, axis=0), 3))
    print("L2 error median {:.3f} p90 {:.3f} p99 {:.3f}".format(*np.percentile(l2, [50, 90, 99])))
    if same:
        print(f"{MEAN_FRAMES}-frame means of the leader, one against the next: median {np.median(same):.3f} "
              f"({len(same)} logs)")
    if twin:
        print(f"{MEAN_FRAMES}-frame means, the leader against a look-alike: median {np.median(twin):.3f} "
              f"({len(twin)} logs)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

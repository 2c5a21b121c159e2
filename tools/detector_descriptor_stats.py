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

from eval.learning.drive_log import read_drive_log
from eval.learning.people_data import log_people
from eval.learning.people_eval import match_people
from eval.learning.samples import manifest_logs
from followers.vision.people_detector import PeopleCameraDetector, decode_people
from followers.vision.people_labels import person_points
from vehicle_model.pedestrian import LOOKALIKE_MARK
from vehicle_model.visibility import VISIBLE_FRACTION

#: Frames a descriptor mean is taken over (the tracker's re-identification needs six hits).
MEAN_FRAMES = 6
BATCH = 128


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
    for entry in manifest_logs(data, "people", args.split):
        log = read_drive_log(data / entry["file"])
        xy, looks, fraction = log_people(log)
        range_m, bearing, _ = person_points(log.camera, log.series["vehicle_pose"], xy, looks)
        raw = np.concatenate([det.raw(log.frames[s:s + BATCH]) for s in range(0, len(log), BATCH)])
        per_person: dict[int, list[np.ndarray]] = {j: [] for j in range(len(looks))}
        for n in range(len(log)):
            found = decode_people(raw[n], args.threshold)
            shown = np.flatnonzero(fraction[n] >= VISIBLE_FRACTION)
            for i, c in match_people(range_m[n, shown], bearing[n, shown], found):
                j = int(shown[i])
                error = np.array(found[c].descriptor) - np.array(looks[j].descriptor)
                component.append(np.abs(error))
                l2.append(float(np.linalg.norm(error)))
                per_person[j].append(np.array(found[c].descriptor))
        leader = per_person[0]
        if len(leader) >= 2 * MEAN_FRAMES:
            first = np.mean(leader[:MEAN_FRAMES], axis=0)
            same.append(float(np.linalg.norm(first - np.mean(leader[MEAN_FRAMES:2 * MEAN_FRAMES], axis=0))))
            for j, look in enumerate(looks):
                if j and look.id.startswith(looks[0].id + LOOKALIKE_MARK) and len(per_person[j]) >= MEAN_FRAMES:
                    twin.append(float(np.linalg.norm(first - np.mean(per_person[j][:MEAN_FRAMES], axis=0))))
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

"""Development checks of the people families: who follows whom, and what occlusion changes in the v1 scenes.

    python -m tools.people_check families --followers pursuit-kf-v1,pursuit-kf-v2 --walks 4
    python -m tools.people_check occlusion

``families`` runs each follower on ``--walks`` walks of every people family
(generation seeds from ``--first-seed``, default 500: outside every suite's
range so far, and never the reserved held-out range) and prints success,
identity switches and collisions per family.  ``occlusion`` counts the
frames of expert-v1 drives over every built-in scenario whose visibility
label flips with the detector's ray-cast occlusion on, and the demo rows of
the followers on the simulated detector that change with it.

These are development checks on a handful of walks, not a verdict: the
held-out verdict is ``ftl benchmark`` on a frozen test suite.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from collections import defaultdict
from pathlib import Path

import yaml

import followers
from eval.episode.metrics import compute_metrics
from eval.episode.procedural import PEOPLE_FAMILY_NAMES, generate_walk
from eval.episode.runner import run_episode
from eval.episode.scenarios import Scenario, get_scenario, load_scenario_text, scenario_ids
from eval.episode.suites import RESERVED_SEED_MIN
from eval.sweep.spec import load_spec
from vehicle_model.errors import FtlError
from vehicle_model.threads import limit_threads

DEMO_SPEC = Path(__file__).resolve().parents[1] / "eval" / "sweep" / "specs" / "demo.yaml"
TIMING = {"compute_ms_p50", "compute_ms_p99", "deadline_misses", "leader_occluded_s"}


def families(follower_ids: list[str], walks: int, first_seed: int) -> list[str]:
    """Lines of ``family follower success switches collisions`` over ``walks`` walks of each people family."""
    if first_seed < 0 or first_seed + walks >= RESERVED_SEED_MIN:
        raise SystemExit(f"--first-seed: generation seeds must lie in [0, {RESERVED_SEED_MIN}) (from there on "
                         "they are held out)")
    counts: dict[tuple[str, str], list[tuple[int, int, int, int]]] = defaultdict(list)
    for family in PEOPLE_FAMILY_NAMES:
        for k in range(walks):
            name = f"{family}-{first_seed + k}"
            scenario = load_scenario_text(yaml.safe_dump(generate_walk(family, first_seed + k, name)), f"{name}.yaml")
            for follower_id in follower_ids:
                m = compute_metrics(run_episode(followers.make(follower_id), scenario, 0))
                counts[(family, follower_id)].append((int(m["success"]), int(m["identity_switches"]),
                                                      int(m["collisions_others"]), int(m["collisions"])))
    lines = ["family      follower             success  switches  collisions(others)  collisions(leader)"]
    for (family, follower_id), rows in sorted(counts.items()):
        lines.append(f"{family:11s} {follower_id:20s} {sum(r[0] for r in rows)}/{len(rows):<6d} "
                     f"{sum(r[1] for r in rows):<9d} {sum(r[2] for r in rows):<19d} {sum(r[3] for r in rows)}")
    return lines


def _with_occlusion(scenario: Scenario) -> Scenario:
    return dataclasses.replace(scenario, sensor_overrides={**scenario.sensor_overrides, "occlusion": True})


def occlusion(follower_ids: list[str]) -> list[str]:
    """Lines saying what turning occlusion on would change in the v1 scenarios: labels and demo rows."""
    flips = frames = 0
    for scenario_id in scenario_ids():
        scenario = get_scenario(scenario_id)
        for seed in (0, 1, 2):
            driver = followers.make("expert-v1")
            driver.reset(seed)
            sensors = frozenset(driver.sensors)
            off, on = scenario.make_world(), _with_occlusion(scenario).make_world()
            obs, _ = off.reset(seed, sensors), on.reset(seed, sensors)
            for _ in range(int(round(scenario.duration_s * off.config.control_rate_hz))):
                flips += off.leader_seen() != on.leader_seen()
                frames += 1
                command = driver.act(obs)
                obs, _ = off.step(command, sensors), on.step(command, sensors)
    lines = [f"labels: {flips} of {frames} frames ({100 * flips / frames:.2f}%) flip with occlusion on "
             "(expert-v1 driving every built-in scenario, seeds 0-2)"]
    demo = load_spec(DEMO_SPEC)
    for follower_id in follower_ids:
        changed = success_changed = 0
        for name in demo.scenarios:
            plain = get_scenario(name)
            for seed in demo.seeds:
                a = compute_metrics(run_episode(followers.make(follower_id), plain, seed))
                b = compute_metrics(run_episode(followers.make(follower_id), _with_occlusion(plain), seed))
                keys = [k for k in a if k not in TIMING]
                changed += any(a[k] != b[k] and not (a[k] != a[k] and b[k] != b[k]) for k in keys)
                success_changed += a["success"] != b["success"]
        lines.append(f"{follower_id}: {changed} of {len(demo.scenarios) * len(demo.seeds)} demo rows change "
                     f"with occlusion on, success in {success_changed}")
    return lines


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``python -m tools.people_check``."""
    parser = argparse.ArgumentParser(prog="python -m tools.people_check", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="check", required=True)
    p = sub.add_parser("families", help="followers on walks of every people family")
    p.add_argument("--followers", default="pursuit-kf-v1,pursuit-kf-v2", help="comma-separated ids")
    p.add_argument("--walks", type=int, default=4, help="walks per family (default 4)")
    p.add_argument("--first-seed", type=int, default=500, help="first generation seed (default 500)")
    p = sub.add_parser("occlusion", help="what occlusion on would change in the v1 scenarios")
    p.add_argument("--followers", default="pursuit-kf-v1,pid-gap-v1,l-psi-v1,klancar-v1",
                   help="comma-separated ids on the simulated detector")
    args = parser.parse_args(argv)
    limit_threads(1)
    ids = [f for f in args.followers.split(",") if f]
    try:
        for f in ids:
            followers.spec(f)  # an unknown id fails here, before any episode
        lines = families(ids, args.walks, args.first_seed) if args.check == "families" else occlusion(ids)
    except FtlError as err:
        print(f"people_check: {err}", file=sys.stderr)
        return 2
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

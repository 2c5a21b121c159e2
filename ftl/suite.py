"""``ftl suite``: the benchmark suites (list, show, export)."""

from __future__ import annotations

import argparse
from collections import Counter

from ftl.render import Output


def cmd_list(args: argparse.Namespace, out: Output) -> int:
    """Print every committed suite: kind, splits, walks and seeds."""
    from eval.episode.suites import get_suite, suite_ids

    rows = [["suite", "kind", "split", "walks", "seeds", "episodes", "description"]]
    listed = []
    for suite_id in suite_ids():
        suite, _ = get_suite(suite_id)
        for split in suite.splits.values():
            rows.append([suite.id, suite.kind, split.name, str(len(split.walks)),
                         ", ".join(map(str, split.seeds)), str(len(split.walks) * len(split.seeds)),
                         suite.description])
            listed.append({"suite": suite.id, "kind": suite.kind, "split": split.name, "walks": len(split.walks),
                           "seeds": list(split.seeds), "digest": split.digest})
    if args.json:
        out.json(listed)
    else:
        out.table("benchmark suites", rows, right_from=3)
    return 0


def cmd_show(args: argparse.Namespace, out: Output) -> int:
    """Print a suite reference's walks: family, duration and difficulty features."""
    from eval.episode.procedural import FAMILIES
    from eval.episode.suites import get_suite

    suite, splits = get_suite(args.suite)
    walks = []
    for split in splits:
        for doc in suite.documents(split):
            walks.append({"split": split, "walk": doc["name"], "family": doc["walk_info"]["family"],
                          "duration_s": doc["duration_s"], "features": doc["walk_info"]["features"]})
    if args.json:
        out.json({"suite": suite.id, "kind": suite.kind, "walks": walks})
        return 0
    counts = Counter(w["family"] for w in walks)
    out.table(f"{args.suite}: {suite.kind} suite, {len(walks)} walks", [["family", "walks", "stresses"]]
              + [[name, str(counts[name]), family.description] for name, family in FAMILIES.items() if counts[name]],
              right_from=1)
    out.table("walks", [["split", "walk", "duration [s]", "features"]]
              + [[w["split"], w["walk"], f"{w['duration_s']:g}",
                  ", ".join(f"{k}={v:g}" for k, v in w["features"].items())] for w in walks], right_from=2)
    return 0


def cmd_export(args: argparse.Namespace, out: Output) -> int:
    """Write a suite reference's walks as scenario YAML files and its seeds as suite.yaml."""
    from eval.episode.suites import export_suite

    files = export_suite(args.suite, args.dir)
    out.line(f"{len(files) - 1} walks and {files[-1]} written")
    return 0


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Add ``suite list``, ``suite show`` and ``suite export``."""
    p = sub.add_parser("suite", help="benchmark suites: procedural walks and seeds, frozen per version")
    actions = p.add_subparsers(dest="suite_command", required=True)
    q = actions.add_parser("list", help="every committed suite")
    q.add_argument("--json", action="store_true", help="print JSON")
    q.set_defaults(handler=cmd_list)
    q = actions.add_parser("show", help="a suite's walks and their difficulty features")
    q.add_argument("suite", help="suite id (test-v1) or split (tune-v1/train)")
    q.add_argument("--json", action="store_true", help="print JSON")
    q.set_defaults(handler=cmd_show)
    q = actions.add_parser("export", help="write a suite's walks as scenario YAML files")
    q.add_argument("suite", help="suite id (test-v1) or split (tune-v1/train)")
    q.add_argument("dir", help="output folder (an existing file with other content is refused)")
    q.set_defaults(handler=cmd_export)

"""``ftl benchmark``: followers x suites x seeds (resumable), then the leaderboard."""

from __future__ import annotations

import argparse
import os

from ftl.render import Output


def cmd_benchmark(args: argparse.Namespace, out: Output) -> int:
    """Run every follower (defaults and tuned settings) on the suites, then write the leaderboard."""
    import followers
    from eval.sweep.benchmark import benchmark_entries, run_benchmark, suite_folder, write_leaderboard
    from followers.param_sets import parameter_set_file, parameter_sets

    ids = [s.id for s in followers.registered()] if args.followers in ([], ["all"]) else args.followers
    for follower_id in ids:
        followers.spec(follower_id)
    tuned = list(args.tuned)
    for name in args.param_set:  # a shipped set is a tuned.yaml too
        tuned += [parameter_set_file(f, name) for f in ids if name in parameter_sets(f)]
    entries = benchmark_entries(ids, tuned, safety=args.safety)
    suites = args.suite or ["test-v1"]
    with out.progress("failed") as progress:
        task = progress.add_task("episodes", total=None, failed="0 failed")

        def started(suite: str, cells: int) -> None:
            out.note(f"{suite}: {len(entries)} followers, {cells} episodes -> {suite_folder(args.out, suite)}")
            progress.update(task, description=suite, completed=0, total=None)

        def done(row: dict, counts) -> None:
            progress.update(task, total=counts.total, completed=counts.done, failed=f"{counts.failed} failed")

        if not args.leaderboard_only:
            run_benchmark(suites, entries, args.out, workers=args.workers, scheduler=args.scheduler,
                          on_cell=done, on_suite=started)
    result = write_leaderboard(args.out, suites, args.leaderboard_dir, beside=args.beside)
    if args.json:
        out.json({"tables": result["tables"], "files": [str(f) for f in result["files"]]})
        return 0
    out.table("ranking", result["tables"]["ranking"], right_from=2)
    out.line(f"leaderboard: {result['files'][0]}")
    return 0


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Add ``benchmark``."""
    p = sub.add_parser("benchmark", help="followers x a suite x its seeds (resumable), then the paired leaderboard")
    p.add_argument("followers", nargs="*", default=[], help="follower ids (default: every registered one)")
    p.add_argument("--suite", action="append", default=[],
                   help="suite to run (default test-v1); the first is the leaderboard's, a second one "
                        "(e.g. tune-v1/val) is compared with it by rank correlation")
    p.add_argument("--beside", action="append", default=[], metavar="SUITE",
                   help="an earlier suite benchmarked into the same --out (e.g. test-v1): the success of the same "
                        "follower and settings there shows beside the ranking (it is not run)")
    p.add_argument("--tuned", action="append", default=[], metavar="DIR",
                   help="an ftl tune folder (or its tuned.yaml): its follower also runs with the tuned settings")
    p.add_argument("--param-set", action="append", default=[], metavar="NAME",
                   help="a shipped parameter set (e.g. tuned-tune-v1): every follower that has it also runs "
                        "with it, labelled '<id> (tuned)' as with --tuned")
    p.add_argument("--safety", choices=("none", "ttc"), default="none",
                   help="ttc: every follower also with the time-to-collision brake under it (labels '... +ttc')")
    p.add_argument("--out", required=True, help="output folder; re-running resumes it")
    p.add_argument("--leaderboard-dir", default=None, help="where to write the leaderboard (default OUT)")
    p.add_argument("--leaderboard-only", action="store_true", help="only (re)write the leaderboard")
    p.add_argument("--workers", type=int, default=max(1, min(os.cpu_count() or 1, 2)),
                   help="local worker processes (default: up to 2)")
    p.add_argument("--scheduler", default=None, help="address of a Dask scheduler, e.g. tcp://10.0.0.5:8786")
    p.add_argument("--json", action="store_true", help="print the tables and files as JSON")
    p.set_defaults(handler=cmd_benchmark)

"""``ftl tune``: equal-budget tuning of one follower on a tune suite (Optuna; resumable)."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from ftl.render import Output


def cmd_tune(args: argparse.Namespace, out: Output) -> int:
    """Tune a follower's declared tunables; write tuned.yaml, the history and the importances."""
    from eval.sweep.tuning import TuneBudget, Tuner

    budget = TuneBudget(args.trials, args.episodes, args.top, args.chunks, args.seed, args.val_walks)
    tuner = Tuner(args.follower, args.suite, Path(args.out), budget, workers=args.workers,
                  scheduler=args.scheduler)
    out.note(f"tuning {args.follower} on {args.suite}/train: {budget.trials} trials x {budget.episodes} "
             f"episodes, then the best {budget.top} and the defaults on {args.suite}/val -> {args.out}")
    with out.progress("stage") as progress:
        task = progress.add_task("trials", total=budget.trials, stage="")
        result = tuner.run(on_trial=lambda done, total: progress.update(task, completed=done, total=total))
    if args.json:
        out.json(result)
        return 0
    out.table(f"{args.follower} on {args.suite}/val (score = success - 0.1 x gap error - 0.5 x collisions)",
              [["setting", "train score", "val score", "val success", "val episodes"]]
              + [[r["setting"], "n/a" if r["train_score"] is None else f"{r['train_score']:.3f}",
                  f"{r['val_score']:.3f}", f"{100 * r['val_success']:.0f}%", str(r["val_episodes"])]
                 for r in result["rescored"]], right_from=1)
    out.line(f"chosen: {result['chosen']}; tuned settings: {Path(args.out) / 'tuned.yaml'}")
    return 0


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Add ``tune``."""
    p = sub.add_parser("tune", help="tune a follower's declared tunables on a tune suite (equal budget, Optuna)")
    p.add_argument("follower", help="registered follower id (the privileged experts are not tuned)")
    p.add_argument("--suite", default="tune-v1", help="tune suite with train and val splits (default tune-v1)")
    p.add_argument("--trials", type=int, default=24, help="finished trials (default 24)")
    p.add_argument("--episodes", type=int, default=16, help="train episodes per trial, even (default 16)")
    p.add_argument("--top", type=int, default=3, help="best trials re-scored on val with the defaults (default 3)")
    p.add_argument("--chunks", type=int, default=4, help="partial results a trial may be pruned on (default 4)")
    p.add_argument("--seed", type=int, default=0, help="seeds the sampler and the draw of train walks")
    p.add_argument("--val-walks", type=int, default=0,
                   help="val walks of the re-scoring (default 0: all; fewer only to try the tool out)")
    p.add_argument("--out", required=True, help="output folder; re-running resumes it")
    p.add_argument("--workers", type=int, default=max(1, min(os.cpu_count() or 1, 2)),
                   help="local worker processes per trial (default: up to 2)")
    p.add_argument("--scheduler", default=None, help="address of a Dask scheduler, e.g. tcp://10.0.0.5:8786")
    p.add_argument("--json", action="store_true", help="print tuned.yaml's content as JSON")
    p.set_defaults(handler=cmd_tune)

"""``ftl dagger``: the closed imitation loop for the DNN hierarchy (the work is :mod:`eval.learning.dagger`)."""

from __future__ import annotations

import argparse

from ftl.render import Output


def _seeds(text: str) -> tuple[int, ...]:
    from vehicle_model.errors import ConfigError

    try:
        return tuple(int(v) for v in text.split(","))
    except ValueError:
        raise ConfigError(f"--validation-seeds must be integers separated by commas, got {text!r}") from None


def cmd_dagger(args: argparse.Namespace, out: Output) -> int:
    """Run (or resume) K DAgger rounds with progress; print the per-round table."""
    from eval.learning.dagger import VALIDATION, DaggerRun, DaggerSettings

    settings = DaggerSettings(
        tuple(args.data), args.mcn, args.rn, learner=args.learner, expert=args.expert, rounds=args.rounds,
        beta=args.beta, beta_decay=args.beta_decay, rollout_protocol=args.rollout_protocol,
        rollout_scale=args.rollout_scale, validation=tuple(args.validation) if args.validation else VALIDATION,
        validation_seeds=_seeds(args.validation_seeds), validation_suite=args.validation_suite,
        selection=args.selection, leader_gate=args.leader_gate, rn_epochs=args.rn_epochs, mcn_epochs=args.mcn_epochs,
        learning_rate=args.learning_rate, episodes_together=args.episodes_together, seed=args.seed,
        threads=args.threads)
    run = DaggerRun(settings, args.out)  # checks data, networks, learner, expert and scenarios first
    with out.progress("info") as progress:
        task = progress.add_task("round 0: evaluate", total=None, info="")

        def stage(r: int, name: str) -> None:
            progress.update(task, description=f"round {r}: {name}", completed=0, total=None)

        def episodes(done: int, total: int) -> None:
            progress.update(task, completed=done, total=total, info=f"{done}/{total} episodes")

        best = run.run(args.resume, on_stage=stage, on_progress=episodes)
    from eval.learning.dagger import CSV_FIELDS, read_rows

    rows = read_rows(args.out)
    if args.json:
        out.json({"rounds": rows, "best": best})
        return 0
    out.table("DAgger rounds (closed loop on the validation walks; offline on the held-out split)",
              [list(CSV_FIELDS)] + [[row[k] for k in CSV_FIELDS] for row in rows], right_from=1)
    out.line(f"kept round {best['round']} ({args.selection} selection): networks in {args.out}/best/, curve in "
             f"{args.out}/learning-curve.png")
    return 0


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Add ``dagger``."""
    p = sub.add_parser("dagger", help="DAgger rounds for the DNN hierarchy: roll out, label, aggregate, retrain")
    p.add_argument("--data", required=True, action="append", help="record folder of the initial logs (repeatable)")
    p.add_argument("--mcn", required=True, help="MCN network file of round 0")
    p.add_argument("--rn", required=True, help="RN network file of round 0")
    p.add_argument("--out", required=True, help="run folder (rounds, dagger.csv, learning-curve.png, best/)")
    p.add_argument("--learner", default="dnn-hierarchy-v2", help="camera follower rolled out (dnn-hierarchy-v2)")
    p.add_argument("--expert", default="expert-v2", help="privileged follower that labels (expert-v2)")
    p.add_argument("--rounds", type=int, default=3,
                   help="DAgger rounds (3; 0: evaluate the starting networks only; more on --resume go on)")
    p.add_argument("--beta", type=float, default=0.5, help="share of expert-executed steps in round 1 (0.5)")
    p.add_argument("--beta-decay", type=float, default=0.5, help="factor on beta per round (0.5)")
    p.add_argument("--rollout-protocol", choices=("extended", "tune-v2"), default="extended",
                   help="whose training walks are rolled out: the extended protocol's (v2's) or tune-v2/train's")
    p.add_argument("--rollout-scale", type=float, default=0.5, help="length of the rollout walks (0.5)")
    p.add_argument("--validation", action="append", default=None,
                   help="validation scenario id or YAML (repeatable; default eval/specs/validation/*.yaml)")
    p.add_argument("--validation-seeds", default="100,101", help="validation seeds (100,101)")
    p.add_argument("--validation-suite", default=None,
                   help="validate on every walk and seed of a tuning suite's split instead (e.g. tune-v2/val)")
    p.add_argument("--selection", choices=("paired", "best"), default="paired",
                   help="kept round: paired (a round replaces the kept one only if its paired success "
                        "difference's 95%% interval lies above 0; default) or best (highest success: v2's)")
    p.add_argument("--leader-gate", action="store_true",
                   help="the RN trains on frames masked around the leader's track (with a gated learner, "
                        "followers.dnn.gated:DnnGatedFollower)")
    p.add_argument("--rn-epochs", type=int, default=2, help="RN fine-tuning epochs per round (2)")
    p.add_argument("--mcn-epochs", type=int, default=1, help="MCN fine-tuning epochs per round (1)")
    p.add_argument("--learning-rate", type=float, default=0.005, help="SGD learning rate of the fine-tuning")
    p.add_argument("--episodes-together", type=int, default=16, help="episodes stepped in one batch (16)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=None, help="torch threads (default 1 per follower)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out")
    p.add_argument("--json", action="store_true", help="print the rounds as JSON")
    p.set_defaults(handler=cmd_dagger)

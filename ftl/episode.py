"""``ftl list`` and ``ftl run``: the registry and one episode."""

from __future__ import annotations

import argparse

from followers.dnn.backends import BACKENDS
from ftl.render import Output
from vehicle_model.errors import FtlError


def cmd_list(args: argparse.Namespace, out: Output) -> int:
    """Print the registered followers (plugins included) and the built-in scenarios."""
    import followers
    from eval.episode.scenarios import SCENARIOS
    from followers.param_sets import parameter_sets

    specs = followers.registered()
    if args.json:
        out.json({"followers": [{"id": s.id, "description": s.description, "source": s.source,
                                 "parameter_sets": parameter_sets(s.id)} for s in specs],
                  "scenarios": [{"id": s.id, "description": s.description, "success": s.success,
                                 "duration_s": s.duration_s} for s in SCENARIOS.values()]})
        return 0
    out.table("followers", [["id", "description", "source", "parameter sets"]]
              + [[s.id, s.description, s.source, ", ".join(parameter_sets(s.id)) or "-"] for s in specs],
              right_from=4)
    out.table("scenarios", [["id", "duration [s]", "success", "description"]]
              + [[s.id, f"{s.duration_s:g}", s.success, s.description] for s in SCENARIOS.values()], right_from=1)
    return 0


def cmd_run(args: argparse.Namespace, out: Output) -> int:
    """Run one follower through one scenario; write its trajectory, plot and metrics."""
    import followers
    from eval.episode.artefacts import save_episode
    from eval.episode.runner import run_episode
    from eval.episode.scenarios import get_scenario
    from followers.param_sets import parameter_set

    if args.seed < 0:
        raise FtlError(f"--seed must be >= 0, got {args.seed}")
    scenario = get_scenario(args.scenario)
    params = parameter_set(args.follower, args.param_set) if args.param_set else {}
    if args.backend:
        params["backend"] = args.backend
    follower = followers.make(args.follower, **params)
    files = save_episode(run_episode(follower, scenario, args.seed, safety=args.safety), args.out)
    if args.json:
        out.json(files.metrics)
        return 0
    out.table(f"{follower.id} on {scenario.id}, seed {args.seed}", [["metric", "value"]] + [
        [name, "n/a" if value is None else (f"{value:.3f}" if isinstance(value, float) else str(value))]
        for name, value in files.metrics.items()])
    out.line(f"trajectory: {files.trajectory}\nplot:       {files.plot}\nmetrics:    {files.metrics_json}")
    return 0


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Add ``list`` and ``run``."""
    p = sub.add_parser("list", help="list registered followers (plugins included) and built-in scenarios")
    p.add_argument("--json", action="store_true", help="print JSON instead of tables")
    p.set_defaults(handler=cmd_list)
    p = sub.add_parser("run", help="run one follower through one scenario")
    p.add_argument("--follower", required=True, help="registered follower id (e.g. expert-v1) or module:Class")
    p.add_argument("--scenario", required=True, help="scenario id (e.g. lap-ccw-12) or a .yaml file")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    p.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    p.add_argument("--out", default="runs", help="folder for the trajectory, plot and metrics (default runs/)")
    p.add_argument("--backend", choices=BACKENDS, default=None,
                   help="inference backend of a DNN follower (default onnx; torch needs the train extra)")
    p.add_argument("--param-set", default=None,
                   help="a shipped parameter set of the follower (e.g. tuned-tune-v1; ftl list names them)")
    p.add_argument("--safety", choices=("none", "ttc"), default="none",
                   help="a safety filter under the follower: ttc, the time-to-collision brake (default none)")
    p.set_defaults(handler=cmd_run)

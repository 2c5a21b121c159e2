"""The comparison report of a sweep folder (``ftl report DIR``): tables, plots and one animated episode.

Everything is read from the sweep's results table and saved trajectories:

- ``report.md``: per follower x scenario the mean and 95% confidence
  interval (Student's t over the episodes) of the key metrics and the
  success rate with its Wilson interval; a ranking of the followers; their
  paired comparisons (:mod:`eval.sweep.stats`); a table per varied
  condition; the failed cells.
- the plots of :mod:`eval.sweep.plots` and one animated episode.
"""

from __future__ import annotations

import math
from collections import defaultdict
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np
from scipy import stats

from eval.sweep.execution import read_results
from eval.sweep.plots import (
    KEY_METRICS,
    episode_gif,
    first_of_each,
    plot_boxes,
    plot_compute,
    plot_mode_timelines,
    plot_scenario,
    plot_success_heatmap,
    scenario_name,
)
from eval.sweep.provenance import check_mergeable, read_provenance
from eval.sweep.stats import episode_key, format_rate, pairwise_table, ratio_interval
from eval.tables import markdown_table
from vehicle_model.errors import ConfigError


def mean_ci(values: list[float]) -> tuple[float, float]:
    """Mean and the half-width of its 95% confidence interval (NaN for fewer than two values)."""
    x = np.asarray([v for v in values if v is not None and math.isfinite(v)], float)
    if len(x) == 0:
        return math.nan, math.nan
    if len(x) < 2:
        return float(x.mean()), math.nan
    return float(x.mean()), float(stats.t.ppf(0.975, len(x) - 1) * x.std(ddof=1) / math.sqrt(len(x)))


def format_mean_ci(mean: float, half: float, digits: int = 2) -> str:
    """``0.31 ± 0.02`` (the half-width left out when it is not finite; ``n/a`` for no mean)."""
    if not math.isfinite(mean):
        return "n/a"
    return f"{mean:.{digits}f}" + (f" ± {half:.{digits}f}" if math.isfinite(half) else "")


def load_rows(out: str | Path) -> list[dict[str, Any]]:
    """Result rows of a sweep folder.

    Raises
    ------
    ConfigError
        If the folder holds no sweep results.
    """
    table = read_results(out)
    if table.num_rows == 0:
        raise ConfigError(f"{out} holds no sweep results (run a sweep into this folder first)")
    return table.to_pylist()


def summary_tables(rows: list[dict[str, Any]]) -> dict[str, list[list[str]]]:
    """The report's tables as lists of string rows (header first), for Markdown and rich alike."""
    ok = [r for r in rows if r["status"] == "ok"]
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in ok:
        groups[(r["label"], r["scenario"])].append(r)
    header = ["follower", "scenario", "n", "success"] + [KEY_METRICS[m][0] for m in KEY_METRICS]
    per_cell = [header]
    for (label, scenario), rs in sorted(groups.items()):
        success = [r["success"] for r in rs]
        per_cell.append([label, scenario_name(scenario), str(len(rs)), format_rate(success)]
                        + [format_mean_ci(*mean_ci([r[m] for r in rs])) for m in KEY_METRICS])
    by_follower: dict[str, list[dict]] = defaultdict(list)
    for r in ok:
        by_follower[r["label"]].append(r)
    ranked = sorted(by_follower.items(), key=lambda kv: (-np.mean([r["success"] for r in kv[1]]),
                                                         np.nanmean([r["distance_error_rms_m"] for r in kv[1]])))
    ranking = [["rank", "follower", "episodes", "success", "gap error RMS [m]", "collisions / episode",
                "compute p50 [ms]"]]
    for rank, (label, rs) in enumerate(ranked, 1):
        if any(r.get("deterministic") is False for r in rs):
            label = f"{label} (load-dependent)"
        ranking.append([str(rank), label, str(len(rs)), format_rate([r["success"] for r in rs]),
                        format_mean_ci(*mean_ci([r["distance_error_rms_m"] for r in rs])),
                        format_mean_ci(*mean_ci([r["collisions"] for r in rs])),
                        format_mean_ci(*mean_ci([r["compute_ms_p50"] for r in rs]), 3)])
    tables = {"ranking (success rate, then gap error)": ranking}
    if len(ranked) > 1:
        tables["paired comparisons (same walks and seeds; Holm-corrected)"] = pairwise_table(
            ok, [label for label, _ in ranked])
    tables["per follower x scenario"] = per_cell
    people = people_table(ok, [label for label, _ in ranked])
    if people:
        tables["among other people (the scenes that held anyone but the leader)"] = people
    perception = perception_table(ok)
    if perception:
        tables["perception: simulated detector vs camera (success rate)"] = perception
    conditions = sorted({k[5:] for r in rows for k in r if k.startswith("cond_")})
    for name in conditions:
        values = sorted({r[f"cond_{name}"] for r in ok})
        if len(values) < 2:
            continue
        table = [["follower", name, "n", "success", "gap error RMS [m]", "in view"]]
        for label in sorted(by_follower):
            for v in values:
                rs = [r for r in by_follower[label] if r[f"cond_{name}"] == v]
                table.append([label, f"{v:g}", str(len(rs)), format_rate([r["success"] for r in rs]),
                              format_mean_ci(*mean_ci([r["distance_error_rms_m"] for r in rs])),
                              format_mean_ci(*mean_ci([r["in_view_fraction"] for r in rs]))])
        tables[f"by {name}"] = table
    failed = [r for r in rows if r["status"] != "ok"]
    if failed:
        tables["failed cells"] = [["follower", "scenario", "seed", "error"]] + [
            [r["label"], scenario_name(r["scenario"]), str(r["seed"]), r["error"]] for r in failed]
    return tables


def among_others(r: dict[str, Any]) -> bool:
    """Whether a row's scene held other people, as its metrics show (someone else was nearer, hit or followed)."""
    def value(name: str) -> float:
        v = r.get(name)
        return 0.0 if v is None or v != v else float(v)
    return (value("identity_switches") > 0 or value("wrong_person_s") > 0 or value("collisions_others") > 0
            or value("leader_occluded_s") > 0 or value("min_distance_anyone_m") < value("min_distance_m"))


def people_table(ok: list[dict[str, Any]], labels: list[str] | None = None,
                 durations: Mapping[str, float] | None = None) -> list[list[str]] | None:
    """Per follower, what happened among other people, on the episodes whose scene held any.

    Identity switches, time on the wrong person, collisions with others,
    time the leader was occluded and the least distance to anyone; None when
    no episode's scene held anyone but the leader.  With ``durations``
    (scenario -> the walk's duration [s]) also the share of the walks' time
    spent on the wrong person [%], its interval bootstrapped over walks.
    """
    scenes = {r["scenario"] for r in ok if among_others(r)}
    if not scenes:
        return None
    rows = [r for r in ok if r["scenario"] in scenes]
    labels = labels or sorted({r["label"] for r in rows})
    share = ["wrong person [% of the walks' time]"] if durations is not None else []
    table = [["follower", "episodes", "success", "identity switches / episode", "wrong person [s]", *share,
              "collisions with others / episode", "leader occluded [s]", "min distance to anyone [m]"]]
    for label in labels:
        rs = [r for r in rows if r["label"] == label]
        if not rs:
            continue
        cells = [format_mean_ci(*mean_ci([r[m] for r in rs])) for m in (
            "identity_switches", "wrong_person_s", "collisions_others", "leader_occluded_s", "min_distance_anyone_m")]
        if durations is not None:
            keys = [episode_key(r) for r in rs]
            mean, low, high = ratio_interval({k: r["wrong_person_s"] for k, r in zip(keys, rs)},
                                             {k: durations[r["scenario"]] for k, r in zip(keys, rs)},
                                             {k: r["scenario"] for k, r in zip(keys, rs)})
            cells.insert(2, f"{100 * mean:.1f}% [{100 * low:.1f}, {100 * high:.1f}]")
        table.append([label, str(len(rs)), format_rate([r["success"] for r in rs]), *cells])
    return table


def perception_table(ok: list[dict[str, Any]]) -> list[list[str]] | None:
    """Per scenario, each controller's success with the simulated detector and with the camera, the DNNs beside.

    None when the sweep ran no vision follower beside its twin.
    """
    from followers.vision import TWINS

    followers = {r["follower"] for r in ok}
    pairs = [(vision, twin) for vision, twin in TWINS.items() if vision in followers and twin in followers]
    if not pairs:
        return None
    dnns = sorted(f for f in followers if f.startswith("dnn-"))
    header = ["scenario"] + [f"{twin}: detector / camera" for _, twin in pairs] + dnns

    def rate(follower: str, scenario: str | None) -> str:
        rs = [r["success"] for r in ok if r["follower"] == follower and scenario in (None, r["scenario"])]
        return f"{100 * np.mean(rs):.0f}%" if rs else "n/a"

    table = [header]
    for scenario in [*sorted({r["scenario"] for r in ok}), None]:
        name = scenario_name(scenario) if scenario else "all"
        table.append([name] + [f"{rate(twin, scenario)} / {rate(vision, scenario)}" for vision, twin in pairs]
                     + [rate(d, scenario) for d in dnns])
    return table


def plot_stem(scenario: str) -> str:
    """A file-name stem for a scenario: its id, or a scenario file's stem (no folders in a file name)."""
    return Path(scenario).stem if scenario.endswith((".yaml", ".yml")) else scenario.replace("/", "_")


def provenance_lines(out: Path) -> list[str]:
    """The report's provenance section: what made the rows (every run into the folder)."""
    runs = read_provenance(out)
    if not runs:
        return ["## Provenance", "", "Not recorded (the folder was written before provenance was recorded).", ""]
    lines = ["## Provenance", ""]
    for k, run in enumerate(runs, 1):
        libraries = ", ".join(f"{name} {v}" for name, v in run["libraries"].items() if v != "absent")
        commit = run["git_commit"] + (" (dirty)" if run.get("git_dirty") else "")
        lines.append(f"- run {k}: follow-the-leader {run['package_version']}, commit {commit} "
                     f"(from {run['git_from']}), Python {run['python']}, {run['cpu_count']} CPUs, "
                     f"{run['platform']}" + (f", suite {run['suite']}" if run.get("suite") else "")
                     + f"; {libraries}")
    table = [["follower", "id", "follower hash", "source sha256", "modules", "weight files"]]
    for label, f in runs[-1]["followers"].items():
        if "error" in f:
            table.append([label, f["id"], "n/a", f["error"], "", ""])
        else:
            table.append([label, f["id"], f["follower_hash"], f["source_sha256"][:16], str(f["modules_hashed"]),
                          str(f["weight_files_hashed"])])
    lines += ["", markdown_table(table), "",
              "Resolved settings of every follower: `provenance.json` in the sweep folder.", ""]
    return lines


def write_report(out: str | Path, report_dir: str | Path | None = None,
                 on_progress: Callable[[int, int, str], None] | None = None, *,
                 allow_mixed: bool = False) -> dict[str, Any]:
    """Write ``report.md``, the PNGs and the GIF; returns the tables and the files written.

    ``on_progress(done, total, name)`` is called after each plot (the CLI's progress bar).

    Raises
    ------
    ConfigError
        When one follower's rows were made by different package versions,
        sources or settings (:func:`eval.sweep.provenance.check_mergeable`),
        unless ``allow_mixed``.
    """
    out = Path(out)
    rows = load_rows(out)
    if not allow_mixed:
        check_mergeable([r for r in rows if r["status"] == "ok"])
    target = Path(report_dir) if report_dir else out / "report"
    target.mkdir(parents=True, exist_ok=True)
    tables = summary_tables(rows)
    ok = [r for r in rows if r["status"] == "ok"]
    files: list[Path] = []
    if ok:
        by_scenario = defaultdict(list)
        for (_, scenario), row in first_of_each(ok, lambda r: (r["label"], r["scenario"])).items():
            by_scenario[scenario].append(row)
        total = len(by_scenario) + 5

        def done(name: str, made: Path | None) -> None:
            if made is not None:
                files.append(made)
            if on_progress is not None:
                on_progress(len(files), total, name)
        for scenario, chosen in sorted(by_scenario.items()):
            seed = min(r["seed"] for r in chosen)
            done(scenario, plot_scenario(out, scenario, [r for r in chosen if r["seed"] == seed] or chosen,
                                         target / f"scenario-{plot_stem(scenario)}.png"))
        done("metrics", plot_boxes(rows, target / "metrics-boxplots.png"))
        done("success", plot_success_heatmap(rows, target / "success-heatmap.png"))
        done("modes", plot_mode_timelines(out, rows, target / "dnn-modes.png"))
        done("compute", plot_compute(out, rows, target / "compute-per-step.png"))
        gif_row = next((r for r in sorted(ok, key=lambda r: (r["seed"], r["scenario"]))
                        if r["follower"].startswith("dnn-") and "lap" in r["scenario"]), ok[0])
        done("episode gif", episode_gif(out, gif_row, target / "episode.gif"))
    n_ok = len(ok)
    lines = [f"# Sweep report: {rows[0]['sweep']}", "",
             f"{len(rows)} episodes ({n_ok} ok, {len(rows) - n_ok} failed), "
             f"{len({r['label'] for r in rows})} followers, {len({r['scenario'] for r in rows})} scenarios, "
             f"seeds {sorted({r['seed'] for r in rows})}. Success: rate [95% Wilson interval]; other metrics: "
             "mean ± half-width of the 95% confidence interval (Student's t over the episodes of a group). "
             "Paired comparisons: mean difference on the episodes both followers ran, 95% bootstrap interval "
             "over walks, Holm-corrected p; a pair whose p is 0.05 or more is a tie. A follower marked "
             "(load-dependent) lets wall time decide (an MPC's deadline): its rows change with the machine's "
             "load.", ""]
    for title, table in tables.items():
        lines += [f"## {title[0].upper() + title[1:]}", "", markdown_table(table), ""]
    lines += provenance_lines(out)
    lines += ["## Plots", ""]
    for f in files:
        rel = f.relative_to(target) if f.is_relative_to(target) else f
        lines += [f"![{f.stem}]({rel})", ""]
    report = target / "report.md"
    report.write_text("\n".join(lines))
    return {"tables": tables, "files": [report, *files], "report": report}

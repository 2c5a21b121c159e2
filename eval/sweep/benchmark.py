"""``ftl benchmark``: followers x a suite x its seeds, and the leaderboard a reviewer can check.

Runs as a sweep (resumable across runs and days: re-running the command
skips every finished episode), with every MPC id in its iteration-capped
mode, and writes ``leaderboard.md`` beside its plots:

- the ranking: success with its Wilson interval, gap error, collisions, and
  whether the follower is the same on any load;
- the paired comparisons of every pair (same walks and seeds), bootstrap
  over walks, Holm-corrected, and the "better than" matrix they give;
- success by walk family (a heatmap) and by each family's difficulty
  feature (success against the feature's terciles: which walk breaks which
  follower);
- for each other suite benchmarked beside it (``tune-v1/val``), Spearman's
  rank correlation of the followers' success between the two;
- the provenance of every run into the folder.

The rows of each suite live in ``OUT/<suite>/`` (a sweep folder); the
leaderboard reads them and all the rows as ``OUT/rows.csv``.
"""

from __future__ import annotations

import csv
import math
from collections import defaultdict
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np
from scipy import stats

from eval.episode.suites import suite_scenarios
from eval.sweep.execution import read_results, run_sweep
from eval.sweep.plots import plot_success_heatmap
from eval.sweep.provenance import check_mergeable
from eval.sweep.report import among_others, format_mean_ci, mean_ci, people_table, provenance_lines
from eval.sweep.safety_table import SUFFIX, safety_table
from eval.sweep.spec import FollowerEntry, SweepSpec, parse_spec
from eval.sweep.stats import format_rate, pairwise_table, succeeded
from eval.sweep.tuning import benchmark_params
from eval.tables import markdown_table
from followers.param_sets import read_tuned
from vehicle_model import schema
from vehicle_model.errors import ConfigError


def benchmark_entries(follower_ids: Sequence[str], tuned: Sequence[str | Path] = (),
                      safety: str = "none") -> tuple[FollowerEntry, ...]:
    """Every follower with its default settings (in benchmark mode), and each ``tuned.yaml`` as ``<id> (tuned)``.

    A tuned setting that is the defaults (tuning kept them) labels the default entry ``<id> (= tuned)``.
    With a ``safety`` filter every entry comes twice: as it is, and with the filter under it (``<label> +ttc``).
    """
    entries = [FollowerEntry(f, benchmark_params(f), f) for f in follower_ids]
    for path in tuned:
        doc = read_tuned(path)
        follower_id, params = doc["follower"], dict(doc["params"])
        same = [i for i, e in enumerate(entries) if e.id == follower_id and e.params == params]
        if same:  # tuning kept the defaults: one entry, named for both
            entries[same[0]] = FollowerEntry(follower_id, params, f"{follower_id} (= tuned)")
        else:
            entries.append(FollowerEntry(follower_id, params, f"{follower_id} (tuned)"))
    if safety != "none":
        entries += [FollowerEntry(e.id, e.params, f"{e.name} +{safety}", safety) for e in entries]
    return tuple(entries)


def benchmark_spec(suite: str, entries: tuple[FollowerEntry, ...]) -> SweepSpec:
    """The sweep of the entries on a suite reference."""
    return parse_spec({"name": f"benchmark-{suite_folder('.', suite).name.replace('.', '-')}", "suite": suite,
                       "followers": [{"id": e.id, "params": e.params, "label": e.name, "safety": e.safety}
                                     for e in entries]},
                      f"ftl benchmark --suite {suite}")


def run_benchmark(suites: Sequence[str], entries: tuple[FollowerEntry, ...], out: str | Path, *, workers: int = 1,
                  scheduler: str | None = None, on_cell: Callable | None = None,
                  on_suite: Callable[[str, int], None] | None = None) -> dict[str, Path]:
    """Run (or resume) the entries on every suite; returns suite -> its sweep folder."""
    folders = {}
    for suite in suites:
        spec = benchmark_spec(suite, entries)
        folder = suite_folder(out, suite)
        if on_suite:
            on_suite(suite, len(spec.cells()))
        run_sweep(spec, folder, workers=workers, scheduler=scheduler, on_cell=on_cell)
        folders[suite] = folder
    return folders


def suite_folder(out: str | Path, suite: str) -> Path:
    """The sweep folder of one suite reference inside a benchmark folder."""
    if ".yaml" in suite:
        head, _, split = suite.partition(".yaml")
        suite = Path(head).name + split
    return Path(out) / suite.replace("/", "-")


def walk_documents(suite: str) -> dict[str, dict[str, Any]]:
    """Scenario reference -> its parsed walk document for every walk of a suite reference."""
    texts, _ = suite_scenarios(suite)
    return {ref: schema.parse_yaml(text) for ref, text in texts.items()}



def _ranked(rows: list[dict[str, Any]]) -> list[str]:
    by: dict[str, list[dict]] = defaultdict(list)
    for r in rows:
        by[r["label"]].append(r)
    return sorted(by, key=lambda k: (-np.mean([succeeded(r) for r in by[k]]),
                                     np.nanmean([r["distance_error_rms_m"] for r in by[k]] or [math.nan])))


def success_of(rows: list[dict[str, Any]], label: str) -> list[float]:
    """0/1 outcomes of a label's episodes (a failed cell counts as unsuccessful)."""
    return [float(succeeded(r)) for r in rows if r["label"] == label]


def ranking_table(rows: list[dict[str, Any]], labels: list[str],
                  beside: dict[str, list[dict[str, Any]]] | None = None) -> list[list[str]]:
    """The leaderboard's ranking; ``beside``: suite -> rows whose success shows in a column of its own.

    A follower's column beside holds the episodes of the same follower with the same settings (its label
    may differ there: a tuned setting is tuned on each version's own tune suite), or ``-`` where none ran.
    """
    beside = beside or {}
    table = [["rank", "follower", "episodes", "success [95% CI]", *(f"success on {b}" for b in beside),
              "gap error RMS [m]", "collisions / episode", "same on any load"]]
    for rank, label in enumerate(labels, 1):
        rs = [r for r in rows if r["label"] == label]
        ok = [r for r in rs if r["status"] == "ok"]
        same = "no" if any(r.get("deterministic") is False for r in rs) else "yes"
        settings = {(r["follower"], r["params"]) for r in rs}
        outcomes = [[float(succeeded(r)) for r in other if (r["follower"], r["params"]) in settings]
                    for other in beside.values()]
        elsewhere = [format_rate(o) if o else "-" for o in outcomes]
        table.append([str(rank), label, str(len(rs)), format_rate(success_of(rows, label)), *elsewhere,
                      format_mean_ci(*mean_ci([r["distance_error_rms_m"] for r in ok])),
                      format_mean_ci(*mean_ci([r["collisions"] for r in ok])), same])
    return table


def occlusion_table(rows: list[dict[str, Any]], info: dict[str, dict]) -> list[list[str]]:
    """Per walk family whose scenes held anyone but the leader: how long the leader was hidden.

    The scenes are the people table's (:func:`~eval.sweep.report.among_others`), over every follower's
    episodes.  Empty when no walk holds anyone but the leader.  The time depends on where each car drove, so it is
    given as the mean over all episodes of the family and the range of the followers' means.
    """
    ok = [r for r in rows if r["status"] == "ok" and math.isfinite(r.get("leader_occluded_s", math.nan))]
    scenes = {r["scenario"] for r in ok if among_others(r)}  # the people table's episodes
    families = sorted({info[s]["family"] for s in scenes if s in info})
    table = [["family", "episodes", "leader hidden [s], mean ± 95%", "followers' means [s]",
              "episodes with the leader hidden >= 1 s"]]
    for family in families:
        fam = [r for r in ok if r["scenario"] in scenes and info[r["scenario"]]["family"] == family]
        hidden = [r["leader_occluded_s"] for r in fam]
        means = [float(np.mean([r["leader_occluded_s"] for r in fam if r["label"] == label]))
                 for label in sorted({r["label"] for r in fam})]
        table.append([family, str(len(fam)), format_mean_ci(*mean_ci(hidden)),
                      f"{min(means):.2f} to {max(means):.2f}", format_rate([float(h >= 1.0) for h in hidden])])
    return table if len(table) > 1 else []


def better_than_matrix(pairs: list[list[str]], labels: list[str]) -> list[list[str]]:
    """``>`` where the row's follower beats the column's (Holm-corrected), ``<`` where it loses, ``=`` a tie."""
    verdict = {}
    for row in pairs[1:]:
        first, second, text = row[0], row[1], row[-1]
        if text == "tie":
            verdict[(first, second)] = verdict[(second, first)] = "="
        else:
            winner = text.removesuffix(" better")
            loser = second if winner == first else first
            verdict[(winner, loser)], verdict[(loser, winner)] = ">", "<"
    short = [str(i + 1) for i in range(len(labels))]
    return [["", *short]] + [[f"{i + 1}. {a}", *("" if a == b else verdict.get((a, b), "n/a") for b in labels)]
                             for i, a in enumerate(labels)]


def family_table(rows: list[dict[str, Any]], labels: list[str], info: dict[str, dict]) -> list[list[str]]:
    """Success per follower and walk family."""
    families = sorted({i["family"] for i in info.values()})
    table = [["follower", *families]]
    for label in labels:
        cells = []
        for family in families:
            outcomes = [float(succeeded(r)) for r in rows
                        if r["label"] == label and info.get(r["scenario"], {}).get("family") == family]
            cells.append(format_rate(outcomes))
        table.append([label, *cells])
    return table


def plot_features(rows: list[dict[str, Any]], labels: list[str], info: dict[str, dict], folder: Path) -> list[Path]:
    """Per family, success against each difficulty feature's terciles, one line per follower."""
    from eval.figures import line_style, save_figure, subplots

    files = []
    families = sorted({i["family"] for i in info.values()})
    for family in families:
        walks = {ref: i for ref, i in info.items() if i["family"] == family}
        features = sorted(next(iter(walks.values()))["features"])
        fig, axes = subplots(1, len(features), figsize=(3.2 * len(features), 3.0), squeeze=False)
        for ax, feature in zip(axes[0], features):
            values = np.array([w["features"][feature] for w in walks.values()])
            edges = np.unique(np.quantile(values, [0, 1 / 3, 2 / 3, 1]))
            if len(edges) < 2:
                edges = np.array([values.min(), values.max() + 1e-9])
            centres = (edges[:-1] + edges[1:]) / 2
            for k, label in enumerate(labels):
                rates = []
                for low, high in zip(edges[:-1], edges[1:]):
                    inside = {ref for ref, w in walks.items() if low <= w["features"][feature] <= high}
                    outcomes = [succeeded(r) for r in rows
                                if r["label"] == label and r["scenario"] in inside]
                    rates.append(100 * np.mean(outcomes) if outcomes else np.nan)
                ax.plot(centres, rates, marker="o", label=label, **line_style(k))
            ax.set_xlabel(feature, fontsize=8)
            ax.set_ylim(-5, 105)
            ax.tick_params(labelsize=7)
        axes[0][0].set_ylabel("success [%]", fontsize=8)
        axes[0][-1].legend(fontsize=6, loc="lower left")
        fig.suptitle(f"{family}: success by difficulty (terciles of the walks)", fontsize=9)
        fig.tight_layout()
        files.append(save_figure(fig, folder / f"family-{family}.png"))
    return files


def rank_correlation(first: list[dict[str, Any]], second: list[dict[str, Any]], *,
                     by_settings: bool = False) -> tuple[float, float, int]:
    """Spearman's rho (and its p-value) of the followers' success rates in two suites, over their shared labels.

    ``by_settings``: pair a follower's episodes by its id and settings instead of its label (two versions'
    leaderboards, where ``(tuned)`` names settings tuned on different suites).
    """
    def key(r: dict[str, Any]) -> Any:
        return (r["follower"], r["params"]) if by_settings else r["label"]

    labels = sorted({key(r) for r in first} & {key(r) for r in second})
    if len(labels) < 3:
        return math.nan, math.nan, len(labels)
    a = [np.mean([float(succeeded(r)) for r in first if key(r) == label]) for label in labels]
    b = [np.mean([float(succeeded(r)) for r in second if key(r) == label]) for label in labels]
    if len(set(a)) < 2 or len(set(b)) < 2:
        return math.nan, math.nan, len(labels)
    rho, p = stats.spearmanr(a, b)
    return float(rho), float(p), len(labels)


def write_leaderboard(out: str | Path, suites: Sequence[str], target: str | Path | None = None,
                      beside: Sequence[str] = ()) -> dict[str, Any]:
    """Write ``leaderboard.md``, its plots and ``rows.csv`` for the first suite (the others for correlation).

    ``beside``: suites of the same folder (an earlier test suite) whose success of the same follower and
    settings shows in the ranking beside the first suite's.
    """
    out = Path(out)
    target = Path(target) if target else out
    target.mkdir(parents=True, exist_ok=True)
    folders = {s: suite_folder(out, s) for s in [*suites, *(b for b in beside if b not in suites)]}
    rows_of = {}
    for suite, folder in folders.items():
        rows = read_results(folder).to_pylist()
        if not rows:
            raise ConfigError(f"{folder} holds no results: run ftl benchmark first")
        check_mergeable([r for r in rows if r["status"] == "ok"])
        rows_of[suite] = rows
    main_suite = suites[0]
    rows = rows_of[main_suite]
    walks = walk_documents(main_suite)
    info = {ref: doc["walk_info"] for ref, doc in walks.items()}
    labels = _ranked(rows)
    # a follower with the safety filter under it is compared with itself without it (its own table), not with all
    compared = [label for label in labels if not label.endswith(SUFFIX)]
    pairs = pairwise_table([r for r in rows if r["status"] == "ok"], compared)
    tables = {"ranking": ranking_table(rows, labels, {b: rows_of[b] for b in beside}), "paired comparisons": pairs,
              "better than (row vs column, Holm-corrected at 0.05)": better_than_matrix(pairs, compared),
              "success by walk family": family_table(rows, labels, info)}
    people = people_table([r for r in rows if r["status"] == "ok"], labels,
                          {ref: float(doc["duration_s"]) for ref, doc in walks.items()})
    if people:
        tables["among other people (the walks that held anyone but the leader)"] = people
    safety = safety_table([r for r in rows if r["status"] == "ok"], labels,
                          {ref: float(doc["duration_s"]) for ref, doc in walks.items()})
    if safety:
        tables["the time-to-collision brake under each follower (without / with)"] = safety
    occlusion = occlusion_table(rows, info)
    if occlusion:
        tables["the leader hidden behind others, by family"] = occlusion
    correlations = []
    for other in [*suites[1:], *(b for b in beside if b not in suites)]:
        rho, p, n = rank_correlation(rows_of[other], rows, by_settings=other in beside)
        correlations.append([other, main_suite, str(n), f"{rho:+.2f}" if math.isfinite(rho) else "n/a",
                             f"{p:.3f}" if math.isfinite(p) else "n/a"])
    if correlations:
        tables["rank correlation of success"] = [["suite", "against", "followers", "Spearman rho", "p"],
                                                 *correlations]
    files = [plot_success_heatmap(rows, target / "success-by-family.png",
                                  column=lambda r: info.get(r["scenario"], {}).get("family", "?"), labels=labels)]
    files += plot_features(rows, labels, info, target)
    n_walks = len({r["scenario"] for r in rows})
    lines = [f"# Leaderboard: {main_suite}", "",
             f"{len(rows)} episodes: {len(labels)} followers x {n_walks} walks x "
             f"{len({r['seed'] for r in rows})} seeds, every follower on the same walks and seeds; the MPCs "
             "iteration-capped. Success: rate [95% Wilson interval]; gap error and collisions: mean ± 95% "
             "half-width (Student's t). Pairs: mean difference on the paired episodes, 95% bootstrap interval "
             "over walks, Holm-corrected p; p >= 0.05 is a tie.", ""]
    for title, table in tables.items():
        lines += [f"## {title[0].upper() + title[1:]}", "", markdown_table(table), ""]
    lines += ["## Success by difficulty", ""] + [f"![{f.stem}]({f.name})" for f in files] + [""]
    for suite, folder in folders.items():
        lines += [f"### Provenance of {suite}", ""] + provenance_lines(folder)[2:]
    (target / "leaderboard.md").write_text("\n".join(lines))
    columns = ["label", "follower", "params", "scenario", "seed", "status", "success", "distance_error_rms_m",
               "collisions", "in_view_fraction", "min_distance_m", "collisions_others", "identity_switches",
               "wrong_person_s", "leader_occluded_s", "min_distance_anyone_m", "safety", "safety_interventions",
               "safety_brakes", "deterministic", "follower_hash", "package_version"]
    with (target / "rows.csv").open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["suite", *columns])
        for suite, suite_rows in rows_of.items():
            for r in sorted(suite_rows, key=lambda r: (r["label"], r["scenario"], r["seed"])):
                writer.writerow([suite, *(r.get(c) for c in columns)])
    return {"tables": tables, "files": [target / "leaderboard.md", target / "rows.csv", *files]}

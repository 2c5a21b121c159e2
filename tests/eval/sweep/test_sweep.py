"""Sweep specs, running them (locally, resumed after a kill, on a real Dask LocalCluster) and the report."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from eval.sweep.execution import TIMING_METRICS, read_results, run_sweep
from eval.sweep.report import mean_ci, write_report
from eval.sweep.spec import load_spec, parse_spec
from ftl import main
from vehicle_model.errors import ConfigError, SchedulerError

REPO = Path(__file__).resolve().parents[3]
TINY = """
name: tiny
followers: [pursuit-kf-v1, {id: pid-gap-v1, label: pid, params: {kp_rc_per_m: 25.0}}]
scenarios: [stand-12, vanish]
seeds: [0, 1]
conditions: {dropout_rate: [0.05, 0.5]}
"""


def write_spec(tmp_path: Path, text: str = TINY, name: str = "spec.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def metrics_by_cell(out: Path) -> dict[str, dict]:
    rows = read_results(out).to_pylist()
    return {r["cell_id"]: {k: v for k, v in r.items() if k not in TIMING_METRICS | {"wall_s", "host"}}
            for r in rows}


@pytest.mark.parametrize("text, message", [
    ("name: x\nfollowers: [pursuit-kf-v1]\nscenarios: [vanish]\nseeds: [0]\nconditon: {}\n",
     "unknown key 'conditon'"),
    ("name: x\nfollowers: [nobody-v1]\nscenarios: [vanish]\nseeds: [0]\n", "unknown follower 'nobody-v1'"),
    ("name: x\nfollowers: [{id: pid-gap-v1, params: {kp: 1}}]\nscenarios: [vanish]\nseeds: [0]\n",
     r"followers\[0\]: pid-gap-v1: unknown key 'kp'"),
    ("name: x\nfollowers: [pursuit-kf-v1]\nscenarios: [mars]\nseeds: [0]\n", r"scenarios\[0\]: unknown scenario"),
    ("name: x\nfollowers: [pursuit-kf-v1]\nscenarios: [vanish]\nseeds: [-1]\n",
     r"seeds\[0\] must be an integer >= 0, got -1"),
    ("name: x\nfollowers: [pursuit-kf-v1]\nscenarios: [vanish]\nseeds: [0]\nconditions: {dropout_rate: [2]}\n",
     r"conditions.dropout_rate\[0\] must be in \[0, 1\], got 2"),
    ("name: x\nfollowers: [pursuit-kf-v1]\nscenarios: [vanish]\n", "missing required key 'seeds'"),
])
def test_spec_errors_name_the_file_and_key(tmp_path, text, message):
    path = write_spec(tmp_path, text)
    with pytest.raises(ConfigError, match=message) as err:
        load_spec(path)
    assert str(path) in str(err.value)


def test_cli_prints_the_error_without_traceback(tmp_path, capsys):
    path = write_spec(tmp_path, "name: x\nfollowers: [pursuit-kf-v1]\nscenarios: [vanish]\nseeds: [0]\nfoo: 1\n")
    assert main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "unknown key 'foo'" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_the_grid_expands_to_every_combination(tmp_path):
    spec = load_spec(write_spec(tmp_path))
    cells = spec.cells()
    assert len(cells) == 2 * 2 * 2 * 2
    assert len({c["cell_id"] for c in cells}) == len(cells)
    everyone = parse_spec({"name": "all", "followers": "all", "scenarios": ["vanish"], "seeds": [0]}, "inline")
    import followers
    assert [f.id for f in everyone.followers] == [s.id for s in followers.registered()]


def test_run_twice_second_does_nothing_and_a_failing_cell_is_recorded(tmp_path):
    spec = load_spec(write_spec(tmp_path))
    out = tmp_path / "out"
    first = run_sweep(spec, out, workers=2)
    assert (first.done, first.failed, first.skipped) == (16, 0, 0)
    table = pq.read_table(out / "results")
    assert table.num_rows == 16 and set(table.column("status").to_pylist()) == {"ok"}
    assert {"config_hash", "follower_version", "cond_dropout_rate", "success", "wall_s"} <= set(table.column_names)
    assert len(list((out / "trajectories").glob("*.npz"))) == 16
    stamps = {p.name: p.stat().st_mtime_ns for p in (out / "results").iterdir()}
    second = run_sweep(spec, out, workers=2)
    assert (second.done, second.skipped) == (0, 16)
    assert stamps == {p.name: p.stat().st_mtime_ns for p in (out / "results").iterdir()}

    # a bad value is refused when the spec loads, before any cell runs ...
    with pytest.raises(ConfigError, match=r"followers\[0\]: pursuit-kf-v1: PursuitSettings.target_gap_m must be > 0"):
        load_spec(write_spec(tmp_path, """
            name: bad
            followers: [{id: pursuit-kf-v1, params: {target_gap_m: -1.0}}]
            scenarios: [stand-12]
            seeds: [0]
            """, "bad.yaml"))
    with pytest.raises(ConfigError, match=r"mpc-v1: unknown key 'settings' \(known keys: .*problem"):
        load_spec(write_spec(tmp_path, """
            name: bad
            followers: [{id: mpc-v1, params: {settings: {horizon_steps: 10}}}]
            scenarios: [stand-12]
            seeds: [0]
            """, "bad.yaml"))
    # ... while a cell that fails only when it runs (a weights file that is not there) is recorded
    broken = load_spec(write_spec(tmp_path, f"""
        name: broken
        followers: [{{id: dnn-hierarchy-v1, params: {{backend: torch, mcn_weights: {tmp_path / 'none.pt'}}}}},
                    pid-gap-v1]
        scenarios: [stand-12]
        seeds: [0]
        """, "broken.yaml"))
    counts = run_sweep(broken, tmp_path / "broken")
    assert (counts.done, counts.failed) == (2, 1)
    rows = {r["follower"]: r for r in read_results(tmp_path / "broken").to_pylist()}
    failed = rows["dnn-hierarchy-v1"]
    assert failed["status"] == "failed" and "none.pt does not exist" in failed["error"]
    assert rows["pid-gap-v1"]["status"] == "ok"


def test_a_killed_sweep_resumes_without_losing_or_duplicating_rows(tmp_path):
    spec_path = write_spec(tmp_path, TINY.replace("seeds: [0, 1]", "seeds: [0, 1, 2]"))
    out = tmp_path / "out"
    command = [sys.executable, "-m", "ftl", "sweep", str(spec_path), "--out", str(out), "--workers", "1"]
    proc = subprocess.Popen(command, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    deadline = time.time() + 120
    while time.time() < deadline and len(list((out / "results").glob("*.parquet"))) < 3:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    finished = len(list((out / "results").glob("*.parquet")))
    assert 3 <= finished < 24
    resumed = run_sweep(load_spec(spec_path), out)
    assert resumed.skipped == finished and resumed.done == 24 - finished
    ids = read_results(out).column("cell_id").to_pylist()
    assert len(ids) == 24 == len(set(ids)) == len({c["cell_id"] for c in load_spec(spec_path).cells()})


def test_a_dask_local_cluster_gives_the_local_metrics(tmp_path):
    from dask.distributed import LocalCluster

    spec = load_spec(write_spec(tmp_path, TINY.replace("seeds: [0, 1]", "seeds: [3]")))
    run_sweep(spec, tmp_path / "local", workers=1)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        counts = run_sweep(spec, tmp_path / "dask", scheduler=cluster.scheduler_address)
    assert counts.done == 8 and counts.failed == 0
    local, dask = metrics_by_cell(tmp_path / "local"), metrics_by_cell(tmp_path / "dask")
    assert local.keys() == dask.keys()
    for cell in local:
        assert local[cell] == dask[cell]


def test_an_unreachable_scheduler_is_a_clear_error(tmp_path):
    spec = load_spec(write_spec(tmp_path, TINY.replace("seeds: [0, 1]", "seeds: [0]")))
    with pytest.raises(SchedulerError, match="cannot reach the Dask scheduler"):
        run_sweep(spec, tmp_path / "out", scheduler="tcp://127.0.0.1:1", connect_timeout_s=2.0)


def test_report_writes_the_files_it_promises(tmp_path):
    spec = load_spec(write_spec(tmp_path))
    run_sweep(spec, tmp_path / "out", workers=2)
    result = write_report(tmp_path / "out")
    names = {p.name for p in result["files"]}
    assert {"report.md", "metrics-boxplots.png", "success-heatmap.png", "compute-per-step.png", "episode.gif",
            "scenario-stand-12-v1.png", "scenario-vanish-v1.png"} <= names
    assert all(p.stat().st_size > 0 for p in result["files"])
    text = (tmp_path / "out" / "report" / "report.md").read_text()
    assert "## Ranking" in text and "## By dropout_rate" in text and "pursuit-kf-v1" in text
    for png in (tmp_path / "out" / "report").glob("*.png"):
        assert f"({png.name})" in text


def test_mean_ci_is_students_t_interval():
    mean, half = mean_ci([1.0, 2.0, 3.0, 4.0])
    # t_{0.975, 3} = 3.182446; sd = 1.290994
    assert mean == 2.5 and half == pytest.approx(3.182446 * 1.290994 / 2, rel=1e-5)
    assert mean_ci([5.0])[0] == 5.0 and mean_ci([])[0] != mean_ci([])[0]


def test_report_of_an_empty_folder_is_a_clear_error(tmp_path, capsys):
    assert main(["report", str(tmp_path)]) == 2
    assert "holds no sweep results" in capsys.readouterr().err


def test_the_shipped_specs_parse_and_the_demo_copy_is_the_packaged_one():
    demo = REPO / "eval" / "sweep" / "specs" / "demo.yaml"
    assert (REPO / "examples" / "demo.yaml").read_text() == demo.read_text()
    spec = load_spec(demo)
    import followers
    assert {f.id for f in spec.followers} == {s.id for s in followers.newest()}  # the newest of each family
    assert "pursuit-kf-v2" in {f.id for f in spec.followers} and "pursuit-kf-v1" not in {f.id for f in spec.followers}
    assert {"lap-cw-12-v1", "vanish-v1"} <= {s + "-v1" if not s.endswith("-v1") else s for s in spec.scenarios}
    assert len(load_spec(REPO / "examples" / "sweep-small.yaml").cells()) == 16


def test_the_model_cards_sweeps_parse_and_their_reports_cover_every_cell():
    """The sweeps whose committed reports the model cards quote (docs/dnn-v1, docs/dnn-v2) still run as written."""
    spec_files = sorted((REPO / "docs").glob("*/*/sweep.yaml"))
    assert len(spec_files) >= 2
    for spec_file in spec_files:
        spec = load_spec(spec_file)
        report = (spec_file.parent / "report.md").read_text()
        assert report.startswith(f"# Sweep report: {spec.name}\n"), spec_file
        assert f"{len(spec.cells())} episodes ({len(spec.cells())} ok, 0 failed)" in report, spec_file


def test_a_resumed_dnn_sweep_on_other_workers_gives_the_uninterrupted_rows(tmp_path):
    """Batches come from the spec alone: cells re-run after a loss meet the same neighbours as before."""
    import shutil

    assert main(["suite", "export", "tune-v1/val", str(tmp_path / "walks")]) == 0
    spec = load_spec(write_spec(tmp_path, """
        name: dnn-resume
        followers: [dnn-hierarchy-v2]
        scenarios: [walks/val/curve-2000.yaml]
        seeds: [0, 1, 2, 3]
        """))
    whole = tmp_path / "whole"
    run_sweep(spec, whole, workers=1, batch_cells=2)
    cells = [c["cell_id"] for c in spec.cells()]
    resumed = tmp_path / "resumed"
    shutil.copytree(whole, resumed)
    for lost in (cells[1], cells[2]):  # one cell of each batch, as a kill in flight would lose them
        (resumed / "results" / f"{lost}.parquet").unlink()
    counts = run_sweep(spec, resumed, workers=2, batch_cells=2)
    assert counts.skipped == 2 and counts.done == 2
    assert metrics_by_cell(resumed) == metrics_by_cell(whole)


def test_results_written_before_other_people_existed_read_as_scenes_with_the_leader_alone(tmp_path):
    # a real row of the test-v1 benchmark run at commit 43b65f3, before the metric existed
    old = REPO / "tests" / "data" / "results-row-before-collisions-others.parquet"
    assert "collisions_others" not in pq.read_schema(old).names
    (tmp_path / "results").mkdir()
    (tmp_path / "results" / old.name).write_bytes(old.read_bytes())
    failed = pq.read_table(old).to_pylist()[0] | {"cell_id": "x", "status": "failed"}
    pq.write_table(pq.read_table(old).from_pylist([failed], schema=pq.read_schema(old)),
                   tmp_path / "results" / "failed.parquet")
    rows = {r["status"]: r for r in read_results(tmp_path).to_pylist()}
    ok, failed = rows["ok"], rows["failed"]
    assert ok["collisions_others"] == ok["identity_switches"] == ok["wrong_person_s"] == 0.0
    assert ok["leader_occluded_s"] == 0.0 and ok["min_distance_anyone_m"] == ok["min_distance_m"] > 0
    assert failed["collisions_others"] != failed["collisions_others"]  # NaN, as every metric there
    only = read_results(tmp_path, columns=["cell_id", "status", "min_distance_anyone_m"])
    assert only.column_names == ["cell_id", "status", "min_distance_anyone_m"]
    assert only.to_pylist()[0]["min_distance_anyone_m"] == ok["min_distance_m"]


def test_a_packed_folder_reads_the_same_rows_and_resumes_only_what_failed(tmp_path, capsys):
    from eval.sweep.execution import PACKED_RESULTS, pack_results
    from tools import pack_results as tool

    spec = load_spec(write_spec(tmp_path, f"""
        name: packed
        followers: [{{id: dnn-hierarchy-v1, params: {{backend: torch, mcn_weights: {tmp_path / 'none.pt'}}}}},
                    pid-gap-v1]
        scenarios: [stand-12, vanish]
        seeds: [0]
        """))
    out = tmp_path / "out"
    run_sweep(spec, out)
    def rows_of(folder):  # NaN (a failed cell's metrics) compared as equal to NaN
        return sorted(({k: "nan" if v != v else v for k, v in r.items()} for r in read_results(folder).to_pylist()),
                      key=lambda r: r["cell_id"])

    before = rows_of(out)
    assert len(before) == 4 and {r["status"] for r in before} == {"ok", "failed"}
    assert tool.main([str(out)]) == 0 and f"{out}: 4 rows" in capsys.readouterr().out
    assert [p.name for p in (out / "results").iterdir()] == [PACKED_RESULTS]
    assert rows_of(out) == before
    assert pack_results(out) == 4  # packing a packed folder changes nothing

    resumed = run_sweep(spec, out)  # the two failed cells run again, the two finished ones are kept
    assert (resumed.skipped, resumed.done, resumed.failed) == (2, 2, 2)
    rows = read_results(out).to_pylist()
    assert len(rows) == 4 == len({r["cell_id"] for r in rows})
    again = {r["cell_id"]: r["wall_s"] for r in rows}
    rerun = {p.stem for p in (out / "results").iterdir()} - {PACKED_RESULTS.removesuffix(".parquet")}
    assert len(rerun) == 2 and all(again[c] == pq.read_table(out / "results" / f"{c}.parquet")["wall_s"][0].as_py()
                                   for c in rerun)  # the later file wins over the packed row

    empty = tmp_path / "empty"
    (empty / "results").mkdir(parents=True)
    assert pack_results(empty) == 0 and list((empty / "results").iterdir()) == []  # nothing to pack, no file
    assert tool.main([str(tmp_path)]) == 2
    assert f"{tmp_path} is not a sweep folder (it has no sweep.json)" in capsys.readouterr().err


def test_a_follower_with_the_safety_filter_is_its_own_entry_its_mode_in_each_row_and_its_merge_key(tmp_path):
    from eval.sweep.spec import parse_spec

    doc = {"name": "safety", "scenarios": ["stand-3", "stop-and-go"], "seeds": [0],
           "followers": ["pid-gap-v1", {"id": "pid-gap-v1", "safety": "ttc", "label": "pid-gap-v1 +ttc"}]}
    spec = parse_spec(doc, "test")
    plain = parse_spec({**doc, "followers": ["pid-gap-v1"]}, "test")
    assert [c["cell_id"] for c in plain.cells()] == [c["cell_id"] for c in spec.cells()][:2]  # unchanged ids
    run_sweep(spec, tmp_path, workers=1)
    rows = read_results(tmp_path).to_pylist()
    by = {label: [r for r in rows if r["label"] == label] for label in ("pid-gap-v1", "pid-gap-v1 +ttc")}
    plain_rows, braked_rows = by["pid-gap-v1"], by["pid-gap-v1 +ttc"]
    assert {r["safety"] for r in plain_rows} == {"none"} and {r["safety"] for r in braked_rows} == {"ttc"}
    assert {r["follower_hash"] for r in plain_rows}.isdisjoint({r["follower_hash"] for r in braked_rows})
    assert all(r["safety_interventions"] == 0 for r in by["pid-gap-v1"])
    provenance = json.loads((tmp_path / "provenance.json").read_text())["runs"][-1]["followers"]
    assert provenance["pid-gap-v1 +ttc"]["safety"]["mode"] == "ttc" and "safety" not in provenance["pid-gap-v1"]
    assert provenance["pid-gap-v1 +ttc"]["follower_hash"] == by["pid-gap-v1 +ttc"][0]["follower_hash"]
    with pytest.raises(ConfigError, match=r"followers\[0\]: safety: unknown mode 'aeb'"):
        parse_spec({**doc, "followers": [{"id": "pid-gap-v1", "safety": "aeb"}]}, "test")
    old = REPO / "tests" / "data" / "results-row-before-collisions-others.parquet"
    (tmp_path / "old" / "results").mkdir(parents=True)
    (tmp_path / "old" / "results" / old.name).write_bytes(old.read_bytes())
    (row,) = read_results(tmp_path / "old").to_pylist()
    assert row["safety"] == "none" and row["safety_interventions"] == 0.0


def test_the_safety_table_pairs_each_follower_with_its_twin_and_counts_interventions_per_minute():
    from eval.sweep.safety_table import safety_table

    def row(label, walk, seed, success, collisions, interventions=0.0):
        return {"label": label, "scenario": walk, "seed": seed, "success": success, "collisions": collisions,
                "collisions_others": 0.0, "safety_interventions": interventions, "status": "ok"}
    episodes = [("w1", 0), ("w1", 1), ("w2", 0), ("w2", 1)]
    without = [row("a", w, s, ok, c) for (w, s), ok, c in zip(episodes, (1, 0, 1, 1), (0, 1, 0, 0))]
    with_ = [row("a +ttc", w, s, 1, 0, n) for (w, s), n in zip(episodes, (0, 2, 1, 0))]
    lonely = [row("b", w, s, 1, 0) for w, s in episodes]  # no twin: not in the table
    table = safety_table(without + with_ + lonely, ["a", "a +ttc", "b"], {"w1": 30.0, "w2": 60.0})
    header, a, pooled = table
    assert header[0] == "follower" and a[0] == "a" and a[1] == "4" and len(table) == 3
    assert a[6].startswith("+25.0 [")  # with - without: (0 + 1 + 0 + 0) / 4
    # 3 interventions in 2 x 0.5 + 2 x 1.0 = 3 minutes; without the episode that collided: 1 in 2.5 minutes
    assert (a[7], a[8]) == ("1.00", "0.40")
    assert pooled[0] == "all followers (pooled)" and pooled[1] == "4" and pooled[7:] == ["1.00", "0.40"]
    assert safety_table(lonely, ["b"], {"w1": 30.0, "w2": 60.0}) is None

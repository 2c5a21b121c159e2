"""The report breaks results down among other people, and only where a scene held anyone but the leader."""

from __future__ import annotations

import yaml

from eval.episode.procedural import generate_walk
from eval.sweep.execution import run_sweep
from eval.sweep.report import load_rows, summary_tables
from eval.sweep.spec import parse_spec

TITLE = "among other people (the scenes that held anyone but the leader)"


def test_a_crossing_gets_the_people_table_and_a_lap_alone_does_not(tmp_path):
    walk = tmp_path / "crossing.yaml"
    walk.write_text(yaml.safe_dump(generate_walk("crossing", 500, "crossing-500")))
    spec = parse_spec({"name": "people", "followers": ["pursuit-kf-v1", "pursuit-kf-v2"],
                       "scenarios": [str(walk), "stand-12"], "seeds": [0]}, "spec.yaml")
    run_sweep(spec, tmp_path / "out", workers=1)
    rows = load_rows(tmp_path / "out")
    table = summary_tables(rows)[TITLE]
    assert sorted(row[0] for row in table[1:]) == ["pursuit-kf-v1", "pursuit-kf-v2"]
    assert all(row[1] == "1" for row in table[1:])  # only the crossing counts, not the lap alone
    crossing = {r["label"]: r for r in rows if r["scenario"].endswith("crossing.yaml")}
    # the released tracker takes the look-alike in the gap for the leader; the multi-person one does not
    assert crossing["pursuit-kf-v1"]["identity_switches"] >= 1
    assert crossing["pursuit-kf-v1"]["leader_occluded_s"] > 1.0
    assert crossing["pursuit-kf-v2"]["identity_switches"] == 0 and crossing["pursuit-kf-v2"]["success"] == 1.0
    alone = [r for r in rows if not r["scenario"].endswith("crossing.yaml")]
    assert TITLE not in summary_tables(alone)


def test_the_leaderboards_people_table_gives_the_share_of_time_on_the_wrong_person():
    from eval.sweep.report import people_table

    def row(label, scenario, seed, wrong, alone=False):
        return {"label": label, "scenario": scenario, "seed": seed, "status": "ok", "success": 1.0,
                "identity_switches": 0.0, "wrong_person_s": wrong, "collisions_others": 0.0,
                "leader_occluded_s": 0.0, "min_distance_m": 1.0, "min_distance_anyone_m": 1.0 if alone else 0.8}

    rows = [row("a", "w1", 0, 3.0), row("a", "w1", 1, 1.0), row("a", "w2", 0, 0.0), row("a", "w2", 1, 0.0),
            row("a", "lap", 0, 0.0, alone=True)]
    table = people_table(rows, durations={"w1": 20.0, "w2": 60.0, "lap": 30.0})
    column = table[0].index("wrong person [% of the walks' time]")
    # 4 s over the 160 s of the four episodes among others (the lap alone does not count): 2.5%
    assert table[1][1] == "4" and table[1][column].startswith("2.5% [")
    assert "wrong person [% of the walks' time]" not in people_table(rows)[0]  # a sweep's report: no durations

"""Walk families with other people: feasible for a car holding the gap, and hiding the leader where they say."""

from __future__ import annotations

import math

import pytest

from eval.episode import people_walks
from eval.episode.people_walks import car_stopping_distance_m, hiding, people_problems
from eval.episode.procedural import FAMILIES, PEOPLE_FAMILY_NAMES, feasibility_problems, generate_walk
from vehicle_model.params import ActuatorParams
from vehicle_model.sensors import SensorParams

SEEDS = range(25)
HIDING_FAMILIES = ("crossing", "overtaking", "fork")


def _docs(family: str):
    return [generate_walk(family, seed, f"{family}-{seed}") for seed in SEEDS]


@pytest.mark.parametrize("family", PEOPLE_FAMILY_NAMES)
def test_every_people_walk_is_feasible_and_turns_occlusion_on(family):
    for doc in _docs(family):
        assert feasibility_problems(doc) == [] and people_problems(doc) == []
        assert doc["sensors"]["occlusion"] is True and doc["others"]
        assert set(doc["walk_info"]["features"]) == set(FAMILIES[family].features)


def test_at_least_half_the_people_walks_hide_the_leader_a_second_with_a_look_alike_near_when_it_reappears():
    results = {family: [hiding(doc) for doc in _docs(family)] for family in PEOPLE_FAMILY_NAMES}
    hidden = {f: sum(1 for t, gap in r if t >= 1.0 and gap <= 1.5) for f, r in results.items()}
    assert sum(hidden.values()) >= 0.5 * len(SEEDS) * len(PEOPLE_FAMILY_NAMES)
    for family in HIDING_FAMILIES:  # these three do it by construction: the look-alike walks in the gap
        assert hidden[family] == len(SEEDS), family


def test_every_people_walk_of_the_v2_suites_is_feasible_and_half_of_them_hide_the_leader():
    from eval.episode.suites import get_suite

    docs = [doc for suite_id in ("tune-v2", "test-v2") for split in get_suite(suite_id)[1]
            for doc in get_suite(suite_id)[0].documents(split) if doc["walk_info"]["family"] in PEOPLE_FAMILY_NAMES]
    assert len(docs) == 5 * (8 + 14 + 16)  # the five families in every split of tune-v2 and test-v2
    hidden = 0
    for doc in docs:
        assert people_problems(doc) == [] and feasibility_problems(doc) == [], doc["name"]
        hidden_s, gap_m = hiding(doc)
        hidden += hidden_s >= 1.0 and gap_m <= 1.5
        if doc["walk_info"]["family"] in HIDING_FAMILIES:
            assert hidden_s >= 1.0 and gap_m <= 1.5, doc["name"]
    assert hidden >= 0.5 * len(docs)


def test_the_stopping_distance_is_reaction_then_braking():
    sensors, actuators = SensorParams(), ActuatorParams()
    v = 1.2
    expected = v * (sensors.latency_s + actuators.esc_time_constant_s) + v * v / (2 * actuators.brake_decel_mps2)
    assert car_stopping_distance_m(v) == pytest.approx(expected)
    assert car_stopping_distance_m(0.0) == 0.0


def test_the_checker_catches_someone_stepping_in_too_close_and_people_overlapping():
    doc = generate_walk("crossing", 3, "crossing-3")
    crosser = doc["others"][0]["walk"]
    # start the crossing 1.5 s later: the gap-holding car is then right at the crossing point
    crosser["start_delay_s"] = crosser["start_delay_s"] + 1.5
    problems = people_problems(doc)
    assert problems and "steps into the car's way" in problems[0] and "inside its stopping distance" in problems[0]
    doc = generate_walk("standing", 3, "standing-3")
    doc["others"].append({"pedestrian": "C", "walk": {"start": doc["others"][0]["walk"]["start"], "legs": [
        {"pause": 5.0}]}})
    assert any("starts overlapping" in p for p in people_problems(doc))
    doc["others"][-1]["walk"]["legs"] = [{"to": [60.0, 0.0], "speed": 1.0}]
    assert any("leaves the arena" in p for p in people_problems(doc))


def test_a_clutter_walk_and_its_bare_twin_are_the_same_walk_without_the_poles():
    for seed in (0, 7):
        cluttered, bare = generate_walk("clutter", seed, "c"), generate_walk("clutter-bare", seed, "c")
        assert bare["walk"] == cluttered["walk"]
        poles = [c for c in cluttered["clutter"] if c["kind"] == "pole"]
        assert poles and not [c for c in bare["clutter"] if c["kind"] == "pole"]
        assert math.isclose(len(cluttered["clutter"]) - len(poles), len(bare["clutter"]))


def test_the_look_alike_of_each_leader_is_registered():
    from vehicle_model.pedestrian import APPEARANCES, LEADER_APPEARANCES_V1

    assert all(people_walks.lookalike_of(leader) in APPEARANCES for leader in LEADER_APPEARANCES_V1)


def test_the_development_check_runs_followers_on_every_people_family_and_names_a_bad_id(capsys):
    from tools.people_check import main

    assert main(["families", "--followers", "pursuit-kf-v2", "--walks", "1"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines[1:]] == sorted(PEOPLE_FAMILY_NAMES)
    assert main(["families", "--followers", "nope-v1"]) == 2
    assert "unknown follower 'nope-v1'" in capsys.readouterr().err
    with pytest.raises(SystemExit, match="held out"):
        main(["families", "--first-seed", "999999", "--walks", "2"])

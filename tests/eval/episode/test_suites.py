"""Benchmark suites: feasible procedural walks, frozen versions, held-out seeds that nothing tunes on."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from eval.episode import procedural, suites
from eval.episode.procedural import (
    ARENA,
    ARENA_MARGIN_M,
    FAMILIES,
    MAX_LEADER_SPEED_MPS,
    feasibility_problems,
    generate_walk,
)
from eval.episode.scenarios import load_scenario, load_scenario_text
from eval.episode.suites import (
    RESERVED_SEED_MIN,
    HeldOutError,
    get_suite,
    load_suite,
    refuse_held_out,
    suite_ids,
    walk_text,
)
from eval.learning import PROTOCOLS
from eval.learning.dagger import VALIDATION_SEEDS, DaggerSettings, check_settings
from eval.learning.protocols import protocol_logs
from eval.sweep.spec import load_spec, parse_spec
from ftl import main
from vehicle_model.errors import ConfigError, FtlError

ROOT = Path(__file__).resolve().parents[3]


def _all_walks():
    for suite_id in suite_ids():
        suite, splits = get_suite(suite_id)
        for split in splits:
            for doc in suite.documents(split):
                yield suite, split, doc


ALL_WALKS = list(_all_walks())


def test_the_committed_suites_are_v1_and_v2_with_test_suites_of_at_least_400_episodes():
    assert {"tune-v1", "test-v1", "tune-v2", "test-v2"} <= set(suite_ids())
    for version in (1, 2):
        tune, _ = get_suite(f"tune-v{version}")
        test, _ = get_suite(f"test-v{version}")
        assert tune.kind == "tune" and set(tune.splits) == {"train", "val"}
        assert test.kind == "test"
        episodes = sum(len(s.walks) * len(s.seeds) for s in test.splits.values())
        # a 95% interval of at most +-5 points at p = 0.5 needs n >= (1.96 / 0.05)^2 / 4 = 385 episodes
        assert episodes >= (1.96 / 0.05) ** 2 / 4
    val = get_suite("tune-v2")[0].splits["val"]
    assert len(val.walks) * len(val.seeds) >= 400


def test_every_walk_of_every_suite_is_feasible_read_back_from_its_walk_plan():
    x0, x1, y0, y1 = ARENA
    assert len(ALL_WALKS) > 250
    for suite, split, doc in ALL_WALKS:
        where = f"{suite.id}/{split}/{doc['name']}"
        assert feasibility_problems(doc) == [], where
        scenario = load_scenario_text(walk_text(doc), f"{doc['name']}.yaml")
        plan = scenario.plan_source()(np.random.default_rng(0))
        assert plan.speeds_mps.max() <= MAX_LEADER_SPEED_MPS + 1e-9, where
        assert (plan.xs_m >= x0 + ARENA_MARGIN_M).all() and (plan.xs_m <= x1 - ARENA_MARGIN_M).all(), where
        assert (plan.ys_m >= y0 + ARENA_MARGIN_M).all() and (plan.ys_m <= y1 - ARENA_MARGIN_M).all(), where
        assert plan.duration_s < scenario.duration_s, where
        walls = [c for c in scenario.clutter if c.kind == "wall"]
        assert len(walls) == 4, where
        assert scenario.suite == suite.id and scenario.walk_info["split"] == split


def test_every_family_is_in_every_split_and_the_features_it_declares_are_drawn():
    for suite_id in suite_ids():
        suite, splits = get_suite(suite_id)
        # v1 holds the nine families without other people; v2 every family, the people ones included
        families = set(procedural.FAMILIES_V1) if suite.version == 1 else set(FAMILIES)
        for split in splits:
            docs = suite.documents(split)
            assert {d["walk_info"]["family"] for d in docs} == families, (suite_id, split)
            for doc in docs:
                assert set(doc["walk_info"]["features"]) == set(FAMILIES[doc["walk_info"]["family"]].features)
                # occlusion is ray-cast in every v2 walk, and in no v1 walk but where a family turns it on
                assert doc.get("sensors", {}).get("occlusion", False) is (suite.version == 2), doc["name"]


def test_a_v2_split_holds_every_clutter_walk_also_without_its_poles():
    for suite_id in ("tune-v2", "test-v2"):
        suite, splits = get_suite(suite_id)
        for split in splits:
            docs = suite.documents(split)
            clutter = {d["walk_info"]["generation_seed"]: d for d in docs if d["walk_info"]["family"] == "clutter"}
            bare = {d["walk_info"]["generation_seed"]: d for d in docs if d["walk_info"]["family"] == "clutter-bare"}
            assert clutter and set(bare) == set(clutter)
            for seed, doc in bare.items():
                assert doc["walk"] == clutter[seed]["walk"]
                poles = [c for c in clutter[seed]["clutter"] if c["kind"] != "wall"]
                assert poles and doc["clutter"] == [c for c in clutter[seed]["clutter"] if c["kind"] == "wall"]


def test_a_suite_file_lists_its_families_once_and_says_occlusion_with_a_boolean(tmp_path):
    doc = yaml.safe_load((ROOT / "eval" / "specs" / "suites" / "tune-v2.yaml").read_text())
    for key, value, message in [("families", ["curve", "curve"], "families: a family is listed twice"),
                                ("families", [], "families must be a non-empty list of families"),
                                ("families", ["curve", "moonwalk"], "families: unknown family 'moonwalk'"),
                                ("occlusion", "yes", "occlusion must be true or false, got 'yes'")]:
        bad = copy.deepcopy(doc)
        bad["splits"]["train"]["walks"][key] = value
        path = tmp_path / "bad.yaml"
        path.write_text(yaml.safe_dump(bad))
        with pytest.raises(ConfigError, match=f"bad.yaml: splits.train.walks.{message}"):
            load_suite(path, check_digest=False)


def test_a_step_back_ends_a_metre_ahead_of_a_car_holding_the_target_gap():
    step_backs = [doc for _, _, doc in ALL_WALKS if doc["walk_info"]["family"] == "step-back"]
    for doc in step_backs:
        assert doc["walk_info"]["features"]["step_back_m"] <= 1.5 - 1.0 + 1e-9
    # the checker catches the infeasible ones by geometry alone: a stop at x = 6, a step back of 0.6 m
    doc = {"walk": {"start": [2.5, 0.0], "legs": [{"to": [6.0, 0.0], "speed": 1.0}, {"pause": 1.0},
                                                  {"to": [5.4, 0.0], "speed": 0.5}]}}
    assert any("steps back 0.60 m" in p for p in feasibility_problems(doc))
    doc["walk"]["legs"][2]["to"] = [5.55, 0.0]
    assert feasibility_problems(doc) == []
    # two short steps back add up
    doc["walk"]["legs"] += [{"to": [5.1, 0.0], "speed": 0.5}]
    assert any("steps back 0.90 m" in p for p in feasibility_problems(doc))


@pytest.mark.parametrize("leg, message", [
    ({"to": [6.0, 0.0], "speed": 2.0}, "speed 2.0 m/s > 1.8"),
    ({"to": [60.0, 0.0], "speed": 1.0}, "outside the arena"),
    ({"to": [0.5, 0.0], "speed": 1.0}, "the first leg walks toward the car"),
])
def test_the_checker_names_what_is_infeasible(leg, message):
    doc = {"walk": {"start": [2.5, 0.0], "legs": [leg]}}
    assert any(message in p for p in feasibility_problems(doc))
    assert any("closer than the target gap" in p
               for p in feasibility_problems({"walk": {"start": [1.0, 0.0], "legs": []}}))


def test_a_family_and_seed_give_the_same_walk_and_another_seed_another():
    for family in FAMILIES:
        assert generate_walk(family, 7, "w") == generate_walk(family, 7, "w")
        assert generate_walk(family, 7, "w")["walk"] != generate_walk(family, 8, "w")["walk"]
    with pytest.raises(ConfigError, match="unknown walk family 'zigzag'"):
        generate_walk("zigzag", 0, "w")


def test_tune_splits_are_disjoint_and_test_seeds_lie_in_the_reserved_range():
    tune_walks, tune_seeds = set(), set()
    for tune_id in ("tune-v1", "tune-v2"):
        tune, _ = get_suite(tune_id)
        train, val = ({w.generation_seed for w in tune.splits[s].walks} for s in ("train", "val"))
        assert train and val and not train & val
        for split in tune.splits.values():
            assert all(w.generation_seed < RESERVED_SEED_MIN for w in split.walks)
            assert all(s < RESERVED_SEED_MIN for s in split.seeds)
        tune_walks |= train | val
        tune_seeds |= {s for split in tune.splits.values() for s in split.seeds}
    test_walks: dict[str, set[int]] = {}
    for test_id in ("test-v1", "test-v2"):
        test, _ = get_suite(test_id)
        for split in test.splits.values():
            assert all(w.generation_seed >= RESERVED_SEED_MIN for w in split.walks)
            assert all(s >= RESERVED_SEED_MIN for s in split.seeds)
            assert not {w.generation_seed for w in split.walks} & tune_walks
        test_walks[test_id] = {w.generation_seed for s in test.splits.values() for w in s.walks} | set(
            seed for s in test.splits.values() for seed in s.seeds)
    # v2's walks and seeds are new: none of v1's (generation or episode seeds)
    assert not test_walks["test-v1"] & test_walks["test-v2"]
    v1, v2 = (get_suite(t)[0] for t in ("tune-v1", "tune-v2"))
    assert not ({w.generation_seed for s in v1.splits.values() for w in s.walks}
                & {w.generation_seed for s in v2.splits.values() for w in s.walks})
    assert not {x for s in v1.splits.values() for x in s.seeds} & {x for s in v2.splits.values() for x in s.seeds}


def test_a_frozen_suite_refuses_a_generator_that_changed(tmp_path, monkeypatch):
    source = ROOT / "eval" / "specs" / "suites" / "tune-v1.yaml"
    load_suite(source)  # the committed digests match
    doc = yaml.safe_load(source.read_text())
    tampered = copy.deepcopy(doc)
    tampered["splits"]["val"]["digest"] = "0" * 64
    (tmp_path / "t.yaml").write_text(yaml.safe_dump(tampered))
    with pytest.raises(ConfigError, match="splits.val: the walks no longer match the frozen digest"):
        load_suite(tmp_path / "t.yaml")
    # a change to a family's draw (here: faster walking) is caught the same way
    monkeypatch.setattr(procedural, "TAIL_S", procedural.TAIL_S + 1.0)
    suites._documents.cache_clear()
    with pytest.raises(ConfigError, match="put the change into a new version"):
        load_suite(source)
    monkeypatch.undo()
    suites._documents.cache_clear()


def test_a_tune_suite_with_a_reserved_seed_or_a_shared_walk_is_refused(tmp_path):
    doc = yaml.safe_load((ROOT / "eval" / "specs" / "suites" / "tune-v1.yaml").read_text())
    doc["splits"]["val"]["seeds"] = [RESERVED_SEED_MIN]
    (tmp_path / "a.yaml").write_text(yaml.safe_dump(doc))
    with pytest.raises(ConfigError, match=f"seed {RESERVED_SEED_MIN} must lie outside the range reserved"):
        load_suite(tmp_path / "a.yaml", check_digest=False)
    doc["splits"]["val"]["seeds"] = [0]
    doc["splits"]["val"]["walks"] = doc["splits"]["train"]["walks"]
    (tmp_path / "b.yaml").write_text(yaml.safe_dump(doc))
    with pytest.raises(ConfigError, match="is in both train and val"):
        load_suite(tmp_path / "b.yaml", check_digest=False)


def _spec_files() -> list[Path]:
    found = []
    for folder in ("examples", "docs", "eval/sweep/specs", "eval/specs/validation", "benchmarks"):
        found += [p for p in (ROOT / folder).rglob("*.yaml") if "seeds:" in p.read_text()]
    return found


def test_no_built_in_scenario_protocol_spec_or_example_uses_a_reserved_seed():
    specs = _spec_files()
    assert len(specs) >= 4
    for path in specs:
        spec = load_spec(path)
        if spec.suite.startswith("test-"):
            continue
        assert max(spec.seeds) < RESERVED_SEED_MIN, path
    for protocol in PROTOCOLS:
        assert max(plan.seed for plan in protocol_logs(protocol)) < RESERVED_SEED_MIN, protocol
    assert max(VALIDATION_SEEDS) < RESERVED_SEED_MIN
    assert max(DaggerSettings(data=("x",), mcn_init="m", rn_init="r").validation_seeds) < RESERVED_SEED_MIN


def test_what_selects_refuses_a_held_out_walk_and_a_reserved_seed(tmp_path):
    """ftl dagger selects its best round on its validation walks: a test-v1 walk or seed is refused."""
    assert main(["suite", "export", "test-v1", str(tmp_path / "test")]) == 0
    walk = sorted((tmp_path / "test" / "test").glob("*.yaml"))[0]
    settings = DaggerSettings(data=(str(tmp_path / "no-data"),), mcn_init="m.pt", rn_init="r.pt",
                              validation=(str(walk),))
    with pytest.raises(HeldOutError, match="held-out test suite test-v1"):
        check_settings(settings)
    tune_walk = tmp_path / "tune"
    assert main(["suite", "export", "tune-v1/val", str(tune_walk)]) == 0
    val = sorted((tune_walk / "val").glob("*.yaml"))[0]
    with pytest.raises(HeldOutError, match=f"seed {RESERVED_SEED_MIN + 1} lies in the range reserved"):
        check_settings(DaggerSettings(data=("x",), mcn_init="m", rn_init="r", validation=(str(val),),
                                      validation_seeds=(0, RESERVED_SEED_MIN + 1)))
    # a tune walk with ordinary seeds passes the guard (and fails later, on the missing data)
    with pytest.raises(FtlError) as err:
        check_settings(DaggerSettings(data=(str(tmp_path / "no-data"),), mcn_init="m", rn_init="r",
                                      validation=(str(val),)))
    assert not isinstance(err.value, HeldOutError)
    assert "suite: test-v1" in walk.read_text()
    with pytest.raises(HeldOutError):
        refuse_held_out("training", seeds=[RESERVED_SEED_MIN])


def test_a_sweep_spec_takes_a_suite_in_place_of_scenarios_and_seeds(tmp_path):
    spec = parse_spec({"name": "s", "followers": ["pid-gap-v1"], "suite": "tune-v1/val"}, "spec.yaml")
    tune, _ = get_suite("tune-v1")
    assert len(spec.scenarios) == len(tune.splits["val"].walks) and spec.seeds == tune.splits["val"].seeds
    cells = spec.cells()
    assert len(cells) == len(spec.scenarios) * len(spec.seeds)
    assert all(c["scenario_source"] == "suite" and c["scenario_text"] for c in cells)
    assert len({c["cell_id"] for c in cells}) == len(cells)
    with pytest.raises(ConfigError, match="spec.yaml: give either suite or scenarios"):
        parse_spec({"name": "s", "followers": ["pid-gap-v1"], "suite": "tune-v1/val", "scenarios": ["vanish"]},
                   "spec.yaml")
    with pytest.raises(ConfigError, match="spec.yaml: suite: unknown suite 'tune-v9'"):
        parse_spec({"name": "s", "followers": ["pid-gap-v1"], "suite": "tune-v9"}, "spec.yaml")
    with pytest.raises(ConfigError, match="has no split 'test'"):
        parse_spec({"name": "s", "followers": ["pid-gap-v1"], "suite": "tune-v1/test"}, "spec.yaml")
    whole = parse_spec({"name": "s", "followers": ["pid-gap-v1"], "suite": "tune-v1"}, "spec.yaml")
    assert len(whole.scenarios) == len(tune.splits["train"].walks) + len(tune.splits["val"].walks)


def test_suite_cli_lists_shows_and_exports_and_never_overwrites(tmp_path, capsys):
    assert main(["suite", "list", "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)
    assert {(r["suite"], r["split"]) for r in listed} >= {("tune-v1", "train"), ("tune-v1", "val"),
                                                          ("test-v1", "test")}
    assert main(["suite", "show", "tune-v1/val", "--json"]) == 0
    shown = json.loads(capsys.readouterr().out)
    assert len(shown["walks"]) == len(get_suite("tune-v1")[0].splits["val"].walks)
    out = tmp_path / "val"
    assert main(["suite", "export", "tune-v1/val", str(out)]) == 0
    files = sorted((out / "val").glob("*.yaml"))
    index = yaml.safe_load((out / "suite.yaml").read_text())
    assert index["splits"]["val"]["seeds"] == [0, 1] and len(index["splits"]["val"]["walks"]) == len(files)
    assert main(["suite", "export", "tune-v1/val", str(out)]) == 0  # the same content again: fine
    files[0].write_text(files[0].read_text() + "# mine\n")
    assert main(["suite", "export", "tune-v1/val", str(out)]) == 2
    assert "exists with other content" in capsys.readouterr().err
    assert files[0].read_text().endswith("# mine\n")
    assert main(["suite", "show", "nope-v1"]) == 2
    assert "unknown suite 'nope-v1'" in capsys.readouterr().err


def test_an_exported_walk_runs_as_a_scenario_and_its_duration_covers_the_walk(tmp_path):
    import followers
    from eval.episode.runner import run_episode

    assert main(["suite", "export", "tune-v1/train", str(tmp_path)]) == 0
    path = sorted((tmp_path / "train").glob("step-back-*.yaml"))[0]
    scenario = load_scenario(path)
    traj = run_episode(followers.make("pid-gap-v1"), scenario, 0)
    assert traj.t_s[-1] == pytest.approx(scenario.duration_s, abs=0.2)
    assert math.isfinite(float(traj.ped_x[-1]))

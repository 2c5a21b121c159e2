"""Same spec, same metrics on an idle and on a loaded machine, for every follower that claims determinism."""

from __future__ import annotations

import subprocess
import sys

import pytest

import followers
from eval.sweep.execution import TIMING_METRICS, claims_determinism, run_cell
from eval.sweep.spec import parse_spec
from ftl import main

#: The MPC ids in the benchmark's mode (iteration cap, no wall-clock deadline).
ITERATIONS = {"problem": {"timing": "iterations"}}


def _params(follower_id: str) -> dict:
    return ITERATIONS if follower_id.startswith("mpc") else {}


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    folder = tmp_path_factory.mktemp("walks")
    assert main(["suite", "export", "tune-v1/val", str(folder)]) == 0
    return sorted((folder / "val").glob("lateral-exit-*.yaml"))[0]


def _cell(follower_id: str, walk) -> dict:
    spec = parse_spec({"name": "load", "followers": [{"id": follower_id, "params": _params(follower_id)}],
                       "scenarios": [str(walk)], "seeds": [4]}, "load.yaml")
    return spec.cells()[0]


def _metrics(row: dict) -> dict:
    assert row["status"] == "ok", row["error"]
    return {k: v for k, v in row.items() if k not in TIMING_METRICS | {"wall_s", "host"}}


#: One of each kind runs in CI (a classical law, the Kalman pursuit, an MPC, the DNN, a camera follower);
#: the rest of the registry with ``-m soak`` (by hand: about a minute more).
IN_CI = {"pid-gap-v1", "pursuit-kf-v1", "mpc-v2", "dnn-hierarchy-v2", "pursuit-kf-vision-v1"}


@pytest.mark.parametrize("follower_id", [
    pytest.param(s.id, marks=[pytest.mark.slow] if s.id in IN_CI else [pytest.mark.slow, pytest.mark.soak])
    for s in followers.registered()])
def test_one_cell_gives_the_same_metrics_beside_a_cpu_hog(follower_id, walk):
    cell = _cell(follower_id, walk)
    if not claims_determinism(followers.make(follower_id, **_params(follower_id))):
        pytest.skip(f"{follower_id} claims deterministic = False")
    idle, _ = run_cell(cell)
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(3)]
    try:
        loaded, _ = run_cell(cell)
    finally:
        for hog in hogs:
            hog.kill()
            hog.wait()
    assert _metrics(loaded) == _metrics(idle)


def test_every_mpc_id_claims_determinism_only_without_its_deadline():
    mpcs = [s.id for s in followers.registered() if s.id.startswith("mpc")]
    assert len(mpcs) == 6
    for follower_id in mpcs:
        # the released ids keep mpc-v1's wall-clock deadline; mpc-v3 and mpc-vision-v2 are registered
        # iteration-capped
        assert followers.make(follower_id).deterministic is (follower_id in ("mpc-v3", "mpc-vision-v2"))
        assert followers.make(follower_id, **ITERATIONS).deterministic is True

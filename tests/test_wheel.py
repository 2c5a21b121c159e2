"""The wheel is complete: built once, installed with no extras into a venv outside the checkout, it runs
episodes of every kind and names the missing extra of every module that needs one; with the onboard extra
added to the same venv it runs the simulated car for 3 seconds.  Slow: it builds and installs for real."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow
IGNORED = shutil.ignore_patterns(".venv", "runs", "build", "*.egg-info", "__pycache__", ".pytest_cache",
                                 ".hypothesis", "docs")


def run(args: list, cwd: Path, **kwargs) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    return subprocess.run([str(a) for a in args], cwd=cwd, capture_output=True, text=True, env=env, **kwargs)


@pytest.fixture(scope="module")
def venv(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("wheel")
    source = tmp / "source"
    # the build writes build/ beside its sources; .git comes along so the build can stamp its commit
    shutil.copytree(ROOT, source, ignore=IGNORED, symlinks=True)
    built = run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", "-w",
                 tmp / "dist", source], cwd=tmp)
    assert built.returncode == 0, built.stderr[-3000:]
    (wheel,) = (tmp / "dist").glob("follow_the_leader-*.whl")
    created = run([sys.executable, "-m", "venv", tmp / "venv"], cwd=tmp)
    assert created.returncode == 0, created.stderr
    installed = run([tmp / "venv" / "bin" / "pip", "install", "-q", wheel], cwd=tmp)
    assert installed.returncode == 0, installed.stderr[-3000:]
    (tmp / "wheel-path").write_text(str(wheel))
    return tmp / "venv"


def test_the_base_install_has_none_of_the_extras(venv):
    out = run([venv / "bin" / "python", "-c", "import importlib.util as u; "
               "print([m for m in ('torch', 'h5py', 'dask', 'serial', 'zenoh', 'mcap') if u.find_spec(m)])"],
              cwd=venv.parent)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr


def test_every_module_imports_or_names_its_extra(venv):
    shutil.copy(ROOT / "tests" / "wheel_checks.py", venv.parent / "wheel_checks.py")
    out = run([venv / "bin" / "python", "wheel_checks.py"], cwd=venv.parent)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "named their missing extra" in out.stdout


def test_a_command_that_needs_an_extra_says_which_in_one_line(venv, tmp_path):
    out = run([venv / "bin" / "ftl", "train", "mcn", "--data", tmp_path, "--out", tmp_path / "mcn"], cwd=tmp_path)
    assert out.returncode == 2
    assert out.stderr.count("\n") == 1 and "pip install 'follow-the-leader[" in out.stderr, out.stderr


@pytest.mark.parametrize("follower_id", ["pursuit-kf-v1", "dnn-hierarchy-v2", "pursuit-kf-vision-v1"])
def test_one_episode_of_each_kind(venv, tmp_path, follower_id):
    out = run([venv / "bin" / "ftl", "run", "--follower", follower_id, "--scenario", "lap-ccw-12", "--seed", "0",
               "--json"], cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-3000:]
    row = json.loads(out.stdout)
    assert row["path_length_m"] > 1.0 and 0.0 <= row["in_view_fraction"] <= 1.0


def test_a_sweep_and_its_report_run_in_the_base_install(venv, tmp_path):
    spec = tmp_path / "tiny.yaml"
    spec.write_text("name: tiny\nfollowers: [pid-gap-v1, dnn-hierarchy-v2]\nscenarios: [lap-ccw-12]\nseeds: [0]\n")
    swept = run([venv / "bin" / "ftl", "sweep", spec, "--out", tmp_path / "out", "--workers", "1"], cwd=tmp_path)
    assert swept.returncode == 0, swept.stderr[-3000:]
    report = run([venv / "bin" / "ftl", "report", tmp_path / "out"], cwd=tmp_path)
    assert report.returncode == 0, report.stderr[-3000:]
    written = tmp_path / "out" / "report"
    assert (written / "report.md").is_file() and (written / "episode.gif").is_file()
    # no .git beside the installed package: the provenance is the commit stamped into the wheel at build time
    run_record = json.loads((tmp_path / "out" / "provenance.json").read_text())["runs"][-1]
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True).stdout
    assert run_record["git_from"] == "build" and run_record["git_commit"] == head.strip()
    assert run_record["followers"]["dnn-hierarchy-v2"]["weight_files_hashed"] > 0
    assert "commit " + head.strip() in (written / "report.md").read_text()


def test_with_the_onboard_extra_the_simulated_car_runs(venv, tmp_path):
    wheel = (venv.parent / "wheel-path").read_text()
    added = run([venv / "bin" / "pip", "install", "-q", f"{wheel}[onboard]"], cwd=tmp_path)
    assert added.returncode == 0, added.stderr[-3000:]
    out = run([venv / "bin" / "ftl", "onboard", "--vehicle", "sim", "--follower", "pursuit-kf-v1", "--duration", "3",
               "--no-control", "--json"], cwd=tmp_path, timeout=120)
    assert out.returncode == 0, out.stderr[-3000:]
    summary = json.loads(out.stdout)
    assert summary["steps"] > 0 and summary["link_frames_sent"] > 0

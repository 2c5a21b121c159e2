"""The plugin template in examples/plugin installs, is found through its entry point and passes its own tests;
a plugin that fails to import or reuses a built-in id is skipped with one warning line naming its distribution."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def env_with(site: Path) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), str(ROOT)])}


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("plugin")
    shutil.copytree(ROOT / "examples" / "plugin", tmp / "plugin")  # the build writes beside the sources
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation",
                    "--target", str(tmp / "site"), str(tmp / "plugin")], check=True, capture_output=True)
    return tmp / "site"


def fake_distribution(site: Path, name: str, entry_points: str) -> None:
    info = site / f"{name.replace('-', '_')}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[ftl.followers]\n{entry_points}\n")


def test_the_template_passes_its_own_tests_once_installed(site):
    out = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                          str(site.parent / "plugin" / "tests")], capture_output=True, text=True,
                         env=env_with(site), cwd=site.parent)
    assert out.returncode == 0, out.stdout[-2000:]
    assert "4 passed" in out.stdout


def test_ftl_lists_the_plugin_and_skips_broken_ones_with_one_line_each(site, tmp_path):
    broken = tmp_path / "site"
    shutil.copytree(site, broken)
    fake_distribution(broken, "ftl-broken", "broken-v1 = ftl_no_such_module:Follower")
    fake_distribution(broken, "ftl-thief", "pursuit-kf-v1 = ftl_creep.follower:Creep")
    out = subprocess.run([sys.executable, "-m", "ftl", "list"], capture_output=True, text=True,
                         env=env_with(broken))
    assert out.returncode == 0, out.stderr
    assert "creep-v1" in out.stdout and "ftl-creep" in out.stdout and "mpc-v2" in out.stdout
    assert "broken-v1" not in out.stdout
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 2, out.stderr
    assert any("ftl-broken" in line and "broken-v1" in line and "ModuleNotFoundError" in line for line in lines)
    assert any("ftl-thief" in line and "already registered" in line for line in lines)

"""Stamps the git commit into the wheel (``eval/build_commit.json``), for provenance in installs without .git.

Everything else about the build is in pyproject.toml.
"""

import json
import subprocess
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent


def _git(*args: str) -> str:
    return subprocess.run(["git", "-C", str(HERE), *args], capture_output=True, text=True, check=True,
                          timeout=10).stdout.strip()


class StampCommit(build_py):
    """build_py, plus the commit the wheel is built from (``unknown`` outside a git checkout)."""

    def run(self) -> None:
        """Build as usual, then write the stamp beside the built ``eval`` package."""
        super().run()
        try:
            stamp = {"commit": _git("rev-parse", "HEAD"),
                     "dirty": bool(_git("status", "--porcelain", "--untracked-files=no"))}
        except (OSError, subprocess.SubprocessError):
            stamp = {"commit": "unknown", "dirty": None}
        target = Path(self.build_lib) / "eval" / "build_commit.json"
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(json.dumps(stamp) + "\n")


setup(cmdclass={"build_py": StampCommit})

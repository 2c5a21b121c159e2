"""The README's two commands and what CI runs stay in step."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def readme_commands() -> list[str]:
    return re.findall(r"```bash\n(.+?)\n```", (ROOT / "README.md").read_text())


def test_readme_starts_with_the_main_job_and_the_test_command():
    install_and_run, install_and_test = readme_commands()[:2]
    assert "pip install -e ." in install_and_run and " ftl " in install_and_run
    assert "pip install torch==2.13.0" in install_and_test and install_and_test.endswith("python -m pytest")
    assert "ruff check ." in install_and_test and "&& mypy &&" in install_and_test


def test_ci_runs_the_readme_test_command_unchanged():
    ci = (ROOT / ".ci" / "run").read_text()
    assert readme_commands()[1] in ci.splitlines()

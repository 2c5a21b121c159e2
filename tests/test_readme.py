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
    last = install_and_test.rsplit("&&", 1)[-1]
    assert "pip install torch==2.13.0" in install_and_test and last.strip().startswith("python -m pytest")
    assert "ruff check ." in install_and_test and "&& mypy &&" in install_and_test


def test_ci_runs_the_readme_test_command_unchanged():
    ci = (ROOT / ".ci" / "run").read_text()
    assert readme_commands()[1] in ci.splitlines()


def test_the_readme_is_read_in_five_minutes_and_opens_with_what_it_is():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 250
    first_block = text.index("```")
    title, sentence = text[:first_block].strip().split("\n", 1)
    assert title.startswith("# ") and len(sentence.split()) > 15  # a title and a sentence, then the commands


def test_the_main_job_needs_no_torch():
    install_and_run = readme_commands()[0]
    assert "torch" not in install_and_run and "[" not in install_and_run  # the base install, no extras


def test_every_relative_link_of_the_readme_and_docs_exists():
    missing = []
    for page in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for target in re.findall(r"\]\(([^)#\s]+)", page.read_text()):
            if "://" not in target and not (page.parent / target).exists():
                missing.append(f"{page.relative_to(ROOT)} -> {target}")
    assert missing == []

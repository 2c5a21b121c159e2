"""Freeze a new suite: fill in the digest of every split whose digest is empty.

    python -m tools.freeze_suite eval/specs/suites/tune-v2.yaml

A split that already has a digest is never changed (a committed suite is
frozen; a change to the generator goes into a new suite version), so this
refuses a file whose digests would change.
"""

from __future__ import annotations

import sys
from pathlib import Path

import yaml

from eval.episode.suites import load_suite, split_digest


def freeze(path: Path) -> list[str]:
    """Fill empty digests of the suite file at ``path``; returns the splits frozen."""
    suite = load_suite(path, check_digest=False)
    doc = yaml.safe_load(path.read_text())
    frozen = []
    for name, split in suite.splits.items():
        digest = split_digest(suite.documents(name))
        if split.digest and split.digest != digest:
            raise SystemExit(f"{path}: splits.{name} is frozen with another digest; make a new suite version")
        if not split.digest:
            doc["splits"][name]["digest"] = digest
            frozen.append(name)
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return frozen


if __name__ == "__main__":
    for arg in sys.argv[1:]:
        print(f"{arg}: froze {', '.join(freeze(Path(arg))) or 'nothing (already frozen)'}")

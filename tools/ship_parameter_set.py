"""Ship an ``ftl tune`` result as a named parameter set of its follower.

    python -m tools.ship_parameter_set runs/tune/klancar-v1 --name tuned-tune-v1

Copies the folder's ``tuned.yaml`` to ``followers/tuned/<follower>/<name>.yaml``
(:mod:`followers.param_sets`).  Refuses settings tuned on a held-out suite, a
bad name, and a set of that name already shipped with other content (it is
never overwritten: a new tuning ships under a new name).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from types import SimpleNamespace

from eval.episode.suites import held_out_reason
from followers.param_sets import NAME_PATTERN, TUNED_DIR, parameter_set, read_tuned, tuned_file
from vehicle_model.errors import ConfigError


def ship(tuned: str | Path, name: str, root: Path = TUNED_DIR) -> Path:
    """Copy a tuning result (its folder or ``tuned.yaml``) in as the set ``name``; returns the file.

    Raises
    ------
    ConfigError
        For a bad name, a file that is not a tuning result, settings tuned on a
        held-out suite, or a set of that name shipped with other content.
    """
    if not NAME_PATTERN.match(name):
        raise ConfigError(f"parameter set name {name!r}: use lower-case letters, digits, '.' and '-'")
    path = tuned_file(tuned)
    doc = read_tuned(path)
    text = path.read_text()
    suite = str(doc.get("suite", ""))
    reason = held_out_reason(SimpleNamespace(suite=suite.split("/")[0], id=path.name)) if suite else None
    if reason:
        raise ConfigError(f"{path}: tuned on {suite!r} ({reason}): held-out results cannot ship as tuned settings")
    target = root / doc["follower"] / f"{name}.yaml"
    if target.exists() and target.read_text() != text:
        raise ConfigError(f"{target} exists with other content: ship the new tuning under another name")
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(text)
    parameter_set(doc["follower"], name, root)  # the shipped set reads back and fits the follower's settings
    return target


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("tuned", nargs="+", help="ftl tune folders (or their tuned.yaml)")
    parser.add_argument("--name", required=True, help="name of the set, e.g. tuned-tune-v1")
    args = parser.parse_args()
    try:
        for item in args.tuned:
            print(f"{item}: shipped as {ship(item, args.name)}")
    except ConfigError as err:
        sys.exit(f"error: {err}")

"""Named parameter sets shipped beside a follower's defaults (tuned settings, by name).

A released id never changes: what tuning finds ships as a named set of
overrides of that id's settings, in ``followers/tuned/<follower id>/<name>.yaml``
(the ``tuned.yaml`` that ``ftl tune`` wrote, with the suite, budget and
scores that made it).  Sweep specs take ``{id: klancar-v1, param_set:
tuned-tune-v1}``, ``ftl run`` takes ``--param-set``, ``ftl benchmark`` runs
every follower that has a set of that name with it beside its defaults, and
``ftl list`` names each follower's sets.

``python -m tools.ship_parameter_set DIR --name NAME`` ships a tuning result
(and refuses one tuned on a held-out suite).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from vehicle_model.errors import ConfigError
from vehicle_model.schema import parse_yaml

#: Where the shipped sets live.
TUNED_DIR = Path(__file__).resolve().parent / "tuned"
NAME_PATTERN = re.compile(r"^[a-z0-9][a-z0-9.-]{0,63}$")


def parameter_sets(follower_id: str, root: Path = TUNED_DIR) -> list[str]:
    """Names of the sets shipped for ``follower_id``, sorted (none: ``[]``)."""
    folder = root / follower_id
    return sorted(p.stem for p in folder.glob("*.yaml")) if folder.is_dir() else []


def tuned_file(path: str | Path) -> Path:
    """The ``tuned.yaml`` of an ``ftl tune`` folder (or the file itself).

    Raises
    ------
    ConfigError
        When there is none.
    """
    path = Path(path)
    path = path / "tuned.yaml" if path.is_dir() else path
    if not path.is_file():
        raise ConfigError(f"{path}: no tuned.yaml (run ftl tune first)")
    return path


def read_tuned(path: str | Path) -> dict[str, Any]:
    """A tuning result: an ``ftl tune`` folder, its ``tuned.yaml``, or a shipped set.

    It holds at least ``follower`` (an id) and ``params`` (a mapping).

    Raises
    ------
    ConfigError
        For a missing file, or one without a ``follower`` name and a ``params`` mapping, naming it.
    """
    path = tuned_file(path)
    doc = parse_yaml(path.read_text())
    if not isinstance(doc, dict) or not isinstance(doc.get("follower"), str) or not isinstance(doc.get("params"),
                                                                                              dict):
        raise ConfigError(f"{path}: not a tuned.yaml of ftl tune (needs 'follower' and 'params')")
    return doc


def parameter_set_file(follower_id: str, name: str, root: Path = TUNED_DIR) -> Path:
    """The shipped file of a set.

    Raises
    ------
    ConfigError
        For a set that is not shipped, naming the follower's sets.
    """
    path = root / follower_id / f"{name}.yaml"
    if not NAME_PATTERN.match(name) or not path.is_file():
        known = parameter_sets(follower_id, root)
        raise ConfigError(f"{follower_id} has no parameter set {name!r} (shipped: "
                          f"{', '.join(known) if known else 'none'})")
    return path


def parameter_set_document(follower_id: str, name: str, root: Path = TUNED_DIR) -> dict[str, Any]:
    """The whole shipped file of a set: ``follower``, ``params`` and how tuning made them.

    Raises
    ------
    ConfigError
        For a set that is not shipped (naming the follower's sets) or a file that is not a set.
    """
    path = parameter_set_file(follower_id, name, root)
    doc = read_tuned(path)
    if doc["follower"] != follower_id:
        raise ConfigError(f"{path}: not a parameter set of {follower_id} (it names {doc['follower']!r})")
    return doc


def parameter_set(follower_id: str, name: str, root: Path = TUNED_DIR) -> dict[str, Any]:
    """The overrides of a shipped set (checked against the follower's settings)."""
    from followers.registry import check_params

    params = dict(parameter_set_document(follower_id, name, root)["params"])
    try:
        check_params(follower_id, params)
    except ConfigError as err:
        raise ConfigError(f"parameter set {name!r} of {follower_id}: {err}") from None
    return params

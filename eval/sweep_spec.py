"""Sweep specifications: followers x scenarios x seeds x a grid of conditions, from YAML.

Schema (every key is checked; an unknown or misspelt one is an error naming
the file and the key)::

    name: sweep-small                 # lower-case, digits, '-'
    description: ...                  # optional
    followers:                        # 'all' (every registered follower), or a list of registered
                                      # ids and mappings with parameter overrides
      - pursuit-kf-v1
      - {id: pid-gap-v1, label: pid-1.2m, params: {target_gap_m: 1.2}}
    scenarios: [lap-ccw-12, random-walk, my-walk.yaml]   # ids or files (relative to the spec)
    seeds: [0, 1, 2]                  # or {start: 0, count: 3}
    conditions:                       # optional grid: every combination is a cell
      pedestrian_speed_scale: [0.8, 1.0]
      detector_noise_scale: [1.0, 2.0]
      dropout_rate: [0.05, 0.3]
      haze_per_m: [0.0, 0.15]
      target_gap_m: [1.5]

The conditions and what they change are :data:`CONDITIONS`.  A cell is one
episode: one follower, one scenario, one seed and one value of every
condition in the grid.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import followers
from eval.scenarios import get_scenario, read_yaml
from followers.registry import parameters
from vehicle_model.errors import ConfigError

#: Condition name -> (what it changes, lower bound, upper bound).
CONDITIONS: dict[str, tuple[str, float, float]] = {
    "pedestrian_speed_scale": ("factor on the pedestrian's walking speeds", 0.05, 5.0),
    "detector_noise_scale": ("factor on every detector and odometry noise (SensorParams.noise_scale)", 0.0, 100.0),
    "dropout_rate": ("probability that a detection is dropped (SensorParams.dropout_prob)", 0.0, 1.0),
    "haze_per_m": ("haze extinction for the detector and the renderer, 1/m", 0.0, 5.0),
    "target_gap_m": ("the follower's target camera-to-pedestrian distance, m", 0.3, 10.0),
}
SPEC_KEYS = {"name", "description", "followers", "scenarios", "seeds", "conditions"}


@dataclass(frozen=True)
class FollowerEntry:
    """A follower of the sweep: registry id, parameter overrides, the label shown in reports."""

    id: str
    params: dict[str, Any] = field(default_factory=dict)
    label: str = ""

    @property
    def name(self) -> str:
        """Label, or the id."""
        return self.label or self.id


@dataclass(frozen=True)
class SweepSpec:
    """A parsed, validated sweep.

    Attributes
    ----------
    name, description
        From the file.
    followers
        The followers.
    scenarios
        Scenario references: ids or absolute paths of YAML files.
    seeds
        Episode seeds.
    conditions
        Grid: condition name -> its values.
    source
        The spec file.
    """

    name: str
    description: str
    followers: tuple[FollowerEntry, ...]
    scenarios: tuple[str, ...]
    seeds: tuple[int, ...]
    conditions: dict[str, tuple[float, ...]]
    source: str

    def cells(self) -> list[dict[str, Any]]:
        """Every cell, in a fixed order, each with its ``cell_id`` (a hash of what it runs)."""
        names = sorted(self.conditions)
        grid = list(itertools.product(*(self.conditions[n] for n in names))) if names else [()]
        texts = {s: Path(s).read_text() if s.endswith((".yaml", ".yml")) else None for s in self.scenarios}
        cells = []
        for entry, scenario, seed, values in itertools.product(self.followers, self.scenarios, self.seeds, grid):
            cell = {"follower": entry.id, "label": entry.name, "params": dict(entry.params),
                    "scenario": scenario, "scenario_text": texts[scenario], "seed": seed,
                    "conditions": dict(zip(names, values))}
            cell["cell_id"] = cell_id(cell)
            cells.append(cell)
        return cells


def cell_id(cell: dict[str, Any]) -> str:
    """Hash of everything that determines a cell's episode (16 hex digits)."""
    scenario = cell["scenario_text"] if cell["scenario_text"] is not None else cell["scenario"]
    key = {"follower": cell["follower"], "params": cell["params"], "scenario": scenario, "seed": cell["seed"],
           "conditions": cell["conditions"]}
    return hashlib.sha256(json.dumps(key, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _require_keys(mapping: Any, where: str, allowed: set[str], required: set[str]) -> dict:
    if not isinstance(mapping, dict):
        raise ConfigError(f"{where} must be a mapping, got {type(mapping).__name__}")
    unknown = sorted(set(mapping) - allowed)
    if unknown:
        raise ConfigError(f"{where}: unknown key {unknown[0]!r} (allowed: {', '.join(sorted(allowed))})")
    missing = sorted(required - set(mapping))
    if missing:
        raise ConfigError(f"{where}: missing key {missing[0]!r}")
    return mapping


def _follower(item: Any, where: str) -> FollowerEntry:
    if isinstance(item, str):
        item = {"id": item}
    item = _require_keys(item, where, {"id", "params", "label"}, {"id"})
    entry = FollowerEntry(str(item["id"]), dict(item.get("params") or {}), str(item.get("label", "")))
    try:
        followers.spec(entry.id)
    except ConfigError as err:
        raise ConfigError(f"{where}: {err}") from None
    if entry.params:
        unknown = sorted(set(entry.params) - parameters(entry.id))
        if unknown:
            raise ConfigError(f"{where}: {entry.id} has no parameter {unknown[0]!r}")
    return entry


def _seeds(value: Any, where: str) -> tuple[int, ...]:
    if isinstance(value, dict):
        value = _require_keys(value, where, {"start", "count"}, {"count"})
        start, count = value.get("start", 0), value["count"]
        if not all(isinstance(v, int) and not isinstance(v, bool) for v in (start, count)) or count < 1 or start < 0:
            raise ConfigError(f"{where}: start and count must be integers, start >= 0 and count >= 1")
        return tuple(range(start, start + count))
    if not isinstance(value, list) or not value:
        raise ConfigError(f"{where} must be a non-empty list of seeds or {{start, count}}")
    for seed in value:
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ConfigError(f"{where}: seeds must be integers >= 0, got {seed!r}")
    if len(set(value)) != len(value):
        raise ConfigError(f"{where}: repeated seed")
    return tuple(value)


def _conditions(value: Any, where: str) -> dict[str, tuple[float, ...]]:
    value = _require_keys(value or {}, where, set(CONDITIONS), set())
    grid = {}
    for name, values in value.items():
        values = values if isinstance(values, list) else [values]
        _, low, high = CONDITIONS[name]
        for v in values:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not low <= v <= high:
                raise ConfigError(f"{where}.{name}: values must be numbers in [{low:g}, {high:g}], got {v!r}")
        if not values or len(set(values)) != len(values):
            raise ConfigError(f"{where}.{name}: give one or more distinct values")
        grid[name] = tuple(float(v) for v in values)
    return grid


def parse_spec(doc: Any, source: str, base: Path | None = None) -> SweepSpec:
    """Validate a spec document (the YAML's content); scenario files resolve against ``base``."""
    doc = _require_keys(doc, source, SPEC_KEYS, {"name", "followers", "scenarios", "seeds"})
    name = doc["name"]
    if not isinstance(name, str) or not re.match(r"^[a-z0-9][a-z0-9-]*$", name):
        raise ConfigError(f"{source}: name must be lower-case letters, digits and '-', got {name!r}")
    if doc["followers"] == "all":
        doc = dict(doc, followers=[entry.id for entry in followers.registered()])
    if not isinstance(doc["followers"], list) or not doc["followers"]:
        raise ConfigError(f"{source}: followers must be a non-empty list or 'all'")
    entries = tuple(_follower(item, f"{source}: followers[{i}]") for i, item in enumerate(doc["followers"]))
    labels = [e.name for e in entries]
    if len(set(labels)) != len(labels):
        raise ConfigError(f"{source}: followers: two entries share the label {labels[0]!r}; give each a label")
    if not isinstance(doc["scenarios"], list) or not doc["scenarios"]:
        raise ConfigError(f"{source}: scenarios must be a non-empty list")
    scenarios = []
    for i, ref in enumerate(doc["scenarios"]):
        ref = str(ref)
        if ref.endswith((".yaml", ".yml")):
            ref = str(((base or Path.cwd()) / ref).resolve())
        try:
            get_scenario(ref)
        except ConfigError as err:
            raise ConfigError(f"{source}: scenarios[{i}]: {err}") from None
        scenarios.append(ref)
    return SweepSpec(name, str(doc.get("description", "")), entries, tuple(scenarios),
                     _seeds(doc["seeds"], f"{source}: seeds"), _conditions(doc.get("conditions"),
                                                                           f"{source}: conditions"), source)


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a sweep spec file.

    Raises
    ------
    ConfigError
        Naming the file and the bad key or value.
    """
    path = Path(path)
    return parse_spec(read_yaml(path, "sweep spec"), str(path), path.parent)

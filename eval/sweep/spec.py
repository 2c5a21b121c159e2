"""Sweep specifications: followers x scenarios x seeds x a grid of conditions, from YAML.

Schema (every key is checked; an unknown or misspelt one is an error naming
the file and the key)::

    name: sweep-small                 # lower-case, digits, '-'
    description: ...                  # optional
    followers:                        # 'all' (every registered follower), 'newest' (the newest version
                                      # of each family: pursuit-kf-v2, not -v1), or a list of registered
                                      # ids and mappings with parameter overrides
      - pursuit-kf-v1
      - {id: pid-gap-v1, label: pid-1.2m, params: {target_gap_m: 1.2}}
      - {id: klancar-v1, param_set: tuned-tune-v1}   # a shipped parameter set (params go over it)
      - {id: mpc-v2, safety: ttc, label: mpc-v2+ttc}  # the time-to-collision brake under it (default none)
    scenarios: [lap-ccw-12, random-walk, my-walk.yaml]   # ids or files (relative to the spec)
    seeds: [0, 1, 2]                  # or {start: 0, count: 3}
    # or, in place of scenarios and seeds, a benchmark suite (its walks and its seeds):
    # suite: tune-v1/val              # see `ftl suite list`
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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import followers
from eval.episode.safety import SAFETY_MODES
from eval.episode.scenarios import get_scenario
from followers.param_sets import parameter_set
from followers.registry import merged_params
from vehicle_model import schema
from vehicle_model.errors import ConfigError

#: Condition name -> (what it changes, lower bound, upper bound).
CONDITIONS: dict[str, tuple[str, float, float]] = {
    "pedestrian_speed_scale": ("factor on the pedestrian's walking speeds", 0.05, 5.0),
    "detector_noise_scale": ("factor on every detector and odometry noise (SensorParams.noise_scale)", 0.0, 100.0),
    "dropout_rate": ("probability that a detection is dropped (SensorParams.dropout_prob)", 0.0, 1.0),
    "haze_per_m": ("haze extinction for the detector and the renderer, 1/m", 0.0, 5.0),
    "target_gap_m": ("the follower's target camera-to-pedestrian distance, m", 0.3, 10.0),
}
SPEC_KEYS = {"name", "description", "followers", "scenarios", "seeds", "conditions", "suite"}


@dataclass(frozen=True)
class FollowerEntry:
    """A follower of the sweep: registry id, parameter overrides, the label shown in reports, the safety filter."""

    id: str
    params: dict[str, Any] = field(default_factory=dict)
    label: str = ""
    safety: str = "none"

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
    suite
        The benchmark suite reference the scenarios and seeds come from (``tune-v1/val``), or ``""``.
    walk_texts
        Scenario reference -> YAML text of the suite's walks.
    """

    name: str
    description: str
    followers: tuple[FollowerEntry, ...]
    scenarios: tuple[str, ...]
    seeds: tuple[int, ...]
    conditions: dict[str, tuple[float, ...]]
    source: str
    suite: str = ""
    walk_texts: dict[str, str] = field(default_factory=dict)

    def cells(self) -> list[dict[str, Any]]:
        """Every cell, in a fixed order, each with its ``cell_id`` (a hash of what it runs)."""
        names = sorted(self.conditions)
        grid = list(itertools.product(*(self.conditions[n] for n in names))) if names else [()]
        texts = {s: self.walk_texts.get(s) or (Path(s).read_text() if s.endswith((".yaml", ".yml")) else None)
                 for s in self.scenarios}
        cells = []
        for entry, scenario, seed, values in itertools.product(self.followers, self.scenarios, self.seeds, grid):
            cell = {"follower": entry.id, "label": entry.name, "params": dict(entry.params),
                    "safety": entry.safety, "scenario": scenario, "scenario_text": texts[scenario], "seed": seed,
                    "scenario_source": ("suite" if scenario in self.walk_texts
                                        else "file" if texts[scenario] is not None else "built-in"),
                    "conditions": dict(zip(names, values))}
            cell["cell_id"] = cell_id(cell)
            cells.append(cell)
        return cells


def cell_id(cell: dict[str, Any]) -> str:
    """Hash of everything that determines a cell's episode (16 hex digits).

    A safety filter is part of it where one runs (cells without one hash as they did before filters existed).
    """
    scenario = cell["scenario_text"] if cell["scenario_text"] is not None else cell["scenario"]
    key = {"follower": cell["follower"], "params": cell["params"], "scenario": scenario, "seed": cell["seed"],
           "conditions": cell["conditions"]}
    if cell.get("safety", "none") != "none":
        key["safety"] = cell["safety"]
    return hashlib.sha256(json.dumps(key, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _follower(item: Any, where: str) -> FollowerEntry:
    if isinstance(item, str):
        item = {"id": item}
    item = schema.mapping(item, where, required={"id"}, optional={"params", "label", "param_set", "safety"})
    safety = str(item.get("safety", "none"))
    if safety not in SAFETY_MODES:
        raise ConfigError(f"{where}: safety: unknown mode {safety!r} (known: {', '.join(SAFETY_MODES)})")
    follower_id, params, label = str(item["id"]), dict(item.get("params") or {}), str(item.get("label", ""))
    try:
        if item.get("param_set") is not None:  # a shipped set, with the entry's own params over it
            name = str(item["param_set"])
            params = merged_params(parameter_set(follower_id, name), params)
            label = label or f"{follower_id} [{name}]"
        followers.check_params(follower_id, params)
    except ConfigError as err:
        raise ConfigError(f"{where}: {err}") from None
    return FollowerEntry(follower_id, params, label, safety)


def _seeds(value: Any, where: str) -> tuple[int, ...]:
    if isinstance(value, dict):
        value = schema.mapping(value, where, required={"count"}, optional={"start"})
        start = schema.integer(value.get("start", 0), f"{where}.start", minimum=0)
        return tuple(range(start, start + schema.integer(value["count"], f"{where}.count", minimum=1)))
    seeds = [schema.integer(seed, f"{where}[{i}]", minimum=0)
             for i, seed in enumerate(schema.non_empty_list(value, where, "seeds or {start, count}"))]
    if len(set(seeds)) != len(seeds):
        raise ConfigError(f"{where}: repeated seed")
    return tuple(seeds)


def _conditions(value: Any, where: str) -> dict[str, tuple[float, ...]]:
    value = schema.mapping(value or {}, where, optional=set(CONDITIONS))
    grid = {}
    for key, values in value.items():
        values = values if isinstance(values, list) else [values]
        _, low, high = CONDITIONS[key]
        for j, v in enumerate(values):
            schema.number(v, f"{where}.{key}[{j}]", low=low, high=high)
        if not values or len(set(values)) != len(values):
            raise ConfigError(f"{where}.{key}: give one or more distinct values")
        grid[key] = tuple(float(v) for v in values)
    return grid


def parse_spec(doc: Any, source: str, base: Path | None = None) -> SweepSpec:
    """Validate a spec document (the YAML's content); scenario files resolve against ``base``."""
    doc = schema.mapping(doc, source, required={"name", "followers"}, optional=SPEC_KEYS)
    if "suite" in doc:
        for key in ("scenarios", "seeds"):
            if key in doc:
                raise ConfigError(f"{source}: give either suite or {key}: a suite brings its walks and seeds")
    else:
        for key in ("scenarios", "seeds"):
            if key not in doc:
                raise ConfigError(f"{source}: missing required key {key!r} (or give a suite)")
    name = schema.name(doc["name"], f"{source}: name")
    if doc["followers"] == "all":
        doc = dict(doc, followers=[entry.id for entry in followers.registered()])
    elif doc["followers"] == "newest":
        doc = dict(doc, followers=[entry.id for entry in followers.newest()])
    items = schema.non_empty_list(doc["followers"], f"{source}: followers", "followers (or 'all' or 'newest')")
    entries = tuple(_follower(item, f"{source}: followers[{i}]") for i, item in enumerate(items))
    labels = [e.name for e in entries]
    if len(set(labels)) != len(labels):
        raise ConfigError(f"{source}: followers: two entries share the label {labels[0]!r}; give each a label")
    conditions = _conditions(doc.get("conditions"), f"{source}: conditions")
    if "suite" in doc:
        from eval.episode.suites import suite_scenarios

        try:
            texts, seeds = suite_scenarios(str(doc["suite"]))
        except ConfigError as err:
            raise ConfigError(f"{source}: suite: {err}") from None
        return SweepSpec(name, str(doc.get("description", "")), entries, tuple(texts), seeds, conditions, source,
                         str(doc["suite"]), texts)
    scenarios = []
    for i, ref in enumerate(schema.non_empty_list(doc["scenarios"], f"{source}: scenarios", "scenarios")):
        ref = str(ref)
        if ref.endswith((".yaml", ".yml")):
            ref = str(((base or Path.cwd()) / ref).resolve())
        try:
            get_scenario(ref)
        except ConfigError as err:
            raise ConfigError(f"{source}: scenarios[{i}]: {err}") from None
        scenarios.append(ref)
    return SweepSpec(name, str(doc.get("description", "")), entries, tuple(scenarios),
                     _seeds(doc["seeds"], f"{source}: seeds"), conditions, source)


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a sweep spec file.

    Raises
    ------
    ConfigError
        Naming the file and the bad key or value.
    """
    path = Path(path)
    return parse_spec(schema.read_yaml(path, "sweep spec"), str(path), path.parent)


def demo_spec() -> SweepSpec:
    """The packaged spec of ``ftl demo`` (``eval/sweep/specs/demo.yaml``)."""
    from importlib import resources

    with resources.as_file(resources.files("eval.sweep") / "specs" / "demo.yaml") as path:
        return load_spec(path)

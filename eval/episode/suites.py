"""Benchmark suites: named, versioned, frozen lists of procedural walks and episode seeds.

A suite file (``eval/specs/suites/<name>-v<version>.yaml``) names its kind,
its splits and, per split, the walks (a family and a generation seed each,
drawn by :mod:`eval.episode.procedural`) and the episode seeds.  Each
split's ``digest`` (sha256 of its walks' documents) freezes it: if the
generator changes, :func:`get_suite` refuses the suite, and the change goes
into a new version.

Two kinds:

``tune``
    for tuning, training and model selection (``tune-v1``: ``train`` and
    ``val`` splits, disjoint);
``test``
    held out, for reporting only (``test-v1``).  Its generation and episode
    seeds lie in the reserved range (>= :data:`RESERVED_SEED_MIN`) that no
    built-in scenario, protocol, spec or example uses, and every command
    that tunes, trains or selects refuses it (:func:`refuse_held_out`).

A split is referred to as ``tune-v1/train``; a whole suite of one split
(``test-v1``) by its id alone.  Exported walks (:func:`export_suite`) are
scenario YAML files that carry ``suite: <id>``.
"""

from __future__ import annotations

import copy
import functools
import hashlib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Iterable

import yaml

from eval.episode.procedural import FAMILIES, FAMILIES_V1, SAME_DRAW_AS, generate_walk
from vehicle_model import schema
from vehicle_model.atomic import atomic_write_text
from vehicle_model.errors import ConfigError

#: Seeds (generation and episode) from here on belong to held-out test suites only.
RESERVED_SEED_MIN = 1_000_000
SUITE_KINDS = ("tune", "test")


class HeldOutError(ConfigError):
    """A held-out test suite, walk or seed was given to something that tunes, trains or selects."""


@dataclass(frozen=True)
class WalkRef:
    """One walk of a split: its family and generation seed, and whether its detector ray-casts occlusion."""

    family: str
    generation_seed: int
    occlusion: bool = False

    @property
    def name(self) -> str:
        """Scenario name, e.g. ``curve-1003``."""
        return f"{self.family}-{self.generation_seed}"


@dataclass(frozen=True)
class Split:
    """A split of a suite: its walks, its episode seeds and the digest that freezes it."""

    name: str
    walks: tuple[WalkRef, ...]
    seeds: tuple[int, ...]
    digest: str


@dataclass(frozen=True)
class Suite:
    """A parsed suite file.

    Attributes
    ----------
    name, version
        The id is ``f"{name}-v{version}"``.
    kind
        ``"tune"`` or ``"test"``.
    description
        One line.
    splits
        Split name -> :class:`Split`.
    source
        The suite file.
    """

    name: str
    version: int
    kind: str
    description: str
    splits: dict[str, Split]
    source: str

    @property
    def id(self) -> str:
        """``tune-v1``."""
        return f"{self.name}-v{self.version}"

    def documents(self, split: str) -> list[dict[str, Any]]:
        """The scenario documents of a split's walks (tagged ``suite: <id>``, ``walk_info.split``)."""
        return copy.deepcopy(_documents(self.id, split, self.split(split).walks))

    def split(self, name: str) -> Split:
        """One split by name."""
        if name not in self.splits:
            raise ConfigError(f"suite {self.id} has no split {name!r} (splits: {', '.join(self.splits)})")
        return self.splits[name]


@functools.lru_cache(maxsize=16)
def _documents(suite_id: str, split: str, walks: tuple[WalkRef, ...]) -> list[dict[str, Any]]:
    docs = []
    for walk in walks:
        doc = generate_walk(walk.family, walk.generation_seed, walk.name)
        if walk.occlusion:  # the split's sensing: people (and clutter) hide whoever is behind them
            doc.setdefault("sensors", {})["occlusion"] = True
        doc["suite"] = suite_id
        doc["walk_info"]["split"] = split
        docs.append(doc)
    return docs


def walk_text(doc: dict[str, Any]) -> str:
    """A walk document as the YAML text that is exported, hashed and run."""
    return yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=120)


def split_digest(docs: Iterable[dict[str, Any]]) -> str:
    """sha256 of a split's walk documents."""
    h = hashlib.sha256()
    for doc in docs:
        h.update(walk_text(doc).encode())
    return h.hexdigest()


def _suites_folder():
    return resources.files("eval") / "specs" / "suites"


def suite_ids() -> list[str]:
    """Ids of the committed suites."""
    return sorted(p.name[:-len(".yaml")] for p in _suites_folder().iterdir() if p.name.endswith(".yaml"))


def _walks(value: Any, where: str) -> tuple[WalkRef, ...]:
    """A split's walks: round ``k`` gives family ``j`` the generation seed ``first_seed + k * families + j``.

    A family that draws from another's generator (``clutter-bare``) takes that family's seed of the same
    round when the split lists it too: the same walk, without its poles.  ``occlusion: true`` turns the
    detector's ray-cast occlusion on in every walk.
    """
    value = schema.mapping(value, where, required={"per_family", "first_seed"}, optional={"families", "occlusion"})
    # a suite file that names no families means the nine of v1 (the format's first version); later ones list theirs
    families = list(schema.non_empty_list(value["families"], f"{where}.families", "families")
                    if "families" in value else FAMILIES_V1)
    for family in families:
        if family not in FAMILIES:
            raise ConfigError(f"{where}.families: unknown family {family!r} (known: {', '.join(FAMILIES)})")
    if len(set(families)) < len(families):
        raise ConfigError(f"{where}.families: a family is listed twice")
    per = schema.integer(value["per_family"], f"{where}.per_family", minimum=1)
    first = schema.integer(value["first_seed"], f"{where}.first_seed", minimum=0)
    occlusion = value.get("occlusion", False)
    if not isinstance(occlusion, bool):
        raise ConfigError(f"{where}.occlusion must be true or false, got {occlusion!r}")
    slot = {f: families.index(SAME_DRAW_AS[f]) if SAME_DRAW_AS.get(f) in families else j
            for j, f in enumerate(families)}
    return tuple(WalkRef(family, first + k * len(families) + slot[family], occlusion)
                 for k in range(per) for family in families)


def load_suite(path: str | Path, *, check_digest: bool = True) -> Suite:
    """Read and validate a suite file.

    Raises
    ------
    ConfigError
        Naming the file and key; for a split whose walks no longer match its
        digest (the generator changed: make a new suite version); for seeds
        of a test suite outside the reserved range, or of a tune suite inside
        it; for splits that share a walk or an episode seed with each other.
    """
    where = str(path)
    doc = schema.mapping(schema.read_yaml(path, "suite file"), where,
                         required={"name", "version", "kind", "splits"}, optional={"description"})
    name = schema.name(doc["name"], f"{where}: name")
    version = schema.integer(doc["version"], f"{where}: version", minimum=1)
    if doc["kind"] not in SUITE_KINDS:
        raise ConfigError(f"{where}: kind must be one of {list(SUITE_KINDS)}, got {doc['kind']!r}")
    splits_doc = schema.mapping(doc["splits"], f"{where}: splits", optional={"train", "val", "test"})
    splits = {}
    for split_name, value in splits_doc.items():
        here = f"{where}: splits.{split_name}"
        value = schema.mapping(value, here, required={"walks", "seeds", "digest"})
        seeds = tuple(schema.integer(s, f"{here}.seeds[{i}]", minimum=0)
                      for i, s in enumerate(schema.non_empty_list(value["seeds"], f"{here}.seeds", "seeds")))
        splits[split_name] = Split(split_name, _walks(value["walks"], f"{here}.walks"), seeds, str(value["digest"]))
    suite = Suite(name, version, str(doc["kind"]), str(doc.get("description", "")), splits, where)
    _check_seed_ranges(suite)
    if check_digest:
        for split in splits.values():
            actual = split_digest(suite.documents(split.name))
            if actual != split.digest:
                raise ConfigError(f"{where}: splits.{split.name}: the walks no longer match the frozen digest "
                                  f"({actual[:12]}... != {split.digest[:12]}...): the walk generator changed; "
                                  f"a committed suite never changes, so put the change into a new version")
    return suite


def _check_seed_ranges(suite: Suite) -> None:
    held_out = suite.kind == "test"
    seen_walks: dict[WalkRef, str] = {}
    for split in suite.splits.values():
        for value in [w.generation_seed for w in split.walks] + list(split.seeds):
            if (value >= RESERVED_SEED_MIN) != held_out:
                side = "inside" if held_out else "outside"
                raise ConfigError(f"{suite.source}: splits.{split.name}: seed {value} must lie {side} the range "
                                  f"reserved for held-out test suites (>= {RESERVED_SEED_MIN})")
        for walk in split.walks:
            if walk in seen_walks:
                raise ConfigError(f"{suite.source}: walk {walk.name} is in both {seen_walks[walk]} and {split.name}")
            seen_walks[walk] = split.name


@functools.lru_cache(maxsize=None)
def _committed(suite_id: str) -> Suite:
    if suite_id not in suite_ids():
        raise ConfigError(f"unknown suite {suite_id!r} (committed: {', '.join(suite_ids())})")
    with resources.as_file(_suites_folder() / f"{suite_id}.yaml") as path:
        return load_suite(path)


def get_suite(ref: str) -> tuple[Suite, list[str]]:
    """A suite and the splits a reference names (``tune-v1/train``: one; ``test-v1``: all).

    A reference is a committed suite's id, or a suite file of one's own (``my-suite.yaml``,
    ``my-suite.yaml/val``), checked the same way.

    Raises
    ------
    ConfigError
        For an unknown suite or split.
    """
    if ".yaml" in ref:  # a suite file of one's own: path.yaml or path.yaml/<split>
        head, _, split = ref.partition(".yaml")
        suite, split = load_suite(Path(head + ".yaml")), split.lstrip("/")
    else:
        suite_id, _, split = ref.partition("/")
        suite = _committed(suite_id)
    if split:
        suite.split(split)
        return suite, [split]
    return suite, list(suite.splits)


def suite_scenarios(ref: str) -> tuple[dict[str, str], tuple[int, ...]]:
    """What a sweep runs for a suite reference: scenario ref -> walk text, and the episode seeds.

    A reference of several splits with different seeds is refused (give the split).
    """
    suite, splits = get_suite(ref)
    seeds = {suite.splits[s].seeds for s in splits}
    if len(seeds) > 1:
        raise ConfigError(f"suite {ref}: its splits have different seeds; name one split ({suite.id}/<split>)")
    texts = {}
    for split in splits:
        for doc in suite.documents(split):
            texts[f"{suite.id}/{split}/{doc['name']}"] = walk_text(doc)
    return texts, seeds.pop()


def export_suite(ref: str, folder: str | Path) -> list[Path]:
    """Write every walk of a suite reference as a scenario YAML file, plus ``suite.yaml`` with the seeds.

    Files go to ``folder/<split>/<walk>.yaml``; an existing file with other content is refused (nothing is
    overwritten).
    """
    suite, splits = get_suite(ref)
    folder = Path(folder)
    planned: dict[Path, str] = {}
    for split in splits:
        for doc in suite.documents(split):
            planned[folder / split / f"{doc['name']}.yaml"] = walk_text(doc)
    index = {"suite": suite.id, "kind": suite.kind,
             "splits": {s: {"seeds": list(suite.splits[s].seeds),
                            "walks": [f"{s}/{w.name}.yaml" for w in suite.splits[s].walks]} for s in splits}}
    planned[folder / "suite.yaml"] = yaml.safe_dump(index, sort_keys=False)
    for path, text in planned.items():
        if path.exists() and path.read_text() != text:
            raise ConfigError(f"{path} exists with other content: export into an empty folder")
    for path, text in planned.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(path, text)
    return list(planned)


def held_out_reason(scenario: Any = None, seed: int | None = None) -> str | None:
    """Why a scenario (object with ``suite``) or a seed is held out, or None."""
    if seed is not None and seed >= RESERVED_SEED_MIN:
        return f"seed {seed} lies in the range reserved for held-out test suites (>= {RESERVED_SEED_MIN})"
    suite_id = getattr(scenario, "suite", "") if scenario is not None else ""
    if suite_id:
        if suite_id in suite_ids():
            kind = _committed(suite_id).kind
        else:
            kind = "test" if suite_id.startswith("test") else "tune"
        if kind == "test":
            return f"scenario {getattr(scenario, 'id', scenario)} is a walk of the held-out test suite {suite_id}"
    return None


def refuse_held_out(purpose: str, scenarios: Iterable[Any] = (), seeds: Iterable[int] = ()) -> None:
    """Refuse held-out test walks and seeds for something that tunes, trains or selects.

    Parameters
    ----------
    purpose
        What is refused, named in the message (``"ftl dagger's validation"``).
    scenarios
        Scenario objects (their ``suite`` tag is read).
    seeds
        Episode or generation seeds.

    Raises
    ------
    HeldOutError
        Naming the first held-out walk or seed.
    """
    for scenario in scenarios:
        reason = held_out_reason(scenario=scenario)
        if reason:
            raise HeldOutError(f"{purpose} tunes, trains or selects, and {reason}: held-out walks are for "
                               f"reporting only")
    for seed in seeds:
        reason = held_out_reason(seed=int(seed))
        if reason:
            raise HeldOutError(f"{purpose} tunes, trains or selects, and {reason}: held-out seeds are for "
                               f"reporting only")

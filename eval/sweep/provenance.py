"""Provenance of results: which code, settings, libraries and machine made them.

Every sweep folder holds ``provenance.json``: one entry per run into it
(:func:`run_provenance`: package version, git commit and dirty flag -- or,
in an install without ``.git``, the commit stamped into the wheel at build
time, else ``unknown`` --, Python and key library versions, CPU count), and
per follower label its resolved settings and source hash
(:func:`follower_provenance`), and the suite the walks came from.  Each
result row carries ``package_version`` and ``follower_hash`` (source hash
and resolved settings), so :func:`check_mergeable` can refuse a report that
would mix rows made by different code or settings.

The source hash covers every module of the project that the follower's
module imports, directly or through others (read from the import
statements, not from what happens to be loaded), the ``__init__`` of each
package on the way, and every file under the ``weights/`` folder of those
packages.
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import hashlib
import json
import os
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Any, Iterable

from vehicle_model.errors import ConfigError

ROOT = Path(__file__).resolve().parents[2]
#: Top-level packages whose modules count toward a follower's source hash.
PROJECT_PACKAGES = ("vehicle_model", "followers", "eval", "onboard")
#: Libraries whose versions are recorded.
LIBRARIES = ("numpy", "scipy", "casadi", "onnxruntime", "torch", "numba", "pyarrow", "filterpy", "control",
             "optuna", "dask")
#: Written into the wheel at build time (``setup.py``) for installs without ``.git``.
BUILD_COMMIT_FILE = Path(__file__).resolve().parents[1] / "build_commit.json"


def package_version() -> str:
    """The installed distribution's version, or ``unknown``."""
    try:
        return metadata.version("follow-the-leader")
    except metadata.PackageNotFoundError:
        return "unknown"


def git_commit() -> dict[str, Any]:
    """``{"commit", "dirty", "from"}`` of the code that runs: git, else the build stamp, else unknown."""
    if (ROOT / ".git").exists():
        try:
            commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True,
                                    check=True, timeout=10).stdout.strip()
            status = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"],
                                    capture_output=True, text=True, check=True, timeout=10).stdout
            return {"commit": commit, "dirty": bool(status.strip()), "from": "git"}
        except (OSError, subprocess.SubprocessError):
            pass
    if BUILD_COMMIT_FILE.is_file():
        try:
            stamp = json.loads(BUILD_COMMIT_FILE.read_text())
            return {"commit": str(stamp["commit"]), "dirty": bool(stamp.get("dirty", False)), "from": "build"}
        except (ValueError, KeyError, TypeError):
            pass
    return {"commit": "unknown", "dirty": None, "from": "unknown"}


def library_versions(names: Iterable[str] = LIBRARIES) -> dict[str, str]:
    """Installed version of each library (``absent`` when not installed)."""
    out = {}
    for name in names:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "absent"
    return out


@functools.lru_cache(maxsize=1)
def run_provenance() -> dict[str, Any]:
    """What made this run: package, commit, Python, libraries, machine."""
    return {"package_version": package_version(), **{f"git_{k}": v for k, v in git_commit().items()},
            "python": platform.python_version(), "libraries": library_versions(),
            "cpu_count": os.cpu_count(), "platform": platform.platform(), "host": platform.node()}


def _module_file(name: str) -> Path | None:
    parts = name.split(".")
    if parts[0] not in PROJECT_PACKAGES:
        return None
    base = ROOT.joinpath(*parts)
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _imports(path: Path, module: str) -> set[str]:
    tree = ast.parse(path.read_text(), str(path))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                prefix = ".".join(base + ([node.module] if node.module else []))
            else:
                prefix = node.module or ""
            found.add(prefix)
            found.update(f"{prefix}.{alias.name}" for alias in node.names)
    return found


@functools.lru_cache(maxsize=64)
def import_closure(module: str) -> tuple[Path, ...]:
    """Every project file ``module`` runs when imported: its imports' closure and their packages' ``__init__``."""
    seen: dict[str, Path] = {}
    todo = [module]
    while todo:
        name = todo.pop()
        parts = name.split(".")
        for k in range(1, len(parts) + 1):  # a package's __init__ runs before its modules
            prefix = ".".join(parts[:k])
            path = _module_file(prefix)
            if path is None or prefix in seen:
                continue
            seen[prefix] = path
            todo.extend(_imports(path, prefix))
    return tuple(sorted(set(seen.values())))


def _weights(files: Iterable[Path]) -> list[Path]:
    folders = {p.parent / "weights" for p in files if (p.parent / "weights").is_dir()}
    return sorted(f for folder in folders for f in folder.rglob("*") if f.is_file())


@functools.lru_cache(maxsize=64)
def source_hash(module: str) -> tuple[str, int, int]:
    """sha256 over the module's import closure and weight files; and how many of each it covers."""
    files = import_closure(module)
    weights = _weights(files)
    h = hashlib.sha256()
    for path in [*files, *weights]:
        h.update(str(path.relative_to(ROOT)).encode())
        h.update(hashlib.sha256(path.read_bytes()).digest())
    return h.hexdigest(), len(files), len(weights)


def _jsonable(value: Any) -> Any:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, float) and value != value:
        return "nan"
    return value if isinstance(value, (str, int, float, bool, type(None))) else repr(value)


@functools.lru_cache(maxsize=256)
def _follower_provenance(follower_id: str, params_json: str) -> dict[str, Any]:
    import followers

    params = json.loads(params_json)
    cls = followers.spec(follower_id).load()
    settings = followers.check_params(follower_id, params)
    digest, modules, weights = source_hash(cls.__module__)
    resolved = _jsonable(settings) if settings is not None else params
    combined = hashlib.sha256((digest + json.dumps(resolved, sort_keys=True)).encode()).hexdigest()
    return {"id": follower_id, "class": f"{cls.__module__}:{cls.__qualname__}", "settings": resolved,
            "source_sha256": digest, "modules_hashed": modules, "weight_files_hashed": weights,
            "follower_hash": combined[:16]}


def follower_provenance(follower_id: str, params: dict[str, Any]) -> dict[str, Any]:
    """A follower's resolved settings, its source hash and ``follower_hash`` (both together, 16 hex digits)."""
    return dict(_follower_provenance(follower_id, json.dumps(params, sort_keys=True, default=str)))


#: The module whose import closure is a safety filter's source (the filter and its simulation glue).
SAFETY_MODULE = "eval.episode.safety"


def safety_provenance(mode: str) -> dict[str, Any]:
    """A safety filter's mode and source hash (``none``: no filter, no source)."""
    if mode == "none":
        return {"mode": "none", "source_sha256": ""}
    digest, modules, _ = source_hash(SAFETY_MODULE)
    return {"mode": mode, "source_sha256": digest, "modules_hashed": modules}


def with_safety(follower_hash: str, mode: str) -> str:
    """A row's merge key with a safety filter under the follower: its hash, the filter's mode and source (16 hex)."""
    safety = safety_provenance(mode)
    return hashlib.sha256(f"{follower_hash}|{safety['mode']}|{safety['source_sha256']}".encode()).hexdigest()[:16]


def check_mergeable(rows: list[dict[str, Any]]) -> None:
    """Refuse rows of one follower label made by different package versions, sources or settings.

    Raises
    ------
    ConfigError
        Naming the label and what differs.
    """
    seen: dict[str, dict[tuple, int]] = {}
    for r in rows:
        key = (r.get("package_version"), r.get("follower_hash"))
        seen.setdefault(r["label"], {}).setdefault(key, 0)
        seen[r["label"]][key] += 1
    for label, kinds in sorted(seen.items()):
        if len(kinds) > 1:
            versions = sorted({str(v) for v, _ in kinds})
            what = (f"package versions {', '.join(versions)}" if len(versions) > 1
                    else f"follower source or settings (hashes {', '.join(sorted(str(h) for _, h in kinds))})")
            counts = ", ".join(f"{n} rows" for n in kinds.values())
            raise ConfigError(f"the rows of {label} were made by different {what} ({counts}): report them "
                              f"apart, or pass --allow-mixed to merge them anyway")


def record_run(out: Path, spec: Any) -> dict[str, Any]:
    """Append this run's provenance (and each follower's) to ``out/provenance.json``; returns the entry."""
    from vehicle_model.atomic import atomic_write_text

    path = out / "provenance.json"
    history = json.loads(path.read_text()) if path.exists() else {"runs": []}
    followers: dict[str, Any] = {}
    entry: dict[str, Any] = dict(run_provenance(), suite=getattr(spec, "suite", "") or None, spec=str(spec.source),
                                 argv=sys.argv[1:], followers=followers)
    for follower in spec.followers:
        try:
            followers[follower.name] = follower_provenance(follower.id, follower.params)
            mode = getattr(follower, "safety", "none")
            if mode != "none":
                followers[follower.name].update(safety=safety_provenance(mode),
                                                follower_hash=with_safety(followers[follower.name]["follower_hash"],
                                                                          mode))
        except Exception as err:  # noqa: BLE001 - a follower that cannot load fails in its cells, not here
            followers[follower.name] = {"id": follower.id, "error": f"{type(err).__name__}: {err}"}
    history["runs"].append(entry)
    atomic_write_text(path, json.dumps(history, indent=1, default=str) + "\n")
    return entry


def read_provenance(out: Path) -> list[dict[str, Any]]:
    """The runs recorded in a sweep folder (empty for a folder written before provenance was recorded)."""
    path = Path(out) / "provenance.json"
    return json.loads(path.read_text())["runs"] if path.exists() else []

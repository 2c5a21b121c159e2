"""The layout holds: imports point one way (vehicle_model <- followers <- eval / onboard <- paper_figs <- ftl),
no cycle between followers' modules, each subpackage loads only its own heavy libraries, no module imports
another's private name, and importing the project leaves matplotlib's backend alone."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("vehicle_model", "followers", "eval", "onboard", "paper_figs", "ftl")
#: What each top-level package may import (besides itself); ``ftl`` sits above everything.
ALLOWED = {
    "vehicle_model": set(),
    "followers": {"vehicle_model"},
    "eval": {"vehicle_model", "followers"},
    "onboard": {"vehicle_model", "followers"},
    "paper_figs": {"vehicle_model", "followers", "eval"},
    "ftl": {"vehicle_model", "followers", "eval", "onboard", "paper_figs"},
}
#: The one onboard module that joins the runtime to evaluation code.
ONBOARD_ADAPTER = "onboard/eval_adapter.py"
HEAVY = ("torch", "h5py", "pyarrow", "dask", "casadi", "onnxruntime")


def loaded_after(imports: str, env: dict[str, str] | None = None) -> set[str]:
    code = f"import sys; {imports}; print(' '.join(m for m in {HEAVY!r} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT,
                         env=env)
    return set(out.stdout.split())


def project_imports(path: Path) -> set[str]:
    """Every project module ``path`` imports, at module level or inside a function."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
            [node.module] if isinstance(node, ast.ImportFrom) and node.module and node.level == 0 else []
        found |= {n for n in names if n.split(".")[0] in PACKAGES}
    return found


def module_files(package: str):
    yield from sorted((ROOT / package).rglob("*.py"))


def test_imports_point_one_way():
    wrong = []
    for package, allowed in ALLOWED.items():
        for path in module_files(package):
            extra = {"eval"} if str(path.relative_to(ROOT)) == ONBOARD_ADAPTER else set()
            wrong += [f"{path.relative_to(ROOT)} imports {name}" for name in project_imports(path)
                      if name.split(".")[0] not in allowed | extra | {package}]
    assert wrong == []


def test_the_layout_check_sees_a_wrong_import(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("def f():\n    from onboard.runtime import Runtime\n    import eval.sweep\n")
    assert project_imports(bad) == {"onboard.runtime", "eval.sweep"}


def followers_graph() -> dict[str, set[str]]:
    """Imports between ``followers``' modules and subpackages (``followers.dnn``, ``followers.mpc``, ...)."""
    def unit(name: str) -> str:
        return ".".join(name.split(".")[:2])
    graph: dict[str, set[str]] = {}
    for path in module_files("followers"):
        parts = path.relative_to(ROOT).with_suffix("").parts
        src = unit(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
        graph.setdefault(src, set()).update(unit(n) for n in project_imports(path)
                                            if n.startswith("followers.") and unit(n) != src)
    return graph


def cycle_in(graph: dict[str, set[str]]) -> list[str]:
    """One import cycle of ``graph`` (empty if none), by depth-first search."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str]:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        state[node] = 2
        stack.pop()
        return []
    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return []


def test_no_import_cycle_between_followers_modules():
    assert cycle_in(followers_graph()) == []
    assert cycle_in({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]


@pytest.mark.parametrize("imports, allowed", [
    ("import eval", set()),
    ("import eval.episode.scenarios, eval.episode.runner, eval.episode.metrics, eval.episode.artefacts", set()),
    ("import vehicle_model.schema, eval.figures, eval.tables", set()),
    ("import eval.sweep.spec, eval.sweep.execution, eval.sweep.report, eval.sweep.plots", {"pyarrow"}),
    ("import eval.learning.drive_log, eval.learning.protocols, eval.learning.recorder, eval.learning.show",
     {"h5py"}),
    ("import eval.learning.train, eval.learning.offline_eval", {"h5py", "torch"}),
    ("import ftl", set()),
    ("import onboard.runtime, onboard.link, onboard.sources, onboard.control, "
     "onboard.runlog, onboard.eval_adapter, onboard.simcar", set()),
])
def test_each_subpackage_imports_only_its_own_dependencies(imports, allowed):
    assert loaded_after(imports) <= allowed


def private_imports() -> list[str]:
    """``from project.module import _name`` anywhere in the project's packages."""
    found = []
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] in PACKAGES:
                    found += [f"{path.relative_to(ROOT)}: {node.module}.{a.name}" for a in node.names
                              if a.name.startswith("_") and a.name != "__version__"]
    return found


def test_no_module_imports_another_modules_private_name():
    assert private_imports() == []


def test_every_subpackage_says_its_job():
    for package in ("eval", "eval/episode", "eval/sweep", "eval/learning", "onboard", "ftl", "followers/ocp",
                    "followers/dnn", "followers/vision"):
        doc = ast.get_docstring(ast.parse((ROOT / package / "__init__.py").read_text()))
        assert doc and len(doc.splitlines()[0]) > 20, package


def test_importing_the_project_leaves_the_matplotlib_backend_alone():
    env = {**os.environ, "MPLBACKEND": "svg"}
    code = ("import matplotlib, eval.episode.plots, eval.sweep.plots, eval.learning.show, eval.learning.offline_eval; "
            "print(matplotlib.get_backend())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT, env=env)
    assert out.stdout.strip() == "svg"


def test_the_onboard_runtime_is_not_loaded_by_a_follower():
    code = ("import sys, followers, vehicle_model.world; followers.make('pursuit-kf-v1'); "
            "print(' '.join(m for m in ('onboard', 'zenoh', 'serial', 'mcap', 'foxglove') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.split() == []

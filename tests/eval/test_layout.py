"""The layout holds: each subpackage of eval/ imports only its own dependencies, no module imports
another's private name, and importing the project leaves matplotlib's backend alone."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("vehicle_model", "followers", "eval", "paper_figs")
HEAVY = ("torch", "h5py", "pyarrow", "dask", "casadi", "onnxruntime")


def loaded_after(imports: str, env: dict[str, str] | None = None) -> set[str]:
    code = f"import sys; {imports}; print(' '.join(m for m in {HEAVY!r} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT,
                         env=env)
    return set(out.stdout.split())


@pytest.mark.parametrize("imports, allowed", [
    ("import eval", set()),
    ("import eval.episode.scenarios, eval.episode.runner, eval.episode.metrics, eval.episode.artefacts", set()),
    ("import eval.schema, eval.figures, eval.tables", set()),
    ("import eval.sweep.spec, eval.sweep.execution, eval.sweep.report", {"pyarrow"}),
    ("import eval.data.drive_log, eval.data.record, eval.data.show", {"h5py"}),
    ("import eval.data.train, eval.data.offline_eval", {"h5py", "torch"}),
    ("import eval.cli", set()),
    ("import eval.onboard.runtime, eval.onboard.link, eval.onboard.sources, eval.onboard.control, "
     "eval.onboard.runlog, eval.onboard.results, eval.onboard.simcar", set()),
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
    for package in ("eval/episode", "eval/sweep", "eval/data", "eval/cli"):
        doc = ast.get_docstring(ast.parse((ROOT / package / "__init__.py").read_text()))
        assert doc and len(doc.splitlines()[0]) > 20, package


def test_importing_the_project_leaves_the_matplotlib_backend_alone():
    env = {**os.environ, "MPLBACKEND": "svg"}
    code = ("import matplotlib, eval.episode.plots, eval.sweep.plots, eval.data.show, eval.data.offline_eval; "
            "print(matplotlib.get_backend())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT, env=env)
    assert out.stdout.strip() == "svg"


def test_the_onboard_runtime_is_not_imported_below_it():
    code = ("import sys, followers, vehicle_model.world; followers.make('pursuit-kf-v1'); "
            "print(' '.join(m for m in ('eval.onboard', 'zenoh', 'serial', 'mcap', 'foxglove') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.split() == []
    for package in ("vehicle_model", "followers"):
        for path in (ROOT / package).rglob("*.py"):
            assert "eval.onboard" not in path.read_text(), path

"""Every results folder says which code, settings, libraries and machine made it; mixed rows are refused."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from eval.sweep import provenance
from eval.sweep.execution import read_results, run_sweep
from eval.sweep.provenance import check_mergeable, follower_provenance, import_closure, source_hash
from eval.sweep.spec import parse_spec
from ftl import main
from vehicle_model.errors import ConfigError

ROOT = Path(__file__).resolve().parents[3]


def _spec(label_params: dict, name: str = "prov") -> object:
    return parse_spec({"name": name, "followers": [{"id": "pid-gap-v1", "label": "pid", "params": label_params}],
                       "scenarios": ["stand-12"], "seeds": [0]}, "prov.yaml")


def test_a_sweep_folder_records_the_commit_libraries_machine_and_resolved_settings(tmp_path):
    run_sweep(_spec({"kp_rc_per_m": 31.0}), tmp_path)
    (run,) = json.loads((tmp_path / "provenance.json").read_text())["runs"]
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True).stdout
    assert run["git_commit"] == head.strip() and run["git_from"] == "git" and isinstance(run["git_dirty"], bool)
    assert run["libraries"]["numpy"] == np.__version__ and run["cpu_count"] == os.cpu_count()
    pid = run["followers"]["pid"]
    assert pid["settings"]["kp_rc_per_m"] == 31.0 and len(pid["source_sha256"]) == 64
    row = read_results(tmp_path).to_pylist()[0]
    assert row["follower_hash"] == pid["follower_hash"] and row["package_version"] == run["package_version"]
    run_sweep(_spec({"kp_rc_per_m": 31.0}), tmp_path)  # a resumed run is a second entry
    assert len(json.loads((tmp_path / "provenance.json").read_text())["runs"]) == 2
    assert main(["report", str(tmp_path)]) == 0
    assert f"commit {head.strip()}" in (tmp_path / "report" / "report.md").read_text()


def test_the_import_closure_follows_the_import_statements():
    names = {str(p.relative_to(ROOT)) for p in import_closure("followers.pid_gap")}
    assert {"followers/pid_gap.py", "followers/classical.py", "followers/__init__.py", "vehicle_model/world.py",
            "vehicle_model/__init__.py"} <= names
    assert "followers/mpc.py" not in names and not any(n.startswith("eval/") for n in names)
    dnn = {str(p.relative_to(ROOT)) for p in import_closure("followers.dnn.follower")}
    assert "followers/dnn/__init__.py" in dnn and "followers/netfiles.py" in dnn


def test_the_source_hash_changes_with_a_module_it_imports_or_a_weight_file(tmp_path, monkeypatch):
    for package in ("followers", "vehicle_model"):
        shutil.copytree(ROOT / package, tmp_path / package, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(provenance, "ROOT", tmp_path)

    def fresh(module: str) -> str:
        provenance.import_closure.cache_clear()
        provenance.source_hash.cache_clear()
        return source_hash(module)[0]

    before = fresh("followers.pid_gap")
    (tmp_path / "vehicle_model" / "dynamics.py").write_text((tmp_path / "vehicle_model" / "dynamics.py")
                                                           .read_text() + "\n# edited\n")
    assert fresh("followers.pid_gap") != before
    (tmp_path / "followers" / "mpc.py").write_text("# not imported by pid_gap\n")
    edited = fresh("followers.pid_gap")
    assert edited == fresh("followers.pid_gap")
    dnn = fresh("followers.dnn.follower")
    weight = next((tmp_path / "followers" / "dnn" / "weights").glob("*.pt"))
    weight.write_bytes(weight.read_bytes() + b"\0")
    assert fresh("followers.dnn.follower") != dnn
    provenance.import_closure.cache_clear()
    provenance.source_hash.cache_clear()


def test_other_settings_give_another_follower_hash():
    assert follower_provenance("pid-gap-v1", {})["follower_hash"] != \
        follower_provenance("pid-gap-v1", {"kp_rc_per_m": 31.0})["follower_hash"]
    assert follower_provenance("pid-gap-v1", {})["follower_hash"] == follower_provenance("pid-gap-v1", {})[
        "follower_hash"]


def test_rows_of_one_label_from_other_code_or_settings_are_refused_unless_asked(tmp_path, capsys):
    run_sweep(_spec({"kp_rc_per_m": 31.0}), tmp_path)
    run_sweep(_spec({"kp_rc_per_m": 20.0}), tmp_path)
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "the rows of pid were made by different follower source or settings" in err and "--allow-mixed" in err
    assert not (tmp_path / "report").exists()
    assert main(["report", str(tmp_path), "--allow-mixed"]) == 0
    rows = [{"label": "x", "package_version": v, "follower_hash": "h"} for v in ("0.2.0", "0.3.0")]
    with pytest.raises(ConfigError, match="different package versions 0.2.0, 0.3.0"):
        check_mergeable(rows)
    check_mergeable(rows[:1] * 3)

"""Equal-budget tuning of a follower's declared tunables with Optuna (``ftl tune``).

Every follower gets the same budget (:class:`TuneBudget`): ``trials`` trials,
each scoring one setting on the same ``episodes`` episodes of the tune
suite's ``train`` split (a seeded draw of walks, both of their seeds; the
same draw for every follower), pruned on partial results by Optuna's median
pruner; then the ``top`` best trials and the defaults are re-scored on the
``val`` split and the best of them on ``val`` is the tuned setting (so a
tuned setting never claims to beat the defaults on walks it was chosen on
alone).  The held-out test suites are refused (:func:`eval.episode.suites.refuse_held_out`).

The score of a setting (:func:`score`) is its success rate less 0.1 per
metre of mean RMS gap error (an episode without one counts 2 m) and 0.5 per
collision per episode: success decides, gap error breaks ties.

Everything lives in the output folder and survives ``kill -9``: ``tune.json``
(what was asked; another follower, suite or budget is refused), the study's
Optuna journal (``study.log``), one sweep folder per setting
(``trials/<hash>/``, resumed cell by cell), and at the end ``tuned.yaml``
(the parameters, in the form sweep ``params`` take), ``history.csv`` and
``history.png`` (the optimisation history) and ``importances.csv`` (fANOVA
parameter importances).  A trial cut short by a kill is marked failed and
its setting is run again (its finished episodes are kept), so the budget
counts finished trials only.  The MPC ids are tuned in their
iteration-capped mode (``problem.timing: iterations``), so no wall-clock
deadline decides a score.
"""

from __future__ import annotations

import concurrent.futures
import csv
import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np
import yaml

from eval.episode.suites import HeldOutError, get_suite, refuse_held_out, suite_scenarios
from eval.sweep.execution import read_results, run_sweep, worker_pool
from eval.sweep.spec import FollowerEntry, SweepSpec
from eval.sweep.stats import succeeded
from vehicle_model.atomic import atomic_write_text
from vehicle_model.errors import ConfigError
from vehicle_model.extras import optional_imports

#: Parameters every MPC id is tuned and benchmarked with: the iteration cap decides, not wall time.
BENCHMARK_MODE: dict[str, dict[str, Any]] = {"mpc": {"problem": {"timing": "iterations"}}}
GAP_PENALTY_PER_M = 0.1
MISSING_GAP_M = 2.0
COLLISION_PENALTY = 0.5


@dataclass(frozen=True)
class TuneBudget:
    """What every follower gets: trials, train episodes per trial, re-scored trials, pruning chunks, val walks.

    ``val_walks = 0`` re-scores on every walk of the val split (the default; fewer only to try the tool out).
    """

    trials: int = 24
    episodes: int = 16
    top: int = 3
    chunks: int = 4
    seed: int = 0
    val_walks: int = 0

    def __post_init__(self) -> None:
        if self.val_walks < 0:
            raise ConfigError(f"--val-walks must be >= 0 (0: every walk of val), got {self.val_walks}")
        for name in ("trials", "episodes", "top", "chunks"):
            if getattr(self, name) < 1:
                raise ConfigError(f"--{name} must be >= 1, got {getattr(self, name)}")
        if self.episodes % 2:
            raise ConfigError(f"--episodes must be even (each walk runs both of its seeds), got {self.episodes}")


def benchmark_params(follower_id: str) -> dict[str, Any]:
    """The parameters a follower runs with in tuning and benchmarks (the MPCs' iteration-capped mode)."""
    return next((dict(v) for prefix, v in BENCHMARK_MODE.items() if follower_id.startswith(prefix)), {})


def score(rows: list[dict[str, Any]]) -> float:
    """Success rate - 0.1 x mean RMS gap error (m; missing: 2 m) - 0.5 x collisions per episode.

    A failed cell (the follower raised) counts as an unsuccessful episode with no gap error.
    """
    if not rows:
        return -math.inf
    ok = [r["status"] == "ok" for r in rows]
    gaps = [r["distance_error_rms_m"] if good and math.isfinite(r["distance_error_rms_m"]) else MISSING_GAP_M
            for r, good in zip(rows, ok)]
    return float(np.mean([succeeded(r) for r in rows])
                 - GAP_PENALTY_PER_M * np.mean(gaps)
                 - COLLISION_PENALTY * np.mean([r["collisions"] if good else 0.0 for r, good in zip(rows, ok)]))


class Tuner:
    """One follower's tuning run in a folder (resumable).

    Parameters
    ----------
    follower_id
        A registered follower with tunables.
    suite
        A tune suite id with ``train`` and ``val`` splits (``tune-v1``).
    out
        The output folder.
    budget
        The budget.
    workers, scheduler
        Where each setting's episodes run (local processes or a Dask scheduler), as in a sweep.
    """

    def __init__(self, follower_id: str, suite: str, out: str | Path, budget: TuneBudget = TuneBudget(), *,
                 workers: int = 1, scheduler: str | None = None) -> None:
        import followers
        from followers.tunables import tunables
        from vehicle_model.sensors import Sensor

        with optional_imports("ftl tune"):
            import optuna  # noqa: F401 - fail here, before anything is written, without the tune extra

        self.follower_id, self.out, self.budget = follower_id, Path(out), budget
        self.workers, self.scheduler = workers, scheduler
        cls = followers.spec(follower_id).load()
        if Sensor.PRIVILEGED_TRUTH in frozenset(getattr(cls, "sensors", ())):
            raise ConfigError(f"{follower_id} reads the true state (a privileged expert): experts are not tuned")
        self.tunables = tunables(getattr(cls, "settings_type", object))
        if not self.tunables:
            raise ConfigError(f"{follower_id} declares no tunables (TUNABLES beside its settings)")
        self.suite, splits = get_suite(suite)
        self._refuse_held_out()
        if "/" in suite or set(splits) != {"train", "val"}:
            raise ConfigError(f"ftl tune needs a tune suite with train and val splits (e.g. tune-v1), got {suite!r}")
        self.train_texts, self.train_seeds = suite_scenarios(f"{self.suite.id}/train")
        self.val_texts, self.val_seeds = suite_scenarios(f"{self.suite.id}/val")
        refuse_held_out("ftl tune", seeds=[*self.train_seeds, *self.val_seeds])
        walks = len(self.train_texts)
        if budget.episodes // len(self.train_seeds) > walks:
            raise ConfigError(f"--episodes {budget.episodes} is more than {self.suite.id}/train holds "
                              f"({walks * len(self.train_seeds)})")
        order = np.random.default_rng(budget.seed).permutation(walks)
        names = list(self.train_texts)
        self.trial_walks = [names[i] for i in order[:budget.episodes // len(self.train_seeds)]]
        self.fixed = benchmark_params(follower_id)
        self._pool: concurrent.futures.Executor | None = None

    def _refuse_held_out(self) -> None:
        if self.suite.kind != "tune":
            raise HeldOutError(f"ftl tune tunes, and {self.suite.id} is a held-out {self.suite.kind} suite: "
                               f"held-out walks are for reporting only")

    # -- the folder ------------------------------------------------------
    def config(self) -> dict[str, Any]:
        """What this run was asked: refused in a folder made with anything else."""
        return {"follower": self.follower_id, "suite": self.suite.id, **dataclasses.asdict(self.budget),
                "tunables": {k: dataclasses.asdict(v) for k, v in self.tunables.items()}}

    def start(self) -> None:
        """Create the folder, or check that it holds this follower, suite and budget."""
        path = self.out / "tune.json"
        mine = self.config()
        if path.exists():
            saved = json.loads(path.read_text())
            changed = sorted(k for k in mine if saved.get(k) != mine[k])
            if changed:
                was = ", ".join(f"{k}={saved.get(k)!r}" if k != "tunables" else "other search ranges"
                                for k in changed)
                raise ConfigError(f"{self.out} holds a tuning run with another {', '.join(changed)} ({was}): "
                                  f"choose another output folder")
        else:
            self.out.mkdir(parents=True, exist_ok=True)
            atomic_write_text(path, json.dumps(mine, indent=2) + "\n")

    def study(self):
        """The Optuna study, from its journal in the folder (created on first use)."""
        with optional_imports(__name__):
            import optuna
            from optuna.storages import JournalStorage
            from optuna.storages.journal import JournalFileBackend

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        storage = JournalStorage(JournalFileBackend(str(self.out / "study.log")))
        pruner = optuna.pruners.MedianPruner(n_startup_trials=4, n_warmup_steps=0)
        return optuna.create_study(study_name=f"{self.follower_id}-{self.suite.id}", storage=storage,
                                   direction="maximize", load_if_exists=True, pruner=pruner,
                                   sampler=optuna.samplers.TPESampler(seed=self.budget.seed))

    # -- scoring ---------------------------------------------------------
    def params_of(self, values: dict[str, Any]) -> dict[str, Any]:
        """Sweep parameters of a trial's values (dotted names), with the benchmark mode on top."""
        from followers.registry import merged_params
        from followers.tunables import nested_params

        return merged_params(nested_params(values), self.fixed)

    def setting_folder(self, params: dict[str, Any], split: str) -> Path:
        """The sweep folder of one setting on one split (named by a hash of the parameters)."""
        key = hashlib.sha256(json.dumps(params, sort_keys=True).encode()).hexdigest()[:12]
        return self.out / split / key

    def run_setting(self, params: dict[str, Any], split: str, walks: list[str],
                    on_cell: Callable | None = None) -> list[dict[str, Any]]:
        """Run (or resume) one setting on some walks of a split; returns their result rows."""
        texts = self.train_texts if split == "train" else self.val_texts
        seeds = self.train_seeds if split == "train" else self.val_seeds
        spec = SweepSpec(f"tune-{self.follower_id}", "", (FollowerEntry(self.follower_id, params, "setting"),),
                         tuple(walks), seeds, {}, f"ftl tune {self.follower_id}", f"{self.suite.id}/{split}",
                         {w: texts[w] for w in walks})
        folder = self.setting_folder(params, split)
        run_sweep(spec, folder, workers=self.workers, scheduler=self.scheduler, on_cell=on_cell, pool=self._pool)
        wanted = {(w, s) for w in walks for s in seeds}
        return [r for r in read_results(folder).to_pylist() if (r["scenario"], r["seed"]) in wanted]

    def objective(self, trial, on_cell: Callable | None = None) -> float:
        """Suggest values, score them chunk by chunk on the train walks, prune a poor trial early."""
        import optuna

        values = {}
        for name, t in self.tunables.items():
            if t.integer:
                values[name] = trial.suggest_int(name, int(t.low), int(t.high), log=t.log)
            else:
                values[name] = trial.suggest_float(name, t.low, t.high, log=t.log)
        params = self.params_of(values)
        per = max(1, math.ceil(len(self.trial_walks) / self.budget.chunks))
        rows: list[dict[str, Any]] = []
        for step, start in enumerate(range(0, len(self.trial_walks), per)):
            rows += self.run_setting(params, "train", self.trial_walks[start:start + per], on_cell)
            trial.report(score(rows), step)
            if start + per < len(self.trial_walks) and trial.should_prune():
                raise optuna.TrialPruned()
        return score(rows)

    def run(self, on_trial: Callable[[int, int], None] | None = None,
            on_cell: Callable | None = None) -> dict[str, Any]:
        """Every trial not yet finished, then the re-scoring on val and the outputs; returns tuned.yaml's content."""
        self.start()
        if self.workers > 1 and not self.scheduler:
            with worker_pool(self.workers) as self._pool:  # started once for every trial
                try:
                    return self._run(on_trial, on_cell)
                finally:
                    self._pool = None
        return self._run(on_trial, on_cell)

    def _run(self, on_trial: Callable[[int, int], None] | None, on_cell: Callable | None) -> dict[str, Any]:
        import optuna
        from optuna.trial import TrialState

        study = self.study()
        for stale in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
            study.tell(stale.number, state=TrialState.FAIL)  # cut short by a kill: run its setting again
            study.enqueue_trial(stale.params, skip_if_exists=False)
        done = lambda: len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.PRUNED)))  # noqa: E731
        while done() < self.budget.trials:
            if len(study.get_trials(deepcopy=False, states=(TrialState.FAIL,))) > 2 * self.budget.trials:
                raise ConfigError(f"more than {2 * self.budget.trials} trials of {self.follower_id} failed: "
                                  f"see the errors in {self.out / 'train'}")
            study.optimize(lambda t: self.objective(t, on_cell), n_trials=1, catch=(ConfigError,))
            if on_trial:
                on_trial(done(), self.budget.trials)
        complete = sorted(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)),
                          key=lambda t: -t.value)
        candidates = [("default", self.params_of({}), None)] + [
            (f"trial {t.number}", self.params_of(t.params), t) for t in complete[:self.budget.top]]
        val_walks = list(self.val_texts)[:self.budget.val_walks or None]
        rescored = []
        for name, params, trial in candidates:
            rows = self.run_setting(params, "val", val_walks, on_cell)
            rescored.append({"setting": name, "params": params, "train_score": trial.value if trial else None,
                             "val_score": score(rows), "val_episodes": len(rows),
                             "val_success": float(np.mean([succeeded(r) for r in rows])) if rows else math.nan})
        best = max(rescored, key=lambda r: r["val_score"])
        result = {"follower": self.follower_id, "suite": self.suite.id, "budget": dataclasses.asdict(self.budget),
                  "chosen": best["setting"], "params": best["params"], "val_score": best["val_score"],
                  "default_val_score": rescored[0]["val_score"], "rescored": rescored}
        self._write_outputs(study, result, optuna)
        return result

    def _write_outputs(self, study, result: dict[str, Any], optuna) -> None:
        from optuna.trial import TrialState

        from eval.figures import save_figure, subplots

        plain = json.loads(json.dumps(result))  # no shared objects, so no YAML anchors
        atomic_write_text(self.out / "tuned.yaml", yaml.safe_dump(plain, sort_keys=False))
        trials = [t for t in study.get_trials(deepcopy=False) if t.state in (TrialState.COMPLETE, TrialState.PRUNED)]
        with (self.out / "history.csv").open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["trial", "state", "score", *self.tunables])
            for t in trials:
                value = t.value if t.value is not None else (max(t.intermediate_values.values())
                                                             if t.intermediate_values else math.nan)
                writer.writerow([t.number, t.state.name.lower(), value, *(t.params.get(k) for k in self.tunables)])
        fig, ax = subplots(figsize=(6, 3.5))
        xs = [t.number for t in trials if t.state == TrialState.COMPLETE]
        ys = [t.value for t in trials if t.state == TrialState.COMPLETE]
        ax.plot(xs, ys, "o", label="trial score (train)")
        ax.plot(xs, np.maximum.accumulate(ys) if ys else [], "-", label="best so far")
        ax.axhline(result["default_val_score"], color="grey", ls="--", label="defaults (val)")
        ax.set_xlabel("trial")
        ax.set_ylabel("score")
        ax.set_title(f"{self.follower_id} on {self.suite.id}")
        ax.legend(fontsize=8)
        save_figure(fig, self.out / "history.png")
        rows = [["parameter", "importance"]]
        try:
            importances = optuna.importance.get_param_importances(study)
            rows += [[k, f"{v:.4f}"] for k, v in importances.items()]
        except (RuntimeError, ValueError) as err:
            rows += [["(not computed)", str(err)]]
        with (self.out / "importances.csv").open("w", newline="") as f:
            csv.writer(f).writerows(rows)

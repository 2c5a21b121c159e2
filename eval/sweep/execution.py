"""Running a sweep: every cell one episode, on local worker processes or on a Dask cluster.

Results live in ``OUT/results/``, a Parquet dataset of one file per finished
cell (``<cell_id>.parquet``, written to a temporary name and renamed), and
each episode's trajectory in ``OUT/trajectories/<cell_id>.npz``.  Killing a
sweep at any moment loses at most the cells in flight; re-running the same
command skips every cell that finished and runs the rest (a failed cell is
run again).  Read the table with ``pyarrow.parquet.read_table("OUT/results")``
or :func:`read_results`.

A cell is a pure function of its description (:func:`run_cell`), so local
workers and Dask workers give the same metrics for the same spec (the
compute-time metrics measure the machine and differ run to run; see
:data:`TIMING_METRICS`).  Cells of a follower with batched inference (the
DNN hierarchy) run ``batch_cells`` at a time in one process, stepped
together (:func:`run_cells`); their networks' batched arithmetic rounds
differently from a lone episode's (~1e-6 RC), which a closed loop can
amplify, so such a cell's metrics are those of its batch (batches are
formed from the whole spec: same spec, same batches, whether a sweep runs
uninterrupted, resumes or runs on another number of workers; a resumed
batch re-runs its finished cells and keeps their stored rows).  Every worker process gets its
share of the cores for numba, torch and BLAS (:mod:`vehicle_model.threads`).
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import json
import multiprocessing
import socket
import tempfile
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from eval.episode.metrics import METRICS
from eval.sweep.provenance import follower_provenance, record_run, run_provenance, with_safety
from eval.sweep.spec import SweepSpec
from followers.contract import is_batched
from vehicle_model.atomic import atomic_path, atomic_write_bytes, atomic_write_text
from vehicle_model.errors import ConfigError, SchedulerError
from vehicle_model.extras import optional_imports
from vehicle_model.threads import limit_threads, share_of_cores

RESULTS_DIR, TRAJECTORIES_DIR, SPEC_FILE = "results", "trajectories", "sweep.json"
#: The file :func:`pack_results` folds a folder's results into; it sorts before every ``<cell_id>.parquet``
PACKED_RESULTS = "0-packed.parquet"
TIMING_METRICS = frozenset({"compute_ms_p50", "compute_ms_p99", "deadline_misses"})
_FIXED = [("cell_id", pa.string()), ("sweep", pa.string()), ("follower", pa.string()),
          ("follower_version", pa.int32()), ("label", pa.string()), ("params", pa.string()),
          ("scenario", pa.string()), ("scenario_source", pa.string()), ("seed", pa.int64()),
          ("config_hash", pa.string()), ("status", pa.string()), ("error", pa.string()),
          ("wall_s", pa.float64()), ("host", pa.string()), ("deterministic", pa.bool_()),
          ("package_version", pa.string()), ("follower_hash", pa.string()), ("safety", pa.string())]


def schema(condition_names: list[str]) -> pa.Schema:
    """Columns of the results table: the cell, ``cond_<name>`` per condition, every metric."""
    return pa.schema(_FIXED + [(f"cond_{n}", pa.float64()) for n in sorted(condition_names)]
                     + [(m, pa.float64()) for m in METRICS])


def cell_scenario(cell: dict[str, Any]):
    """The cell's scenario with its conditions applied."""
    from eval.episode.scenarios import get_scenario, load_scenario_text

    if cell["scenario_text"] is not None:
        scenario = load_scenario_text(cell["scenario_text"], Path(cell["scenario"]).name)
        scenario = dataclasses.replace(scenario, source=cell["scenario"])
    else:
        scenario = get_scenario(cell["scenario"])
    c = cell["conditions"]
    sensors = dict(scenario.sensor_overrides)
    for name, field in (("detector_noise_scale", "noise_scale"), ("dropout_rate", "dropout_prob"),
                        ("haze_per_m", "haze_extinction_per_m")):
        if name in c:
            sensors[field] = c[name]
    return dataclasses.replace(scenario, sensor_overrides=sensors,
                               speed_scale=scenario.speed_scale * c.get("pedestrian_speed_scale", 1.0))


def run_cell(cell: dict[str, Any]) -> tuple[dict[str, Any], bytes | None]:
    """Run one cell; returns its result row and its trajectory file's bytes.

    Any exception inside the episode is caught and recorded in the row
    (``status = "failed"``, ``error``), so one bad cell never stops a sweep.
    """
    from eval.episode.runner import run_episode

    started = time.perf_counter()
    row = _cell_row(cell)
    blob = None
    try:
        follower = _cell_follower(cell)
        row["deterministic"] = claims_determinism(follower)
        scenario = cell_scenario(cell)
        row["scenario"] = scenario.id if cell["scenario_text"] is None else cell["scenario"]
        blob = _finish_row(row, run_episode(follower, scenario, cell["seed"], safety=cell.get("safety", "none")))
    except Exception as err:  # noqa: BLE001 - a failing cell is data, not a crash
        row.update(status="failed", error=f"{type(err).__name__}: {err}")
    row["wall_s"] = time.perf_counter() - started
    return row, blob


def run_cells(cells: list[dict[str, Any]], threads: int | None = None) -> list[tuple[dict[str, Any], bytes | None]]:
    """Run cells of one follower configuration stepped together (:func:`eval.episode.batch.run_batch`).

    A single cell, or any failure of the batch, falls back to :func:`run_cell`
    for each cell, so a bad cell is still recorded as failed on its own.
    ``wall_s`` is the batch's wall time shared among its cells.
    """
    from eval.episode.batch import run_batch

    if threads is not None:
        limit_threads(threads)
    if len(cells) == 1:
        return [run_cell(cells[0])]
    started = time.perf_counter()
    try:
        scenarios = [cell_scenario(cell) for cell in cells]
        trajectories = run_batch(lambda: _cell_follower(cells[0]), [(s, c["seed"]) for s, c in zip(scenarios, cells)],
                                 batch_size=len(cells), safety=cells[0].get("safety", "none"))
    except Exception:  # noqa: BLE001 - let each cell fail (or pass) on its own
        return [run_cell(cell) for cell in cells]
    out: list[tuple[dict[str, Any], bytes | None]] = []
    import followers

    deterministic = claims_determinism(followers.spec(cells[0]["follower"]).load())
    for cell, scenario, trajectory in zip(cells, scenarios, trajectories):
        row = _cell_row(cell)
        row["deterministic"] = deterministic
        row["scenario"] = scenario.id if cell["scenario_text"] is None else cell["scenario"]
        blob = _finish_row(row, trajectory)
        row["wall_s"] = (time.perf_counter() - started) / len(cells)
        out.append((row, blob))
    return out


def claims_determinism(follower: Any) -> bool:
    """Whether a follower (or its class) claims the same commands for the same inputs on any machine load."""
    value = getattr(follower, "deterministic", True)
    return value if isinstance(value, bool) else True


def _effective_params(cell: dict[str, Any]) -> dict[str, Any]:
    """The cell's parameter overrides with its conditions that are follower settings applied."""
    params = dict(cell["params"])
    if "target_gap_m" in cell["conditions"]:
        params["target_gap_m"] = cell["conditions"]["target_gap_m"]
    return params


def _cell_follower(cell: dict[str, Any]):
    import followers

    return followers.make(cell["follower"], **_effective_params(cell))


def _finish_row(row: dict[str, Any], trajectory) -> bytes:
    """Put the trajectory's metrics into ``row``; return the trajectory file's bytes."""
    from eval.episode.metrics import compute_metrics

    row.update({k: float(v) for k, v in compute_metrics(trajectory).items()})
    with tempfile.TemporaryDirectory() as tmp:
        return trajectory.save(Path(tmp) / "t.npz").read_bytes()


def batch_tasks(cells: list[dict[str, Any]], batch_cells: int) -> list[list[dict[str, Any]]]:
    """Cells grouped into tasks, each run by :func:`run_cells`.

    Cells of a follower with a batched ``act_batch`` (the DNN) and the same
    parameters and conditions go ``batch_cells`` at a time; every other cell alone.
    """
    import followers

    groups: dict[str, list[dict[str, Any]]] = {}
    tasks = []
    for cell in cells:
        try:
            batchable = batch_cells > 1 and is_batched(followers.spec(cell["follower"]).load())
        except Exception:  # noqa: BLE001 - run_cell records the error
            batchable = False
        if batchable:
            key = json.dumps([cell["follower"], cell["params"], cell["conditions"], cell.get("safety", "none")],
                             sort_keys=True)
            groups.setdefault(key, []).append(cell)
        else:
            tasks.append([cell])
    for group in groups.values():
        tasks += [group[i:i + batch_cells] for i in range(0, len(group), batch_cells)]
    return tasks


def _cell_row(cell: dict[str, Any]) -> dict[str, Any]:
    """The columns of a result row that describe the cell (status ``ok`` until told otherwise)."""
    safety = cell.get("safety", "none")
    try:
        follower_hash = follower_provenance(cell["follower"], _effective_params(cell))["follower_hash"]
        if safety != "none":  # the filter's mode and source join the merge key
            follower_hash = with_safety(follower_hash, safety)
    except Exception:  # noqa: BLE001 - a follower that cannot load is recorded as a failed cell
        follower_hash = None
    return {
        "package_version": run_provenance()["package_version"], "follower_hash": follower_hash,
        "cell_id": cell["cell_id"], "sweep": cell.get("sweep", ""), "follower": cell["follower"],
        "follower_version": int(cell["follower"].rsplit("-v", 1)[1]), "label": cell["label"],
        "params": json.dumps(cell["params"], sort_keys=True), "scenario": cell["scenario"],
        "scenario_source": cell.get("scenario_source", "file" if cell["scenario_text"] is not None else "built-in"),
        "seed": cell["seed"], "safety": safety,
        "config_hash": cell["cell_id"], "status": "ok", "error": "", "host": socket.gethostname(),
        **{f"cond_{k}": float(v) for k, v in cell["conditions"].items()},
    }


class ResultsStore:
    """The output folder of a sweep: one Parquet part per finished cell, plus trajectories."""

    def __init__(self, out: str | Path, spec: SweepSpec) -> None:
        self.out = Path(out)
        self.conditions = sorted(spec.conditions)
        self.schema = schema(self.conditions)
        (self.out / RESULTS_DIR).mkdir(parents=True, exist_ok=True)
        (self.out / TRAJECTORIES_DIR).mkdir(exist_ok=True)
        meta = self.out / SPEC_FILE
        mine = {"name": spec.name, "conditions": self.conditions, "source": spec.source}
        if meta.exists():
            saved = json.loads(meta.read_text())
            if saved.get("conditions") != self.conditions:
                raise ConfigError(f"{self.out} holds a sweep over conditions {saved.get('conditions')}, not "
                                  f"{self.conditions}: choose another output folder")
        else:
            atomic_write_text(meta, json.dumps(mine, indent=2) + "\n")

    def finished(self) -> dict[str, str]:
        """Cell id -> status of every cell with a results part."""
        table = read_results(self.out, columns=["cell_id", "status"])
        return dict(zip(table.column("cell_id").to_pylist(), table.column("status").to_pylist()))

    def write(self, row: dict[str, Any], trajectory: bytes | None) -> None:
        """Store one finished cell: trajectory first, then its row (each written atomically)."""
        cell = row["cell_id"]
        if trajectory is not None:
            atomic_write_bytes(self.out / TRAJECTORIES_DIR / f"{cell}.npz", trajectory)
        full = {name: row.get(name, np.nan if pa.types.is_floating(t) else None)
                for name, t in zip(self.schema.names, self.schema.types)}
        table = pa.Table.from_pylist([full], schema=self.schema)
        with atomic_path(self.out / RESULTS_DIR / f"{cell}.parquet") as tmp:
            pq.write_table(table, tmp)


#: Metrics added after results were first written, and their value in every row written before (a number,
#: or the column it equals there): those rows come from scenes with the leader alone and occlusion off, where
#: nobody else can be hit or followed, nothing hides the leader and the nearest person is the leader, and from
#: episodes without a safety filter, which never intervened.
ADDED_METRICS: dict[str, float | str] = {"collisions_others": 0.0, "identity_switches": 0.0, "wrong_person_s": 0.0,
                                         "leader_occluded_s": 0.0, "min_distance_anyone_m": "min_distance_m",
                                         "safety_interventions": 0.0, "safety_brakes": 0.0}
#: Text columns added after results were first written, and their value in every row written before.
ADDED_COLUMNS: dict[str, str] = {"safety": "none"}


def _read_part(path: Path, columns: list[str] | None) -> pa.Table:
    """One results file, a metric it predates filled with its :data:`ADDED_METRICS` value (failed cells: NaN)."""
    part = pq.ParquetFile(path)  # one open for the schema and the rows
    names = part.schema_arrow.names
    wanted = None if columns is None else [c for c in columns if c in names]
    sources = [v for k, v in ADDED_METRICS.items() if isinstance(v, str) and k not in names
               and (columns is None or k in columns)]
    table = part.read(columns=None if wanted is None else sorted(set(wanted) | set(sources), key=names.index))
    ok = pc.equal(table["status"], "ok").to_pylist() if "status" in table.column_names else None
    for name, value in ADDED_METRICS.items():
        if name in names or (columns is not None and name not in columns):
            continue
        if isinstance(value, str):
            filled = table[value].to_pylist()
        else:
            filled = [value] * len(table) if ok is None else [value if v else np.nan for v in ok]
        table = table.append_column(name, pa.array(filled, pa.float64()))
    for name, text in ADDED_COLUMNS.items():
        if name not in names and (columns is None or name in columns):
            table = table.append_column(name, pa.array([text] * len(table), pa.string()))
    if columns is not None:
        table = table.select([c for c in columns if c in table.column_names])
    return table


def read_results(out: str | Path, columns: list[str] | None = None) -> pa.Table:
    """Every finished cell of the sweep in ``out`` as one table (empty if none), one row per cell.

    Files written before a metric of :data:`ADDED_METRICS` existed read with its value there.  A cell
    with rows in two files (run again after :func:`pack_results` folded in its failed row, or a pack
    killed before it removed the parts it folded in) reads as its row in the later file: the packed
    file sorts first.
    """
    parts = sorted((Path(out) / RESULTS_DIR).glob("*.parquet"))
    if not parts:
        return pa.table({name: pa.array([], pa.string()) for name in (columns or ["cell_id", "status"])})
    wanted = None if columns is None or "cell_id" in columns else [*columns, "cell_id"]
    table = pa.concat_tables([_read_part(p, wanted or columns) for p in parts], promote_options="default")
    ids = table.column("cell_id").to_pylist()
    last = {cell: i for i, cell in enumerate(ids)}
    if len(last) < len(ids):
        table = table.take(sorted(last.values()))
    return table.drop_columns(["cell_id"]) if wanted else table


def pack_results(out: str | Path) -> int:
    """Fold every results file of the sweep in ``out`` into one (:data:`PACKED_RESULTS`); returns its rows.

    The folder stays a resumable sweep (a packed cell counts as finished, a failed one runs again and its
    new file wins), and one file is what a results folder kept in git needs: a leaderboard's rows committed
    beside it, to regenerate it and to resume its compute on another machine.  The trajectories are not
    touched.  Killed at any moment, nothing is lost: the packed file is written atomically before the
    files it holds are removed.
    """
    folder = Path(out) / RESULTS_DIR
    parts = sorted(folder.glob("*.parquet"))
    if not parts:  # nothing finished yet: no file to write
        return 0
    table = read_results(out)
    if [p.name for p in parts] != [PACKED_RESULTS]:
        with atomic_path(folder / PACKED_RESULTS) as tmp:
            pq.write_table(table, tmp)
        for part in parts:
            if part.name != PACKED_RESULTS:
                part.unlink()
    return len(table)


@dataclasses.dataclass
class SweepProgress:
    """Counts reported to the progress callback."""

    total: int
    skipped: int
    done: int = 0
    failed: int = 0


def run_sweep(spec: SweepSpec, out: str | Path, *, workers: int = 1, scheduler: str | None = None,
              on_cell: Callable[[dict[str, Any], SweepProgress], None] | None = None,
              on_start: Callable[[SweepProgress], None] | None = None,
              connect_timeout_s: float = 20.0, batch_cells: int = 12,
              pool: concurrent.futures.Executor | None = None) -> SweepProgress:
    """Run every cell of ``spec`` not yet finished in ``out``.

    Parameters
    ----------
    spec
        The sweep.
    out
        Output folder (created; an earlier run's results are kept and skipped).
    workers
        Local worker processes (ignored with ``scheduler``).
    scheduler
        Address of a running Dask scheduler (``tcp://host:8786``): the cells
        run on its workers through ``dask.distributed.Client``.
    on_cell
        Called after every finished cell with its row and the counts so far.
    on_start
        Called once with the counts before the first cell runs.
    connect_timeout_s
        How long to try reaching ``scheduler``, s.
    batch_cells
        Cells of a camera follower with batched inference (the DNN) run this
        many at a time in one process (:func:`run_cells`); 1: one at a time.
    pool
        A running pool of worker processes (:func:`worker_pool`) to use
        instead of starting ``workers`` new ones (many small sweeps in a row,
        such as tuning trials, then pay the workers' start-up once).
    """
    if workers < 1:
        raise ConfigError(f"workers must be >= 1, got {workers}")
    store = ResultsStore(out, spec)
    record_run(Path(out), spec)
    finished = store.finished()
    cells = [dict(c, sweep=spec.name) for c in spec.cells()]
    todo = [c for c in cells if finished.get(c["cell_id"]) != "ok"]
    waiting = {c["cell_id"] for c in todo}
    progress = SweepProgress(total=len(todo), skipped=len(cells) - len(todo))
    if on_start:
        on_start(progress)

    def record(row: dict[str, Any], blob: bytes | None) -> None:
        if row["cell_id"] not in waiting:  # a finished neighbour of a resumed batch keeps its stored row
            return
        store.write(row, blob)
        progress.done += 1
        progress.failed += row["status"] != "ok"
        if on_cell:
            on_cell(row, progress)

    if not todo:
        return progress
    # batches are formed from the whole spec, never from what is left to run, so a resumed sweep (or
    # another worker count) steps every cell beside the same neighbours as an uninterrupted one
    tasks = [task for task in batch_tasks(cells, batch_cells) if any(c["cell_id"] in waiting for c in task)]
    if scheduler:
        _run_on_dask(tasks, scheduler, record, connect_timeout_s)
    elif pool is not None:
        _run_on_pool(pool, tasks, record)
    elif workers == 1:
        for task in tasks:
            for result in run_cells(task, share_of_cores(1)):
                record(*result)
    else:
        with worker_pool(workers) as own:
            _run_on_pool(own, tasks, record)
    return progress


def worker_pool(workers: int) -> concurrent.futures.ProcessPoolExecutor:
    """``workers`` spawned processes, each limited to its share of the cores (use it as a context manager)."""
    context = multiprocessing.get_context("spawn")
    return concurrent.futures.ProcessPoolExecutor(workers, mp_context=context, initializer=limit_threads,
                                                  initargs=(share_of_cores(workers),))


def _run_on_pool(pool: concurrent.futures.Executor, tasks: list[list[dict[str, Any]]], record) -> None:
    futures = {pool.submit(run_cells, task): task for task in tasks}
    for future in concurrent.futures.as_completed(futures):
        for result in _results_or_failures(future, futures[future]):
            record(*result)


def _results_or_failures(future, task: list[dict[str, Any]]) -> list[tuple[dict[str, Any], bytes | None]]:
    """A worker that died (not an exception inside the episode) still yields a failed row per cell."""
    try:
        return future.result()
    except Exception as err:  # noqa: BLE001 - lost worker, unpicklable result...
        return [(dict(_cell_row(cell), status="failed", error=f"worker lost: {type(err).__name__}: {err}"), None)
                for cell in task]


def _run_on_dask(todo: list[list[dict[str, Any]]], scheduler: str, record, timeout_s: float) -> None:
    with optional_imports(__name__):
        from dask.distributed import Client, as_completed

    try:
        client = Client(scheduler, timeout=f"{timeout_s}s")
    except (OSError, TimeoutError) as err:
        raise SchedulerError(f"cannot reach the Dask scheduler at {scheduler!r} ({err})") from None
    with client:
        futures = client.map(run_cells, todo, threads=1, pure=False)
        tasks = {f.key: t for f, t in zip(futures, todo)}
        for future in as_completed(futures):
            for result in _results_or_failures(future, tasks[future.key]):
                record(*result)

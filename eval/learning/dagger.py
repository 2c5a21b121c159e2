"""``ftl dagger``: the closed imitation loop (DAgger, Ross, Gordon and Bagnell 2011) for the DNN hierarchy.

Round ``r`` (1..K):

1. **Roll out** the current hierarchy on the rollout walks (the extended
   protocol's training walks, seeds new each round), all episodes stepped
   together (:func:`eval.episode.batch.run_batch`).  On every step the
   expert labels the visited state; with probability ``beta_r`` the
   expert's command is executed instead of the learner's
   (``beta_r = beta * beta_decay ** (r - 1)``).  Each episode becomes a
   drive log of the usual schema (``dataset`` ``both``: the MCN learns
   from the learner's sweeps and edge views, the RN from the labels); its
   frames are the learner's own camera frames, rendered once.
2. **Aggregate and train**: both networks are fine-tuned from the previous
   round's on the initial data and every round's logs so far.
3. **Evaluate** closed loop on the validation walks (:data:`VALIDATION`,
   seeds 100 and 101: scenarios and seeds that are neither in the demo nor
   trained on; or every walk of a tuning suite's split with its seeds,
   ``validation_suite``, e.g. ``tune-v2/val``'s 420 episodes) and offline on
   the held-out split of the first data folder.

A row per round goes to ``dagger.csv`` (round 0: the starting networks;
each success rate with its Wilson 95% interval), ``learning-curve.png``
plots it, and ``best/`` holds the networks of the kept round.  Which round
is kept (``selection``): ``paired`` (the default) starts from round 0, and
a later round replaces the kept one only if the paired difference of their
success on the same validation episodes, bootstrapped over walks, has its
95% interval wholly above 0 -- so a round that is better only inside the
noise is not selected; ``best`` (how ``dnn-hierarchy-v2``'s round was
chosen) keeps the highest success, then fewer collisions, then the smaller
gap error.  Every stage leaves a file that says it is finished, so a run
killed at any point resumes where it stopped with ``--resume``.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

import followers
from eval.episode.batch import run_batch
from eval.episode.metrics import compute_metrics
from eval.episode.scenarios import Scenario, get_scenario
from eval.episode.suites import refuse_held_out
from eval.figures import save_figure, subplots
from eval.learning import BOTH
from eval.learning.drive_log import DriveLogMeta, DriveLogWriter
from eval.learning.protocols import LogPlan, protocol_logs
from eval.learning.recorder import log_row, write_manifest
from eval.learning.samples import manifest_logs
from eval.sweep.stats import PairedDifference, paired_difference, wilson_interval
from followers.contract import is_batched
from followers.dnn.labels import THROTTLE_LABELS
from vehicle_model.actuators import Command
from vehicle_model.atomic import atomic_write_bytes, atomic_write_text
from vehicle_model.errors import ConfigError
from vehicle_model.render import RenderSettings
from vehicle_model.sensors import Observation, Sensor
from vehicle_model.world import World

SPECS_DIR = Path(__file__).resolve().parent.parent / "specs" / "validation"
#: DAgger's validation walks: not in the demo, not trained on.
VALIDATION = tuple(str(p) for p in sorted(SPECS_DIR.glob("*.yaml")))
VALIDATION_SEEDS = (100, 101)
CSV_FIELDS = ("round", "beta", "frames_added", "frames_total", "mcn_test_accuracy", "rn_worst_lap_rmse_pct",
              "episodes", "success", "success_low", "success_high", "collisions_per_episode", "gap_error_rms_m",
              "vs_kept", "vs_kept_low", "vs_kept_high", "kept")
#: How the kept round is chosen (see the module docstring).
SELECTIONS = ("paired", "best")
#: What each validation episode keeps for the paired selection.
EPISODE_FIELDS = ("success", "collisions", "distance_error_rms_m", "identity_switches", "wrong_person_s")


@dataclass(frozen=True)
class DaggerSettings:
    """One DAgger run.

    Attributes
    ----------
    data
        Record folders of the initial demonstrations; the first one's
        held-out split is the offline test set.
    mcn_init, rn_init
        Networks of round 0.
    learner
        The follower rolled out (its supervisor settings are kept; its
        networks are replaced every round).
    expert
        The follower that labels every visited state (reads the true state).
    rounds
        DAgger rounds K; 0 evaluates the starting networks only (round 0's
        row, e.g. an ablation of two starting points on the same episodes).
        A run resumed with more rounds goes on from its last one.
    beta, beta_decay
        Share of steps on which the expert's command is executed in round 1,
        and its factor per round.
    rollout_protocol, rollout_scale
        The protocol whose training walks are rolled out each round, and the scale of their length.
    validation, validation_seeds
        Closed-loop validation scenarios (ids or YAML files) and seeds.
    validation_suite
        A tuning suite's split (``tune-v2/val``) whose every walk and seed validate instead of
        ``validation`` and ``validation_seeds``; a test suite is refused.
    selection
        How the kept round is chosen: ``"paired"`` or ``"best"`` (:data:`SELECTIONS`).
    rn_epochs, mcn_epochs
        Fine-tuning epochs per round.
    learning_rate, momentum
        SGD of the fine-tuning.
    rn_batch_size, mcn_batch_size
        Training batch sizes.
    throttle_label
        The RN's throttle target (:data:`followers.dnn.labels.THROTTLE_LABELS`).
    leader_gate
        The RN trains and is evaluated offline on frames masked by the leader gate
        (:mod:`followers.dnn.leader_gate`); the learner must then be one whose gate is on
        (``followers.dnn.gated:DnnGatedFollower``), and a learner whose gate is on needs it.
    episodes_together
        Episodes stepped together in rollouts and validation.
    seed
        Seeds the mixing and the shuffling.
    """

    data: tuple[str, ...]
    mcn_init: str
    rn_init: str
    learner: str = "dnn-hierarchy-v2"
    expert: str = "expert-v2"
    rounds: int = 3
    beta: float = 0.5
    beta_decay: float = 0.5
    rollout_protocol: str = "extended"
    rollout_scale: float = 0.5
    validation: tuple[str, ...] = VALIDATION
    validation_seeds: tuple[int, ...] = VALIDATION_SEEDS
    validation_suite: str | None = None
    selection: str = "paired"
    rn_epochs: int = 2
    mcn_epochs: int = 1
    learning_rate: float = 0.005
    momentum: float = 0.9
    rn_batch_size: int = 16
    mcn_batch_size: int = 8
    throttle_label: str = "signed-brake"
    leader_gate: bool = False
    episodes_together: int = 16
    seed: int = 0
    threads: int | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "data", tuple(str(d) for d in self.data))
        object.__setattr__(self, "validation", tuple(str(v) for v in self.validation))
        object.__setattr__(self, "validation_seeds", tuple(int(s) for s in self.validation_seeds))
        for name in ("beta", "beta_decay"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and 0.0 <= value <= 1.0):
                raise ConfigError(f"--{name.replace('_', '-')} must be in [0, 1], got {value!r}")
        if self.rounds < 0:
            raise ConfigError(f"DaggerSettings.rounds must be >= 0, got {self.rounds}")
        for name in ("rn_epochs", "mcn_epochs", "rn_batch_size", "mcn_batch_size", "episodes_together"):
            if getattr(self, name) < 1:
                raise ConfigError(f"DaggerSettings.{name} must be >= 1, got {getattr(self, name)}")
        if self.throttle_label not in THROTTLE_LABELS:
            raise ConfigError(f"DaggerSettings.throttle_label must be one of {', '.join(THROTTLE_LABELS)}, "
                              f"got {self.throttle_label!r}")
        if not self.data:
            raise ConfigError("DaggerSettings.data: give at least one data folder")
        if not self.validation or not self.validation_seeds:
            raise ConfigError("give at least one validation scenario and seed")
        if self.selection not in SELECTIONS:
            raise ConfigError(f"--selection must be one of {', '.join(SELECTIONS)}, got {self.selection!r}")

    def beta_of(self, round_number: int) -> float:
        """The expert's share of executed commands in round ``round_number`` (1-based)."""
        return self.beta * self.beta_decay ** (round_number - 1)


def validation_episodes(settings: DaggerSettings) -> tuple[list[Scenario], tuple[int, ...]]:
    """The validation scenarios and seeds: ``validation_suite``'s walks and seeds, else the listed ones.

    Raises
    ------
    ConfigError
        For an unknown scenario or suite, or a held-out test walk or seed (it selects the kept round).
    """
    from eval.episode.scenarios import load_scenario_text
    from eval.episode.suites import suite_scenarios

    if settings.validation_suite:
        try:
            texts, seeds = suite_scenarios(settings.validation_suite)
        except ConfigError as err:
            raise ConfigError(f"--validation-suite: {err}") from None
        scenarios = [dataclasses.replace(load_scenario_text(text, f"{ref.rpartition('/')[2]}.yaml"), source=ref)
                     for ref, text in texts.items()]
    else:
        scenarios, seeds = [], settings.validation_seeds
        for name in settings.validation:
            try:
                scenarios.append(get_scenario(name))
            except ConfigError as err:
                raise ConfigError(f"validation scenario: {err}") from None
    refuse_held_out("ftl dagger's validation (it selects the kept round)", scenarios, seeds)
    return scenarios, tuple(seeds)


def check_settings(settings: DaggerSettings) -> tuple[list[Scenario], tuple[int, ...], list[LogPlan]]:
    """Everything a run needs, checked before anything is written.

    Returns the validation scenarios, their seeds and the rollout walks.

    Raises
    ------
    ConfigError, DataFileError
        Naming the missing data folder or network file, the driver that does
        not read the camera, the labeller that is not privileged, or the
        unknown scenario.
    """
    scenarios, seeds = validation_episodes(settings)
    learner = followers.spec(settings.learner).load()
    if Sensor.STEREO_CAMERA not in frozenset(getattr(learner, "sensors", ())) or not is_batched(learner):
        raise ConfigError(f"learner {settings.learner} does not drive from the stereo camera: DAgger here "
                          f"trains the DNN hierarchy's networks")
    # the learner's settings, not the learner: built, it would load the shipped networks (and the gated one
    # warn that their RN never trained behind its gate)
    gate = getattr(followers.check_params(settings.learner, {}), "gate", None)
    if bool(gate is not None and gate.enabled) != settings.leader_gate:
        raise ConfigError(f"learner {settings.learner} {'masks' if not settings.leader_gate else 'does not mask'} "
                          f"the RN's input but --leader-gate is {'off' if not settings.leader_gate else 'on'}: the "
                          f"RN must train on what it sees (followers.dnn.gated:DnnGatedFollower with --leader-gate)")
    for folder in settings.data:
        manifest_logs(folder, "regression", "train")
    for path in (settings.mcn_init, settings.rn_init):
        if not Path(path).is_file():
            raise ConfigError(f"network file {path} not found")
    expert = followers.spec(settings.expert).load()
    if Sensor.PRIVILEGED_TRUTH not in frozenset(getattr(expert, "sensors", ())):
        raise ConfigError(f"expert {settings.expert} does not read the true state, so it cannot label the "
                          f"states the learner visits")
    walks = [p for p in protocol_logs(settings.rollout_protocol, settings.rollout_scale, "train")
             if p.dataset in (BOTH, "regression")]
    refuse_held_out("ftl dagger's rollouts", [p.scenario() for p in walks if p.walk],
                    [p.seed for p in walks] + [settings.seed])
    return scenarios, seeds, walks


class MixingLabeller:
    """DAgger's step hook for one episode: the expert labels, the learner or (with probability beta) the expert drives.

    Parameters
    ----------
    expert
        The labelling follower (reset with the episode's seed).
    beta
        Probability that the expert's command is executed on a step.
    rng
        Draws the mixing.
    """

    def __init__(self, expert: followers.Follower, beta: float, rng: np.random.Generator) -> None:
        self.expert, self.beta, self.rng = expert, beta, rng
        self.frames: list[np.ndarray] = []
        self.rows: list[tuple] = []

    def __call__(self, world: World, obs: Observation, command: Command) -> Command:
        """Record the frame and the expert's label; return the command to execute."""
        label = self.expert.act(obs)
        self.frames.append(np.asarray(obs.stereo_frame))
        self.rows.append(log_row(world, label))
        return label if self.rng.random() < self.beta else command


class DaggerRun:
    """A DAgger run in its output folder (see the module docstring for the stages).

    Parameters
    ----------
    settings
        The run.
    out
        Output folder.
    """

    def __init__(self, settings: DaggerSettings, out: str | Path) -> None:
        self.settings = settings
        self.out = Path(out)
        self.validation, self.validation_seeds, self.walks = check_settings(settings)

    # -- folders -------------------------------------------------------------------------
    def round_dir(self, r: int) -> Path:
        """Folder of round ``r`` (0: the starting networks)."""
        return self.out / f"round-{r:02d}"

    def networks(self, r: int) -> tuple[str, str]:
        """MCN and RN files after round ``r``."""
        if r == 0:
            return self.settings.mcn_init, self.settings.rn_init
        return str(self.round_dir(r) / "mcn" / "mcn.pt"), str(self.round_dir(r) / "rn" / "rn.pt")

    def start(self, resume: bool) -> None:
        """Create the folder, or check that it holds this same run when resuming."""
        saved = self.out / "settings.json"
        # more (or fewer) rounds extend (or stop earlier in) the same run: every round's stages depend only
        # on the rounds before it
        mine = _portable({k: v for k, v in dataclasses.asdict(self.settings).items() if k not in ("threads", "rounds")})
        if saved.exists():
            if not resume:
                raise ConfigError(f"{self.out} already holds a DAgger run: resume it or choose another output folder")
            theirs = _portable(json.loads(saved.read_text()))
            changed = sorted(k for k in mine if json.loads(json.dumps(mine[k])) != theirs.get(k))
            if changed:
                raise ConfigError(f"{saved} was run with other settings ({', '.join(changed)}); resume with the "
                                  f"same ones")
        self.out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(saved, json.dumps(mine, indent=2) + "\n")

    # -- the stages ----------------------------------------------------------------------
    def learner_factory(self, r: int) -> Callable[[], followers.Follower]:
        """Builds the learner with the networks after round ``r``."""
        mcn, rn = self.networks(r)
        threads = self.settings.threads or 1
        return lambda: followers.make(self.settings.learner, backend="torch", mcn_weights=mcn, rn_weights=rn,
                                      threads=threads)

    def rollout(self, r: int, on_episode: Callable[[int, int], None] | None = None) -> Path:
        """Round ``r``'s rollouts with the networks of round ``r - 1``, as drive logs; returns their folder."""
        folder = self.round_dir(r) / "logs"
        if (folder / "manifest.json").exists():
            return folder
        s = self.settings
        make = self.learner_factory(r - 1)
        probe = make()
        settings = probe.render_settings or RenderSettings()
        plans = [dataclasses.replace(p, name=f"round-{r:02d}-{p.name}", seed=p.seed + 10_000 * r, dataset=BOTH,
                                     driver=f"{s.learner}/{s.expert}", explore=False) for p in self.walks]
        jobs = [(dataclasses.replace(p.scenario(), duration_s=p.frames / probe.control_rate_hz), p.seed)
                for p in plans]
        hooks: dict[int, MixingLabeller] = {}

        def hook_for(index: int) -> MixingLabeller:
            expert = followers.make(s.expert)
            expert.reset(jobs[index][1])
            hooks[index] = MixingLabeller(expert, s.beta_of(r), np.random.default_rng([s.seed, r, index]))
            return hooks[index]

        def write(index: int, trajectory) -> None:
            plan, hook = plans[index], hooks.pop(index)
            scenario = jobs[index][0]
            meta = DriveLogMeta(scenario.id, plan.seed, scenario.pedestrian_id, plan.driver, probe.control_rate_hz,
                                trajectory.other_ids)
            camera = trajectory.config.sensors.camera.scaled(settings.width_px, settings.height_px)  # the frames'
            with DriveLogWriter(folder / f"{plan.name}.h5", camera, settings, meta, visibility=True) as writer:
                for frame, row in zip(hook.frames, hook.rows):
                    writer.append(frame, *row)
            if on_episode:
                on_episode(index + 1, len(jobs))

        run_batch(make, jobs, batch_size=s.episodes_together, extra_sensors={Sensor.PRIVILEGED_TRUTH},
                  hook_for=hook_for, on_episode=write)
        write_manifest(folder, plans, settings, protocol=f"dagger-round-{r}")
        return folder

    def train(self, r: int, on_epoch: Callable[[str, dict], None] | None = None) -> None:
        """Fine-tune both networks from round ``r - 1``'s on the initial data and rounds 1..r."""
        from eval.learning.train import Trainer, TrainSettings

        s = self.settings
        data = (*s.data, *(str(self.round_dir(k) / "logs") for k in range(1, r + 1)))
        mcn, rn = self.networks(r - 1)
        for network, init, epochs, batch in (("rn", rn, s.rn_epochs, s.rn_batch_size),
                                             ("mcn", mcn, s.mcn_epochs, s.mcn_batch_size)):
            settings = TrainSettings(network, data, epochs=epochs, batch_size=batch, learning_rate=s.learning_rate,
                                     momentum=s.momentum, seed=s.seed + r, init=init,
                                     throttle_label=s.throttle_label if network == "rn" else "rc",
                                     leader_gate=s.leader_gate and network == "rn")
            folder = self.round_dir(r) / network
            trainer = Trainer(settings, folder, s.threads)
            callback = None if on_epoch is None else (lambda row, n=network: on_epoch(n, row))
            trainer.fit(resume=True, on_epoch=callback)

    def evaluate(self, r: int, on_episode: Callable[[int, int], None] | None = None) -> dict:
        """Closed-loop validation and offline test of the networks after round ``r`` (cached in the round folder)."""
        from eval.learning.offline_eval import evaluate_mcn, evaluate_rn
        from followers.dnn.leader_gate import LeaderGateSettings
        from followers.dnn.nets import load_mcn, load_rn

        path = self.round_dir(r) / "evaluation.json"
        if path.exists():
            row = json.loads(path.read_text())
            if "success_low" not in row:  # evaluated before the intervals were kept
                row["success_low"], row["success_high"] = wilson_interval(round(row["success"] * row["episodes"]),
                                                                          row["episodes"])
            return row
        s = self.settings
        jobs = [(scenario, seed) for scenario in self.validation for seed in self.validation_seeds]
        done = [0]

        def progress(index: int, trajectory) -> None:
            done[0] += 1
            if on_episode:
                on_episode(done[0], len(jobs))

        metrics = [compute_metrics(t) for t in run_batch(self.learner_factory(r), jobs,
                                                         batch_size=s.episodes_together, on_episode=progress)]
        mcn, rn = self.networks(r)
        offline_mcn = evaluate_mcn(load_mcn(mcn), s.data[0])
        offline_rn = evaluate_rn(load_rn(rn), s.data[0], LeaderGateSettings() if s.leader_gate else None)
        frames_added = _frames(self.round_dir(r) / "logs") if r else 0
        row = {"round": r, "beta": s.beta_of(r) if r else 1.0, "frames_added": frames_added,
               "frames_total": sum(_frames(Path(d)) for d in s.data)
               + sum(_frames(self.round_dir(k) / "logs") for k in range(1, r + 1)),
               "mcn_test_accuracy": offline_mcn["accuracy"], "rn_worst_lap_rmse_pct": offline_rn["worst_lap_rmse_pct"],
               "episodes": len(metrics), "success": float(np.mean([m["success"] for m in metrics])),
               "collisions_per_episode": float(np.mean([m["collisions"] for m in metrics])),
               "gap_error_rms_m": _mean_of_finite([m["distance_error_rms_m"] for m in metrics])}
        row["success_low"], row["success_high"] = wilson_interval(sum(bool(m["success"]) for m in metrics),
                                                                  len(metrics))
        row["per_episode"] = [{"scenario": scenario.source or scenario.id, "seed": seed,
                               **{k: float(m[k]) for k in EPISODE_FIELDS if k in m}}
                              for (scenario, seed), m in zip(jobs, metrics)]
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(path, json.dumps(row, indent=2) + "\n")
        return row

    def run(self, resume: bool = False, *, on_stage: Callable[[int, str], None] | None = None,
            on_progress: Callable[[int, int], None] | None = None) -> dict:
        """Every round (resuming finished stages), then the CSV, the plot and ``best/``; returns the best row."""
        self.start(resume)
        rows: list[dict] = []
        for r in range(self.settings.rounds + 1):
            if r:
                if on_stage:
                    on_stage(r, "rollout")
                self.rollout(r, on_progress)
                if on_stage:
                    on_stage(r, "train")
                self.train(r)
            if on_stage:
                on_stage(r, "evaluate")
            rows.append(self.evaluate(r, on_progress))
            self.write_summary(rows)
        return self.write_best(rows)

    def write_summary(self, rows: Sequence[dict]) -> None:
        """``dagger.csv`` and ``learning-curve.png`` of the rounds so far (each row's selection added)."""
        select_rounds(rows, self.settings.selection)
        lines = [",".join(CSV_FIELDS)]
        for row in rows:
            lines.append(",".join(f"{row[k]:.4g}" if isinstance(row[k], float) else str(row[k]) for k in CSV_FIELDS))
        atomic_write_text(self.out / "dagger.csv", "\n".join(lines) + "\n")
        fig, (top, bottom) = subplots(2, 1, figsize=(6, 5), sharex=True)
        rounds = [row["round"] for row in rows]
        success = np.array([[row["success"], row["success_low"], row["success_high"]] for row in rows]) * 100
        top.errorbar(rounds, success[:, 0], yerr=[success[:, 0] - success[:, 1], success[:, 2] - success[:, 0]],
                     fmt="o-", capsize=3, label=f"success [%] (95%, {rows[0]['episodes']} episodes)")
        kept = [row["round"] for row in rows if row["kept"]]
        top.plot(kept, [100 * rows[k]["success"] for k in kept], "*", markersize=12, label="kept")
        top.plot(rounds, [100 * row["collisions_per_episode"] for row in rows], "s--",
                 label="collisions per 100 episodes")
        top.set_title("DAgger on the validation walks (closed loop)", fontsize=9)
        top.legend(fontsize=8)
        bottom.plot(rounds, [row["rn_worst_lap_rmse_pct"] for row in rows], "o-",
                    label="RN worst held-out lap RMSE [%]")
        bottom.plot(rounds, [row["gap_error_rms_m"] * 100 for row in rows], "s--", label="gap error RMS [cm]")
        bottom.set_xlabel("round")
        bottom.set_xticks(rounds)
        bottom.legend(fontsize=8)
        save_figure(fig, self.out / "learning-curve.png")

    def write_best(self, rows: Sequence[dict]) -> dict:
        """Copy the kept round's networks to ``best/`` and describe it in ``best/best.json``."""
        best = next(row for row in rows if row["kept"])
        best = {k: v for k, v in best.items() if k != "per_episode"}
        folder = self.out / "best"
        folder.mkdir(exist_ok=True)
        for source, name in zip(self.networks(best["round"]), ("mcn.pt", "rn.pt")):
            atomic_write_bytes(folder / name, Path(source).read_bytes())
        atomic_write_text(folder / "best.json", json.dumps(best, indent=2) + "\n")
        return best


def select_rounds(rows: Sequence[dict], selection: str = "paired") -> None:
    """Mark the kept round (``kept``) and each round's paired success difference to the round kept before it.

    ``vs_kept``, ``vs_kept_low``, ``vs_kept_high``: the mean difference of success (this round minus the
    round kept so far) on the validation episodes both ran, and its 95% interval bootstrapped over walks
    (:func:`eval.sweep.stats.paired_difference`); NaN for round 0.  ``paired``: a round is kept when that
    interval lies wholly above 0; ``best``: the highest success, then fewer collisions, then the smaller
    gap error (:data:`SELECTIONS`).

    Raises
    ------
    ConfigError
        For ``paired`` on rows without their episodes (evaluated by an older version: delete the rounds'
        ``evaluation.json`` to re-evaluate).
    """
    if selection not in SELECTIONS:
        raise ConfigError(f"selection must be one of {', '.join(SELECTIONS)}, got {selection!r}")
    kept = 0
    for row in rows:
        row["vs_kept"] = row["vs_kept_low"] = row["vs_kept_high"] = math.nan
        if row["round"] == 0:
            continue
        reference = rows[kept]
        if "per_episode" in row and "per_episode" in reference:
            diff = paired_success(row, reference)
            row["vs_kept"], row["vs_kept_low"], row["vs_kept_high"] = diff.mean, diff.low, diff.high
        elif selection == "paired":
            raise ConfigError(f"round {row['round']}'s evaluation holds no episodes (an older run): delete the "
                              f"rounds' evaluation.json to re-evaluate them")
        if selection == "paired":
            better = row["vs_kept_low"] > 0.0
        else:
            better = _best_key(row) > _best_key(reference)
        kept = row["round"] if better else kept
    for row in rows:
        row["kept"] = row["round"] == kept


def _best_key(row: dict) -> tuple[float, float, float]:
    return row["success"], -row["collisions_per_episode"], -row["gap_error_rms_m"]


def paired_success(row: dict, reference: dict) -> PairedDifference:
    """Success of ``row`` minus ``reference`` on the validation episodes both ran, bootstrapped over walks.

    Parameters
    ----------
    row, reference
        Round evaluations (``round-RR/evaluation.json``) holding their ``per_episode`` results: two rounds
        of one run, or the same round of two runs on the same validation episodes (an ablation).

    Returns
    -------
    PairedDifference
        In fractions of episodes; NaN when no episode is shared.
    """
    a, b = (_episode_success(r) for r in (row, reference))
    return paired_difference(a, b, {key: key[0] for key in a})


def _portable(fields: dict) -> dict:
    """Settings as ``settings.json`` keeps them: the built-in validation walks relative to the checkout.

    So a run folder committed on one machine resumes in a checkout elsewhere.
    """
    root = SPECS_DIR.parents[2]
    walks = [Path(p) for p in fields.get("validation", ())]
    return {**fields, "validation": [str(p.relative_to(root)) if p.is_relative_to(root) else str(p) for p in walks]}


def _episode_success(row: dict) -> dict[tuple[str, int], float]:
    return {(e["scenario"], int(e["seed"])): float(e["success"]) for e in row["per_episode"]}


def _mean_of_finite(values: Sequence[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.mean(finite)) if finite else math.nan


def _frames(folder: Path) -> int:
    manifest = json.loads((folder / "manifest.json").read_text())
    return sum(log["frames"] for log in manifest["logs"] if log["split"] == "train")


def read_rows(out: str | Path) -> list[dict]:
    """The rows of a run's ``dagger.csv``."""
    with (Path(out) / "dagger.csv").open(newline="") as f:
        return list(csv.DictReader(f))

"""`bench tune`: a method's hyperparameters tuned on one task with Optuna, on a budget that is the same for every
method and is disclosed with the result.

A study tunes one suite entry on the first task of one domain: every trial samples the entry's search space (TPE),
trains the sampled configuration on the tuning seeds one after another, each a job through the harness, and reports
the running mean of their final scaled returns, so that the median pruner stops a trial that is worse than the
trials before it at the same point. The tuning seeds follow the suite's evaluation seeds and imitate other
demonstrations (`tuning_seeds`), so a tuned configuration is never chosen on the runs that evaluate it.

Everything lives under <results>/_tune/<entry>-<domain>/: Optuna's journal (the study), a results folder per trial
(its jobs, stored like any others: a resumed trial reuses what it finished) and `best.json`, the record a suite
reads with `tuned:` (search space, trials, seeds, steps, the best value and configuration). A killed study resumes:
its unfinished trial is run again with the same configuration.

The search spaces are declared beside each algorithm's Params (`search_space`, of Float, Int and Choice); a key
with a dot reaches into a dict-valued parameter (`hyperparameters.learning_rate`).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import yaml

from benchmark.data import datasets
from benchmark.plugin import registry
from benchmark.plugin.search import Dimension, with_sampled
from benchmark.provenance import git_state
from benchmark.results.store import Store
from benchmark.suites.spec import Job, Suite, parse_suite

TRIALS = 10
"""Trials per study unless asked otherwise: the budget every method gets, the same for all, and that of the
committed studies (reports/tuned), so that a method tuned with the defaults has the references' budget."""
SEEDS = 2
"""Tuning seeds per trial."""
STARTUP_TRIALS = 5
"""Trials sampled at random before TPE models the space, and let finish before the median pruner compares (the
pruner's default; TPE's is 10, which would leave a 10-trial study a random search)."""


class TuningError(Exception):
    """A study that cannot be run as asked (no such entry or domain, nothing to tune): a user error."""


def search_space(params_class: type) -> dict[str, Dimension]:
    return dict(getattr(params_class, "search_space", {}))


def tuning_seeds(jobs: list[Job], count: int, dataset_root: Path | None = None) -> list[int]:
    """The first `count` seeds past the evaluation seeds of `jobs` (one entry's on one task) that imitate no
    demonstration an evaluation seed imitates (where every seed imitates the same ones, `first`, seeds alone)."""
    demos, spec = jobs[0].spec["demonstrations"], jobs[0].spec
    dataset = datasets.load(spec["domain"], dataset_root, spec.get("dataset"), spec.get("expert", "ours"))
    available = dataset.trajectories
    seen = {i for job in jobs for i in job.spec["demonstrations"]["indices"]}
    chosen: list[int] = []
    seed = max(job.spec["seed"] for job in jobs) + 1
    while len(chosen) < count and seed < 10_000:
        indices = set(datasets.trajectory_indices(demos["selection"], demos["trajectories"], seed, available))
        if demos["selection"] == "first" or not indices & seen:
            chosen.append(seed)
        seed += 1
    if len(chosen) < count:
        raise TuningError(f"{jobs[0].task}: no {count} seeds imitate demonstrations the evaluation seeds do not")
    return chosen


def _algorithm(suite: Suite, label: str) -> str:
    entry = suite.spec.algorithms[label]
    return entry.algorithm or label


def trial_suite(
    suite: Suite, label: str, task_index: int, domain: str, seeds: list[int], sampled: dict, dataset_root: Path | None
) -> Suite:
    """A suite of one task and one entry, the sampled configuration on the tuning seeds.

    Args:
        suite: the suite tuned on.
        label: its entry.
        task_index: the task's index in the suite's tasks.
        domain: the task's domain, where the sampled values go.
        seeds: the tuning seeds.
        sampled: the trial's values (dotted keys reach into dict-valued parameters).
        dataset_root: the datasets folder (None: the shipped one).

    Returns:
        The validated trial suite."""
    spec = suite.spec.model_dump(mode="json", exclude_defaults=True)
    entry = with_sampled(spec["algorithms"][label], domain, sampled)
    entry.pop("seeds", None)
    entry.pop("tasks", None)
    data = {
        "name": f"tune-{suite.name}-{label}",
        "seeds": seeds,
        "evaluation": spec.get("evaluation", {}),
        "tasks": [spec["tasks"][task_index]],
        "algorithms": {label: entry},
    }
    return parse_suite(yaml.safe_dump(data, sort_keys=False), suite.source, dataset_root)


def final_score(store: Store, job: Job) -> float:
    """A done job's mean scaled return at its last evaluation."""
    rows = store.rows()
    rows = rows[rows["job_id"] == job.id]
    return float(rows.loc[rows["step"] == rows["step"].max(), "scaled_return"].mean())


@dataclass
class Study:
    """What `bench tune` did, as `best.json` records it."""

    suite: str
    algorithm: str
    domain: str
    task: str
    search_space: dict[str, str]
    trials: int
    finished: int
    pruned: int
    seeds: list[int]
    evaluation_seeds: list[int]
    steps_per_job: int
    best_value: float
    best_params: dict[str, Any]
    commit: str | None


def tune(
    suite: Suite,
    label: str,
    domain: str,
    results: Path,
    trials: int = TRIALS,
    seeds: int = SEEDS,
    dataset_root: Path | None = None,
    run: Callable[[Suite, Path, Job], None] | None = None,
    progress: Callable[[str], None] = lambda line: None,
) -> Study:
    """Run (or resume) the study of `label` on `domain`'s first task of `suite` until `trials` trials finished.

    Args:
        suite: the validated suite.
        label: its algorithm entry.
        domain: the domain whose first task is tuned on.
        results: the suite's results folder; the study goes to <results>/_tune/<label>-<domain>/.
        trials: trials to finish (completed or pruned).
        seeds: tuning seeds per trial.
        dataset_root: the datasets folder (None: the shipped one).
        run: runs a trial's job: (trial suite, its results folder, the job) -> None (default: the scheduler's
            serial run, quietly).
        progress: called with one line per trial as it ends (its value, or where it was pruned, and its values).

    Returns:
        The study's record (also written to best.json).

    Raises:
        TuningError: no such entry or task, no search space, no tuning seeds, or a trial's job failed."""
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    if label not in suite.spec.algorithms:
        raise TuningError(f"{suite.source}: no algorithm entry {label!r} ({', '.join(suite.spec.algorithms)})")
    tasks = [(i, t) for i, t in enumerate(suite.spec.tasks) if t.domain == domain]
    if not tasks:
        raise TuningError(f"{suite.source}: no task on {domain!r}")
    task_index = tasks[0][0]
    space = search_space(registry.get(_algorithm(suite, label)).Params)
    if not space:
        raise TuningError(f"{_algorithm(suite, label)} declares no search space")
    evaluated = [j for j in suite.jobs if j.spec["domain"] == domain and j.spec["algorithm"] == label]
    task_name = evaluated[0].task
    evaluated = [j for j in evaluated if j.task == task_name]
    chosen = tuning_seeds(evaluated, seeds, dataset_root)
    folder = results / "_tune" / f"{label}-{domain}"
    folder.mkdir(parents=True, exist_ok=True)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = JournalStorage(JournalFileBackend(str(folder / "study.journal")))
    study = optuna.create_study(
        study_name=f"{suite.name}/{label}/{domain}",
        storage=storage,
        load_if_exists=True,
        direction="maximize",
        pruner=optuna.pruners.MedianPruner(n_startup_trials=STARTUP_TRIALS, n_warmup_steps=0),
    )
    states = optuna.trial.TrialState
    for old in study.get_trials(deepcopy=False, states=(states.RUNNING,)):  # a killed study's trial: run it again
        study.tell(old.number, state=states.FAIL)
        study.enqueue_trial(old.params, user_attrs={"rerun_of": old.number})
    run = run or (lambda trial_suite, folder, job: _run_serial(trial_suite, folder, job, dataset_root))
    recorded = folder / "best.json"
    settled = (states.COMPLETE, states.PRUNED)
    if recorded.exists() and len(study.get_trials(deepcopy=False, states=settled)) >= trials:
        return Study(**json.loads(recorded.read_text()))  # done: its record keeps the commit that ran it
    while (finished := len(study.get_trials(deepcopy=False, states=settled))) < trials:
        # A sampler seeded by the trials finished, not once: a study resumed in a new process draws what the
        # uninterrupted one would have (TPE ignores the failed trial a kill leaves), where one seeded sampler would
        # replay its first draws and spend trials on configurations already run.
        study.sampler = optuna.samplers.TPESampler(n_startup_trials=STARTUP_TRIALS, seed=finished)
        trial = study.ask()
        sampled = {name: dimension.suggest(trial, name) for name, dimension in space.items()}
        number = trial.user_attrs.get("rerun_of", trial.number)
        trial_results = folder / f"trial-{number}"
        one = trial_suite(suite, label, task_index, domain, chosen, sampled, dataset_root)
        scores = []
        for step, job in enumerate(one.jobs):
            run(one, trial_results, job)
            if job.id not in Store(trial_results).done_ids():  # a configuration that fails is a bug to see first
                study.tell(trial, state=states.FAIL)
                raise TuningError(f"trial {number}: {job.label} failed; `bench status {trial_results} --traceback`")
            scores.append(final_score(Store(trial_results), job))
            trial.report(sum(scores) / len(scores), step)
            if trial.should_prune():
                break
        mean, pruned = sum(scores) / len(scores), len(scores) < len(one.jobs)
        if pruned:
            study.tell(trial, state=states.PRUNED)
        else:
            study.tell(trial, mean)
        ended = "pruned" if pruned else "done"
        progress(f"trial {number}: {ended}, mean final scaled return {mean:.3f} over {len(scores)} seeds; {sampled}")
    done = study.get_trials(deepcopy=False, states=(states.COMPLETE,))
    best = max(done, key=lambda t: t.value) if done else None
    record = Study(
        suite=suite.name,
        algorithm=label,
        domain=domain,
        task=task_name,
        search_space={name: repr(dimension) for name, dimension in space.items()},
        trials=trials,
        finished=len(done),
        pruned=len(study.get_trials(deepcopy=False, states=(states.PRUNED,))),
        seeds=chosen,
        evaluation_seeds=sorted({j.spec["seed"] for j in evaluated}),
        steps_per_job=suite.spec.tasks[task_index].budget,
        best_value=float(best.value) if best else float("nan"),
        best_params=dict(best.params) if best else {},
        commit=git_state().get("commit"),
    )
    written = folder / "best.json.partial"
    written.write_text(json.dumps(asdict(record), indent=1) + "\n")
    written.replace(recorded)  # whole or not at all: a suite reads it with `tuned:`
    return record


def _run_serial(suite: Suite, results: Path, job: Job, dataset_root: Path | None) -> None:
    from rich.console import Console

    from benchmark.execution.scheduler import run_suite

    run_suite(suite, results, executor="serial", dataset_root=dataset_root, console=Console(quiet=True), only=[job])

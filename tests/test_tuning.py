"""`bench tune` (benchmark.execution.tuning): a study samples the declared space, keeps its trial budget, resumes after
a kill as if it had not been killed, and tunes on seeds that imitate demonstrations no evaluation seed does."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from benchmark.execution import tuning
from benchmark.results.store import Store
from benchmark.suites.spec import Job, Suite, parse_suite

SUITE = """\
name: tiny
seeds: 3
evaluation: {every: 300, episodes: 2}
tasks:
  - {domain: mountain-car, budget: 300, demonstrations: {trajectories: 1, subsample: 10}}
algorithms:
  nearest-progress:
    params: {learner: PPO, hyperparameters: {n_steps: 64, batch_size: 32}}
"""


def tiny(tmp_path: Path) -> Suite:
    return parse_suite(SUITE, tmp_path / "tiny.yaml")


def fake_scores(monkeypatch: pytest.MonkeyPatch, calls: list[Job]) -> None:
    """No training: a job's score is a function of its sampled alpha, so that the study has something to find."""
    monkeypatch.setattr(tuning, "final_score", lambda store, job: 1 - abs(job.spec["params"]["alpha"] - 0.3))

    def run(suite: Suite, folder: Path, job: Job) -> None:
        calls.append(job)

    monkeypatch.setattr(tuning.Store, "done_ids", lambda store: {job.id for job in calls})

    return run  # type: ignore[return-value]


def test_a_study_runs_its_trial_budget_and_records_it(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[Job] = []
    lines: list[str] = []
    record = tuning.tune(tiny(tmp_path), "nearest-progress", "mountain-car", tmp_path, trials=8, seeds=2,
                         run=fake_scores(monkeypatch, calls), progress=lines.append)  # fmt: skip
    assert [line.split(":")[0] for line in lines] == [f"trial {n}" for n in range(8)]  # one line as each trial ends
    assert sum("pruned" in line for line in lines) == record.pruned
    assert record.finished + record.pruned == 8 and record.finished >= tuning.STARTUP_TRIALS
    assert set(record.search_space) == {"hyperparameters.learning_rate", "alpha"}
    assert record.seeds == [3, 4] and record.evaluation_seeds == [0, 1, 2] and record.steps_per_job == 300
    assert {job.spec["seed"] for job in calls} == {3, 4}  # never an evaluation seed
    trial_alphas = [job.spec["params"]["alpha"] for job in calls]
    assert record.best_value == pytest.approx(1 - abs(record.best_params["alpha"] - 0.3))
    assert record.best_value == max(1 - abs(a - 0.3) for a in trial_alphas)
    learning_rates = {job.spec["params"]["hyperparameters"]["learning_rate"] for job in calls}
    assert all(1e-5 <= lr <= 3e-3 for lr in learning_rates) and len(learning_rates) > 1  # sampled, not fixed
    assert {job.spec["params"]["hyperparameters"]["n_steps"] for job in calls} == {64}  # the entry's own stay
    assert json.loads((tmp_path / "_tune" / "nearest-progress-mountain-car" / "best.json").read_text())["trials"] == 8
    # rerun when done (a resumed loop over many studies), by another checkout: nothing runs, the record stays
    monkeypatch.setattr(tuning, "git_state", lambda: {"commit": "another"})
    again = tuning.tune(tiny(tmp_path), "nearest-progress", "mountain-car", tmp_path, trials=8, seeds=2,
                        run=fake_scores(monkeypatch, calls))  # fmt: skip
    assert again == record and again.commit != "another" and len(lines) == 8


def test_tpe_models_the_space_after_the_startup_trials(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[Job] = []
    tuning.tune(tiny(tmp_path), "nearest-progress", "mountain-car", tmp_path, trials=10, seeds=1,
                run=fake_scores(monkeypatch, calls))  # fmt: skip
    miss = [abs(job.spec["params"]["alpha"] - 0.3) for job in calls]  # the score peaks at alpha 0.3
    startup, modelled = miss[: tuning.STARTUP_TRIALS], miss[tuning.STARTUP_TRIALS :]
    assert len(modelled) == 5 and np.median(modelled) < np.median(startup)  # at random, the medians are alike


def test_a_killed_study_resumes_as_if_it_had_not_been_killed(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    trials = tuning.STARTUP_TRIALS + 2  # random draws, then TPE's
    uninterrupted: list[Job] = []
    tuning.tune(tiny(tmp_path / "a"), "nearest-progress", "mountain-car", tmp_path / "a", trials, 2,
                run=fake_scores(monkeypatch, uninterrupted))  # fmt: skip
    drawn = {json.dumps(job.spec["params"], sort_keys=True) for job in uninterrupted}
    assert len(drawn) == trials  # a new configuration each trial
    calls: list[Job] = []
    run = fake_scores(monkeypatch, calls)
    killed: list[Job] = []

    def killed_in_trial_three(suite: Suite, folder: Path, job: Job) -> None:
        if len(calls) == 4:  # trials 0 and 1 ran both seeds; trial 2's first job is killed
            killed.append(job)
            raise KeyboardInterrupt
        run(suite, folder, job)

    with pytest.raises(KeyboardInterrupt):
        tuning.tune(tiny(tmp_path), "nearest-progress", "mountain-car", tmp_path, trials, 2, run=killed_in_trial_three)
    record = tuning.tune(tiny(tmp_path), "nearest-progress", "mountain-car", tmp_path, trials, 2, run=run)
    assert record.finished + record.pruned == trials  # the killed trial is not counted
    assert calls[4].id == killed[0].id  # the very job that was killed, sampled values and seed alike
    assert [job.id for job in calls] == [job.id for job in uninterrupted]  # then the draws it would have made


def test_tuning_seeds_imitate_no_demonstration_of_an_evaluation_seed() -> None:
    suite = parse_suite(SUITE.replace("trajectories: 1", "trajectories: 5"), Path("five.yaml"))
    jobs = list(suite.jobs)
    seeds = tuning.tuning_seeds(jobs, 2)
    seen = {i for job in jobs for i in job.spec["demonstrations"]["indices"]}  # 0-14 of 20
    assert seeds == [3, 7]  # 3 imitates 15-19; 4, 5 and 6 wrap around onto 0-14
    assert all(seed not in {0, 1, 2} for seed in seeds) and seen == set(range(15))


def test_a_real_study_trains_each_sampled_configuration_through_the_harness(tmp_path: Path) -> None:
    record = tuning.tune(tiny(tmp_path), "nearest-progress", "mountain-car", tmp_path, trials=2, seeds=1)
    folder = tmp_path / "_tune" / "nearest-progress-mountain-car"
    stored = [Store(folder / f"trial-{n}").records() for n in range(2)]
    assert [len(r) for r in stored] == [1, 1] and all(set(r["status"]) == {"done"} for r in stored)
    alphas = [json.loads(r["spec"][0])["params"]["alpha"] for r in stored]
    assert record.best_params["alpha"] in alphas and record.finished == 2


def test_a_suite_asks_for_the_tuned_configuration_and_its_jobs_say_so(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from benchmark.suites.spec import SuiteError, load_suite

    record = tuning.tune(tiny(tmp_path), "nearest-progress", "mountain-car", tmp_path / "results", 6, 1,
                         run=fake_scores(monkeypatch, []))  # fmt: skip
    path = tmp_path / "tuned.yaml"
    path.write_text(SUITE.replace("  nearest-progress:\n", "  nearest-progress:\n    tuned: results/_tune\n"))
    jobs = load_suite(path).jobs
    assert {job.spec["params"]["alpha"] for job in jobs} == {record.best_params["alpha"]}
    rate = record.best_params["hyperparameters.learning_rate"]
    assert {job.spec["params"]["hyperparameters"]["learning_rate"] for job in jobs} == {rate}
    assert jobs[0].spec["params"]["hyperparameters"]["n_steps"] == 64  # the entry's own, where not tuned
    assert jobs[0].spec["tuned"] == {"suite": "tiny", "task": "mountain-car n1 k10", "trials": 6,
                                     "finished": record.finished, "pruned": record.pruned, "seeds": [3],
                                     "steps_per_job": 300}  # fmt: skip
    path.write_text(SUITE.replace("  nearest-progress:\n", "  nearest-progress:\n    tuned: elsewhere\n"))
    with pytest.raises(
        SuiteError, match=r"tuned.yaml:8: algorithms.nearest-progress.tuned: no readable study for mountain-car"
    ):
        load_suite(path)


def test_the_report_says_which_methods_were_tuned_and_on_what_budget() -> None:
    import pandas as pd

    from benchmark.reporting.report import tuning_lines

    study = {"suite": "tiny", "task": "mountain-car n1 k10", "trials": 6, "finished": 5, "pruned": 1, "seeds": [3, 4],
             "steps_per_job": 300}  # fmt: skip
    records = pd.DataFrame(
        [
            {"status": "done", "algorithm": "nearest-progress", "spec": json.dumps({"tuned": study})},
            {"status": "done", "algorithm": "cbirl", "spec": json.dumps({})},
            {"status": "failed", "algorithm": "gaifo", "spec": json.dumps({})},
        ]
    )
    assert tuning_lines(records) == [
        "cbirl: not tuned",
        "nearest-progress: tuned on mountain-car n1 k10 of tiny: 6 trials (1 pruned) of up to 2 seeds x 300 steps",
    ]
    assert tuning_lines(records.iloc[1:]) == []  # none tuned: the report says so in one line


def test_a_trial_whose_job_fails_stops_the_study_with_where_to_look(tmp_path: Path) -> None:
    def fails(suite: Suite, folder: Path, job: Job) -> None:
        pass  # stores nothing, as a failed job stores no rows

    with pytest.raises(tuning.TuningError, match=r"trial 0: mountain-car n1 k10 nearest-progress seed 3 failed"):
        tuning.tune(tiny(tmp_path), "nearest-progress", "mountain-car", tmp_path, 2, 1, run=fails)

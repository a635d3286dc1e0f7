"""The harness: hidden reward, enforced budget, evaluation schedule, determinism."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from benchmark.execution.harness import evaluation_seeds, run_job
from benchmark.suites.spec import load_suite


def job_of(suite_path: Path, algorithm: str, seed: int = 0):  # type: ignore[no-untyped-def]
    return next(j for j in load_suite(suite_path).jobs if j.spec["algorithm"] == algorithm and j.spec["seed"] == seed)


def test_reward_and_info_are_hidden_and_the_budget_is_enforced(tiny_suite: Path) -> None:
    outcome = run_job(job_of(tiny_suite, "test-greedy"))
    assert outcome.status == "done"
    rewards = [d["value"] for d in outcome.diagnostics if d["name"] == "reward"]
    assert len(rewards) == 400  # its endless loop was cut at the budget exactly
    assert all(np.isnan(r) for r in rewards)
    assert all(d["value"] == 0 for d in outcome.diagnostics if d["name"] == "info keys")


def test_evaluations_fall_on_schedule_with_the_true_reward(tiny_suite: Path) -> None:
    outcome = run_job(job_of(tiny_suite, "test-greedy"))
    steps = sorted({(r["step"], r["env_steps"]) for r in outcome.rows})
    assert steps == [(200, 200), (400, 400)]  # evaluated from inside the env step that reached the checkpoint
    assert len(outcome.rows) == 2 * 2
    assert all(r["return"] == -200.0 for r in outcome.rows)  # always pushing left never reaches the goal
    assert all(r["scaled_return"] == pytest.approx(0.0, abs=0.02) for r in outcome.rows)


def test_an_algorithm_that_never_steps_is_evaluated_at_every_checkpoint(tiny_suite: Path) -> None:
    outcome = run_job(job_of(tiny_suite, "random"))
    assert sorted({(r["step"], r["env_steps"]) for r in outcome.rows}) == [(200, 0), (400, 0)]


def test_evaluation_seeds_are_fixed_per_job_and_differ_between_seeds() -> None:
    assert evaluation_seeds(0, 5) == evaluation_seeds(0, 5)
    assert set(evaluation_seeds(0, 5)).isdisjoint(evaluation_seeds(1, 5))


RL_SUITE = """\
name: rl
seeds: [3]
evaluation: {every: 500, episodes: 3}
tasks:
  - {domain: mountain-car, budget: 1000}
algorithms:
  rl: {params: {learner: PPO, hyperparameters: {n_steps: 128, batch_size: 64}}}
"""


def test_same_seed_gives_identical_rows(tmp_path: Path) -> None:
    path = tmp_path / "rl.yaml"
    path.write_text(RL_SUITE)
    job = load_suite(path).jobs[0]

    def strip(rows):  # type: ignore[no-untyped-def]
        return [{k: v for k, v in r.items() if k != "wall_time"} for r in rows]

    first, second = run_job(job), run_job(job)
    assert first.status == second.status == "done"
    assert strip(first.rows) == strip(second.rows)
    assert len(first.rows) == 6

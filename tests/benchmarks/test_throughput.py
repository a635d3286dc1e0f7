"""End-to-end throughput: env steps per second of CB-IRL training against the same SB3 learner with the same
hyperparameters on the environment's own reward (`rl`), both taken from the cbirl-paper-fast suite.

    pytest tests/benchmarks/test_throughput.py --benchmark-only --benchmark-group-by=param:domain

Each round is one training run (shortened budgets, one evaluation episode at the end); the ratio of the two medians
in a group is CB-IRL's speed relative to plain RL. Goal: >= 0.8.
"""

from __future__ import annotations

from typing import Any

import pytest

from benchmark.harness import run_job
from benchmark.spec import Job, load_suite

BUDGETS = {"mountain-car": 30_000, "acrobot": 30_000}  # mountain-car's DQN starts learning at 10,000 steps


def shortened_job(domain: str, algorithm: str) -> Job:
    job = next(
        j
        for j in load_suite("cbirl-paper-fast").jobs
        if j.spec["domain"] == domain and j.spec["algorithm"] == algorithm and j.spec["seed"] == 0
    )
    budget = BUDGETS[domain]
    return Job(job.suite, {**job.spec, "budget": budget, "evaluation": {"every": budget, "episodes": 1}})


@pytest.mark.parametrize("domain", sorted(BUDGETS))
@pytest.mark.parametrize("algorithm", ["rl", "cbirl"])
def test_training_throughput(benchmark: Any, domain: str, algorithm: str) -> None:
    job = shortened_job(domain, algorithm)
    outcome = benchmark.pedantic(run_job, args=(job,), rounds=3, iterations=1)
    assert outcome.status == "done"
    benchmark.extra_info["env_steps_per_second"] = BUDGETS[domain] / outcome.train_seconds

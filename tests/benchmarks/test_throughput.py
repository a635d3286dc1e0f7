"""End-to-end throughput: env steps per second of CB-IRL training against the same SB3 learner with the same
hyperparameters on the environment's own reward (`rl`), both taken from the paper suite, on its four domains; and
CB-IRL's two opt-in faster modes, which are not bit-identical and never run in the paper suites.

    OMP_NUM_THREADS=1 pytest tests/benchmarks/test_throughput.py --benchmark-only --benchmark-group-by=param:domain

Each round is one training run (shortened budgets, one evaluation episode at the end); the ratio of two medians in
a group is one variant's speed relative to the other (goal: cbirl >= 0.85x rl). The opt-in modes:
    cbirl-4envs  4 envs per learner with a quarter of the rollout each, so that PPO's update batch stays the same
                 (PPO domains only);
    cbirl-bf16   the reward's large matrix product in bfloat16 (`reward_precision`; fast with AMX).
"""

from __future__ import annotations

from typing import Any

import pytest

from benchmark.execution.harness import run_job
from benchmark.suites.spec import Job, load_suite

# Long enough to pass mountain-car DQN's 10,000 warm-up steps, and five of lunar-lander's 2048-step PPO rollouts.
BUDGETS = {"mountain-car": 30_000, "acrobot": 30_000, "lunar-lander": 10_240, "half-cheetah-discrete": 10_240}
PPO_ROLLOUT = 2048  # SB3's default n_steps, where a suite sets none


def variant(params: dict[str, Any], name: str) -> dict[str, Any]:
    """The parameters of an opt-in faster mode of CB-IRL (see the module's docstring)."""
    if name == "cbirl-bf16":
        return {**params, "reward_precision": "bfloat16"}
    hyperparameters = params.get("hyperparameters", {})
    rollout = hyperparameters.get("n_steps", PPO_ROLLOUT)
    return {**params, "n_envs": 4, "hyperparameters": {**hyperparameters, "n_steps": rollout // 4}}


def shortened_job(domain: str, algorithm: str) -> Job:
    registered = algorithm if algorithm in ("rl", "gaifo-paper") else "cbirl"
    job = next(
        j
        for j in load_suite("paper").jobs
        if j.spec["domain"] == domain and j.spec["algorithm"] == registered and j.spec["seed"] == 0
    )
    params = job.spec["params"] if algorithm == registered else variant(job.spec["params"], algorithm)
    budget = BUDGETS[domain]
    spec = {**job.spec, "params": params, "budget": budget, "evaluation": {"every": budget, "episodes": 1}}
    return Job(job.suite, spec)


CASES = [
    (domain, algorithm)
    for domain in BUDGETS
    for algorithm in ("rl", "cbirl", "cbirl-4envs", "cbirl-bf16")
    if not (algorithm == "cbirl-4envs" and domain == "mountain-car")  # DQN: more envs change its update schedule
]


@pytest.mark.parametrize(("domain", "algorithm"), CASES)
def test_training_throughput(benchmark: Any, domain: str, algorithm: str) -> None:
    job = shortened_job(domain, algorithm)
    outcome = benchmark.pedantic(run_job, args=(job,), rounds=3, iterations=1)
    assert outcome.status == "done"
    benchmark.extra_info["env_steps_per_second"] = BUDGETS[domain] / outcome.train_seconds

"""Micro-benchmark: the harness's wrappers (fixed horizon, step counting, reward hiding) around a raw env step.

Run with `tox -e bench` (or `pytest tests/benchmarks --benchmark-only`); compare the two groups' medians as a ratio.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import pytest

from benchmark.data.domains import get_domain
from benchmark.execution.harness import StepCounter, TrainingEnv


@pytest.mark.parametrize("name", ["mountain-car", "acrobot"])
def test_raw_env(benchmark: Any, name: str) -> None:
    benchmark.group = f"env step {name}"
    env = gym.make(get_domain(name).env_id)
    benchmark(lambda: [env.reset(seed=0), *[env.step(0) for _ in range(150)]])


@pytest.mark.parametrize("name", ["mountain-car", "acrobot"])
def test_training_env(benchmark: Any, name: str) -> None:
    benchmark.group = f"env step {name}"
    counter = StepCounter(budget=10**12, checkpoints=[], on_checkpoint=None)
    env = TrainingEnv(get_domain(name).make(), counter, reveal_reward=False, evaluation_seeds=set())
    benchmark(lambda: [env.reset(seed=0), *[env.step(0) for _ in range(150)]])

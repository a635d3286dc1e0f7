"""Shared fixtures: small suites on the committed mountain-car dataset, and test-only algorithms."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from benchmark.protocol import Algorithm
from benchmark.registry import register

REPO = Path(__file__).resolve().parent.parent


@register("test-greedy")
class GreedyStepper(Algorithm):
    """Steps one env with action 0 forever, recording what it sees: tests the harness's budget and hiding."""

    def __init__(self, context) -> None:  # type: ignore[no-untyped-def]
        super().__init__(context)
        self.rewards: list[float] = []
        self.infos: list[dict] = []
        self.steps = 0

    def learn(self) -> None:
        env = self.context.make_env()
        env.reset(seed=0)
        while True:
            _, reward, _, truncated, info = env.step(0)
            self.steps += 1
            self.rewards.append(reward)
            self.infos.append(info)
            if truncated:
                env.reset()

    def predict(self, observations: np.ndarray) -> np.ndarray:
        return np.zeros(len(observations), dtype=np.int64)


@register("test-crash")
class Crash(Algorithm):
    """Raises in learn(): a job that fails."""

    def learn(self) -> None:
        raise RuntimeError("planted failure")

    def predict(self, observations: np.ndarray) -> np.ndarray:
        raise AssertionError("never evaluated")


def write_suite(path: Path, body: str) -> Path:
    path.write_text(body)
    return path


@pytest.fixture
def tiny_suite(tmp_path: Path) -> Path:
    """Two algorithms x 2 seeds on mountain-car, 400 steps, evaluated every 200 on 2 episodes."""
    return write_suite(
        tmp_path / "tiny.yaml",
        """\
name: tiny
seeds: 2
evaluation: {every: 200, episodes: 2}
tasks:
  - {domain: mountain-car, budget: 400, demonstrations: {trajectories: 1, subsample: 10}}
algorithms:
  random: {}
  test-greedy: {}
""",
    )

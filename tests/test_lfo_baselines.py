"""The observation-only baselines of the field (density, pwil, waifo, difo) and nearest-progress: their rewards'
semantics, and each learns the 10-cell chain from observed states alone."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from stable_baselines3.common.vec_env import DummyVecEnv

from algorithms.pwil import PWILParams, WassersteinReward
from benchmark.execution.harness import run_job
from benchmark.suites.spec import load_suite
from tests.toy_envs import Clock

CHAIN = """\
name: chain
seeds: [0]
evaluation: {{every: {budget}, episodes: 5}}
tasks:
  - {{domain: BenchChain-v0, horizon: 30, budget: {budget}, demonstrations: {{trajectories: 1, subsample: {k}}}}}
algorithms:
  {name}: {{params: {params}}}
"""
PPO = "hyperparameters: {n_steps: 256, batch_size: 64, learning_rate: 1.0e-3}"
LEARNS = {  # name: (subsample, budget, extra parameters)
    "density": (1, 6144, ""),
    "pwil": (3, 6144, ""),
    "waifo": (1, 6144, ""),
    "difo": (1, 6144, ", disc_lr: 1.0e-3"),
    "nearest-progress": (3, 6144, ""),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(LEARNS))
def test_it_learns_to_walk_the_chain(name: str, tmp_path: Path, chain_datasets: Path) -> None:
    k, budget, extra = LEARNS[name]
    path = tmp_path / "chain.yaml"
    path.write_text(CHAIN.format(name=name, budget=budget, k=k, params="{" + PPO + extra + "}"))
    outcome = run_job(load_suite(path, chain_datasets).jobs[0], chain_datasets)
    assert outcome.status == "done", outcome.error
    assert np.median([r["scaled_return"] for r in outcome.rows]) >= 0.9


def test_pwil_couples_each_state_with_the_nearest_expert_weight_left_and_starts_afresh_each_episode() -> None:
    # expert atoms 1 and 2 (spread 0.5: 2 and 4 standardised); the agent sits at 1 for a 2-step episode
    env = WassersteinReward(DummyVecEnv([lambda: Clock(truncate_at=2, freeze_at=0, start=1.0)]),
                            np.array([[1.0], [2.0]]), horizon=2, params=PWILParams())  # fmt: skip
    env.reset()
    rewards = [float(env.step(np.array([0]))[1][0]) for _ in range(3)]
    # step 1: its 1/2 goes to atom 1 at distance 0 -> 5; step 2: atom 1 is spent, so atom 2 at distance 2 carries
    # it: cost 1/2 x 2 = 1 -> 5 exp(-5 x 2 x 1 / 1); step 3 opens a new episode and a new coupling -> 5 again
    assert rewards == pytest.approx([5.0, 5 * np.exp(-10.0), 5.0])

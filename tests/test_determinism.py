"""Same seed, same result, for every algorithm that learns: two runs of a job end in bit-identical trained state
(weights, optimisers, buffers), and another seed does not (so the comparison can fail)."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from benchmark.execution.harness import run_job
from benchmark.suites.spec import Job, load_suite
from tests.conftest import tensors, train_here, trained_state

pytestmark = pytest.mark.slow  # processes, kills, Ray, whole learning runs

PPO = "{learner: PPO, hyperparameters: {n_steps: 64, batch_size: 32}}"
PARAMS = {
    "cbirl": PPO,
    "gaifo": PPO,
    "gail": "{learner: DQN, round_steps: 100, hyperparameters: {learning_starts: 50}}",
    "rl": PPO,
    "bco": "{pre_demo_steps: 100, alpha: 0.5, updates: 20, inverse_updates: 20}",
    "bc": "{updates: 50}",
}


def state_after(job: Job, datasets: Path) -> torch.Tensor:
    """The trained state through the real harness (the algorithm in its own process), or for one that cannot
    resume (bc, whose state() is None), its cloned policy's weights trained in this process."""
    outcome = run_job(job, datasets, inspect=True)
    assert outcome.status == "done" and outcome.inspection is not None
    state = outcome.inspection["state"]
    return torch.cat(tensors(state)) if state is not None else trained_state(train_here(job, datasets))


@pytest.mark.parametrize("name", sorted(PARAMS))
def test_same_seed_same_trained_state(name: str, tmp_path: Path, chain_datasets: Path) -> None:
    path = tmp_path / "suite.yaml"
    path.write_text(f"""\
name: determinism
seeds: [0, 1]
evaluation: {{every: 300, episodes: 1}}
tasks:
  - {{domain: BenchChain-v0, budget: 300, horizon: 30,
      demonstrations: {{trajectories: 2, subsample: 1, selection: first}}}}
algorithms:
  {name}: {{params: {PARAMS[name]}}}
""")
    seed0, seed1 = sorted(load_suite(path, chain_datasets).jobs, key=lambda job: job.spec["seed"])
    first, again = (state_after(seed0, chain_datasets) for _ in range(2))
    assert torch.equal(first, again)
    assert not torch.equal(first, state_after(seed1, chain_datasets))

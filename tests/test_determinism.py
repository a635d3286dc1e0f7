"""Same seed, same result, for every algorithm that learns: two runs of a job end in bit-identical trained state
(weights, optimisers, buffers), and another seed does not (so the comparison can fail)."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from benchmark.harness import run_job
from benchmark.protocol import Algorithm
from benchmark.spec import Job, load_suite

PPO = "{learner: PPO, hyperparameters: {n_steps: 64, batch_size: 32}}"
PARAMS = {
    "cbirl": PPO,
    "gaifo": PPO,
    "gail": "{learner: DQN, round_steps: 100, hyperparameters: {learning_starts: 50}}",
    "rl": PPO,
    "bco": "{pre_demo_steps: 100, alpha: 0.5, updates: 20, inverse_updates: 20}",
    "bc": "{updates: 50}",
}


def tensors(value: object) -> list[torch.Tensor]:
    """Every tensor in a nested state, in a fixed order."""
    if isinstance(value, torch.Tensor):
        return [value.flatten().double()]
    if isinstance(value, dict):
        return [t for key in sorted(value, key=str) for t in tensors(value[key])]
    if isinstance(value, list | tuple):
        return [t for item in value for t in tensors(item)]
    return [torch.tensor([float(value)])] if isinstance(value, int | float) and not isinstance(value, bool) else []


def trained_state(job: Job, datasets: Path, built: list[Algorithm]) -> torch.Tensor:
    assert run_job(job, datasets).status == "done"
    algorithm = built[-1]
    state = algorithm.state() if type(algorithm).state is not Algorithm.state else None
    if state is None:  # bc: offline, nothing to resume, but its cloned policy is its trained state
        state = {"policy": algorithm.cloner.policy.state_dict()}  # type: ignore[attr-defined]
    return torch.cat(tensors(state))


@pytest.mark.parametrize("name", sorted(PARAMS))
def test_same_seed_same_trained_state(name: str, tmp_path: Path, chain_datasets: Path, built: list[Algorithm]) -> None:
    path = tmp_path / "suite.yaml"
    path.write_text(f"""\
name: determinism
seeds: [0, 1]
evaluation: {{every: 300, episodes: 1}}
tasks:
  - {{domain: BenchChain-v0, budget: 300, horizon: 30, demonstrations: {{trajectories: 2, subsample: 1}}}}
algorithms:
  {name}: {{params: {PARAMS[name]}}}
""")
    seed0, seed1 = sorted(load_suite(path, chain_datasets).jobs, key=lambda job: job.spec["seed"])
    first, again = (trained_state(seed0, chain_datasets, built) for _ in range(2))
    assert torch.equal(first, again)
    assert not torch.equal(first, trained_state(seed1, chain_datasets, built))

"""What reaches each built-in algorithm: the same demonstration states for all (one rule, applied by the harness); an
observation-only one never gets an expert action or an env reward; the privileged ones get exactly what they declare
(which also shows that the spies below would catch a leak)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from benchmark.execution import harness
from benchmark.plugin import registry
from benchmark.plugin.protocol import Capability
from benchmark.plugin.registry import BUILTIN
from benchmark.suites.spec import load_suite

PPO = "{learner: PPO, hyperparameters: {n_steps: 64, batch_size: 32}}"
PARAMS = {"cbirl": PPO, "gaifo": PPO, "gail": PPO, "rl": PPO, "bco": "{pre_demo_steps: 100, updates: 10}"}


@pytest.mark.parametrize("name", sorted(BUILTIN))
def test_an_algorithm_sees_only_what_it_declares(
    name: str, tmp_path: Path, chain_datasets: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    rewards = []
    env_step = harness.TrainingEnv.step

    def spy_step(self, action):  # type: ignore[no-untyped-def]
        result = env_step(self, action)
        rewards.append(result[1])
        return result

    monkeypatch.setattr(harness.TrainingEnv, "step", spy_step)
    path = tmp_path / "suite.yaml"
    path.write_text(f"""\
name: leaks
seeds: [0]
evaluation: {{every: 256, episodes: 1}}
tasks:
  - {{domain: BenchChain-v0, budget: 256, horizon: 30, demonstrations: {{trajectories: 2, subsample: 3}}}}
algorithms:
  {name}: {{params: {PARAMS.get(name, "{}")}}}
""")
    outcome = harness.run_job(load_suite(path, chain_datasets).jobs[0], chain_datasets, inspect=True)
    assert outcome.status == "done", outcome.error
    capabilities = registry.get(name).capabilities
    seen = outcome.inspection  # what the algorithm held in its own process
    assert seen is not None and seen["expert_actions"] == (Capability.EXPERT_ACTIONS in capabilities)
    assert seen["expert_policy"] == (Capability.EXPERT_POLICY in capabilities)
    if rewards:  # the algorithm stepped its envs
        assert np.isnan(rewards).all() != (Capability.ENV_REWARD in capabilities)
    # The chain's expert reaches the last cell at step 9 of 30: kept states 0, 3, 6, 9, never the 21 frozen repeats.
    demonstrations = seen["demonstrations"]
    assert demonstrations["indices"] == [0, 1]
    kept = (np.array([0, 3, 6, 9]) / 9).astype(np.float32).tolist()
    assert [states[:, 0].tolist() for states in demonstrations["observations"]] == [kept] * 2
    if demonstrations["actions"] is not None:
        assert [actions.tolist() for actions in demonstrations["actions"]] == [[1, 1, 1]] * 2  # the goal has none

"""`gail`, the privileged adversarial reference with expert actions: it learns a tiny env and is marked privileged."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from benchmark.execution.harness import run_job
from benchmark.plugin import registry
from benchmark.plugin.protocol import Capability
from benchmark.suites.spec import load_suite

SUITE = """\
name: gail
seeds: [0]
evaluation: {every: 6144, episodes: 5}
tasks:
  - {domain: BenchChain-v0, horizon: 30, budget: 6144, demonstrations: {trajectories: 1, subsample: 1}}
algorithms:
  gail: {params: {learner: PPO, hyperparameters: {n_steps: 128, batch_size: 64, learning_rate: 1.0e-3}}}
"""


@pytest.mark.slow
def test_gail_learns_to_walk_the_chain_from_expert_actions(tmp_path: Path, chain_datasets: Path) -> None:
    path = tmp_path / "suite.yaml"
    path.write_text(SUITE)
    outcome = run_job(load_suite(path, chain_datasets).jobs[0], chain_datasets)
    assert outcome.status == "done"
    assert np.median([r["scaled_return"] for r in outcome.rows]) >= 0.9
    assert registry.get("gail").capabilities == {Capability.EXPERT_ACTIONS}

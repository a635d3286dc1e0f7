"""`bc`, the privileged behavioural-cloning reference: it learns from expert actions, and only it gets them."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from benchmark import registry
from benchmark.harness import run_job
from benchmark.protocol import Capability
from benchmark.spec import load_suite

SUITE = """\
name: bc
seeds: [0]
evaluation: {every: 100, episodes: 10}
tasks:
  - {domain: mountain-car, budget: 100, demonstrations: {trajectories: 20, subsample: 1}}
algorithms:
  bc: {}
  random: {}
"""


def test_bc_clones_twenty_demonstrations_of_mountain_car(tmp_path: Path) -> None:
    path = tmp_path / "suite.yaml"
    path.write_text(SUITE)
    job = next(j for j in load_suite(path).jobs if j.spec["algorithm"] == "bc")
    outcome = run_job(job)
    assert outcome.status == "done"
    assert np.median([r["scaled_return"] for r in outcome.rows]) >= 0.8
    assert {r["env_steps"] for r in outcome.rows} == {0}  # offline: no env step used


def test_only_algorithms_that_declare_it_see_expert_actions(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    seen = {}
    for name in ("bc", "random"):
        cls = registry.get(name)
        original = cls.__init__

        def spy(self, context, original=original, name=name):  # type: ignore[no-untyped-def]
            seen[name] = context.demonstrations.actions
            original(self, context)

        monkeypatch.setattr(cls, "__init__", spy)
    path = tmp_path / "suite.yaml"
    path.write_text(SUITE.replace("trajectories: 20", "trajectories: 1").replace("episodes: 10", "episodes: 1"))
    for job in load_suite(path).jobs:
        run_job(job)
    assert Capability.EXPERT_ACTIONS in registry.get("bc").capabilities
    assert seen["bc"] is not None and seen["bc"].shape == (1, 200)
    assert seen["random"] is None

"""`bc`, the privileged behavioural-cloning reference: it learns mountain-car from twenty demonstrations."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from benchmark.execution.harness import run_job
from benchmark.suites.spec import load_suite

SUITE = """\
name: bc
seeds: [0]
evaluation: {every: 100, episodes: 10}
tasks:
  - {domain: mountain-car, budget: 100, demonstrations: {trajectories: 20, subsample: 1}}
algorithms:
  bc: {}
"""


def test_bc_clones_twenty_demonstrations_of_mountain_car(tmp_path: Path) -> None:
    path = tmp_path / "suite.yaml"
    path.write_text(SUITE)
    job = next(j for j in load_suite(path).jobs if j.spec["algorithm"] == "bc")
    outcome = run_job(job)
    assert outcome.status == "done"
    assert np.median([r["scaled_return"] for r in outcome.rows]) >= 0.8
    assert {r["env_steps"] for r in outcome.rows} == {0}  # offline: no env step used

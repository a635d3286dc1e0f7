"""`bco`: the inverse dynamics model recovers true actions, BCO(alpha) learns tiny discrete and continuous envs from
observed states, every interaction counts against the budget, and the same seed gives the same rows."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from algorithms.bco import BCOParams, Interactions, InverseDynamics
from benchmark.data.domains import get_domain
from benchmark.execution.harness import run_job
from benchmark.suites.spec import Job, load_suite
from tests.conftest import tensors


def random_transitions(domain: str, steps: int, horizon: int | None = None) -> tuple[np.ndarray, ...]:
    env = get_domain(domain, horizon).make()
    env.action_space.seed(0)
    interactions = Interactions(env, seed=0, episodes=[])
    interactions.collect(steps, lambda _: env.action_space.sample())
    return interactions.strided_pairs(1)


@pytest.mark.parametrize("domain, horizon", [("mountain-car", None), ("Pendulum-v1", 200)])
def test_the_inverse_model_recovers_true_actions_on_held_out_transitions(domain: str, horizon: int | None) -> None:
    torch.manual_seed(0)
    starts, ends, actions = random_transitions(domain, 6000, horizon)
    train, held_out = slice(0, 5000), slice(5000, None)
    space = get_domain(domain, horizon).make().action_space
    model = InverseDynamics(starts.shape[1], space, BCOParams(), seed=0)
    model.fit(starts[train], ends[train], actions[train])
    inferred = model.infer(starts[held_out], ends[held_out])
    if domain == "mountain-car":  # three discrete pushes, exactly identifiable from the change of velocity
        assert np.mean(inferred == actions[held_out]) >= 0.95
    else:  # torque in [-2, 2]; guessing uniformly would err by 1.33 on average
        assert np.mean(np.abs(inferred - actions[held_out])) <= 0.15


SUITE = """\
name: bco
seeds: [0]
evaluation: {{every: {budget}, episodes: 5}}
tasks:
  - {{domain: {domain}, budget: {budget}, horizon: 30, demonstrations: {{trajectories: 1, subsample: {k}}}}}
algorithms:
  bco: {{params: {{pre_demo_steps: 300, alpha: 0.5, updates: 200, inverse_updates: 300}}}}
"""


def bco_job(tmp_path: Path, datasets: Path, domain: str = "BenchChain-v0", k: int = 1, budget: int = 900) -> Job:
    path = tmp_path / "suite.yaml"
    path.write_text(SUITE.format(domain=domain, k=k, budget=budget))
    return load_suite(path, datasets).jobs[0]


@pytest.mark.slow
@pytest.mark.parametrize(
    "domain, k",
    [("BenchChain-v0", 1), ("BenchChain-v0", 3), ("BenchLine-v0", 1)],
    ids=["discrete", "discrete-3-step", "continuous"],
)
def test_bco_learns_to_walk_from_observed_states(tmp_path: Path, chain_datasets: Path, domain: str, k: int) -> None:
    outcome = run_job(bco_job(tmp_path, chain_datasets, domain, k), chain_datasets)
    assert outcome.status == "done"
    assert np.median([r["scaled_return"] for r in outcome.rows]) >= 0.9


def test_every_interaction_counts_and_same_seed_same_policy(tmp_path: Path, chain_datasets: Path) -> None:
    job = bco_job(tmp_path, chain_datasets, budget=600)
    job = Job(job.suite, {**job.spec, "evaluation": {"every": 150, "episodes": 2}})
    runs = [run_job(Job(job.suite, {**job.spec, "seed": seed}), chain_datasets, inspect=True) for seed in (0, 0, 1)]
    # random play up to 300, then one post-demonstration iteration of 150 steps each: evaluated at the step counts
    assert sorted({(r["step"], r["env_steps"]) for r in runs[0].rows}) == [(s, s) for s in (150, 300, 450, 600)]
    assert [r["return"] for r in runs[0].rows] == [r["return"] for r in runs[1].rows]
    weights = [torch.cat(tensors(run.inspection["state"])) for run in runs]  # type: ignore[index]
    assert torch.equal(weights[0], weights[1])
    assert not torch.equal(weights[0], weights[2])  # the comparison can fail: another seed, another policy

"""The harness: runs one job. It owns the budget, the evaluation schedule and the true reward; the algorithm owns
only its learning (see benchmark.protocol)."""

from __future__ import annotations

import contextlib
import random
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from benchmark import datasets, experts
from benchmark.domains import Domain, get_domain
from benchmark.protocol import Algorithm, BudgetExhausted, Capability, TrainingContext
from benchmark.spec import Job

EVALUATION_STREAM = 1  # SeedSequence spawn keys: evaluation resets never share seeds with anything else


@dataclass
class StepCounter:
    """Env steps of all training envs of one job, and the checkpoints at which the harness evaluates."""

    budget: int
    checkpoints: list[int]
    on_checkpoint: Callable[[int], None]
    used: int = 0

    def tick(self) -> None:
        """Count one step before it is taken; refuse it past the budget."""
        if self.used >= self.budget:
            raise BudgetExhausted(f"the budget of {self.budget} env steps is spent")
        self.used += 1

    def after_step(self) -> None:
        while self.checkpoints and self.checkpoints[0] <= self.used:
            self.on_checkpoint(self.checkpoints.pop(0))


class TrainingEnv(gym.Wrapper):
    """A training env of one job: counts steps, triggers evaluations, hides the reward and info unless allowed."""

    def __init__(self, env: gym.Env, counter: StepCounter, reveal_reward: bool) -> None:
        super().__init__(env)
        self._counter = counter
        self._reveal_reward = reveal_reward

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict]:
        self._counter.tick()
        obs, reward, terminated, truncated, info = self.env.step(action)
        if not self._reveal_reward:
            reward, info = float("nan"), {}
        self._counter.after_step()
        return obs, reward, terminated, truncated, info


def evaluation_seeds(seed: int, episodes: int) -> list[int]:
    """Reset seeds of the evaluation episodes of a job: the same at every checkpoint, distinct across job seeds."""
    return [int(s) for s in np.random.SeedSequence([seed, EVALUATION_STREAM]).generate_state(episodes)]


def evaluate(domain: Domain, algorithm: Algorithm, seeds: list[int]) -> np.ndarray:
    """Returns (one per seed) of the algorithm's deterministic policy with the true reward."""
    return experts.rollout(domain, algorithm.predict, seeds)["rewards"].sum(axis=1)


def seed_everything(seed: int) -> None:
    import torch

    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)
    # One thread per job: results do not depend on the executor, and parallel workers do not oversubscribe cores.
    torch.set_num_threads(1)


@dataclass
class JobOutcome:
    """What a finished job hands back to the driver."""

    job: Job
    status: str  # "done" or "failed"
    rows: list[dict[str, Any]] = field(default_factory=list)
    error: str | None = None
    traceback: str | None = None
    started: float = 0.0
    finished: float = 0.0
    train_seconds: float = 0.0
    eval_seconds: float = 0.0
    resumed_from: int = 0  # env steps a checkpoint had already done (0: started afresh)


def run_job(job: Job, dataset_root: Path | None = None, checkpoint: Path | None = None) -> JobOutcome:
    """Train one algorithm on one task for its budget, evaluating on schedule; rows are one per evaluation episode.

    With `checkpoint`, a resumable algorithm's state is saved there at every evaluation before the last, and a job
    that finds one continues from it: the evaluations already done are kept, not repeated.
    """
    from benchmark import checkpoints as saved
    from benchmark import registry

    started = time.time()
    spec = job.spec
    seed_everything(spec["seed"])
    cls = registry.get(spec.get("plugin", spec["algorithm"]))
    domain = get_domain(spec["domain"], spec["horizon"])
    dataset = datasets.load(spec["domain"], dataset_root)
    if dataset.digest != spec["dataset_sha256"]:
        raise datasets.DatasetError(f"{dataset.path}: the dataset changed since the suite was expanded")
    capabilities = cls.capabilities
    demos = spec["demonstrations"]
    subsample = 1 if Capability.FULL_TRAJECTORIES in capabilities else demos["subsample"]
    view = dataset.view(demos["trajectories"], subsample, with_actions=Capability.EXPERT_ACTIONS in capabilities)

    budget, every = spec["budget"], spec["evaluation"]["every"]
    checkpoints = [*range(every, budget + 1, every), *([budget] if budget % every else [])]
    seeds = evaluation_seeds(spec["seed"], spec["evaluation"]["episodes"])
    rows: list[dict[str, Any]] = []
    eval_seconds = 0.0
    algorithm: Algorithm | None = None

    def on_checkpoint(step: int) -> None:
        nonlocal eval_seconds
        t0 = time.time()
        returns = evaluate(domain, algorithm, seeds)  # type: ignore[arg-type]
        eval_seconds += time.time() - t0
        scaled = dataset.scaled(returns)
        for episode, (ret, sc) in enumerate(zip(returns, scaled, strict=False)):
            rows.append(
                {
                    "step": step,
                    "env_steps": counter.used,
                    "episode": episode,
                    "return": float(ret),
                    "scaled_return": float(sc),
                    "wall_time": time.time() - started,
                }
            )
        if checkpoint is not None and step < budget and (state := algorithm.state()) is not None:  # type: ignore[union-attr]
            saved.save(checkpoint, job.id, counter.used, rows, state)

    counter = StepCounter(budget, checkpoints, on_checkpoint)
    probe = domain.make()
    context = TrainingContext(
        domain=domain,
        make_env=lambda: TrainingEnv(domain.make(), counter, Capability.ENV_REWARD in capabilities),
        observation_space=probe.observation_space,
        action_space=probe.action_space,
        demonstrations=view,
        seed=spec["seed"],
        budget=budget,
        params=cls.Params.model_validate(spec["params"], strict=False),
        expert_policy=experts.expert_policy(dataset, domain) if Capability.EXPERT_POLICY in capabilities else None,
    )
    algorithm = cls(context)
    resumed = saved.load(checkpoint, job.id) if checkpoint is not None else None
    if resumed is not None:
        algorithm.load_state(resumed["algorithm"], resumed["steps"])
        rows.extend(resumed["rows"])
        counter.used = resumed["steps"]
        counter.checkpoints = [c for c in counter.checkpoints if c > counter.used]
        saved.restore_random_states(resumed["random"])
    with contextlib.suppress(BudgetExhausted):
        algorithm.learn()
    # An algorithm that stopped early (or never steps, like `random`) is evaluated at every remaining checkpoint.
    while counter.checkpoints:
        on_checkpoint(counter.checkpoints.pop(0))
    finished = time.time()
    return JobOutcome(
        job,
        "done",
        rows,
        started=started,
        finished=finished,
        train_seconds=finished - started - eval_seconds,
        eval_seconds=eval_seconds,
        resumed_from=resumed["steps"] if resumed else 0,
    )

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

from benchmark import datasets, experts, guard, provenance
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


class TrainingEnv(gym.Env):
    """A training env of one job: counts steps, triggers evaluations, hides the reward and info unless allowed.

    Not a gym.Wrapper on purpose: it exposes no inner env (`.env`, `.unwrapped`) whose steps would go uncounted.
    """

    def __init__(self, env: gym.Env, counter: StepCounter, reveal_reward: bool) -> None:
        self.__env = env
        self.observation_space, self.action_space = env.observation_space, env.action_space
        self._counter = counter
        self._reveal_reward = reveal_reward

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[Any, dict]:
        obs, info = self.__env.reset(seed=seed, options=options)
        return obs, info if self._reveal_reward else {}

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict]:
        self._counter.tick()
        obs, reward, terminated, truncated, info = self.__env.step(action)
        if not self._reveal_reward:
            reward, info = float("nan"), {}
        self._counter.after_step()
        return obs, reward, terminated, truncated, info

    def close(self) -> None:
        self.__env.close()


def evaluation_seeds(seed: int, episodes: int) -> list[int]:
    """Reset seeds of the evaluation episodes of a job: the same at every checkpoint, distinct across job seeds."""
    return [int(s) for s in np.random.SeedSequence([seed, EVALUATION_STREAM]).generate_state(episodes)]


def evaluate(domain: Domain, algorithm: Algorithm, seeds: list[int]) -> np.ndarray:
    """Returns (one per seed) of the algorithm's deterministic policy with the true reward."""
    with guard.harness_made():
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
    diagnostics: list[dict[str, Any]] = field(default_factory=list)  # step, name, value: what context.log got
    started: float = 0.0
    finished: float = 0.0
    train_seconds: float = 0.0
    eval_seconds: float = 0.0
    resumed_from: int = 0  # env steps a checkpoint had already done (0: started afresh)
    code: dict[str, str | None] = field(default_factory=dict)  # provenance.code_fingerprint of the code that ran


def run_job(
    job: Job,
    dataset_root: Path | None = None,
    checkpoint: Path | None = None,
    inspect: Callable[[Algorithm], None] | None = None,
) -> JobOutcome:
    """Train one algorithm on one task for its budget, evaluating on schedule.

    With `checkpoint`, a resumable algorithm's state is saved there at every evaluation before the last, and a job
    that finds one continues from it: the evaluations already done are kept, not repeated, and `wall_time` goes on
    from the time the interrupted run had spent.

    Args:
        job: the job.
        dataset_root: the datasets folder (None: the shipped one).
        checkpoint: the job's checkpoint file, or None.
        inspect: called with the trained algorithm (benchmark.conformance), or None.

    Returns:
        The outcome: one row per evaluation episode, the diagnostics, timings and the code's fingerprint.

    Raises:
        DatasetError: the dataset changed since the suite was expanded."""
    from benchmark import checkpoints as saved
    from benchmark import registry

    clock = time.time()
    spec = job.spec
    seed_everything(spec["seed"])
    cls = registry.get(spec.get("plugin", spec["algorithm"]))
    domain = get_domain(spec["domain"], spec["horizon"])
    dataset = datasets.load(spec["domain"], dataset_root, spec.get("dataset"), spec.get("expert", "ours"))
    if dataset.digest != spec["dataset_sha256"]:
        raise datasets.DatasetError(f"{dataset.path}: the dataset changed since the suite was expanded")
    capabilities = cls.capabilities
    demos = spec["demonstrations"]
    subsample = 1 if Capability.FULL_TRAJECTORIES in capabilities else demos["subsample"]
    view = dataset.view(
        demos["indices"], subsample, Capability.EXPERT_ACTIONS in capabilities, demos.get("keep", "every-kth")
    )

    budget, every = spec["budget"], spec["evaluation"]["every"]
    checkpoints = [*range(every, budget + 1, every), *([budget] if budget % every else [])]
    seeds = evaluation_seeds(spec["seed"], spec["evaluation"]["episodes"])
    rows: list[dict[str, Any]] = []
    diagnostics: list[dict[str, Any]] = []
    eval_seconds, spent_before = 0.0, 0.0  # spent_before: seconds of the run a checkpoint continues
    algorithm: Algorithm | None = None

    def elapsed() -> float:
        return spent_before + time.time() - clock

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
                    "wall_time": elapsed(),
                }
            )
        if checkpoint is not None and step < budget and (state := algorithm.state()) is not None:  # type: ignore[union-attr]
            saved.save(checkpoint, job.id, counter.used, rows, state, diagnostics, elapsed())

    def make_env() -> gym.Env:
        with guard.harness_made():
            env = domain.make(spec.get("episode_end", "truncation"))
            return TrainingEnv(env, counter, Capability.ENV_REWARD in capabilities)

    def log(name: str, value: float) -> None:
        diagnostics.append({"step": counter.used, "name": name, "value": float(value)})

    counter = StepCounter(budget, checkpoints, on_checkpoint)
    probe = domain.make()
    context = TrainingContext(
        make_env=make_env,
        observation_space=probe.observation_space,
        action_space=probe.action_space,
        horizon=domain.horizon,
        demonstrations=view,
        seed=spec["seed"],
        budget=budget,
        params=cls.Params.model_validate(spec["params"], strict=False),
        expert_policy=experts.expert_policy(dataset, domain) if Capability.EXPERT_POLICY in capabilities else None,
        log=log,
    )
    probe.close()
    resumed = saved.load(checkpoint, job.id) if checkpoint is not None else None
    with guard.enforced(spec["algorithm"]):
        algorithm = cls(context)
        if resumed is not None:
            algorithm.load_state(resumed["algorithm"], resumed["steps"])
            rows.extend(resumed["rows"])
            diagnostics.extend(resumed["diagnostics"])
            spent_before = resumed["seconds"]
            counter.used = resumed["steps"]
            counter.checkpoints = [c for c in counter.checkpoints if c > counter.used]
            saved.restore_random_states(resumed["random"])
        with contextlib.suppress(BudgetExhausted):
            algorithm.learn()
        # An algorithm that stopped early (or never steps, like `random`) is evaluated at every remaining checkpoint.
        while counter.checkpoints:
            on_checkpoint(counter.checkpoints.pop(0))
        if inspect is not None:
            inspect(algorithm)
    finished = time.time()
    return JobOutcome(
        job,
        "done",
        rows,
        diagnostics=diagnostics,
        started=clock,
        finished=finished,
        train_seconds=finished - clock - eval_seconds,
        eval_seconds=eval_seconds,
        resumed_from=resumed["steps"] if resumed else 0,
        code=provenance.code_fingerprint(cls),
    )

"""The harness: runs one job. It owns the budget, the evaluation schedule and the true reward; the algorithm owns
only its learning (see benchmark.plugin.protocol)."""

from __future__ import annotations

import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from benchmark import provenance
from benchmark.data import datasets, experts
from benchmark.data.domains import Domain, get_domain
from benchmark.execution import sandbox
from benchmark.execution.guard import ProtocolViolation
from benchmark.plugin.protocol import BudgetExhausted, Capability
from benchmark.results.store import JobOutcome
from benchmark.suites.spec import Job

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
    """A training env of one job, in the harness's process: counts steps, triggers evaluations, hides the reward and
    info unless allowed, and refuses the evaluation episodes' reset seeds. The algorithm steps it from its own process
    through benchmark.execution.sandbox; nothing of it is reachable there."""

    def __init__(self, env: gym.Env, counter: StepCounter, reveal_reward: bool, evaluation_seeds: set[int]) -> None:
        self.__env = env
        self.observation_space, self.action_space = env.observation_space, env.action_space
        self._counter = counter
        self._reveal_reward = reveal_reward
        self._evaluation_seeds = evaluation_seeds

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[Any, dict]:
        if seed in self._evaluation_seeds:
            raise ProtocolViolation(f"the training env was reset with seed {seed}, one of the evaluation episodes'")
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


class InvalidActions(ValueError):
    """predict() returned something that is not one action of the action space per observation."""


def checked_actions(actions: np.ndarray, count: int, space: gym.Space) -> np.ndarray:
    """`actions` if it holds `count` actions of `space`, else InvalidActions saying what came back."""
    actions = np.asarray(actions)
    if len(actions) != count or actions.shape[1:] != space.shape or not all(space.contains(a) for a in actions):
        shown = f"shape {actions.shape}, dtype {actions.dtype}, first {actions.flat[0] if actions.size else None}"
        raise InvalidActions(f"predict() on {count} observations returned {shown}; expected {count} actions of {space}")
    return actions


def evaluation_seeds(seed: int, episodes: int) -> list[int]:
    """Reset seeds of the evaluation episodes of a job: the same at every checkpoint, distinct across job seeds."""
    return [int(s) for s in np.random.SeedSequence([seed, EVALUATION_STREAM]).generate_state(episodes)]


def evaluate(
    domain: Domain, predict: Callable[[np.ndarray], np.ndarray], seeds: list[int], space: gym.Space
) -> np.ndarray:
    """Returns of a deterministic policy with the true reward, on freshly made envs of the domain.

    Args:
        domain: the domain.
        predict: the policy (the algorithm's, asked in its own process).
        seeds: reset seeds, one episode each.
        space: the action space every action must belong to (else InvalidActions).

    Returns:
        One return per seed."""
    rollout = experts.rollout(domain, lambda obs: checked_actions(predict(obs), len(obs), space), seeds)
    return rollout["rewards"].sum(axis=1)


def run_job(
    job: Job, dataset_root: Path | None = None, checkpoint: Path | None = None, inspect: bool = False
) -> JobOutcome:
    """Train one algorithm on one task for its budget, in its own process (sandbox), evaluating on schedule.

    With `checkpoint`, a resumable algorithm's state is saved there at every evaluation before the last, and a job
    that finds one written by the same code continues from it: the evaluations already done are kept, not repeated,
    and `wall_time` goes on from the time the interrupted run had spent.

    Args:
        job: the job.
        dataset_root: the datasets folder (None: the shipped one).
        checkpoint: the job's checkpoint file, or None.
        inspect: ask the trained algorithm for `bench check`'s probes (conformance), kept in `inspection`.

    Returns:
        The outcome: one row per evaluation episode, the diagnostics, timings and the code's fingerprint.

    Raises:
        DatasetError: the dataset changed since the suite was expanded.
        ProtocolViolation: the algorithm reached for what its task does not give it.
        ChildFailed: the algorithm raised (or its process died)."""
    from benchmark.execution import checkpoints as saved
    from benchmark.plugin import registry

    clock = time.time()
    spec = job.spec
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
    code = provenance.code_fingerprint(cls)

    budget, every = spec["budget"], spec["evaluation"]["every"]
    checkpoints = [*range(every, budget + 1, every), *([budget] if budget % every else [])]
    seeds = evaluation_seeds(spec["seed"], spec["evaluation"]["episodes"])
    rows: list[dict[str, Any]] = []
    diagnostics: list[dict[str, Any]] = []
    eval_seconds, spent_before = 0.0, 0.0  # spent_before: seconds of the run a checkpoint continues

    def elapsed() -> float:
        return spent_before + time.time() - clock

    def on_checkpoint(step: int) -> None:
        nonlocal eval_seconds
        t0 = time.time()
        returns = evaluate(domain, child.predict, seeds, probe.action_space)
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
        if checkpoint is not None and step < budget:
            state, random_states = sandbox.tensors_from_bytes(child.ask(sandbox.STATE))
            if state is not None:
                saved.save(
                    checkpoint, job.id, counter.used, rows, state, diagnostics, elapsed(), random_states, code["code"]
                )

    envs: list[TrainingEnv] = []
    reveal = Capability.ENV_REWARD in capabilities
    expert = experts.expert_policy(dataset, domain) if Capability.EXPERT_POLICY in capabilities else None

    def serve(op: int, payload: bytes) -> tuple[int, bytes]:
        """The child's requests: its training envs, and the expert's actions where it declared the need."""
        if op == sandbox.STEP:
            env, action = sandbox.decode_env_request(payload, envs)
            try:
                return sandbox.encode_step(env.step(action))
            except BudgetExhausted as spent:
                return sandbox.BUDGET, str(spent).encode()
        if op == sandbox.RESET:
            env, (seed, options) = sandbox.decode_env_request(payload, envs)
            return sandbox.REPLY, sandbox.to_child(env.reset(seed=seed, options=options))
        if op == sandbox.MAKE_ENV:
            envs.append(TrainingEnv(domain.make(spec.get("episode_end", "truncation")), counter, reveal, set(seeds)))
            return sandbox.REPLY, sandbox.to_child(len(envs) - 1)
        if op == sandbox.CLOSE:
            sandbox.decode_env_request(payload, envs)[0].close()
            return sandbox.REPLY, b""
        if op == sandbox.EXPERT and expert is not None:
            return sandbox.REPLY, sandbox.encode_value(np.asarray(expert(sandbox.decode_value(payload, safe=True))))
        raise ProtocolViolation(f"algorithm {spec['algorithm']!r} sent a request the harness does not serve ({op})")

    def log(name: str, value: float) -> None:
        diagnostics.append({"step": counter.used, "name": name, "value": value})

    counter = StepCounter(budget, checkpoints, on_checkpoint)
    probe = domain.make()
    probe.close()
    resumed, note = saved.load(checkpoint, job.id, code["code"]) if checkpoint is not None else (None, None)
    if resumed is not None:
        rows.extend(resumed["rows"])
        diagnostics.extend(resumed["diagnostics"])
        spent_before = resumed["seconds"]
        counter.used = resumed["steps"]
        counter.checkpoints = [c for c in counter.checkpoints if c > counter.used]
    setup = {
        "algorithm": spec["algorithm"],
        "plugin": spec.get("plugin", spec["algorithm"]),
        "module": cls.__module__,
        "path": sys.path,
        "capabilities": sorted(c.value for c in capabilities),
        "params": spec["params"],
        "demonstrations": view,
        "observation_space": probe.observation_space,
        "action_space": probe.action_space,
        "horizon": domain.horizon,
        "seed": spec["seed"],
        "budget": budget,
        "protected": sandbox.protected_folders(dataset_root, dataset.path, checkpoint),
        "resume": None
        if resumed is None
        else sandbox.tensors_to_bytes({k: resumed[k] for k in ("steps", "random", "algorithm")}),
        "inspect": inspect,
    }
    inspection = None
    with sandbox.one_cpu():
        child = sandbox.Sandbox(setup, serve, log, {"TMPDIR": tempfile.gettempdir()})
        try:
            child.run()
            # An algorithm that stopped early (or never steps, like `random`) is evaluated at every remaining
            # checkpoint.
            while counter.checkpoints:
                on_checkpoint(counter.checkpoints.pop(0))
            if inspect:
                inspection = sandbox.tensors_from_bytes(child.ask(sandbox.INSPECT, str(counter.used).encode()))
            child.close()
        finally:
            child.kill()
            for env in envs:
                env.close()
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
        code=child.code or code,
        inspection=inspection,
        note=note,
    )

"""The harness protocol: what an algorithm plugin receives and what it must provide.

An algorithm is a class with a pydantic `Params` model, a set of `capabilities` and two methods:

- `learn()`: train in envs made by `context.make_env()` until the harness stops it. Every env step counts against
  the budget; the step after the last one raises `BudgetExhausted`, which the harness catches, so a learner can
  simply be asked for more steps than the budget (SB3's rollouts overshoot) and is cut off exactly.
- `predict(observations)`: deterministic actions for a batch of observations. The harness calls it, with the true
  reward on separately seeded envs, every `evaluation.every` env steps, from inside the env step that reaches the
  checkpoint (as SB3's EvalCallback does), so evaluations fall at exact step counts for every learner.

By default the envs hide the reward (it is NaN, so a learner that uses it by mistake fails loudly) and the info dict,
and the demonstrations hold observations only, subsampled as the task says. An algorithm that needs more declares it
in `capabilities`; results and reports mark it as a privileged reference. While an algorithm is built and trains,
the harness refuses any gymnasium env it makes itself and any dataset it loads (benchmark.execution.guard).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from pydantic import BaseModel, ConfigDict

from benchmark.data.datasets import Demonstrations


class Capability(StrEnum):
    """What an algorithm may use beyond observation-only demonstrations and a reward-free env."""

    ENV_REWARD = "env_reward"  # the environment's true reward during training
    EXPERT_ACTIONS = "expert_actions"  # the expert's actions in the demonstrations
    FULL_TRAJECTORIES = "full_trajectories"  # every expert state, whatever the task's subsample
    EXPERT_POLICY = "expert_policy"  # the expert policy itself


class BudgetExhausted(Exception):
    """Raised by a training env on the step after the budget is spent; the harness catches it."""


class Params(BaseModel):
    """Base of algorithm parameters: unknown keys are refused, types are checked."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


def _ignore(name: str, value: float) -> None:
    pass


@dataclass(frozen=True)
class TrainingContext:
    """Everything an algorithm gets for one job (docs/plugin-api.md describes each field)."""

    make_env: Callable[[], gym.Env]
    """A new training env of the task: fixed horizon, reward NaN and info empty (unless declared), every step
    counted against the budget."""
    observation_space: gym.Space
    action_space: gym.Space
    horizon: int
    """Steps of every episode (the fixed horizon)."""
    demonstrations: Demonstrations
    """The expert's kept states (and actions, if declared), per trajectory."""
    seed: int
    """Seed every generator of the algorithm from this; the harness has already seeded random, numpy and torch."""
    budget: int
    """Env steps of training, all training envs together."""
    params: Params
    """The algorithm's validated parameters."""
    expert_policy: Callable[[np.ndarray], np.ndarray] | None = None
    """Only with Capability.EXPERT_POLICY."""
    log: Callable[[str, float], None] = _ignore
    """Record a training diagnostic (a loss, an accuracy) at the current env step: stored beside the job's rows."""


class Algorithm(ABC):
    """Base class of algorithm plugins; subclasses register with `benchmark.plugin.registry.register`."""

    Params: ClassVar[type[Params]] = Params
    capabilities: ClassVar[frozenset[Capability]] = frozenset()
    observation_spaces: ClassVar[tuple[type[gym.Space], ...]] = (gym.spaces.Box,)
    """The observation spaces it can learn in (as SB3's supported spaces); a suite with another is refused."""
    action_spaces: ClassVar[tuple[type[gym.Space], ...]] = (gym.spaces.Discrete, gym.spaces.Box)
    """The action spaces it can act in."""

    def __init__(self, context: TrainingContext) -> None:
        self.context = context
        self.params = context.params

    @abstractmethod
    def learn(self) -> None:
        """Train until the budget is spent (the harness then raises BudgetExhausted) or the algorithm is done."""

    @abstractmethod
    def predict(self, observations: np.ndarray) -> np.ndarray:
        """Deterministic actions, num_envs x [act_dim], for observations, num_envs x obs_dim."""

    def state(self) -> dict[str, Any] | None:
        """Everything needed to continue training from this point, as tensors, numbers, strings and dicts or lists
        of them (checkpoints load with torch's weights_only); None (the default) if the algorithm cannot resume,
        in which case an interrupted job restarts from scratch."""
        return None

    def load_state(self, state: dict[str, Any], steps_used: int) -> None:
        """Continue from `state()`'s output; `steps_used` env steps of the budget are already spent, and learn()
        must only use the rest."""
        raise NotImplementedError(f"{type(self).__name__} cannot resume from a checkpoint")

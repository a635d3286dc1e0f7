"""Building stable-baselines3 learners from a suite's typed parameters."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
from pydantic import Field
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

from benchmark.protocol import Params

LEARNERS = ("PPO", "A2C", "DQN", "SAC", "TD3", "DDPG")


class LearnerParams(Params):
    """The RL learner that optimises a policy, and its hyperparameters."""

    learner: str = Field("PPO", pattern="^(" + "|".join(LEARNERS) + ")$")
    """stable-baselines3 algorithm class."""
    hyperparameters: dict[str, Any] = Field(default_factory=dict)
    """Keyword arguments of the SB3 constructor (e.g. n_steps, learning_rate, policy_kwargs)."""
    n_envs: int = Field(1, ge=1)
    """Parallel training envs (in-process DummyVecEnv: the harness counts their steps)."""


def make_vec_env(make_env: Callable[[], gym.Env], n_envs: int) -> VecEnv:
    # In-process on purpose: the harness counts steps and triggers evaluations in the env, which a subprocess
    # env would hide from it; with one thread per job there is no core to gain anyway.
    return DummyVecEnv([make_env] * n_envs)


def make_learner(params: LearnerParams, env: VecEnv, seed: int) -> BaseAlgorithm:
    import stable_baselines3

    cls = getattr(stable_baselines3, params.learner)
    return cls("MlpPolicy", env, seed=seed, device="cpu", verbose=0, **params.hyperparameters)

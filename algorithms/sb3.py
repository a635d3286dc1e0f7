"""Building stable-baselines3 learners from a suite's typed parameters."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import torch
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


REPLAY_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def learn_rest(model: BaseAlgorithm, budget: int, **kwargs: Any) -> None:
    """model.learn for the budget not yet used (all of it, unless resumed from a checkpoint)."""
    model.learn(total_timesteps=budget - model.num_timesteps, reset_num_timesteps=model.num_timesteps == 0, **kwargs)


def _attribute(model: BaseAlgorithm, dotted: str) -> Any:
    for name in dotted.split("."):
        model = getattr(model, name)
    return model


def learner_state(model: BaseAlgorithm) -> dict[str, Any]:
    """Weights and optimiser states (those SB3's own save() writes) and an off-policy learner's replay buffer, as
    tensors. The rollout in progress and the env's episode are not included: a resumed learner starts a new one."""
    from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

    names, _ = model._get_torch_save_params()
    state: dict[str, Any] = {"torch": {name: _attribute(model, name).state_dict() for name in names}}
    if isinstance(model, OffPolicyAlgorithm):
        buffer = model.replay_buffer
        stored = buffer.buffer_size if buffer.full else buffer.pos
        state["replay"] = {name: torch.from_numpy(getattr(buffer, name)[:stored].copy()) for name in REPLAY_ARRAYS}
        state["replay"] |= {"pos": buffer.pos, "full": buffer.full}
    return state


def load_learner_state(model: BaseAlgorithm, state: dict[str, Any], steps_used: int) -> None:
    from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

    for name, values in state["torch"].items():
        _attribute(model, name).load_state_dict(values)
    model.num_timesteps = steps_used
    model._n_calls = steps_used // model.n_envs  # DQN's target-network schedule counts vectorised steps
    if isinstance(model, OffPolicyAlgorithm):
        buffer, replay = model.replay_buffer, state["replay"]
        for name in REPLAY_ARRAYS:
            values = replay[name].numpy()
            getattr(buffer, name)[: len(values)] = values
        buffer.pos, buffer.full = replay["pos"], replay["full"]

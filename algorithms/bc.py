"""`bc`: behavioural cloning with the expert's real actions (Pomerleau 1991; Bain & Sammut 1995), on imitation's BC.

A privileged reference: it sees expert actions, which the observation-only algorithms never get. With subsample k
it clones the actions taken in the kept states 0, k, 2k, ... only, the action-level imitation that incomplete
trajectories starve. It uses no env step; the harness evaluates the cloned policy at every checkpoint.
"""

from __future__ import annotations

import warnings
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from pydantic import Field

from benchmark.plugin.protocol import Algorithm, Capability, Params, TrainingContext
from benchmark.plugin.registry import register
from benchmark.plugin.search import Dimension, Float, Int


class BCParams(Params):
    updates: int = Field(3000, ge=1)
    """Gradient steps of supervised learning (imitation's n_batches): epochs mean little on a few dozen states."""
    batch_size: int = Field(32, ge=1)
    """Minibatch size; capped at the number of state-action pairs."""
    learning_rate: float = Field(1e-3, gt=0)
    """Adam learning rate."""
    net_arch: list[int] = Field(default_factory=lambda: [32, 32])
    """Hidden layers of the policy (imitation's default FeedForward32Policy is [32, 32])."""

    search_space: ClassVar[dict[str, Dimension]] = {
        "learning_rate": Float(1e-4, 1e-2, log=True),
        "updates": Int(500, 10_000, log=True),
    }
    """What `bench tune` searches (benchmark.execution.tuning)."""


def transitions(observations: np.ndarray, actions: np.ndarray) -> Any:
    """imitation's Transitions for (state, action) pairs; BC reads obs and acts only, the rest is filler."""
    from imitation.data import types

    return types.Transitions(
        obs=observations,
        acts=actions,
        infos=np.array([{}] * len(observations)),
        next_obs=observations,
        dones=np.zeros(len(observations), dtype=bool),
    )


class Cloner:
    """imitation's BC trainer on an SB3 ActorCriticPolicy: `fit` clones (state, action) pairs, continuing from the
    current weights, and `policy` acts."""

    def __init__(self, observation_space: gym.Space, action_space: gym.Space, params: BCParams, seed: int) -> None:
        from imitation.algorithms import bc
        from imitation.util.logger import HierarchicalLogger
        from stable_baselines3.common.logger import Logger
        from stable_baselines3.common.policies import ActorCriticPolicy

        self.params = params
        self.policy = ActorCriticPolicy(
            observation_space, action_space, lr_schedule=lambda _: params.learning_rate, net_arch=params.net_arch
        )
        self.trainer = bc.BC(
            observation_space=observation_space,
            action_space=action_space,
            rng=np.random.default_rng(seed),
            policy=self.policy,
            batch_size=params.batch_size,
            optimizer_kwargs={"lr": params.learning_rate},
            device="cpu",
            custom_logger=HierarchicalLogger(Logger(None, []), []),  # quiet, no files: the harness reports results
        )

    def fit(self, observations: np.ndarray, actions: np.ndarray) -> None:
        # imitation's loader refuses batches larger than the data: cap them at the pairs there are
        self.trainer.batch_size = self.trainer.minibatch_size = min(self.params.batch_size, len(observations))
        self.trainer.set_demonstrations(transitions(observations, actions))
        with warnings.catch_warnings():  # imitation 1.0.1 logs float(loss) without detach(); harmless
            warnings.filterwarnings("ignore", "Converting a tensor with requires_grad", UserWarning)
            self.trainer.train(n_batches=self.params.updates, progress_bar=False, log_interval=10**9)

    def act(self, observations: np.ndarray, deterministic: bool = True) -> np.ndarray:
        return self.policy.predict(observations, deterministic=deterministic)[0]


@register("bc")
class BehaviouralCloning(Algorithm):
    """Behavioural cloning on the expert's state-action pairs (privileged: uses expert actions)."""

    Params = BCParams
    params: BCParams
    capabilities = frozenset({Capability.EXPERT_ACTIONS})

    def __init__(self, context: TrainingContext) -> None:
        super().__init__(context)
        self.cloner = Cloner(context.observation_space, context.action_space, self.params, context.seed)

    def learn(self) -> None:
        self.cloner.fit(*self.context.demonstrations.state_action_pairs())

    def predict(self, observations: np.ndarray) -> np.ndarray:
        return self.cloner.act(observations)

"""Reference algorithms that bound every report: `random` (scaled ~0), `expert` (~1) and `rl` (the true reward)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from algorithms.common.base import LearnerAlgorithm
from algorithms.common.sb3 import LearnerParams, make_vec_env
from benchmark.plugin.protocol import Algorithm, Capability
from benchmark.plugin.registry import register


@register("random")
class RandomPolicy(Algorithm):
    """Uniform random actions; trains on nothing and uses no env step."""

    observation_spaces = (gym.spaces.Space,)  # any: it never looks
    action_spaces = (gym.spaces.Space,)

    def __init__(self, context) -> None:  # type: ignore[no-untyped-def]
        super().__init__(context)
        self.action_space = context.action_space
        self.action_space.seed(context.seed)

    def learn(self) -> None:
        pass

    def predict(self, observations: np.ndarray) -> np.ndarray:
        return np.array([self.action_space.sample() for _ in range(len(observations))])


@register("expert")
class ExpertPolicy(Algorithm):
    """The dataset's expert policy, replayed (privileged: it is the expert)."""

    capabilities = frozenset({Capability.EXPERT_POLICY})

    def learn(self) -> None:
        pass

    def predict(self, observations: np.ndarray) -> np.ndarray:
        assert self.context.expert_policy is not None
        return self.context.expert_policy(observations)


@register("rl")
class ReinforcementLearning(LearnerAlgorithm):
    """An SB3 learner on the environment's own reward (privileged: it sees the reward the imitators must infer)."""

    Params = LearnerParams
    capabilities = frozenset({Capability.ENV_REWARD})

    def __init__(self, context) -> None:  # type: ignore[no-untyped-def]
        super().__init__(context)
        venv = make_vec_env(context.make_env, self.params.n_envs)
        self.make_model(venv)

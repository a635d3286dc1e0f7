"""nearest-progress: CB-IRL with its learned similarity taken out, the ablation that asks whether E matters.

The reward is the position of the *nearest* case-base state by Euclidean distance, on observations standardised by
the case base's own mean and standard deviation, where CB-IRL takes the most similar one by its Equality Net; no
threshold (a distance has no scale-free "similar enough", so the nearest state always counts) and nothing is trained
but the learner. Everything else is CB-IRL's: the case base (the task's kept states), the positions j / N and their
scale, the step reward r_post - alpha * r_pre with its episode start, the learner (CaseBaseRewardEnv itself).
Dong, Omori and Ross (2025, "Is Optimal Transport Necessary for Inverse Reinforcement Learning?") find such
minimum-distance rewards competitive on 32 benchmarks.
"""

from __future__ import annotations

from typing import ClassVar, Literal

import numpy as np
from pydantic import Field

from algorithms.cbirl.algorithm import CaseBaseRewardEnv
from algorithms.common.base import LearnerAlgorithm
from algorithms.common.sb3 import LearnerParams, make_vec_env
from benchmark.plugin.protocol import TrainingContext
from benchmark.plugin.registry import register
from benchmark.plugin.search import Dimension, Float


class NearestProgressParams(LearnerParams):
    """CB-IRL's parameters that act without an Equality Net (see algorithms.cbirl.algorithm.CBIRLParams)."""

    alpha: float = Field(0.0, ge=0, le=1)
    """Step reward r_post - alpha * r_pre (paper: alpha)."""
    reward_every: int = Field(1, ge=1)
    """Recompute Reward(s') every k-th step of an episode and hold it in between."""
    reward_scale: Literal["clean", "experiments"] = "clean"
    """`clean`: j / N; `experiments`: (j - N) / N, as CB-IRL's."""
    reset_progress: Literal["reward", "zero", "first-step"] = "reward"
    """r_pre at an episode's first state, as CB-IRL's."""
    eval_episode_every: ClassVar[int] = 0  # CB-IRL's greedy episodes train E, which this method has not

    search_space: ClassVar[dict[str, Dimension]] = {**LearnerParams.search_space, "alpha": Float(0.0, 1.0)}
    """What `bench tune` searches (benchmark.execution.tuning)."""


class NearestCaseReward:
    """Reward(s') = the position of the nearest case-base state: observations (envs x obs_dim) -> rewards (envs,).

    Distances on standardised observations, so that no dimension dominates by its units; a dimension that is
    constant over the case base is left in its units (its standard deviation taken as 1)."""

    def __init__(self, cases: list[np.ndarray], scale: str = "clean") -> None:
        states = np.concatenate(cases).astype(np.float64)
        std = states.std(axis=0)
        self.mean, self.std = states.mean(axis=0), np.where(std > 0, std, 1.0)
        self.cases = ((states - self.mean) / self.std).astype(np.float32)  # cases x obs_dim
        self.positions = np.concatenate([np.arange(len(c)) / len(c) for c in cases]).astype(np.float32)
        if scale == "experiments":
            self.positions -= 1

    def __call__(self, observations: np.ndarray) -> np.ndarray:
        agent = ((np.asarray(observations, np.float64) - self.mean) / self.std).astype(np.float32)
        squared = ((agent[:, None, :] - self.cases[None, :, :]) ** 2).sum(axis=2)  # envs x cases
        return self.positions[squared.argmin(axis=1)]


@register("nearest-progress")
class NearestProgress(LearnerAlgorithm):
    """CB-IRL's reward by the nearest case-base state (standardised distance) instead of the Equality Net."""

    Params = NearestProgressParams
    params: NearestProgressParams

    def __init__(self, context: TrainingContext) -> None:
        super().__init__(context)
        p = self.params
        self.case_reward = NearestCaseReward(list(context.demonstrations.observations), p.reward_scale)
        self.learner_steps = 0  # CaseBaseRewardEnv's clock of greedy episodes, which stay off
        env = CaseBaseRewardEnv(make_vec_env(context.make_env, p.n_envs), self)  # type: ignore[arg-type]
        self.make_model(env)

    def reward(self, observations: np.ndarray) -> np.ndarray:
        return self.case_reward(observations)

    def add_episode(self, states: np.ndarray) -> None:
        """A finished agent episode: nothing learns from it but the learner."""

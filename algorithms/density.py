"""`density`: imitation by state-pair density, the reward log p(s, s') of a kernel density of the expert's pairs
(imitation's DensityAlgorithm; the state-state density of Ho & Ermon's GAIL paper's baselines, see also the
imitation library's "Density-based reward modeling" docs).

The density is fit once on the expert's k-step pairs (s_t, s_t+k) of the kept states, with `gaifo`'s absorbing
pairs; the agent's pairs have the same stride (gaifo's StridedObservation: the env's observation is [s_t, s_t-k]),
and the reward of a step is the log density of the pair it reached. The policy's features are the current state
only (gaifo's CurrentState, or shared layers reading it).
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field
from stable_baselines3.common.vec_env import VecEnv

from algorithms.common.base import LearnerAlgorithm
from algorithms.common.sb3 import LearnerParams, make_learner, make_vec_env
from algorithms.gaifo import CurrentState, StridedObservation, expert_pairs
from benchmark.data.datasets import Demonstrations
from benchmark.plugin.protocol import TrainingContext
from benchmark.plugin.registry import register
from benchmark.plugin.search import Dimension, Float


class DensityParams(LearnerParams):
    """The kernel density's settings (imitation's defaults) and the learner (PPO by default)."""

    kernel: Literal["gaussian", "tophat", "epanechnikov", "exponential", "linear", "cosine"] = "gaussian"
    """sklearn's KernelDensity kernel."""
    kernel_bandwidth: float = Field(0.5, gt=0)
    """Its bandwidth, in standardised units (imitation's default 0.5)."""
    standardise: bool = True
    """Standardise the pairs with the expert's mean and spread before fitting (imitation's default)."""
    absorbing: Literal["occupancy", "once", "none"] = "occupancy"
    """The expert's absorbing pairs (s_T, s_T), as `gaifo`'s."""

    search_space: ClassVar[dict[str, Dimension]] = {
        **LearnerParams.search_space,
        "kernel_bandwidth": Float(0.05, 5.0, log=True),
    }
    """What `bench tune` searches (benchmark.execution.tuning)."""


@register("density")
class StatePairDensity(LearnerAlgorithm):
    """Log density of the expert's state pairs (a kernel density estimate) as the reward of an SB3 learner."""

    Params = DensityParams
    params: DensityParams

    def __init__(self, context: TrainingContext) -> None:
        from imitation.rewards.reward_wrapper import RewardVecEnvWrapper

        super().__init__(context)
        p = self.params
        demos = context.demonstrations
        venv = make_vec_env(lambda: StridedObservation(context.make_env(), demos.subsample), p.n_envs)
        self.density = self.pair_density(demos, context.horizon, p, venv, context.seed)
        rewarded = RewardVecEnvWrapper(venv, reward_fn=self.reward)
        hyperparameters = dict(p.hyperparameters)
        if not p.shared_layers:
            kwargs = {**hyperparameters.get("policy_kwargs", {}), "features_extractor_class": CurrentState}
            hyperparameters["policy_kwargs"] = kwargs
        obs_dim = int(np.prod(context.observation_space.shape))
        params = p.model_copy(update={"hyperparameters": hyperparameters})
        self.model = make_learner(params, rewarded, context.seed, obs_dim, log=context.log)

    @staticmethod
    def pair_density(demos: Demonstrations, horizon: int, p: DensityParams, venv: VecEnv, seed: int) -> Any:
        """imitation's DensityAlgorithm fit on the expert's k-step pairs, laid out as the env's [s_t, s_t-k] (with
        gaifo's absorbing pairs).

        Args:
            demos: the task's demonstrations.
            horizon: the domain's horizon (the absorbing pairs' share).
            p: the parameters.
            venv: StridedObservation envs, which give it the spaces.
            seed: its generator's seed.

        Returns:
            The fitted density (called as a reward function)."""
        from imitation.algorithms.density import DensityAlgorithm, DensityType
        from imitation.data import types

        starts, ends = expert_pairs(demos, horizon, p.absorbing)
        pairs = np.concatenate([ends, starts], axis=-1).astype(np.float32)  # as the env's [s_t, s_t-k]
        space = venv.action_space
        expert = types.Transitions(
            obs=pairs,
            acts=np.zeros((len(pairs), *space.shape), dtype=space.dtype),  # placeholders: the density reads obs
            infos=np.array([{}] * len(pairs)),
            next_obs=pairs,
            dones=np.zeros(len(pairs), dtype=bool),
        )
        density = DensityAlgorithm(
            demonstrations=expert,
            venv=venv,
            rng=np.random.default_rng(seed),
            density_type=DensityType.STATE_DENSITY,
            kernel=p.kernel,
            kernel_bandwidth=p.kernel_bandwidth,
            standardise_inputs=p.standardise,
        )
        density.train()
        return density

    def reward(self, obs: np.ndarray, acts: np.ndarray, next_obs: np.ndarray, dones: np.ndarray) -> np.ndarray:
        """The log density of each pair a step reached (imitation's density scores the state it is given).

        Args:
            obs: the observations before the step, envs x 2 obs_dim (unused).
            acts: the actions (unused).
            next_obs: the pairs [s_t+1, s_t+1-k] the step reached, envs x 2 obs_dim.
            dones: episode ends (unused).

        Returns:
            The rewards, envs."""
        return self.density(next_obs, acts, next_obs, dones)

    def predict(self, observations: np.ndarray) -> np.ndarray:
        # The policy reads only the current state, so the history half may be anything: repeat s_t.
        return super().predict(np.concatenate([observations, observations], axis=-1))

"""The plugin base for methods whose policy is one SB3 learner trained on a reward the method makes (CB-IRL,
PWIL, the density baseline, the adversarial ones, the `rl` reference): it holds what they all repeat, so that a
method's file holds only what makes it that method."""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.vec_env import VecEnv

from algorithms.common.sb3 import LearnerParams, learn_rest, learner_state, load_learner_state, make_learner
from benchmark.plugin.protocol import Algorithm


class LearnerAlgorithm(Algorithm):
    """An algorithm that trains one SB3 learner (`self.model`) to the job's budget, acts with its deterministic
    policy and checkpoints it. A subclass builds its rewarded envs and calls `self.make_model(venv)` in its
    `__init__`; it overrides `learn`, `predict`, `state` or `load_state` only where the method differs (and calls
    these for the learner's part)."""

    Params = LearnerParams
    params: LearnerParams
    model: BaseAlgorithm

    def make_model(self, venv: VecEnv, inputs: int = 0) -> BaseAlgorithm:
        """The learner of the job's params on `venv` (its policy reading the first `inputs` observation entries,
        0: all), seeded with the job's seed, its losses logged to the job's diagnostics; kept as `self.model`."""
        self.model = make_learner(self.params, venv, self.context.seed, inputs, log=self.context.log)
        return self.model

    def learn(self) -> None:
        learn_rest(self.model, self.context.budget)

    def predict(self, observations: np.ndarray) -> np.ndarray:
        return self.model.predict(observations, deterministic=True)[0]

    def state(self) -> dict[str, Any]:
        return learner_state(self.model)

    def load_state(self, state: dict[str, Any], steps_used: int) -> None:
        load_learner_state(self.model, state, steps_used)

"""`pwil`: Primal Wasserstein Imitation Learning, state-only (Dadashi, Hussenot, Geist, Pietquin, ICLR 2021,
arXiv 2006.04678); the OT-LfO of the DIFO comparison.

A reward that needs no training: each episode, the agent's states (weight 1/H each, H the fixed horizon) are
coupled greedily with the expert's (weight 1/D each, D of them): a state is moved to the nearest expert states that
still have weight, until its own is spent, at a cost c = sum of the weights moved x their distance. The reward of
that step is alpha exp(-beta H c / sqrt(dim)), the paper's shaping (alpha 5, beta 5). Distances are between states
standardised by the expert's per-dimension spread. The expert's states are the kept ones (every k-th), and, as in
`gaifo`, its absorbing final state weighs what its frozen steps do in the fixed-horizon env (`absorbing`). Written
by hand: no library of the field has PWIL's online greedy coupling.
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from algorithms.common.base import LearnerAlgorithm
from algorithms.common.sb3 import LearnerParams, make_vec_env
from algorithms.gaifo import absorbing_pairs
from benchmark.data.datasets import Demonstrations
from benchmark.plugin.protocol import TrainingContext
from benchmark.plugin.registry import register
from benchmark.plugin.search import Dimension, Float


class PWILParams(LearnerParams):
    """PWIL's reward shaping and the learner (PPO by default)."""

    alpha: float = Field(5.0, gt=0)
    """Scale of the reward, alpha exp(-beta H c / sqrt(dim)) (the paper's 5)."""
    beta: float = Field(5.0, gt=0)
    """Sharpness of the reward (the paper's 5)."""
    absorbing: Literal["occupancy", "once", "none"] = "occupancy"
    """The expert's absorbing final state as extra atoms: its share of the fixed-horizon occupancy (as `gaifo`)."""

    search_space: ClassVar[dict[str, Dimension]] = {
        **LearnerParams.search_space,
        "alpha": Float(0.5, 20.0, log=True),
        "beta": Float(0.5, 20.0, log=True),
    }
    """What `bench tune` searches (benchmark.execution.tuning)."""


def expert_atoms(demonstrations: Demonstrations, horizon: int, absorbing: str) -> np.ndarray:
    """The expert's states as equally weighted atoms, the final state of an ended demonstration repeated as its
    absorbing occupancy says (atoms x obs_dim)."""
    atoms = []
    for states, ended in zip(demonstrations.observations, demonstrations.ended, strict=True):
        atoms.append(states)
        if ended and absorbing != "none":
            extra = 1 if absorbing == "once" else absorbing_pairs(len(states), demonstrations.subsample, horizon)
            atoms.append(np.repeat(states[-1:], extra, axis=0))
    return np.concatenate(atoms).astype(np.float64)


class WassersteinReward(VecEnvWrapper):
    """PWIL's reward in place of the hidden env reward, one greedy coupling per env and episode."""

    def __init__(self, venv: VecEnv, atoms: np.ndarray, horizon: int, params: PWILParams) -> None:
        super().__init__(venv)
        self.scale = atoms.std(axis=0) + 1e-8
        self.atoms = atoms / self.scale
        self.horizon, self.params = horizon, params
        self.left = np.full((venv.num_envs, len(atoms)), 1.0 / len(atoms))  # expert weight not yet coupled

    def reset(self) -> np.ndarray:
        self.left[:] = 1.0 / len(self.atoms)
        return self.venv.reset()

    def reward(self, env: int, state: np.ndarray) -> float:
        distances = np.linalg.norm(self.atoms - state / self.scale, axis=1)
        weight, cost = 1.0 / self.horizon, 0.0
        for nearest in np.argsort(distances):
            if weight <= 1e-12:
                break
            moved = min(weight, self.left[env, nearest])
            cost += moved * distances[nearest]
            self.left[env, nearest] -= moved
            weight -= moved
        p = self.params
        return p.alpha * float(np.exp(-p.beta * self.horizon * cost / np.sqrt(self.atoms.shape[1])))

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        obs, _, dones, infos = self.venv.step_wait()  # the env's reward is NaN: never read
        rewards = np.zeros(len(obs), dtype=np.float32)
        for env, (state, done, info) in enumerate(zip(obs, dones, infos, strict=True)):
            rewards[env] = self.reward(env, info["terminal_observation"] if done else state)
            if done:
                self.left[env] = 1.0 / len(self.atoms)  # a new episode: a new coupling
        return obs, rewards, dones, infos


@register("pwil")
class PWIL(LearnerAlgorithm):
    """Primal Wasserstein imitation: reward from a greedy coupling of the agent's states with the expert's."""

    Params = PWILParams
    params: PWILParams

    def __init__(self, context: TrainingContext) -> None:
        super().__init__(context)
        p = self.params
        atoms = expert_atoms(context.demonstrations, context.horizon, p.absorbing)
        venv = WassersteinReward(make_vec_env(context.make_env, p.n_envs), atoms, context.horizon, p)
        self.make_model(venv)

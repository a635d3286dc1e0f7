"""CB-IRL's reward: the position of the most similar case-base state (paper, Algorithm 1, function Reward)."""

from __future__ import annotations

import numpy as np
import torch

from algorithms.cbirl.equality_net import EqualityNet


def trim_frozen_tail(trajectory: np.ndarray) -> np.ndarray:
    """Drop the repeats of the last observation that the fixed horizon appends after an episode ended.

    The authors' case bases came from variable-length episodes (ORIGINAL-CODE-FACTS 1.6): a MountainCar expert that
    reaches the goal at step 105 gives 11 subsampled states, not 21, the last ten of them identical. Keeping the
    repeats would give the goal state the position of its first copy and stretch the progress scale.
    """
    end = len(trajectory)
    while end > 1 and np.array_equal(trajectory[end - 1], trajectory[end - 2]):
        end -= 1
    return trajectory[:end]


class CaseBaseReward:
    """Reward(s') for a batch of observations against every state of every case-base trajectory, in one pass.

    For each observation the most similar case over all trajectories is found; if its similarity exceeds `tau`, the
    reward is its position j in its trajectory divided by the trajectory's length (in [0, 1), as the authors' code
    did, so that trajectories of different lengths share one scale), else the penalty `mu`.
    """

    def __init__(self, cases: list[np.ndarray], tau: float, mu: float) -> None:
        self.tau, self.mu = tau, mu
        self.states = torch.from_numpy(np.concatenate(cases).astype(np.float32))  # cases x obs_dim
        self.positions = torch.from_numpy(
            np.concatenate([np.arange(len(c)) / len(c) for c in cases]).astype(np.float32)
        )
        self._features: torch.Tensor | None = None
        self._net: EqualityNet | None = None

    @torch.no_grad()
    def refresh(self, net: EqualityNet) -> None:
        """Recompute the expert half of E's first layer; call after every Equality-Net update."""
        self._net = net
        self._features = net.case_features(self.states)

    @torch.no_grad()
    def __call__(self, observations: np.ndarray) -> np.ndarray:
        """observations (envs x obs_dim) -> rewards (envs,), float32."""
        assert self._net is not None and self._features is not None, "call refresh(net) first"
        observations = torch.from_numpy(np.asarray(observations, dtype=np.float32))
        similarity = self._net.similarity_to_cases(observations, self._features)  # envs x cases
        best, index = similarity.max(dim=1)
        return torch.where(best > self.tau, self.positions[index], self.mu).numpy()

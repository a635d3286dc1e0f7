"""CB-IRL's reward: the position of the most similar case-base state (paper, Algorithm 1, function Reward)."""

from __future__ import annotations

import numpy as np
import torch

from algorithms.cbirl.equality_net import EqualityNet


class CaseBaseReward:
    """Reward(s') for a batch of observations against every state of every case-base trajectory, in one pass.

    For each observation the most similar case over all trajectories is found; if its similarity exceeds `tau`, the
    reward is its position j in its trajectory divided by the trajectory's length N (in [0, 1), as the authors' code
    did, so that trajectories of different lengths share one scale), else the penalty `mu`. With
    scale="experiments" it is the formula of the code that made the paper's numbers: (j - N) / N, and (-5 - N) / N
    when no case is similar (N of the first trajectory), whatever `mu` is.

    E's first layer acts on concat(o, e), so W1 [o; e] + b1 = W1_o o + (W1_e e + b1): the expert half is computed in
    `refresh`, once per Equality-Net update, for the whole case base, and a step costs one envs x cases pass of the
    rest of the network. It runs in numpy, in E's precision (`dtype`), on a copy of E's weights: for the small case
    bases CB-IRL is made for, torch's per-operation overhead would cost more than the arithmetic
    (tests/benchmarks/test_cbirl_reward.py). Rewards are float32, as the learners store them.
    """

    def __init__(
        self,
        cases: list[np.ndarray],
        tau: float,
        mu: float,
        scale: str = "clean",
        precision: str = "float32",
        dtype: str = "float32",
    ) -> None:
        self.dtype = np.dtype(dtype)
        self.tau, self.mu = self.dtype.type(tau), np.float32(mu)
        self.bfloat16 = precision == "bfloat16"
        self._w2_bf16: torch.Tensor | None = None
        self.states = np.concatenate(cases).astype(self.dtype)  # cases x obs_dim
        self.positions = np.concatenate([np.arange(len(c)) / len(c) for c in cases]).astype(np.float32)
        if scale == "experiments":
            self.positions -= 1
            self.mu = np.float32((-5 - len(cases[0])) / len(cases[0]))
        self._weights: tuple[np.ndarray, ...] | None = None

    @torch.no_grad()
    def refresh(self, net: EqualityNet) -> None:
        """Copy E's weights and recompute the expert half of its first layer; call after every update of E."""
        d = net.obs_dim
        w1, b1 = net.first.weight.numpy(), net.first.bias.numpy()
        w2, b2 = net.rest[1].weight.numpy(), net.rest[1].bias.numpy()
        w3, b3 = net.rest[3].weight.numpy()[0], net.rest[3].bias.numpy()
        case_features = self.states @ w1[:, d:].T + b1  # cases x hidden
        self._weights = tuple(np.ascontiguousarray(a) for a in (w1[:, :d].T, case_features, w2.T, b2, w3, b3))
        if self.bfloat16:
            self._w2_bf16 = torch.from_numpy(self._weights[2]).bfloat16()

    def similarity(self, observations: np.ndarray) -> np.ndarray:
        """E(o, e) for every observation and case: observations (envs x obs_dim) -> envs x cases."""
        assert self._weights is not None, "call refresh(net) first"
        w1_agent, case_features, w2, b2, w3, b3 = self._weights
        agent_half = np.asarray(observations, dtype=self.dtype) @ w1_agent  # envs x hidden
        first = agent_half[:, None, :] + case_features[None, :, :]  # envs x cases x hidden
        np.maximum(first, 0, out=first)
        flat = first.reshape(-1, first.shape[-1])  # one (envs * cases) x hidden matrix product, in bfloat16 if asked
        second = (torch.from_numpy(flat).bfloat16() @ self._w2_bf16).float().numpy() if self.bfloat16 else flat @ w2
        second += b2
        np.maximum(second, 0, out=second)
        logits = (second @ w3).reshape(first.shape[:2]) + b3
        with np.errstate(over="ignore"):  # exp(-logit) overflows to inf for very dissimilar pairs: sigmoid 0, right
            return 1 / (1 + np.exp(-logits))

    def __call__(self, observations: np.ndarray) -> np.ndarray:
        """observations (envs x obs_dim) -> rewards (envs,), float32."""
        similarity = self.similarity(observations)
        index = similarity.argmax(axis=1)
        best = similarity[np.arange(len(index)), index]
        return np.where(best > self.tau, self.positions[index], self.mu)

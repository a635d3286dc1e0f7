"""The Equality Net E(s1, s2) in [0, 1] and its training by temporal coherence (paper, Section 4, Figure 3).

E says whether two states can occur within `window_frame` steps of each other in one trajectory. It is trained by
supervised learning on pairs drawn afresh for every call (EqualityNet.train and ReplayBuffer.get_train_data in
CB-IRL/ of github.com/JonasNuesslein/CB-IRL):

- agent positives: two states of one agent trajectory at most `window_frame - 1` steps apart, both orders (target 1);
- agent negatives: states of two different agent trajectories (target 0);
- `nu` agent-vs-expert negatives: an agent state paired with a case-base state (target 0);
- expert positives and negatives within each case-base trajectory, at the window scaled by the subsampling rate:
  closer than `expert_window` states is positive, at least `expert_window` apart is negative.

Agent pairs are drawn only once the buffer holds two trajectories, as in the authors' code. Positive pairs start
anywhere: a trajectory's last states, its final one (the goal, the last case) included, are in pairs like any other
(ours); `window_fits` draws them as the authors' experiments code does, from the starts where a whole window fits
before the trajectory's end (an agent pair ends by state L - 2, an expert pair by case N - 2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import nn


class EqualityNet(nn.Module):
    """MLP on concat(s1, s2): Linear(2d, h), ReLU, Linear(h, h), ReLU, Linear(h, 1), sigmoid (the authors' network).

    The reward does not call it: CaseBaseReward evaluates the same network with its first layer split in two.
    """

    def __init__(self, obs_dim: int, hidden_size: int = 256) -> None:
        super().__init__()
        self.obs_dim = obs_dim
        self.first = nn.Linear(2 * obs_dim, hidden_size)
        self.rest = nn.Sequential(nn.ReLU(), nn.Linear(hidden_size, hidden_size), nn.ReLU(), nn.Linear(hidden_size, 1))

    def logits(self, s1: torch.Tensor, s2: torch.Tensor) -> torch.Tensor:
        """Pairs, batch x obs_dim each -> logits, batch."""
        return self.rest(self.first(torch.cat([s1, s2], dim=-1))).squeeze(-1)

    def forward(self, s1: torch.Tensor, s2: torch.Tensor) -> torch.Tensor:
        return torch.sigmoid(self.logits(s1, s2))


@dataclass(frozen=True)
class PairCounts:
    """How many pairs of each kind one training call draws (the authors' numbers)."""

    agent_positives: int = 150  # 75 draws, both orders
    agent_negatives: int = 150
    expert_positives: int = 150
    expert_negatives: int = 150


def sample_pairs(
    rng: np.random.Generator,
    agent: np.ndarray | None,
    cases: list[np.ndarray],
    window_frame: int,
    expert_window: int,
    nu: int,
    counts: PairCounts = PairCounts(),
    window_fits: bool = False,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One training set for E, freshly drawn.

    Args:
        rng: the generator every draw comes from.
        agent: agent trajectories, trajectories x states x obs_dim (all of the horizon's length), or None before
            the first two episodes.
        cases: the case-base trajectories, states x obs_dim each (lengths may differ).
        window_frame: agent states fewer than this many steps apart are positives.
        expert_window: case-base states fewer than this many states apart are positives, farther ones negatives.
        nu: agent-vs-expert negative pairs.
        counts: pairs of each of the four other kinds.
        window_fits: positive pairs start only where a whole window fits before the trajectory's end (the authors'
            experiments code), not anywhere with the window cut at the end (ours). The same draws either way.

    Returns:
        (s1, s2, target): pairs x obs_dim, pairs x obs_dim, pairs (1 similar, 0 not)."""
    first, second, targets = [], [], []
    case_states = np.concatenate(cases)

    def add(s1: np.ndarray, s2: np.ndarray, target: float) -> None:
        first.append(s1)
        second.append(s2)
        targets.append(np.full(len(s1), target, dtype=np.float32))

    if agent is not None and len(agent) >= 2:
        trajectories, length = agent.shape[:2]
        n = counts.agent_positives // 2
        t = rng.integers(trajectories, size=n)
        offset = rng.integers(min(window_frame, length), size=n)
        starts = max(length - window_frame, 1) if window_fits else length - offset  # how many starts each may have
        i = (rng.random(n) * starts).astype(np.int64)
        add(agent[t, i], agent[t, i + offset], 1.0)
        add(agent[t, i + offset], agent[t, i], 1.0)
        n = counts.agent_negatives
        t1 = rng.integers(trajectories, size=n)
        t2 = (t1 + rng.integers(1, trajectories, size=n)) % trajectories  # always another trajectory
        add(agent[t1, rng.integers(length, size=n)], agent[t2, rng.integers(length, size=n)], 0.0)
        if nu:
            agent_states = agent[rng.integers(trajectories, size=nu), rng.integers(length, size=nu)]
            add(agent_states, case_states[rng.integers(len(case_states), size=nu)], 0.0)

    lengths = np.array([len(c) for c in cases])
    starts = np.cumsum(lengths) - lengths  # where each case trajectory begins in case_states
    for target, count in ((1.0, counts.expert_positives), (0.0, counts.expert_negatives)):
        draws = 4 * count  # drawn in excess: negatives are kept only when far enough apart
        c = rng.integers(len(cases), size=draws)
        fits = window_fits and target == 1.0
        i = (rng.random(draws) * (np.maximum(lengths[c] - expert_window, 1) if fits else lengths[c])).astype(np.int64)
        if target == 1.0:
            j = np.minimum(i + rng.integers(expert_window, size=draws), lengths[c] - 1)
            keep = np.arange(count)
        else:
            j = (rng.random(draws) * lengths[c]).astype(np.int64)
            keep = np.flatnonzero(np.abs(i - j) >= expert_window)[:count]
        add(case_states[starts[c[keep]] + i[keep]], case_states[starts[c[keep]] + j[keep]], target)
    return np.concatenate(first), np.concatenate(second), np.concatenate(targets)


def train_epochs(
    net: EqualityNet,
    optimizer: torch.optim.Optimizer,
    pairs: tuple[np.ndarray, np.ndarray, np.ndarray],
    epochs: int,
    batch_size: int,
    loss: str,
    generator: torch.Generator,
) -> float:
    """Supervised epochs over one pair set in shuffled minibatches.

    Args:
        net: the Equality Net, trained in place.
        optimizer: its optimiser.
        pairs: (s1, s2, target) as from `sample_pairs`.
        epochs: passes over the pairs.
        batch_size: pairs per minibatch.
        loss: "mse" on the sigmoid output against 0/1 targets (the authors' choice) or "bce" on the logits.
        generator: the torch generator of the shuffles.

    Returns:
        The mean loss of the last epoch."""
    dtype = net.first.weight.dtype  # float32, or float64 as the authors ran E
    s1, s2, target = (torch.from_numpy(np.ascontiguousarray(a)).to(dtype) for a in pairs)
    losses: list[float] = []
    for _ in range(epochs):
        losses = []
        order = torch.randperm(len(target), generator=generator)
        for batch in order.split(batch_size):
            logits = net.logits(s1[batch], s2[batch])
            if loss == "bce":
                value = nn.functional.binary_cross_entropy_with_logits(logits, target[batch])
            else:
                value = nn.functional.mse_loss(torch.sigmoid(logits), target[batch])
            optimizer.zero_grad()
            value.backward()
            optimizer.step()
            losses.append(value.item())
    return float(np.mean(losses))

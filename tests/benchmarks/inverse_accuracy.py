"""How well BCO's inverse model recovers the action from a k-step pair: fit M(a_t | s_t, s_t+k) on random-policy
play, measure its accuracy on held-out transitions (the README's figures).

    OMP_NUM_THREADS=1 python -m tests.benchmarks.inverse_accuracy

For each domain and k: 5,000 random-policy transitions to fit (one fit of `inverse_updates` Adam steps, BCO's
defaults), 1,000 held out from another seed; chance is 1 / the number of actions.
"""

from __future__ import annotations

import numpy as np
import torch

from algorithms.bco import BCOParams, Interactions, InverseDynamics
from benchmark.data.domains import get_domain


def play(domain: str, steps: int, seed: int, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(s_t, s_t+k, a_t) of `steps` uniform-random steps of `domain` (fixed horizon, frozen tails included)."""
    env = get_domain(domain).make()
    env.action_space.seed(seed)
    interactions = Interactions(env, seed, [])
    interactions.collect(steps, lambda _: env.action_space.sample())
    return interactions.strided_pairs(k)


def accuracy(domain: str, k: int, seed: int = 0) -> float:
    torch.manual_seed(seed)
    env = get_domain(domain).make()
    model = InverseDynamics(int(np.prod(env.observation_space.shape)), env.action_space, BCOParams(), seed)
    model.fit(*play(domain, 5000, seed, k))
    starts, ends, actions = play(domain, 1000, seed + 1000, k)
    return float((model.infer(starts, ends) == actions).mean())


def main() -> None:
    for domain in ("mountain-car", "acrobot"):
        chance = 1 / get_domain(domain).make().action_space.n
        results = ", ".join(f"k={k}: {accuracy(domain, k):.2f}" for k in (1, 10))
        print(f"{domain}: {results} (chance {chance:.2f})")


if __name__ == "__main__":
    main()

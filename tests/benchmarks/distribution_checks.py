"""torch.distributions' argument checks on and off (make_learner turns them off), paired in one process: SB3's PPO
with its own MlpPolicy (the lean policy builds no distribution) on Pendulum, alternating rounds, so that the
machine's drift hits both alike; fails unless both train the same weights bit for bit.

    OMP_NUM_THREADS=1 python -m tests.benchmarks.distribution_checks [--rounds 3] [--steps 4096]
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import torch
from stable_baselines3 import PPO


def train(validate: bool, steps: int) -> tuple[float, list[torch.Tensor]]:
    """Seconds to train PPO for `steps` steps with the checks on or off, and its final weights."""
    torch.distributions.Distribution.set_default_validate_args(validate)
    model = PPO("MlpPolicy", gym.make("Pendulum-v1"), n_steps=1024, batch_size=64, n_epochs=4, seed=0, device="cpu")
    started = time.perf_counter()
    model.learn(steps)
    return time.perf_counter() - started, [p.detach().clone() for p in model.policy.parameters()]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--steps", type=int, default=4096)
    args = parser.parse_args()
    torch.set_num_threads(1)
    seconds: dict[bool, list[float]] = {True: [], False: []}
    weights: dict[bool, list[torch.Tensor]] = {}
    for _ in range(args.rounds):
        for validate in (True, False):
            took, weights[validate] = train(validate, args.steps)
            seconds[validate].append(took)
    on, off = statistics.median(seconds[True]), statistics.median(seconds[False])
    print(f"checks on {on:.2f} s, off {off:.2f} s (medians of {args.rounds}); off / on = {off / on:.3f}")
    assert all(torch.equal(a, b) for a, b in zip(weights[True], weights[False], strict=True)), "weights differ"


if __name__ == "__main__":
    main()

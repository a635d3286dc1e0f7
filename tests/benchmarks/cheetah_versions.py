"""Does half-cheetah-discrete's HalfCheetah-v5 move like older HalfCheetah versions? Step v4 and v5 (both on the
installed MuJoCo) with the same reset seeds and the same actions, and compare what the agent sees and earns.

    python -m tests.benchmarks.cheetah_versions

The authors ran HalfCheetah-v2 (mujoco-py on MuJoCo 1.5/2.0). mujoco-py cannot be installed here (it builds
against a MuJoCo binary that is downloaded, and this machine reaches only the package registries), so v2 itself
is not compared: v4 is the first version on the `mujoco` bindings, with the model file of v2 and v3. Prints the
largest differences over `EPISODES` episodes of uniform random actions among the 20 fixed vectors, and the
expert's mean return on each version.
"""

from __future__ import annotations

import dataclasses
import warnings

import gymnasium as gym
import numpy as np

from benchmark import datasets, experts
from benchmark.domains import get_domain

EPISODES, HORIZON = 5, 1000


def make(version: str) -> gym.Env:
    """half-cheetah-discrete (its wrappers, float32 observations, fixed horizon) on HalfCheetah-`version`."""
    domain = dataclasses.replace(get_domain("half-cheetah-discrete"), env_id=f"HalfCheetah-{version}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # v4 warns that it is out of date
        return domain.make()


def episode(version: str, seed: int, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Observations (HORIZON + 1, 18) and rewards (HORIZON,) of one episode of `actions` on HalfCheetah-`version`."""
    env = make(version)
    obs, _ = env.reset(seed=seed)
    observations, rewards = [obs], []
    for action in actions:
        obs, reward, *_ = env.step(int(action))
        observations.append(obs)
        rewards.append(reward)
    return np.array(observations), np.array(rewards)


def expert_return(version: str) -> float:
    """The shipped expert's mean return over `EPISODES` greedy episodes on HalfCheetah-`version`."""
    domain = get_domain("half-cheetah-discrete")
    policy = experts.expert_policy(datasets.load(domain.name), domain)
    returns = []
    for seed in range(EPISODES):
        env = make(version)
        obs, _ = env.reset(seed=10_000 + seed)
        total = 0.0
        for _ in range(HORIZON):
            obs, reward, *_ = env.step(int(policy(obs[None])[0]))
            total += float(reward)
        returns.append(total)
    return float(np.mean(returns))


def main() -> None:
    rng = np.random.default_rng(0)
    observation_gap = reward_gap = 0.0
    for seed in range(EPISODES):
        actions = rng.integers(0, 20, HORIZON)
        obs4, rew4 = episode("v4", seed, actions)
        obs5, rew5 = episode("v5", seed, actions)
        observation_gap = max(observation_gap, float(np.abs(obs4 - obs5).max()))
        reward_gap = max(reward_gap, float(np.abs(rew4 - rew5).max()))
    print(f"{EPISODES} episodes of {HORIZON} random steps, v4 against v5:")
    print(f"  largest observation difference {observation_gap:.3g}, largest reward difference {reward_gap:.3g}")
    for version in ("v4", "v5"):
        print(f"  the expert's mean return on {version}: {expert_return(version):.1f}")


if __name__ == "__main__":
    main()

"""Does half-cheetah-discrete's HalfCheetah-v5 move like older HalfCheetah versions? Step v4 and v5 (both on the
installed MuJoCo) with the same reset seeds and the same actions, and compare what the agent sees and earns.

    python -m tests.benchmarks.cheetah_versions
    pip install --no-deps --target OLD mujoco==2.3.2
    PYTHONPATH=OLD python -m tests.benchmarks.cheetah_versions --record old.npz
    python -m tests.benchmarks.cheetah_versions --record new.npz
    python -m tests.benchmarks.cheetah_versions --compare old.npz new.npz

The authors ran HalfCheetah-v2 (mujoco-py on MuJoCo 1.5/2.0). mujoco-py cannot be installed here (it builds
against a MuJoCo binary that is downloaded, and this machine reaches only the package registries), so v2 itself
is not compared: v4 is the first version on the `mujoco` bindings, with the model file of v2 and v3. Prints the
largest differences over `EPISODES` episodes of uniform random actions among the 20 fixed vectors, and the
expert's mean return on each version. `--record` stores v5's episodes and the expert's returns under the MuJoCo
that Python imports, so that `--compare` can set two MuJoCo versions side by side (the authors' mujoco-py ran MuJoCo
2.1; the oldest `mujoco` bindings with wheels for this Python are 2.3.2).
"""

from __future__ import annotations

import argparse
import dataclasses
import warnings

import gymnasium as gym
import numpy as np

from benchmark.data import datasets, experts
from benchmark.data.domains import get_domain

EPISODES, HORIZON = 5, 1000
EXPERT_EPISODES = 50  # for --record: the expert's return is noisy from episode to episode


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


def expert_returns(version: str, episodes: int = EPISODES) -> np.ndarray:
    """The shipped expert's returns (episodes,) in greedy episodes on HalfCheetah-`version`."""
    domain = get_domain("half-cheetah-discrete")
    policy = experts.expert_policy(datasets.load(domain.name), domain)
    returns = []
    for seed in range(episodes):
        env = make(version)
        obs, _ = env.reset(seed=10_000 + seed)
        total = 0.0
        for _ in range(HORIZON):
            obs, reward, *_ = env.step(int(policy(obs[None])[0]))
            total += float(reward)
        returns.append(total)
    return np.array(returns)


def random_actions() -> list[np.ndarray]:
    """The same `EPISODES` sequences of uniform random action ids on every call."""
    rng = np.random.default_rng(0)
    return [rng.integers(0, 20, HORIZON) for _ in range(EPISODES)]


def record(path: str) -> None:
    """Store v5's observations (EPISODES, HORIZON + 1, 18) under random actions and the expert's returns."""
    import mujoco

    observations = np.array([episode("v5", seed, actions)[0] for seed, actions in enumerate(random_actions())])
    returns = expert_returns("v5", EXPERT_EPISODES)
    np.savez(path, mujoco=mujoco.__version__, observations=observations, expert_returns=returns)
    print(f"mujoco {mujoco.__version__}: the expert's mean return {returns.mean():.1f} over {len(returns)} episodes")


def compare(first: str, second: str) -> None:
    """How far two records' episodes agree, and their experts' returns (mean +- standard error)."""
    a, b = np.load(first), np.load(second)
    gap = np.abs(a["observations"] - b["observations"]).max(axis=2)  # (EPISODES, HORIZON + 1)
    identical = [int(np.argmax(row > 0)) if (row > 0).any() else HORIZON + 1 for row in gap]
    print(f"mujoco {a['mujoco']} against {b['mujoco']}, {EPISODES} episodes of {HORIZON} random steps:")
    print(
        f"  bit for bit the same for the first {identical} steps; median largest difference at step 100, 1000:"
        f" {np.median(gap[:, 100]):.3g}, {np.median(gap[:, -1]):.3g}"
    )
    for record_ in (a, b):
        returns = record_["expert_returns"]
        error = returns.std(ddof=1) / np.sqrt(len(returns))
        print(f"  mujoco {record_['mujoco']}: the expert's mean return {returns.mean():.1f} +- {error:.1f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--record", metavar="PATH", help="store v5's episodes under the imported MuJoCo")
    parser.add_argument("--compare", nargs=2, metavar="PATH", help="compare two records")
    args = parser.parse_args()
    if args.record:
        return record(args.record)
    if args.compare:
        return compare(*args.compare)
    observation_gap = reward_gap = 0.0
    for seed, actions in enumerate(random_actions()):
        obs4, rew4 = episode("v4", seed, actions)
        obs5, rew5 = episode("v5", seed, actions)
        observation_gap = max(observation_gap, float(np.abs(obs4 - obs5).max()))
        reward_gap = max(reward_gap, float(np.abs(rew4 - rew5).max()))
    print(f"{EPISODES} episodes of {HORIZON} random steps, v4 against v5:")
    print(f"  largest observation difference {observation_gap:.3g}, largest reward difference {reward_gap:.3g}")
    for version in ("v4", "v5"):
        print(f"  the expert's mean return on {version}: {expert_returns(version).mean():.1f}")


if __name__ == "__main__":
    main()

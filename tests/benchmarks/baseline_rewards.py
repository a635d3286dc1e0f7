"""Does a baseline's reward, built from a task's demonstrations, pay more along the expert's behaviour than along a
random policy's? Replays held-out expert trajectories (dataset trajectories 10-19) and ten random-policy episodes
through `pwil`'s and `density`'s own reward code (no learning) and prints each side's mean return, discounted return
(gamma 0.99), length and mean step reward:

    OMP_NUM_THREADS=1 python -m tests.benchmarks.baseline_rewards DOMAIN TRAJECTORIES SUBSAMPLE

A reward under which the random episodes' discounted return is as high as the expert's cannot teach the expert's
behaviour, whatever the learner (README, "Baselines that do not learn").
"""

from __future__ import annotations

import argparse
from collections.abc import Callable

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

from algorithms.density import DensityParams, StatePairDensity
from algorithms.gaifo import StridedObservation
from algorithms.pwil import PWILParams, WassersteinReward, expert_atoms
from benchmark.data import datasets
from benchmark.data.domains import get_domain


class Replay(gym.Env):
    """Steps through recorded states whatever the action; terminates where the episode ended before the horizon."""

    def __init__(self, states: np.ndarray, horizon: int, reference: gym.Env) -> None:
        self.states, self.horizon = states, horizon
        self.observation_space, self.action_space = reference.observation_space, reference.action_space

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        self.t = 0
        return self.states[0], {}

    def step(self, action: object) -> tuple[np.ndarray, float, bool, bool, dict]:
        self.t += 1
        last = self.t >= len(self.states) - 1
        return self.states[self.t], 0.0, last and len(self.states) - 1 < self.horizon, last, {}


def random_episode(domain: object, seed: int) -> np.ndarray:
    env = domain.make()  # type: ignore[attr-defined]
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    states, ended = [obs], False
    while not ended:
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        states.append(obs)
        ended = terminated or truncated
    return np.array(states)


def returns(make_venv: Callable[[np.ndarray], VecEnv], episodes: list[np.ndarray]) -> np.ndarray:
    """Per episode: return, discounted return, steps, mean step reward."""
    out = []
    for states in episodes:
        venv = make_venv(states)
        venv.reset()
        rewards = []
        for _ in range(len(states) - 1):
            _, reward, done, _ = venv.step(np.zeros(1, dtype=np.int64))
            rewards.append(float(reward[0]))
            if done[0]:
                break
        discounted = sum(0.99**t * r for t, r in enumerate(rewards))
        out.append((sum(rewards), discounted, len(rewards), np.mean(rewards)))
    return np.array(out)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("domain")
    parser.add_argument("trajectories", type=int)
    parser.add_argument("subsample", type=int)
    args = parser.parse_args()
    domain = get_domain(args.domain, None)
    data = datasets.load(args.domain)
    demos = data.view(list(range(args.trajectories)), args.subsample)
    horizon, reference = domain.horizon, domain.make()
    recorded = data.array("observations")
    expert = [recorded[i][: datasets.episode_end(recorded[i]) + 1] for i in range(10, 20)]
    randoms = [random_episode(domain, 100 + seed) for seed in range(10)]

    def replay(states: np.ndarray, stride: int = 0) -> VecEnv:
        env = Replay(states, horizon, reference)
        return DummyVecEnv([lambda: StridedObservation(env, stride) if stride else env])

    atoms = expert_atoms(demos, horizon, PWILParams().absorbing)
    rewards: dict[str, Callable[[np.ndarray], VecEnv]] = {
        "pwil": lambda states: WassersteinReward(replay(states), atoms, horizon, PWILParams())
    }
    from imitation.rewards.reward_wrapper import RewardVecEnvWrapper

    density = StatePairDensity.pair_density(demos, horizon, DensityParams(), replay(expert[0], demos.subsample), 0)
    rewards["density"] = lambda states: RewardVecEnvWrapper(
        replay(states, demos.subsample), reward_fn=lambda o, a, reached, d: density(reached, a, reached, d)
    )
    print(f"{args.domain}, {args.trajectories} trajectories, every {args.subsample}. state:")
    for name, make_venv in rewards.items():
        e, r = returns(make_venv, expert).mean(axis=0), returns(make_venv, randoms).mean(axis=0)
        print(
            f"  {name}: expert {e[0]:.1f} (discounted {e[1]:.1f}, {e[2]:.0f} steps, {e[3]:.3f} a step); "
            f"random {r[0]:.1f} (discounted {r[1]:.1f}, {r[2]:.0f} steps, {r[3]:.3f} a step)"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Does a baseline's reward, built from a task's demonstrations, pay more along the expert's behaviour than along a
random policy's? Replays held-out expert trajectories (dataset trajectories 10-19) and ten random-policy episodes
through `pwil`'s and `density`'s own reward code (no learning) and prints each side's mean return, discounted return
(gamma 0.99), length and mean step reward; and, where the episode ends at the goal, the same expert trajectories with
their last state cut off, swung back and forth over their own states until the horizon (a learner that follows the
expert but never finishes):

    OMP_NUM_THREADS=1 python -m tests.benchmarks.baseline_rewards DOMAIN TRAJECTORIES SUBSAMPLE [--bandwidth B]

A reward under which the random episodes' (or the loitering ones') discounted return is as high as the expert's
cannot teach the expert's behaviour, whatever the learner (docs/findings.md, "Baselines that do not learn").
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


def loitering(states: np.ndarray, horizon: int) -> np.ndarray:
    """The expert's states without the goal, then back and forth over them, horizon + 1 states, never terminating."""
    kept = states[:-1]
    swing = np.concatenate([kept, kept[-2:0:-1]]) if len(kept) > 2 else kept
    return np.resize(swing, (horizon + 1, *states.shape[1:]))  # np.resize repeats the swing to the length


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
    parser.add_argument("--bandwidth", type=float, default=DensityParams().kernel_bandwidth, help="density's kernel")
    args = parser.parse_args()
    domain = get_domain(args.domain, None)
    data = datasets.load(args.domain)
    demos = data.view(list(range(args.trajectories)), args.subsample)
    horizon, reference = domain.horizon, domain.make()
    recorded = data.array("observations")
    expert = [recorded[i][: datasets.episode_end(recorded[i]) + 1] for i in range(10, 20)]
    randoms = [random_episode(domain, 100 + seed) for seed in range(10)]
    loiterers = [loitering(states, horizon) for states in expert if len(states) - 1 < horizon]

    def replay(states: np.ndarray, stride: int = 0) -> VecEnv:
        env = Replay(states, horizon, reference)
        return DummyVecEnv([lambda: StridedObservation(env, stride) if stride else env])

    atoms = expert_atoms(demos, horizon, PWILParams().absorbing)
    rewards: dict[str, Callable[[np.ndarray], VecEnv]] = {
        "pwil": lambda states: WassersteinReward(replay(states), atoms, horizon, PWILParams())
    }
    from imitation.rewards.reward_wrapper import RewardVecEnvWrapper

    bandwidth = DensityParams(kernel_bandwidth=args.bandwidth)
    density = StatePairDensity.pair_density(demos, horizon, bandwidth, replay(expert[0], demos.subsample), 0)
    rewards["density"] = lambda states: RewardVecEnvWrapper(
        replay(states, demos.subsample), reward_fn=lambda o, a, reached, d: density(reached, a, reached, d)
    )
    print(f"{args.domain}, {args.trajectories} trajectories, every {args.subsample}. state:")
    for name, make_venv in rewards.items():
        sides = {"expert": expert, "random": randoms, "loitering": loiterers}
        shown = [
            f"{side} {m[0]:.1f} (discounted {m[1]:.1f}, {m[2]:.0f} steps, {m[3]:.3f} a step)"
            for side, episodes in sides.items()
            if episodes
            for m in [returns(make_venv, episodes).mean(axis=0)]
        ]
        print(f"  {name}: " + "; ".join(shown))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Experts: the policies that make the demonstrations, and the command that builds a dataset from them.

A paper domain's expert is either a well-known heuristic controller or a stable-baselines3 policy trained by
`bench datasets build`. A trained policy is stored as plain arrays (`policy.npz`, no pickle) with the hyperparameters
that rebuild its network, so that the `expert` reference algorithm can replay it.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import gymnasium as gym
import numpy as np

from benchmark.datasets import Dataset, file_sha256
from benchmark.domains import Domain, get_domain

Policy = Callable[[np.ndarray], np.ndarray]
"""A deterministic policy: observations (num_envs x obs_dim) -> actions (num_envs [x act_dim])."""

TRAJECTORY_SEEDS = range(0, 20)  # reset seeds of the stored expert trajectories
REFERENCE_SEEDS = range(10_000, 10_100)  # reset seeds of the random and expert reference returns (100 episodes)


def mountain_car_heuristic(obs: np.ndarray) -> np.ndarray:
    """Push in the direction of the velocity (the classic energy-pumping controller)."""
    return np.where(obs[:, 1] >= 0, 2, 0)


def lunar_lander_heuristic(obs: np.ndarray) -> np.ndarray:
    """gymnasium's own PID-style controller for the discrete LunarLander (`box2d.lunar_lander.heuristic`)."""
    from gymnasium.envs.box2d.lunar_lander import heuristic

    discrete_env = SimpleNamespace(unwrapped=SimpleNamespace(continuous=False))
    return np.array([heuristic(discrete_env, o) for o in obs])


HEURISTICS: dict[str, tuple[Policy, str]] = {
    "mountain-car": (mountain_car_heuristic, "push in the direction of the velocity"),
    "lunar-lander": (lunar_lander_heuristic, "gymnasium.envs.box2d.lunar_lander.heuristic (discrete)"),
}

# Recipes of the trained experts (SB3 defaults where not listed). Acrobot: DQN with the RL Baselines3 Zoo's tuned
# hyperparameters (the authors' PPO recipe plateaus near -84 here); half-cheetah-discrete: PPO with SB3 defaults and
# a wider network, as the authors' expert (ORIGINAL-CODE-FACTS 1.6).
TRAINED_EXPERTS: dict[str, dict[str, Any]] = {
    "acrobot": {
        "algorithm": "DQN",
        "steps": 100_000,
        "hyperparameters": {
            "learning_rate": 6.3e-4,
            "batch_size": 128,
            "buffer_size": 50_000,
            "learning_starts": 0,
            "gamma": 0.99,
            "target_update_interval": 250,
            "train_freq": 4,
            "gradient_steps": -1,
            "exploration_fraction": 0.12,
            "exploration_final_eps": 0.1,
            "policy_kwargs": {"net_arch": [256, 256]},
        },
    },
    "half-cheetah-discrete": {
        "steps": 600_000,
        "hyperparameters": {"policy_kwargs": {"net_arch": [256, 256]}},
    },
}


def rollout(domain: Domain, policy: Policy, seeds: range | list[int]) -> dict[str, np.ndarray]:
    """Run one fixed-horizon episode per reset seed, all envs in lockstep (every episode lasts `horizon` steps).

    Returns observations (episodes x horizon+1 x obs_dim), actions (episodes x horizon [x act_dim]),
    rewards (episodes x horizon, float64).
    """
    envs = [domain.make() for _ in seeds]
    obs = np.stack([env.reset(seed=int(seed))[0] for env, seed in zip(envs, seeds, strict=False)])
    observations, actions, rewards = [obs], [], []
    for _ in range(domain.horizon):
        action = policy(obs)
        steps = [env.step(a) for env, a in zip(envs, action, strict=False)]
        obs = np.stack([s[0] for s in steps])
        observations.append(obs)
        actions.append(np.asarray(action))
        rewards.append(np.array([s[1] for s in steps], dtype=np.float64))
    for env in envs:
        env.close()
    return {
        "observations": np.stack(observations, axis=1),
        "actions": np.stack(actions, axis=1),
        "rewards": np.stack(rewards, axis=1),
    }


def random_policy(action_space: gym.Space, seed: int) -> Policy:
    """Uniform random actions from a seeded copy of `action_space`."""
    space = action_space
    space.seed(seed)
    return lambda obs: np.array([space.sample() for _ in range(len(obs))])


def sb3_policy(
    domain: Domain, algorithm: str, hyperparameters: dict[str, Any], weights: dict[str, np.ndarray]
) -> Policy:
    """Rebuild a stored SB3 expert from its hyperparameters and weights; deterministic actions."""
    import stable_baselines3
    import torch

    model = getattr(stable_baselines3, algorithm)("MlpPolicy", domain.make(), device="cpu", **hyperparameters)
    model.policy.load_state_dict({k: torch.as_tensor(v) for k, v in weights.items()})
    return lambda obs: model.predict(obs, deterministic=True)[0]


def train_expert(
    domain: Domain, algorithm: str, steps: int, hyperparameters: dict[str, Any], seed: int = 0, verbose: int = 0
) -> dict[str, np.ndarray]:
    """Train an SB3 learner on the domain's own reward in its fixed-horizon env; returns the policy's weights."""
    import stable_baselines3
    import torch

    torch.set_num_threads(1)
    cls = getattr(stable_baselines3, algorithm)
    model = cls("MlpPolicy", domain.make(), seed=seed, device="cpu", verbose=verbose, **hyperparameters)
    model.learn(steps)
    return {k: v.detach().cpu().numpy() for k, v in model.policy.state_dict().items()}


def expert_policy(dataset: Dataset, domain: Domain) -> Policy:
    """The policy that made `dataset`: its heuristic, or its stored PPO network."""
    expert = dataset.manifest["expert"]
    if expert["kind"] == "heuristic":
        return HEURISTICS[dataset.domain][0]
    return sb3_policy(domain, expert["algorithm"], expert["hyperparameters"], dataset.policy_weights())


def build_dataset(
    name: str, root: Path, steps: int | None = None, horizon: int | None = None, verbose: int = 0
) -> dict[str, Any]:
    """Make the expert of domain `name`, record its trajectories and references, and write `root/<name>/`.

    Returns the manifest. Files are written next to each other, then the manifest last, so that a manifest always
    describes complete files.
    """
    from benchmark.provenance import package_versions

    domain = get_domain(name, horizon)
    out = root / name
    out.mkdir(parents=True, exist_ok=True)
    started = time.time()
    weights: dict[str, np.ndarray] = {}
    if name in HEURISTICS:
        policy, description = HEURISTICS[name]
        expert: dict[str, Any] = {"kind": "heuristic", "description": description}
    else:
        recipe = TRAINED_EXPERTS.get(name, {"steps": 200_000, "hyperparameters": {}})
        train_steps = steps or recipe["steps"]
        algorithm, hyperparameters = recipe.get("algorithm", "PPO"), recipe["hyperparameters"]
        weights = train_expert(domain, algorithm, train_steps, hyperparameters, verbose=verbose)
        policy = sb3_policy(domain, algorithm, hyperparameters, weights)
        expert = {
            "kind": "sb3",
            "algorithm": algorithm,
            "policy": "MlpPolicy",
            "hyperparameters": hyperparameters,
            "train_steps": train_steps,
            "train_seed": 0,
            "policy_file": "policy.npz",
        }
    demos = rollout(domain, policy, TRAJECTORY_SEEDS)
    expert_returns = rollout(domain, policy, REFERENCE_SEEDS)["rewards"].sum(axis=1)
    random_returns = rollout(domain, random_policy(domain.make().action_space, 0), REFERENCE_SEEDS)["rewards"].sum(1)

    written: dict[str, str] = {}
    for key, array in demos.items():
        np.save(out / f"{key}.npy", array, allow_pickle=False)
        written[f"{key}.npy"] = file_sha256(out / f"{key}.npy")
    if weights:
        np.savez(out / "policy.npz", **weights)
        written["policy.npz"] = file_sha256(out / "policy.npz")
    env = domain.make()
    manifest = {
        "domain": name,
        "env_id": domain.env_id,
        "horizon": domain.horizon,
        "observation_space": str(env.observation_space),
        "action_space": str(env.action_space),
        "expert": expert,
        "trajectories": {
            "count": len(TRAJECTORY_SEEDS),
            "reset_seeds": list(TRAJECTORY_SEEDS),
            "returns": [round(float(r), 4) for r in demos["rewards"].sum(axis=1)],
        },
        "references": {
            "random": summary(random_returns, "uniform random actions, action_space.seed(0)"),
            "expert": summary(expert_returns, "the expert policy above, deterministic"),
            "reset_seeds": f"{REFERENCE_SEEDS.start}..{REFERENCE_SEEDS.stop - 1}",
        },
        "files": written,
        "command": f"bench datasets build {name}"
        + (f" --horizon {horizon}" if not domain.builtin else "")
        + (f" --steps {steps}" if steps else ""),
        "build_seconds": round(time.time() - started, 1),
        "versions": package_versions(),
    }
    (out / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n")
    return manifest


def summary(returns: np.ndarray, how: str) -> dict[str, Any]:
    return {
        "mean": round(float(np.mean(returns)), 4),
        "std": round(float(np.std(returns)), 4),
        "episodes": len(returns),
        "policy": how,
    }

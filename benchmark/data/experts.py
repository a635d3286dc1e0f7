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

from benchmark.data.datasets import Dataset, file_sha256, sealed
from benchmark.data.domains import Domain, get_domain

Policy = Callable[[np.ndarray], np.ndarray]
"""A deterministic policy: observations (num_envs x obs_dim) -> actions (num_envs [x act_dim])."""

TRAJECTORY_SEEDS = range(0, 20)  # reset seeds of the stored expert trajectories (a min_return skips some)
REFERENCE_SEEDS = range(10_000, 10_100)  # reset seeds of the random and expert reference returns (100 episodes)
NORMALIZER_CLIP, NORMALIZER_EPSILON = 10.0, 1e-8  # VecNormalize's defaults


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

# Recipes of the trained experts (SB3 defaults where not listed). Acrobot: the authors' PPO hyperparameters
# (`Code used to create the experiments/Expert.py` in github.com/JonasNuesslein/CB-IRL) with the RL Baselines3
# Zoo's 16 envs, normalisation and 1M steps (on one env for 150k steps it plateaus near -84 here);
# half-cheetah-discrete: PPO with SB3 defaults and a wider network.
TRAINED_EXPERTS: dict[str, dict[str, Any]] = {
    "acrobot": {
        "steps": 1_000_000,
        "n_envs": 16,
        "normalize": True,
        "hyperparameters": {"n_steps": 256, "gamma": 0.99, "gae_lambda": 0.94, "n_epochs": 4, "ent_coef": 0.0},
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
    """Rebuild a stored SB3 expert from its hyperparameters and weights; deterministic actions.

    Weights named `normalizer.mean` / `normalizer.var` are VecNormalize's observation statistics, applied first.

    Args:
        domain: the expert's domain.
        algorithm: the SB3 class's name.
        hyperparameters: its constructor keywords (those that shape the policy).
        weights: the policy's parameters by name.

    Returns:
        The policy: observations -> actions."""
    import stable_baselines3
    import torch

    model = getattr(stable_baselines3, algorithm)("MlpPolicy", domain.make(), device="cpu", **hyperparameters)
    network = {k: torch.as_tensor(v) for k, v in weights.items() if not k.startswith("normalizer.")}
    model.policy.load_state_dict(network)
    if "normalizer.mean" not in weights:
        return lambda obs: model.predict(obs, deterministic=True)[0]
    mean, std = weights["normalizer.mean"], np.sqrt(weights["normalizer.var"] + NORMALIZER_EPSILON)
    return lambda obs: model.predict(
        np.clip((obs - mean) / std, -NORMALIZER_CLIP, NORMALIZER_CLIP), deterministic=True
    )[0]


def train_expert(
    domain: Domain, recipe: dict[str, Any], steps: int, seed: int = 0, verbose: int = 0
) -> dict[str, np.ndarray]:
    """Train an SB3 learner on the domain's own reward in its fixed-horizon env.

    Args:
        domain: the domain.
        recipe: TRAINED_EXPERTS' entry: steps, n_envs, normalize, hyperparameters.
        steps: training steps (None: the recipe's).
        seed: the learner's seed.
        verbose: SB3's verbosity.

    Returns:
        The policy's weights (and the observation normaliser's statistics when the recipe normalises)."""
    import stable_baselines3
    import torch
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    torch.set_num_threads(1)
    env = DummyVecEnv([domain.make] * recipe.get("n_envs", 1))
    if recipe.get("normalize"):
        env = VecNormalize(env, clip_obs=NORMALIZER_CLIP, epsilon=NORMALIZER_EPSILON)
    cls = getattr(stable_baselines3, recipe.get("algorithm", "PPO"))
    model = cls("MlpPolicy", env, seed=seed, device="cpu", verbose=verbose, **recipe["hyperparameters"])
    model.learn(steps)
    weights = {k: v.detach().cpu().numpy() for k, v in model.policy.state_dict().items()}
    if recipe.get("normalize"):
        weights.update({"normalizer.mean": env.obs_rms.mean, "normalizer.var": env.obs_rms.var})
    return weights


def read_sb3_file(path: Path) -> tuple[str, dict[str, Any], dict[str, np.ndarray]]:
    """The learner, the policy's shape and its weights, from an SB3 model file's `policy.pth` alone: a plain state
    dict, loaded with torch's weights_only, whose layer shapes give the network. The file's `data` member holds
    pickled Python objects (another Python's, for the authors' SB3 1.4 files) and is never read. The activation is
    SB3's default for the learner (DQN: ReLU, PPO: tanh), which is what a shape-only description can rebuild.

    Returns:
        ("DQN" or "PPO", the policy's constructor keywords, the weights by name)."""
    import io
    import zipfile

    import torch

    with zipfile.ZipFile(path) as archive:
        state = torch.load(io.BytesIO(archive.read("policy.pth")), map_location="cpu", weights_only=True)
    weights = {name: tensor.numpy() for name, tensor in state.items()}

    def hidden(prefix: str, output_layer: bool) -> list[int]:
        layers = sorted(int(k[len(prefix) :].split(".")[0]) for k in weights if k.startswith(prefix) and "weight" in k)
        sizes = [int(weights[f"{prefix}{i}.weight"].shape[0]) for i in layers]
        return sizes[:-1] if output_layer else sizes

    if "q_net.q_net.0.weight" in weights:
        return "DQN", {"policy_kwargs": {"net_arch": hidden("q_net.q_net.", output_layer=True)}}, weights
    if "action_net.weight" in weights:
        pi, vf = hidden("mlp_extractor.policy_net.", False), hidden("mlp_extractor.value_net.", False)
        return "PPO", {"policy_kwargs": {"net_arch": {"pi": pi, "vf": vf}}}, weights
    raise ValueError(f"{path}: policy.pth is neither an SB3 DQN nor an actor-critic MlpPolicy ({sorted(weights)[:4]})")


def expert_policy(dataset: Dataset, domain: Domain) -> Policy:
    """The policy that made `dataset`: its heuristic, or its stored PPO network."""
    expert = dataset.manifest["expert"]
    if expert["kind"] == "heuristic":
        return HEURISTICS[dataset.domain][0]
    return sb3_policy(domain, expert["algorithm"], expert["hyperparameters"], dataset.policy_weights())


def make_expert(domain: Domain, steps: int | None = None, verbose: int = 0) -> tuple[Policy, dict[str, Any], dict]:
    """The domain's expert: its heuristic, or an SB3 learner trained by its recipe. Returns the policy, its
    description for the manifest, and its weights (empty for a heuristic)."""
    if domain.name in HEURISTICS:
        policy, description = HEURISTICS[domain.name]
        return policy, {"kind": "heuristic", "description": description}, {}
    recipe = TRAINED_EXPERTS.get(domain.name, {"steps": 200_000, "hyperparameters": {}})
    train_steps = steps or recipe["steps"]
    algorithm, hyperparameters = recipe.get("algorithm", "PPO"), recipe["hyperparameters"]
    weights = train_expert(domain, recipe, train_steps, verbose=verbose)
    expert = {
        "kind": "sb3",
        "algorithm": algorithm,
        "policy": "MlpPolicy",
        "hyperparameters": hyperparameters,
        "n_envs": recipe.get("n_envs", 1),
        "normalize": bool(recipe.get("normalize")),
        "train_steps": train_steps,
        "train_seed": 0,
        "policy_file": "policy.npz",
    }
    return sb3_policy(domain, algorithm, hyperparameters, weights), expert, weights


def build_dataset(
    name: str,
    root: Path,
    steps: int | None = None,
    horizon: int | None = None,
    verbose: int = 0,
    policy_file: Path | None = None,
    into: str | None = None,
    min_return: float | None = None,
) -> dict[str, Any]:
    """`bench datasets build`: make the expert of domain `name`, or read it from an SB3 model file, and record its
    dataset in `root/<name>/` (or `root/<into>/<name>/`).

    Args:
        name: a built-in domain or a gymnasium id.
        root: the datasets folder.
        steps: training steps of a trained expert (None: its recipe's).
        horizon: for a gymnasium id that is not a built-in domain.
        verbose: SB3's verbosity while the expert trains.
        policy_file: an SB3 model file whose policy is the expert (nothing is trained), or None.
        into: a subfolder of `root` for the dataset (`authors`: the CB-IRL paper's experts), or None.
        min_return: trajectories that return less are drawn again on the next reset seed, or None.

    Returns:
        The dataset's manifest."""
    started = time.time()
    domain = get_domain(name, horizon)
    command = f"bench datasets build {name}" + (f" --horizon {horizon}" if not domain.builtin else "")
    if policy_file is None:
        policy, expert, weights = make_expert(domain, steps, verbose)
        command += f" --steps {steps}" if steps else ""
    else:
        algorithm, hyperparameters, weights = read_sb3_file(policy_file)
        expert = {
            "kind": "sb3",
            "algorithm": algorithm,
            "policy": "MlpPolicy",
            "hyperparameters": hyperparameters,
            "source": {"file": policy_file.name, "sha256": file_sha256(policy_file), "member": "policy.pth"},
            "policy_file": "policy.npz",
        }
        policy = sb3_policy(domain, algorithm, hyperparameters, weights)
        command += f" --policy-file {policy_file}"
    command += (f" --into {into}" if into else "") + (f" --min-return {min_return:g}" if min_return is not None else "")
    out = root / into / name if into else root / name
    return record_dataset(domain, policy, expert, out, weights, command, started, min_return)


def record_dataset(
    domain: Domain,
    policy: Policy,
    expert: dict[str, Any],
    out: Path,
    weights: dict[str, np.ndarray] | None = None,
    command: str = "",
    started: float | None = None,
    min_return: float | None = None,
) -> dict[str, Any]:
    """Record the expert's trajectories and the random and expert references; write the files, then the manifest
    (last, so that a manifest always describes complete files).

    Args:
        domain: the domain.
        policy: the expert, deterministic.
        expert: how the expert was made (the manifest's "expert").
        out: the dataset's folder.
        weights: a trained expert's weights, stored as policy.npz, or None for a heuristic.
        command: the command that rebuilds the dataset.
        started: when building started (for its duration).
        min_return: a trajectory that returns less is replaced by the next reset seed's (the authors redrew their
            lunar-lander demonstration below 230), or None.

    Returns:
        The manifest."""
    from benchmark.provenance import package_versions

    started = started or time.time()
    out.mkdir(parents=True, exist_ok=True)
    demos, seeds, redrawn = draw_trajectories(domain, policy, len(TRAJECTORY_SEEDS), min_return)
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
        "domain": domain.name,
        "env_id": domain.env_id,
        "horizon": domain.horizon,
        "observation_space": str(env.observation_space),
        "action_space": str(env.action_space),
        "expert": expert,
        "trajectories": {
            "count": len(seeds),
            "reset_seeds": seeds,
            "returns": [round(float(r), 4) for r in demos["rewards"].sum(axis=1)],
            **({"min_return": min_return, "redrawn": redrawn} if min_return is not None else {}),
        },
        "references": {
            "random": summary(random_returns, "uniform random actions, action_space.seed(0)"),
            "expert": summary(expert_returns, "the expert policy above, deterministic"),
            "reset_seeds": f"{REFERENCE_SEEDS.start}..{REFERENCE_SEEDS.stop - 1}",
        },
        "files": written,
        "command": command,
        "build_seconds": round(time.time() - started, 1),
        "versions": package_versions(),
    }
    (out / "manifest.json").write_text(json.dumps(sealed(manifest), indent=1) + "\n")
    return manifest


def draw_trajectories(
    domain: Domain, policy: Policy, count: int, min_return: float | None = None
) -> tuple[dict[str, np.ndarray], list[int], dict[str, float]]:
    """`count` expert trajectories on reset seeds 0, 1, 2, ...; with `min_return`, a seed whose episode returns
    less is skipped (redrawn on the next seed).

    Args:
        domain: the domain whose env the expert plays.
        policy: the expert's deterministic policy.
        count: how many trajectories to keep.
        min_return: the lowest return kept, or None to keep every seed's.

    Returns:
        rollout()'s arrays of the kept trajectories, the seeds kept, and the skipped seeds' returns (by seed)."""
    kept: list[dict[str, np.ndarray]] = []
    seeds: list[int] = []
    redrawn: dict[str, float] = {}
    start = 0
    while len(seeds) < count:
        batch = range(start, start + count - len(seeds))
        drawn = rollout(domain, policy, batch)
        for i, seed in enumerate(batch):
            episode_return = float(drawn["rewards"][i].sum())
            if min_return is not None and episode_return < min_return:
                redrawn[str(seed)] = round(episode_return, 4)
                continue
            kept.append({key: array[i] for key, array in drawn.items()})
            seeds.append(seed)
        start = batch.stop
    return {key: np.stack([k[key] for k in kept]) for key in kept[0]}, seeds, redrawn


def summary(returns: np.ndarray, how: str) -> dict[str, Any]:
    return {
        "mean": round(float(np.mean(returns)), 4),
        "std": round(float(np.std(returns)), 4),
        "episodes": len(returns),
        "policy": how,
    }

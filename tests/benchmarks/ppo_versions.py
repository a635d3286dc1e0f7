"""Does our PPO learn as the authors' did? The paper suite's half-cheetah and lunar-lander learner (PPO with shared
256-256 layers, learning rate 1e-4, on SB3 2.x) against SB3 1.4's `PPO("MlpPolicy", env,
policy_kwargs=dict(net_arch=[256, 256]), learning_rate=1e-4)`, the authors' own, from the same weights and random
states on the same episodes; every array a rollout stores and every weight after each update is compared.

    python -m tests.benchmarks.ppo_versions --record ours.npz                  # this project's venv
    python -m tests.benchmarks.ppo_versions --record ours64.npz --gae-float64  # with SB3 1.4's GAE precision
    OLD/bin/python tests/benchmarks/ppo_versions.py --compare ours.npz         # a venv with SB3 1.4 and gym 0.21

OLD is a venv as `../shared/authors-stack/README.md` builds it (the authors' stack; nothing of theirs is imported
here, only SB3 1.4). The episodes are synthetic: 17-dimensional observations and 20 actions (half-cheetah-discrete's
shapes), 1000 steps ending as a terminal (the authors' reward wrapper drops the time limit's info), observations
that do not depend on the actions, so that both learners see the same states and any difference is the learner's.
`--compare` first sets SB3 1.4's initial weights for the same seed beside ours, then trains it from ours.

`--gae-float64` computes the advantages as SB3 1.4 does: its last step's mask `1.0 - dones` is of a bool array, so
numpy makes it float64 and with it the whole recursion; SB3 2.x casts dones to float32 first.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
import torch

DIM, ACTIONS, HORIZON = 17, 20, 1000
ROLLOUT, ROLLOUTS, SEED, TRAINING_SEED = 2048, 5, 0, 123
ARRAYS = ("actions", "values", "log_probs", "rewards", "returns", "advantages")
# Our shared layers are a features extractor; SB3 1.4 built them as the MLP extractor's shared_net.
OURS_TO_THEIRS = {
    f"features_extractor.mlp.{i}.{p}": f"mlp_extractor.shared_net.{i}.{p}" for i in (0, 2) for p in ("weight", "bias")
}


def observation(t: int) -> np.ndarray:
    """The state at step t of every episode, float32 values in a float64 array (as the authors' envs returned)."""
    k = np.arange(DIM)
    return np.float32(np.sin(0.013 * (t + 1) * (k + 1)) + 0.1 * np.cos(0.7 * t + k)).astype(np.float64)


def reward(t: int, action: int) -> float:
    return float(np.cos(0.05 * t) + 0.01 * (action - 10))


def weights(policy: torch.nn.Module) -> dict[str, np.ndarray]:
    """The policy's tensors under SB3 1.4's names; SB3 2.x lists its one shared extractor three times."""
    state = policy.state_dict()
    return {OURS_TO_THEIRS.get(k, k): v.numpy().copy() for k, v in state.items() if not k.startswith(("pi_", "vf_"))}


def gae_as_sb3_1_4(self, last_values: torch.Tensor, dones: np.ndarray) -> None:  # type: ignore[no-untyped-def]
    """RolloutBuffer.compute_returns_and_advantage as SB3 1.4 computes it: the float64 mask of its last step."""
    last_values = last_values.clone().cpu().numpy().flatten()
    advantage = 0
    for step in reversed(range(self.buffer_size)):
        last = step == self.buffer_size - 1
        mask = 1.0 - np.asarray(dones, dtype=bool) if last else 1.0 - self.episode_starts[step + 1]
        following = last_values if last else self.values[step + 1]
        delta = self.rewards[step] + self.gamma * following * mask - self.values[step]
        advantage = delta + self.gamma * self.gae_lambda * mask * advantage
        self.advantages[step] = advantage
    self.returns = self.advantages + self.values


def train(model, record: dict[str, np.ndarray]) -> None:  # type: ignore[no-untyped-def]
    """ROLLOUTS rollouts and updates from the training seed, each one's arrays and weights into `record`."""
    torch.manual_seed(TRAINING_SEED)
    np.random.seed(TRAINING_SEED)
    for i in range(ROLLOUTS):
        model.learn(ROLLOUT, reset_num_timesteps=i == 0)
        record |= {f"{i}/{key}": getattr(model.rollout_buffer, key).copy() for key in ARRAYS}
        record |= {f"{i}/weights/{k}": v for k, v in weights(model.policy).items()}


def record_ours(path: str, gae_float64: bool) -> None:
    import gymnasium as gym
    from stable_baselines3.common.buffers import RolloutBuffer
    from stable_baselines3.common.vec_env import DummyVecEnv

    from algorithms.common.sb3 import LearnerParams, make_learner

    class Episodes(gym.Env):
        observation_space = gym.spaces.Box(-np.inf, np.inf, (DIM,), np.float64)
        action_space = gym.spaces.Discrete(ACTIONS)

        def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
            self.t = 0
            return observation(0), {}

        def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict]:
            r = reward(self.t, int(action))
            self.t += 1
            return observation(self.t), r, self.t >= HORIZON, False, {}

    if gae_float64:
        RolloutBuffer.compute_returns_and_advantage = gae_as_sb3_1_4
    hyperparameters = {"learning_rate": 1e-4, "ent_coef": 0.0}  # the paper suite's half-cheetah PPO
    params = LearnerParams(learner="PPO", hyperparameters=hyperparameters, shared_layers=[256, 256])
    model = make_learner(params, DummyVecEnv([Episodes]), seed=SEED)
    record = {f"start/{k}": v for k, v in weights(model.policy).items()}
    train(model, record)
    np.savez(path, **record)
    print(f"{path}: {ROLLOUTS} rollouts of {ROLLOUT} steps, GAE in {'float64' if gae_float64 else 'float32'}")


def compare(path: str) -> None:
    import gym
    import stable_baselines3
    from stable_baselines3 import PPO

    class Episodes(gym.Env):
        observation_space = gym.spaces.Box(-np.inf, np.inf, (DIM,), np.float64)
        action_space = gym.spaces.Discrete(ACTIONS)

        def reset(self) -> np.ndarray:
            self.t = 0
            return observation(0)

        def step(self, action: int) -> tuple[np.ndarray, float, bool, dict]:
            r = reward(self.t, int(action))
            self.t += 1
            return observation(self.t), r, self.t >= HORIZON, {}

    ours = np.load(path)
    model = PPO("MlpPolicy", Episodes(), policy_kwargs={"net_arch": [256, 256]}, learning_rate=1e-4, seed=SEED)
    start = {k.removeprefix("start/"): ours[k] for k in ours.files if k.startswith("start/")}
    own = weights(model.policy)
    same = all(np.array_equal(own[k], v) for k, v in start.items())
    print(f"SB3 {stable_baselines3.__version__} against {path}; initial weights for seed {SEED} the same: {same}")
    model.policy.load_state_dict({k: torch.as_tensor(v) for k, v in start.items()})
    theirs: dict[str, np.ndarray] = {}
    train(model, theirs)
    for i in range(ROLLOUTS):
        cells = []
        for key in (*ARRAYS, "weights"):
            prefix = f"{i}/weights/" if key == "weights" else f"{i}/{key}"
            names = [k for k in ours.files if k.startswith(prefix)]
            gap = max(float(np.max(np.abs(ours[k] - theirs[k]))) for k in names)
            cells.append(f"{key} {'=' if gap == 0 else f'{gap:.2g}'}")
        print(f"  rollout {i}: " + ", ".join(cells))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--record", metavar="PATH", help="train ours (SB3 2.x) and store what it stored and learned")
    parser.add_argument("--gae-float64", action="store_true", help="with --record: SB3 1.4's GAE precision")
    parser.add_argument("--compare", metavar="PATH", help="train SB3 1.4's PPO (run in its venv) against a record")
    args = parser.parse_args()
    if args.record:
        return record_ours(args.record, args.gae_float64)
    if args.compare:
        return compare(args.compare)
    parser.print_help()
    sys.exit(2)


if __name__ == "__main__":
    main()

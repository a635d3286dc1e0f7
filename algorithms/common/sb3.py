"""Building stable-baselines3 learners from a suite's typed parameters, and checkpointing them.

The supported helpers for plugins (documented in docs/plugin-api.md): `LearnerParams`, `make_vec_env`,
`make_learner`, `learn_rest`, `learner_state`, `load_learner_state`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
import torch
from pydantic import Field
from stable_baselines3 import A2C, PPO
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import KVWriter
from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn
from torch import nn

from algorithms.common.lean_policy import LeanCategoricalPolicy, run_layers
from benchmark.plugin.protocol import Params
from benchmark.plugin.search import Dimension, Float

LEARNERS = ("PPO", "A2C", "DQN", "SAC", "TD3", "DDPG")


class LearnerParams(Params):
    """The RL learner that optimises a policy, and its hyperparameters."""

    learner: str = Field("PPO", pattern="^(" + "|".join(LEARNERS) + ")$")
    """stable-baselines3 algorithm class."""
    hyperparameters: dict[str, Any] = Field(default_factory=dict)
    """Keyword arguments of the SB3 constructor (e.g. n_steps, learning_rate, policy_kwargs)."""
    n_envs: int = Field(1, ge=1)
    """Parallel training envs (in-process DummyVecEnv: the harness counts their steps)."""
    shared_layers: list[int] | None = None
    """Hidden layers shared by an actor-critic's policy and value function, as SB3 < 1.8 built
    `net_arch=[256, 256]` (the authors' SB3 1.4); None: the networks of `policy_kwargs.net_arch`, which SB3 2.x
    keeps separate."""

    search_space: ClassVar[dict[str, Dimension]] = {"hyperparameters.learning_rate": Float(1e-5, 3e-3, log=True)}
    """What `bench tune` searches (benchmark.execution.tuning): the learner's learning rate; a method adds its own."""


class SharedLayers(BaseFeaturesExtractor):
    """An MLP (tanh, SB3's actor-critic default) whose output both the policy and the value head read: SB3 1.x's
    shared `net_arch` layers, rebuilt as a features extractor (SB3 initialises it orthogonally with gain sqrt 2,
    as 1.x did those layers). `inputs` keeps only the first so many observation dimensions (0: all)."""

    def __init__(self, observation_space: gym.spaces.Box, layers: list[int], inputs: int = 0) -> None:
        super().__init__(observation_space, features_dim=layers[-1])
        self.inputs = inputs or int(observation_space.shape[0])
        modules: list[nn.Module] = []
        width = self.inputs
        for size in layers:
            modules += [nn.Linear(width, size), nn.Tanh()]
            width = size
        self.mlp = nn.Sequential(*modules)

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        return run_layers(self.mlp, observations[:, : self.inputs])


class _Infos(list):
    """DummyVecEnv's list of the envs' last info dicts, which it deep-copies at every step. Each env step returns
    a new dict, and nothing changes the values in it afterwards, so copying the dicts gives the same infos."""

    def __deepcopy__(self, memo: dict) -> list[dict[str, Any]]:
        return [dict(info) for info in self]


class CopyingDummyVecEnv(DummyVecEnv):
    """DummyVecEnv that copies a Box observation buffer instead of deep-copying the dict that holds it, and the
    infos' dicts instead of everything in them: the same values, without deepcopy's cost at every step."""

    def __init__(self, env_fns: list[Callable[[], gym.Env]]) -> None:
        super().__init__(env_fns)
        self.buf_infos = _Infos(self.buf_infos)

    def _obs_from_buf(self) -> VecEnvObs:
        return self.buf_obs[None].copy() if list(self.buf_obs) == [None] else super()._obs_from_buf()

    def step_wait(self) -> VecEnvStepReturn:
        """DummyVecEnv.step_wait for one env with a Box observation (the harness's usual case), without the loop
        over envs and observation keys."""
        if self.num_envs != 1 or list(self.buf_obs) != [None]:
            return super().step_wait()
        env = self.envs[0]
        obs, reward, terminated, truncated, info = env.step(self.actions[0])
        done = terminated or truncated
        info["TimeLimit.truncated"] = truncated and not terminated
        if done:
            info["terminal_observation"] = obs
            obs, self.reset_infos[0] = env.reset()
        self.buf_rews[0], self.buf_dones[0], self.buf_infos[0] = reward, done, info
        self.buf_obs[None][0] = obs
        return self.buf_obs[None].copy(), self.buf_rews.copy(), self.buf_dones.copy(), [dict(info)]


class CopyingRolloutBuffer(RolloutBuffer):
    """RolloutBuffer that copies each array once: add() into the buffer, without first cloning the value and
    log-probability tensors and copying the arrays (the forward pass made them, under no_grad), and a minibatch's
    arrays into tensors without a second copy. It fails a rollout whose log-probabilities are NaN."""

    def add(  # type: ignore[override]
        self,
        obs: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        episode_start: np.ndarray,
        value: torch.Tensor,
        log_prob: torch.Tensor,
    ) -> None:
        """RolloutBuffer.add: one step of every env.

        Args:
            obs: observations (envs x obs_dim).
            action: actions taken (envs,) or (envs x action_dim).
            reward: rewards (envs,).
            episode_start: whether each env's episode started with `obs` (envs,).
            value: the value estimates of `obs` (envs x 1), made under no_grad.
            log_prob: log-probabilities of the actions (envs,), made under no_grad."""
        if log_prob.dim() == 0 or not isinstance(self.observation_space, gym.spaces.Box):
            return super().add(obs, action, reward, episode_start, value, log_prob)  # the cases it reshapes
        self.observations[self.pos] = obs
        self.actions[self.pos] = action.reshape((self.n_envs, self.action_dim))
        self.rewards[self.pos] = reward
        self.episode_starts[self.pos] = episode_start
        self.values[self.pos] = value.numpy().flatten()
        self.log_probs[self.pos] = log_prob.numpy()
        self.pos += 1
        self.full = self.pos == self.buffer_size

    def compute_returns_and_advantage(self, last_values: torch.Tensor, dones: np.ndarray) -> None:
        # The lean policy samples without torch.multinomial's checks of its probabilities, which fail only when they
        # are NaN, as are then the log-probabilities: one test per rollout, not ten tensor operations per step.
        if np.isnan(self.log_probs).any():
            raise ValueError("the policy's action probabilities became NaN in this rollout: its weights diverged")
        super().compute_returns_and_advantage(last_values, dones)

    def to_torch(self, array: np.ndarray, copy: bool = True) -> torch.Tensor:
        return torch.as_tensor(array, device=self.device)  # _get_samples' arrays are fresh copies already


def clip_grad_norm(parameters: Iterable[torch.Tensor], max_norm: float, *args: Any, **kwargs: Any) -> torch.Tensor:
    """torch.nn.utils.clip_grad_norm_ (2-norm, foreach) for gradients on the CPU, with the same kernels in the same
    order (the norm of the gradients' norms, then one multiply by min(max_norm / (norm + 1e-6), 1)) without its
    grouping of the tensors by device and dtype, twice per call; other cases go to torch's. `parameters` is an
    iterable of tensors, as SB3's train passes them (not one tensor)."""
    parameters = list(parameters)
    grads = [p.grad for p in parameters if p.grad is not None]
    if args or kwargs or not grads or any(g.device.type != "cpu" or g.dtype != grads[0].dtype for g in grads):
        return _torch_clip_grad_norm(parameters, max_norm, *args, **kwargs)
    with torch.no_grad():
        total = torch.linalg.vector_norm(torch.stack(torch._foreach_norm(grads, 2.0)), 2.0)
        torch._foreach_mul_(grads, torch.clamp(max_norm / (total + 1e-6), max=1.0))
    return total


_torch_clip_grad_norm = torch.nn.utils.clip_grad_norm_


class LeanRollouts(OnPolicyAlgorithm):
    """PPO's and A2C's rollout and update with the lean policy, the same arithmetic in fewer calls: the rollout is
    SB3 2.x's collect_rollouts for Discrete actions and CPU tensors (no action clipping, no state-dependent
    exploration, no device moves; the policy's forward called directly, in inference mode), and the update is
    SB3's train with `clip_grad_norm` in place of torch's, which SB3 calls once per minibatch. Callbacks see the
    local names SB3's loop shows them."""

    def collect_rollouts(
        self, env: VecEnv, callback: BaseCallback, rollout_buffer: RolloutBuffer, n_rollout_steps: int
    ) -> bool:
        """OnPolicyAlgorithm.collect_rollouts: fill the rollout buffer with the policy's steps.

        Args:
            env: the training envs.
            callback: called at each step and at the rollout's start and end.
            rollout_buffer: the buffer to fill (reset first).
            n_rollout_steps: steps per env.

        Returns:
            False if a callback stopped the rollout, else True."""
        if not isinstance(self.policy, LeanCategoricalPolicy) or self.use_sde:
            return super().collect_rollouts(env, callback, rollout_buffer, n_rollout_steps)
        assert self._last_obs is not None, "No previous observation was provided"
        self.policy.set_training_mode(False)
        n_steps = 0
        rollout_buffer.reset()
        callback.on_rollout_start()
        while n_steps < n_rollout_steps:
            with torch.inference_mode():
                obs_tensor = torch.as_tensor(self._last_obs)
                actions, values, log_probs = self.policy.forward(obs_tensor)
            actions = clipped_actions = actions.numpy()
            new_obs, rewards, dones, infos = env.step(clipped_actions)
            self.num_timesteps += env.num_envs
            callback.update_locals(locals())
            if not callback.on_step():
                return False
            self._update_info_buffer(infos, dones)
            n_steps += 1
            actions = actions.reshape(-1, 1)
            for idx, done in enumerate(dones):  # a truncated episode's last reward bootstraps its value (SB3 #633)
                info = infos[idx]
                if done and info.get("terminal_observation") is not None and info.get("TimeLimit.truncated", False):
                    terminal_obs = self.policy.obs_to_tensor(info["terminal_observation"])[0]
                    with torch.no_grad():
                        terminal_value = self.policy.predict_values(terminal_obs)[0]  # type: ignore[arg-type]
                    rewards[idx] += self.gamma * terminal_value
            rollout_buffer.add(self._last_obs, actions, rewards, self._last_episode_starts, values, log_probs)  # type: ignore[arg-type]
            self._last_obs = new_obs  # type: ignore[assignment]
            self._last_episode_starts = dones
        with torch.no_grad():
            values = self.policy.predict_values(torch.as_tensor(new_obs))  # type: ignore[arg-type]
        rollout_buffer.compute_returns_and_advantage(last_values=values, dones=dones)
        callback.update_locals(locals())
        callback.on_rollout_end()
        return True

    def train(self) -> None:
        # SB3's train looks torch.nn.utils.clip_grad_norm_ up at each call; swapped for this update only
        torch.nn.utils.clip_grad_norm_ = clip_grad_norm  # type: ignore[assignment]
        try:
            super().train()
        finally:
            torch.nn.utils.clip_grad_norm_ = _torch_clip_grad_norm


class LeanPPO(LeanRollouts, PPO):
    """stable_baselines3.PPO with LeanRollouts."""


class LeanA2C(LeanRollouts, A2C):
    """stable_baselines3.A2C with LeanRollouts."""


def make_vec_env(make_env: Callable[[], gym.Env], n_envs: int) -> VecEnv:
    # In-process on purpose: the harness counts steps and triggers evaluations in the env, which a subprocess
    # env would hide from it; with one thread per job there is no core to gain anyway.
    return CopyingDummyVecEnv([make_env] * n_envs)


class Diagnostics(KVWriter):
    """An SB3 logger output that hands the learner's own training values (train/loss, train/entropy_loss, ...) to
    the training context's log, as `learner/<name>` (not its settings: learning rate, clip range, update count)."""

    SETTINGS = frozenset({"train/learning_rate", "train/clip_range", "train/n_updates"})

    def __init__(self, log: Callable[[str, float], None]) -> None:
        self.log = log

    def write(self, key_values: dict[str, Any], key_excluded: dict[str, Any], step: int = 0) -> None:
        for key, value in key_values.items():
            if key.startswith("train/") and key not in self.SETTINGS and isinstance(value, int | float | np.floating):
                self.log(f"learner/{key.removeprefix('train/')}", float(value))


def make_learner(
    params: LearnerParams, env: VecEnv, seed: int, inputs: int = 0, log: Callable[[str, float], None] | None = None
) -> BaseAlgorithm:
    """The SB3 learner of `params` on `env`.

    Args:
        params: the learner, its hyperparameters and whether layers are shared.
        env: the (vectorised) training envs.
        seed: the learner's seed.
        inputs: with shared layers, the policy reads only the first so many observation dimensions (0: all).
        log: receives the learner's training values (context.log), or None.

    Returns:
        The learner, built and not yet trained."""
    import stable_baselines3
    from stable_baselines3.common.logger import Logger

    cls = getattr(stable_baselines3, params.learner)
    hyperparameters = dict(params.hyperparameters)
    if params.shared_layers:
        hyperparameters["policy_kwargs"] = {
            **hyperparameters.get("policy_kwargs", {}),
            "features_extractor_class": SharedLayers,
            "features_extractor_kwargs": {"layers": params.shared_layers, "inputs": inputs},
            "net_arch": [],  # the heads read the shared layers directly
        }
    spaces = isinstance(env.observation_space, gym.spaces.Box) and isinstance(env.action_space, gym.spaces.Discrete)
    lean = params.learner in ("PPO", "A2C") and spaces
    policy = LeanCategoricalPolicy if lean else "MlpPolicy"  # the same arithmetic, faster (common/lean_policy.py)
    if lean:
        hyperparameters.setdefault("rollout_buffer_class", CopyingRolloutBuffer)
        cls = {"PPO": LeanPPO, "A2C": LeanA2C}[params.learner]
    # torch.distributions' argument checks only raise on invalid input and change no value: the same arithmetic,
    # some 10% faster for SB3's own policies (tests/benchmarks/distribution_checks.py); the lean policy builds none.
    torch.distributions.Distribution.set_default_validate_args(False)
    model = cls(policy, env, seed=seed, device="cpu", verbose=0, **hyperparameters)
    if log is not None:
        model.set_logger(Logger(folder=None, output_formats=[Diagnostics(log)]))
    return model


REPLAY_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def learn_rest(model: BaseAlgorithm, budget: int, **kwargs: Any) -> None:
    """model.learn for the budget not yet used (all of it, unless resumed from a checkpoint)."""
    model.learn(total_timesteps=budget - model.num_timesteps, reset_num_timesteps=model.num_timesteps == 0, **kwargs)


def _attribute(model: BaseAlgorithm, dotted: str) -> Any:
    for name in dotted.split("."):
        model = getattr(model, name)
    return model


def learner_state(model: BaseAlgorithm) -> dict[str, Any]:
    """Weights and optimiser states (those SB3's own save() writes) and an off-policy learner's replay buffer, as
    tensors. The rollout in progress and the env's episode are not included: a resumed learner starts a new one."""
    from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

    names, _ = model._get_torch_save_params()
    state: dict[str, Any] = {"torch": {name: _attribute(model, name).state_dict() for name in names}}
    if isinstance(model, OffPolicyAlgorithm):
        buffer = model.replay_buffer
        stored = buffer.buffer_size if buffer.full else buffer.pos
        state["replay"] = {name: torch.from_numpy(getattr(buffer, name)[:stored].copy()) for name in REPLAY_ARRAYS}
        state["replay"] |= {"pos": buffer.pos, "full": buffer.full}
    return state


def load_learner_state(model: BaseAlgorithm, state: dict[str, Any], steps_used: int) -> None:
    from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

    for name, values in state["torch"].items():
        _attribute(model, name).load_state_dict(values)
    model.num_timesteps = steps_used
    model._n_calls = steps_used // model.n_envs  # DQN's target-network schedule counts vectorised steps
    if isinstance(model, OffPolicyAlgorithm):
        buffer, replay = model.replay_buffer, state["replay"]
        for name in REPLAY_ARRAYS:
            values = replay[name].numpy()
            getattr(buffer, name)[: len(values)] = values
        buffer.pos, buffer.full = replay["pos"], replay["full"]

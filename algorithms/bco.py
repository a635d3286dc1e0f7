"""`bco`: behavioural cloning from observation, BCO(alpha) (Torabi, Warnell, Stone, IJCAI 2018, arXiv 1805.01954).

    collect pre_demo_steps interactions with a uniform random policy                 BCO.learn
    repeat until the budget is spent:
        fit the inverse dynamics model M(a_t | s_t, s_t+k) on every interaction so far   InverseDynamics.fit
        label each expert segment (s_t, s_t+k) with argmax M, the inferred a_t           InverseDynamics.infer
        behavioural cloning of the inferred (s_t, a_t) pairs (imitation's BC)           Cloner.fit
        collect alpha * pre_demo_steps interactions with the current policy (sampled)

Every interaction goes through the harness's envs and counts against the budget; between iterations the harness
evaluates the current policy on its own schedule, like any other algorithm's.

Subsampled demonstrations (every k-th state) hold no 1-step pairs. BCO then fits a k-step inverse model on the
agent's own k-step pairs (s_t, s_t+k), labelled with the agent's first action a_t, and clones the first action of
each expert segment. This is the action-level imitation the CB-IRL paper argues cannot work from incomplete
trajectories: the first of k actions is ill-determined by the segment's end, and the benchmark shows how much.
With k = 1 it is the original BCO.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
import torch
from pydantic import Field
from torch import nn

from algorithms.bc import BCParams, Cloner
from benchmark.plugin.protocol import Algorithm, TrainingContext
from benchmark.plugin.registry import register
from benchmark.plugin.search import Dimension, Float


class BCOParams(BCParams):
    """BCO(alpha)'s parameters; the inherited updates, batch_size, learning_rate and net_arch clone the policy."""

    updates: int = Field(1000, ge=1)
    """Gradient steps of behavioural cloning per iteration, continuing from the last iteration's policy."""
    pre_demo_steps: int = Field(5000, ge=1)
    """|I^pre|: interactions of the uniform random policy before the first fit."""
    alpha: float = Field(0.5, gt=0)
    """|I^post| / |I^pre|: each iteration collects alpha * pre_demo_steps interactions with the current policy."""
    inverse_hidden: list[int] = Field(default_factory=lambda: [64, 64])
    """Hidden layers of the inverse dynamics model."""
    inverse_updates: int = Field(1000, ge=1)
    """Adam steps of the inverse model per iteration, continuing from the last iteration's weights."""
    inverse_lr: float = Field(1e-3, gt=0)
    """Adam learning rate of the inverse model."""
    inverse_batch_size: int = Field(256, ge=1)
    """Minibatch size of the inverse model."""

    search_space: ClassVar[dict[str, Dimension]] = {**BCParams.search_space, "inverse_lr": Float(1e-4, 1e-2, log=True)}
    """What `bench tune` searches (benchmark.execution.tuning)."""


class InverseDynamics:
    """M(a_t | s_t, s_t+k): a classifier over discrete actions (cross-entropy) or a regressor of continuous ones
    (mean squared error, the maximum likelihood of a fixed-variance Gaussian), clipped to the action bounds.

    Written by hand because neither SB3 nor imitation has an inverse dynamics model. Its input is [s_t, s_t+k - s_t],
    standardised with the statistics of the first data it fits: the action shows in the change of state, which in
    MountainCar is a thousandth of the position's scale.
    """

    def __init__(self, obs_dim: int, action_space: gym.Space, params: BCOParams, seed: int) -> None:
        self.action_space = action_space
        self.discrete = isinstance(action_space, gym.spaces.Discrete)
        outputs = int(action_space.n) if self.discrete else int(np.prod(action_space.shape))
        layers: list[nn.Module] = []
        width = 2 * obs_dim
        for hidden in params.inverse_hidden:
            layers += [nn.Linear(width, hidden), nn.ReLU()]
            width = hidden
        self.net = nn.Sequential(*layers, nn.Linear(width, outputs))
        self.optimizer = torch.optim.Adam(self.net.parameters(), lr=params.inverse_lr)
        self.params = params
        self.rng = np.random.default_rng(seed)
        self.mean: np.ndarray | None = None
        self.std: np.ndarray | None = None

    def _features(self, starts: np.ndarray, ends: np.ndarray) -> torch.Tensor:
        features = np.concatenate([starts, ends - starts], axis=-1)
        if self.mean is None:
            self.mean, self.std = features.mean(0), features.std(0) + 1e-8
        return torch.as_tensor((features - self.mean) / self.std, dtype=torch.float32)

    def fit(self, starts: np.ndarray, ends: np.ndarray, actions: np.ndarray) -> float:
        """Adam steps on (s_t, s_t+k) -> a_t: pairs x obs_dim, pairs x obs_dim, pairs [x act_dim]; returns the last
        step's loss."""
        features = self._features(starts, ends)
        if self.discrete:
            targets, loss_fn = torch.as_tensor(actions, dtype=torch.long), nn.functional.cross_entropy
        else:
            targets = torch.as_tensor(actions.reshape(len(actions), -1), dtype=torch.float32)
            loss_fn = nn.functional.mse_loss
        batch = min(self.params.inverse_batch_size, len(features))
        for _ in range(self.params.inverse_updates):
            index = torch.as_tensor(self.rng.integers(len(features), size=batch))
            loss = loss_fn(self.net(features[index]), targets[index])
            self.optimizer.zero_grad()
            loss.backward()
            self.optimizer.step()
        return float(loss.detach())

    @torch.no_grad()
    def infer(self, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
        """The most likely a_t for each (s_t, s_t+k), in the action space's dtype and shape."""
        output = self.net(self._features(starts, ends)).numpy()
        if self.discrete:
            return output.argmax(-1).astype(np.int64)
        space = self.action_space
        return np.clip(output.reshape(-1, *space.shape), space.low, space.high).astype(space.dtype)


class Interactions:
    """The agent's episodes so far, each its states (T+1 x obs_dim) and actions (T [x act_dim])."""

    def __init__(self, env: gym.Env, seed: int, episodes: list[tuple[np.ndarray, np.ndarray]]) -> None:
        self.env = env
        self.episodes = episodes  # finished episodes, appended to in place
        obs, _ = env.reset(seed=seed)
        self._states, self._actions = [obs], []

    def collect(self, steps: int, act: Callable[[np.ndarray], Any]) -> None:
        """Step the env `steps` times with act(observation) -> action, carrying an episode over between calls."""
        for _ in range(steps):
            action = act(self._states[-1])
            obs, _, terminated, truncated, _ = self.env.step(action)  # the reward is hidden (NaN): never read
            self._actions.append(action)
            self._states.append(obs)
            if terminated or truncated:
                self.episodes.append((np.array(self._states), np.array(self._actions)))
                obs, _ = self.env.reset()
                self._states, self._actions = [obs], []

    def strided_pairs(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s_t, s_t+k, a_t) for every t of every episode, the unfinished one included, with t+k inside it."""
        episodes = [*self.episodes, (np.array(self._states), np.array(self._actions))]
        kept = [(states, actions) for states, actions in episodes if len(actions) >= k]
        return (
            np.concatenate([states[: len(actions) - k + 1] for states, actions in kept]),
            np.concatenate([states[k:] for states, _ in kept]),
            np.concatenate([actions[: len(actions) - k + 1] for _, actions in kept]),
        )


@register("bco")
class BCO(Algorithm):
    """BCO(alpha): behavioural cloning of actions inferred by an inverse dynamics model from the agent's own play."""

    Params = BCOParams
    params: BCOParams

    def __init__(self, context: TrainingContext) -> None:
        super().__init__(context)
        p = self.params
        obs_dim = int(np.prod(context.observation_space.shape))
        self.inverse = InverseDynamics(obs_dim, context.action_space, p, context.seed)
        self.cloner = Cloner(context.observation_space, context.action_space, p, context.seed)
        self.expert_starts, self.expert_ends = context.demonstrations.segments()  # (s_t, s_t+k) of the kept states
        self.space = context.action_space
        self.space.seed(context.seed)
        self.steps_used = 0  # before learn(): more than 0 only when resumed from a checkpoint
        self.episodes: list[tuple[np.ndarray, np.ndarray]] = []  # finished interaction episodes

    def learn(self) -> None:
        p, k = self.params, self.context.demonstrations.subsample
        interactions = Interactions(self.context.make_env(), self.context.seed, self.episodes)
        interactions.collect(max(0, p.pre_demo_steps - self.steps_used), lambda _: self.space.sample())
        post_demo_steps = max(1, round(p.alpha * p.pre_demo_steps))
        while True:
            starts, ends, actions = interactions.strided_pairs(k)
            self.context.log("inverse_model/loss", self.inverse.fit(starts, ends, actions))
            if self.inverse.discrete:  # how often M names the agent's own action (on what it was fit to)
                self.context.log("inverse_model/accuracy", float((self.inverse.infer(starts, ends) == actions).mean()))
            self.cloner.fit(self.expert_starts, self.inverse.infer(self.expert_starts, self.expert_ends))
            interactions.collect(post_demo_steps, lambda obs: self.cloner.act(obs[None], deterministic=False)[0])

    def predict(self, observations: np.ndarray) -> np.ndarray:
        return self.cloner.act(observations)

    def state(self) -> dict[str, Any]:
        """Both models with their optimisers and generators, and the finished episodes; the episode in flight is
        dropped (a resumed BCO starts a new one, and its iterations count from the resume)."""
        inverse = self.inverse
        return {
            "inverse": inverse.net.state_dict(),
            "inverse_optimizer": inverse.optimizer.state_dict(),
            "standardise": None
            if inverse.mean is None
            else [torch.from_numpy(inverse.mean), torch.from_numpy(inverse.std)],
            "inverse_rng": inverse.rng.bit_generator.state,
            "policy": self.cloner.policy.state_dict(),
            "policy_optimizer": self.cloner.trainer.optimizer.state_dict(),
            "action_rng": self.space.np_random.bit_generator.state,
            "episodes": [[torch.from_numpy(s), torch.from_numpy(a)] for s, a in self.episodes],
        }

    def load_state(self, state: dict[str, Any], steps_used: int) -> None:
        inverse = self.inverse
        inverse.net.load_state_dict(state["inverse"])
        inverse.optimizer.load_state_dict(state["inverse_optimizer"])
        if state["standardise"] is not None:
            inverse.mean, inverse.std = (t.numpy() for t in state["standardise"])
        inverse.rng.bit_generator.state = state["inverse_rng"]
        self.cloner.policy.load_state_dict(state["policy"])
        self.cloner.trainer.optimizer.load_state_dict(state["policy_optimizer"])
        self.space.np_random.bit_generator.state = state["action_rng"]
        self.episodes[:] = [(s.numpy(), a.numpy()) for s, a in state["episodes"]]
        self.steps_used = steps_used

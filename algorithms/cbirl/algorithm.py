"""CB-IRL: Case-Based Inverse Reinforcement Learning using temporal coherence (Nüßlein et al.), Algorithm 1.

    C <- the demonstrations (observations only, every k-th state)       CaseBaseReward
    pretrain E on expert pairs                                          CBIRL.__init__
    for every episode:
        r_pre <- Reward(s)
        for every step:  a <- pi(s);  s' <- env(a)
            r_post <- Reward(s');  r <- r_post - alpha * r_pre;  r_pre <- r_post
            the policy learns from (s, a, r, s')                        CaseBaseRewardEnv.step_wait + the SB3 learner
        add the episode to the replay buffer; train E (window_frame, nu)  CaseBaseRewardEnv._end_episode

Rewards are written into the learner's rollout or replay buffer when collected and not recomputed after E changes,
as in the authors' code (newEnvironment.step in CB-IRL/CB_IRL.py of github.com/JonasNuesslein/CB-IRL).
"""

from __future__ import annotations

from collections import deque
from typing import Any, ClassVar, Literal

import gymnasium as gym
import numpy as np
import torch
from pydantic import Field
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from algorithms.cbirl.equality_net import EqualityNet, PairCounts, sample_pairs, train_epochs
from algorithms.cbirl.reward import CaseBaseReward
from algorithms.common.base import LearnerAlgorithm
from algorithms.common.sb3 import LearnerParams, make_vec_env
from benchmark.plugin.protocol import TrainingContext
from benchmark.plugin.registry import register
from benchmark.plugin.search import Dimension, Float, Int


class CBIRLParams(LearnerParams):
    """CB-IRL's hyperparameters; paper names where the paper has them. Defaults: the authors' MountainCar values."""

    tau: float = Field(0.01, ge=0, le=1)
    """Similarity threshold: a case counts as similar when E exceeds it (paper: tau)."""
    mu: float = -0.1
    """Reward when no case is similar (paper: mu, the penalty)."""
    alpha: float = Field(0.0, ge=0, le=1)
    """Step reward r_post - alpha * r_pre: 0 rewards absolute progress, 1 its increase (paper: alpha)."""
    window_frame: int = Field(20, ge=1)
    """Agent states fewer than this many steps apart are positives for E (paper: windowFrame)."""
    nu: int = Field(0, ge=0)
    """Agent-vs-expert negative pairs per training call (paper: nu)."""
    expert_window: int | None = Field(None, ge=1)
    """Positive window within the case base, in case-base states; default window_frame // subsample, at least 1."""
    buffer_trajectories: int = Field(100, ge=2)
    """Agent trajectories kept in E's replay buffer."""
    hidden_size: int = Field(256, ge=1)
    """Width of E's two hidden layers."""
    equality_lr: float = Field(3e-3, gt=0)
    """Adam learning rate of E."""
    loss: Literal["mse", "bce"] = "mse"
    """E's loss: MSE on the sigmoid output against 0/1 (the authors') or binary cross-entropy."""
    batch_size: int = Field(50, ge=1)
    """E's minibatch size."""
    pairs_per_kind: int = Field(150, ge=2)
    """Pairs of each kind (agent positive, agent negative, expert positive, expert negative) per training call."""
    epochs: int = Field(1, ge=1)
    """Epochs over each freshly drawn pair set, after every agent episode."""
    pretrain_epochs: int = Field(100, ge=0)
    """Epochs over one expert-only pair set before the first episode."""
    reward_every: int = Field(1, ge=1)
    """Recompute Reward(s') every k-th step of an episode and hold it in between (the paper's speed-up, Section 6)."""
    reward_scale: Literal["clean", "experiments"] = "clean"
    """`clean`: j / N, and mu when no case is similar (the paper and the authors' clean code); `experiments`:
    (j - N) / N, and (-5 - N) / N when no case is similar (the code that made the paper's numbers)."""
    reset_progress: Literal["reward", "zero", "first-step"] = "reward"
    """r_pre at an episode's first state: its Reward (ours); 0 (the authors' clean code, where rewards are j / N;
    with `reward_scale: experiments` the first step then earns about -1); or `first-step`: the first step's own
    Reward(s_1), so that it earns (1 - alpha) Reward(s_1), 0 at alpha 1 (the experiments code)."""
    reward_precision: Literal["float32", "bfloat16"] = "float32"
    """The reward's one large matrix product in float32, or (opt-in, faster on CPUs with AMX or AVX-512 BF16) in
    bfloat16: not bit-identical, reported apart from float32 runs."""
    equality_precision: Literal["float32", "float64"] = Field("float32", json_schema_extra={"omit_at_default": True})
    """E's weights, its training and the reward's pass in float32 (ours: half the arithmetic) or float64 (the
    authors' code, which ran E in double precision). Added after the reference results: at its default it is left
    out of a job's spec, so that their job ids stay as they were."""
    positive_pairs: Literal["anywhere", "window-fits"] = Field("anywhere", json_schema_extra={"omit_at_default": True})
    """Where E's positive pairs start: anywhere in a trajectory, the window cut at its end, so that its final state
    (the goal, the last case) is in pairs like any other (ours); or `window-fits`, as the authors' experiments code
    draws them, only where a whole window fits before the end, so the final state is never in a positive pair. Added
    after the reference results: at its default it is left out of a job's spec."""
    eval_episode_every: int = Field(0, ge=0, json_schema_extra={"omit_at_default": True})
    """Every this many of the learner's steps, one deterministic episode of the policy (in a new env of the task,
    its steps counted against the budget) also enters E's buffer and trains E, as the episode of the authors'
    EvalCallback did in their training env every 10,000 steps; 0 (ours): E sees the learner's episodes only."""

    search_space: ClassVar[dict[str, Dimension]] = {
        **LearnerParams.search_space,
        "tau": Float(1e-3, 0.9, log=True),
        "equality_lr": Float(1e-5, 1e-2, log=True),
        "window_frame": Int(5, 50),
    }
    """What `bench tune` searches (benchmark.execution.tuning)."""


class CaseBaseRewardEnv(VecEnvWrapper):
    """Puts CB-IRL's reward in place of the env's (hidden) one and trains E after every finished agent episode."""

    def __init__(self, venv: VecEnv, algorithm: CBIRL) -> None:
        super().__init__(venv)
        self.algorithm = algorithm
        self.params = algorithm.params
        self.episodes: list[list[np.ndarray]] = [[] for _ in range(venv.num_envs)]
        self.progress = np.zeros(venv.num_envs, dtype=np.float32)  # r_pre: Reward of each env's current state
        self.last = np.zeros((venv.num_envs, *venv.observation_space.shape), dtype=np.float32)  # its state
        self.t = np.zeros(venv.num_envs, dtype=np.int64)

    def reset(self) -> np.ndarray:
        obs = self.venv.reset()
        self.episodes = [[o] for o in obs]
        self.t[:] = 0
        self._begin(np.arange(len(obs)), obs)
        return obs

    def _begin(self, envs: np.ndarray, obs: np.ndarray) -> None:
        """r_pre of the envs whose episode starts with `obs`: Reward(s_0), 0 (reset_progress: zero), or NaN until
        the first step sets it to that step's Reward (first-step)."""
        self.progress = self.progress.copy()  # it may be the array just returned as a step's rewards
        if self.params.reset_progress != "reward":
            self.progress[envs] = 0.0 if self.params.reset_progress == "zero" else np.nan
            self.last[envs] = np.nan  # no reward is remembered for s_0: the next state is always evaluated
        else:
            self.progress[envs] = self.algorithm.reward(obs[envs])
            self.last[envs] = obs[envs]

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        obs, _, dones, infos = self.venv.step_wait()
        any_done = dones.any()
        reached = obs  # the states the step reached: a finished env's obs is already its next episode's first
        if any_done:
            reached = obs.copy()
            for i in np.flatnonzero(dones):
                reached[i] = infos[i]["terminal_observation"]
        self.t += 1
        # Reward depends only on the state and E, and E changes only between episodes: a repeated state (the frozen
        # end of an episode) keeps its reward without a recomputation.
        due = (reached != self.last).any(axis=1)
        if self.params.reward_every > 1:
            due &= (self.t % self.params.reward_every == 0) | np.isnan(self.progress)  # first-step's first step
        if due.all():
            post = self.algorithm.reward(reached)
            self.last[:] = reached
        else:
            post = self.progress.copy()
            if due.any():
                post[due] = self.algorithm.reward(reached[due])
                self.last[due] = reached[due]
        pre = self.progress
        if self.params.reset_progress == "first-step":
            pre = np.where(np.isnan(pre), post, pre)
        rewards = post - self.params.alpha * pre if self.params.alpha else post
        self.progress = post
        for episode, state in zip(self.episodes, reached, strict=True):
            episode.append(state)  # a row of this step's fresh array, never written again
        if any_done:
            self._start_episodes(np.flatnonzero(dones), obs)
        if every := self.params.eval_episode_every:
            before = self.algorithm.learner_steps
            self.algorithm.learner_steps += len(obs)
            if self.algorithm.learner_steps // every > before // every:
                self.algorithm.add_greedy_episode()
                self.last[:] = np.nan  # E has changed
        return obs, rewards, dones, infos

    def _start_episodes(self, finished: np.ndarray, obs: np.ndarray) -> None:
        """Hand the finished episodes to CB-IRL (which trains E on them) and begin the next ones."""
        for i in finished:
            self.algorithm.add_episode(np.stack(self.episodes[i]))
            self.episodes[i] = [obs[i]]
        self.t[finished] = 0
        self.last[:] = np.nan  # E has changed: no remembered reward is current any more
        self._begin(finished, obs)


@register("cbirl")
class CBIRL(LearnerAlgorithm):
    """Case-Based IRL: reward = position of the most similar expert state, by a temporal-coherence Equality Net."""

    Params = CBIRLParams
    params: CBIRLParams

    def __init__(self, context: TrainingContext) -> None:
        super().__init__(context)
        p = self.params
        demos = context.demonstrations
        self.cases = list(demos.observations)  # the kept states, without the fixed horizon's frozen tail
        self.expert_window = p.expert_window or max(1, p.window_frame // demos.subsample)
        self.rng = np.random.default_rng(context.seed)
        self.generator = torch.Generator().manual_seed(context.seed)
        self.net = EqualityNet(self.cases[0].shape[-1], p.hidden_size).to(getattr(torch, p.equality_precision))
        self.optimizer = torch.optim.Adam(self.net.parameters(), lr=p.equality_lr, fused=True)
        self.buffer: deque[np.ndarray] = deque(maxlen=p.buffer_trajectories)
        self.learner_steps = 0  # the learner's own env steps (eval_episode_every's clock)
        self.greedy_env: gym.Env | None = None
        self.case_reward = CaseBaseReward(
            self.cases, p.tau, p.mu, p.reward_scale, p.reward_precision, p.equality_precision
        )
        self._train_equality_net(p.pretrain_epochs)
        self.case_reward.refresh(self.net)
        env = CaseBaseRewardEnv(make_vec_env(context.make_env, p.n_envs), self)
        self.make_model(env)

    def reward(self, observations: np.ndarray) -> np.ndarray:
        return self.case_reward(observations)

    def add_episode(self, states: np.ndarray) -> None:
        """An agent trajectory (horizon+1 x obs_dim) enters the buffer, then E trains on a fresh pair set."""
        self.buffer.append(states)
        self._train_equality_net(self.params.epochs)

    def add_greedy_episode(self) -> None:
        """One episode of the deterministic policy enters the buffer and trains E (eval_episode_every). Its env is
        seeded from this algorithm's generator, so that a resumed job draws the same starts."""
        if self.greedy_env is None:
            self.greedy_env = self.context.make_env()
        obs, _ = self.greedy_env.reset(seed=int(self.rng.integers(2**31)))
        states, ended = [obs], False
        while not ended:
            obs, _, terminated, truncated, _ = self.greedy_env.step(self.predict(obs[None])[0])
            states.append(obs)
            ended = terminated or truncated
        self.add_episode(np.stack(states).astype(self.context.observation_space.dtype, copy=False))

    def _train_equality_net(self, epochs: int) -> None:
        if epochs == 0:
            return
        p = self.params
        agent = np.stack(self.buffer) if len(self.buffer) >= 2 else None
        counts = PairCounts(*[p.pairs_per_kind] * 4)
        fits = p.positive_pairs == "window-fits"
        pairs = sample_pairs(self.rng, agent, self.cases, p.window_frame, self.expert_window, p.nu, counts, fits)
        loss = train_epochs(self.net, self.optimizer, pairs, epochs, p.batch_size, p.loss, self.generator)
        self.context.log("equality_net/loss", loss)
        self.case_reward.refresh(self.net)

    def state(self) -> dict[str, Any]:
        """The learner, E and its optimiser, E's trajectory buffer and both generators; the agent episodes in flight
        are not kept (a resumed learner starts new ones)."""
        return {
            "learner": super().state(),
            "net": self.net.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "buffer": [torch.from_numpy(states) for states in self.buffer],
            "rng": self.rng.bit_generator.state,
            "generator": self.generator.get_state(),
            "learner_steps": self.learner_steps,
        }

    def load_state(self, state: dict[str, Any], steps_used: int) -> None:
        super().load_state(state["learner"], steps_used)
        self.net.load_state_dict(state["net"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.buffer.clear()
        self.buffer.extend(states.numpy() for states in state["buffer"])
        self.rng.bit_generator.state = state["rng"]
        self.generator.set_state(state["generator"])
        self.learner_steps = state.get("learner_steps", steps_used)
        self.case_reward.refresh(self.net)

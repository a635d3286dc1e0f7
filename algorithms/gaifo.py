"""`gaifo`: generative adversarial imitation from observation (Torabi, Warnell, Stone 2018), on imitation's GAIL.

A discriminator D(s, s') on state transitions, never on actions (imitation's `BasicRewardNet` with use_action=False);
the policy, any SB3 learner, is rewarded for looking like the expert: -log(1 - D) (imitation's GAIL) or log D
(tf2rl's GAIfO, which the CB-IRL paper ran).

Subsampled demonstrations (every k-th state) give expert pairs (s_t, s_t+k). The agent's pairs have the same stride
by default: the training env's observation carries the state k steps back, [s_t, s_t-k] (s_0 repeated for t < k),
and the discriminator reads only the next observation [s_t+1, s_t+1-k], a k-step pair for the agent as for the
expert. The policy's features extractor keeps only s_t, so the policy sees what every other algorithm sees. (The
authors' half-cheetah run paired 1-step agent pairs with 10-step expert pairs: `agent_stride: one`.)

Rewards are written into an on-policy learner's rollout when collected (imitation's RewardVecEnvWrapper) and used
once. An off-policy learner replays old transitions, so its replay buffer computes every sampled batch's reward
with the current D, as tf2rl did (imitation itself would leave them as collected).

`gaifo-paper` is the same code with the paper's GAIfO settings (tf2rl's GAIfO and DQN): see GAIfOPaperParams.
"""

from __future__ import annotations

import tempfile
from collections import deque
from collections.abc import Callable, Iterator, Mapping
from functools import cached_property
from typing import Any, ClassVar, Literal

import gymnasium as gym
import numpy as np
import torch
import torch.nn.functional as F
from pydantic import Field, field_validator, model_validator
from stable_baselines3 import DQN
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

from algorithms.common.lean_dqn import make_lean
from algorithms.common.lean_policy import LeanAdam
from algorithms.common.sb3 import LEARNERS, LearnerParams, learner_state, load_learner_state, make_learner, make_vec_env
from benchmark.data.datasets import Demonstrations
from benchmark.plugin.protocol import Algorithm, TrainingContext
from benchmark.plugin.registry import register
from benchmark.plugin.search import Dimension, Float, Int

OFF_POLICY_ROUND_STEPS = 1000
OFF_POLICY_LEARNERS = ("DQN", "SAC", "TD3", "DDPG")


class GAIfOParams(LearnerParams):
    """GAIfO's parameters; the learner defaults to PPO."""

    disc_hidden: list[int] = Field(default_factory=lambda: [256, 256])
    """Hidden layers of the discriminator (the paper's tf2rl GAIfO: 256-256)."""
    disc_lr: float = Field(1e-4, gt=0)
    """Adam learning rate of the discriminator."""
    disc_betas: list[float] = Field(default_factory=lambda: [0.9, 0.999], min_length=2, max_length=2)
    """Adam's (beta1, beta2) of the discriminator (tf2rl: beta1 0.5)."""
    disc_updates: int = Field(2, ge=1)
    """Discriminator steps per round (imitation's n_disc_updates_per_round)."""
    round_steps: int | None = Field(None, ge=1)
    """Env steps of the policy per adversarial round; default one rollout (n_steps x n_envs) of an on-policy
    learner, 1000 for an off-policy one (imitation's default, one step, would update D after every step)."""
    disc_agent_buffer: int | None = Field(None, ge=1)
    """Agent transitions the discriminator samples from: the last so many (default: the last round's)."""
    demo_batch_size: int = Field(64, ge=1)
    """Expert transitions per discriminator step; capped at the number of expert transitions."""
    reward: Literal["-log(1-D)", "log D"] = "-log(1-D)"
    """The policy's reward from D: imitation's GAIL reward, or tf2rl's log(D + 1e-8)."""
    agent_stride: Literal["matched", "one"] = "matched"
    """Agent pairs (s_t-k, s_t) at the demonstrations' stride k, or 1-step agent pairs whatever k is."""
    absorbing: Literal["occupancy", "once", "none"] = "occupancy"
    """Expert pairs (s_T, s_T) for a demonstration that ended at step T before the horizon H, where the fixed-horizon
    env holds the expert (and an agent) in its final state: `occupancy` as many as that state's share of the
    expert's fixed-horizon occupancy, (H - T) / k, which is the distribution GAIfO matches in this MDP; `once` one
    (the absorbing transition of DAC, Kostrikov et al., ICLR 2019); `none` (the authors' tf2rl data)."""
    eval_epsilon: float = Field(0.0, ge=0, le=1)
    """Probability of a random action when evaluated: 0, the deterministic policy every algorithm is evaluated
    with (tf2rl's own evaluation was greedy too); an option, never in the paper suites."""
    placeholder_action: int = Field(0, ge=0)
    """The valid dummy action imitation's Transitions require for expert samples; D never reads it."""
    disc_schedule: Literal["rounds", "interleaved"] = Field("rounds", json_schema_extra={"omit_at_default": True})
    """`rounds`: `round_steps` env steps of the learner, then `disc_updates` discriminator steps (imitation's
    schedule); `interleaved`: one discriminator step after each of an off-policy learner's gradient steps, on a
    batch of its replay buffer (tf2rl's IRLTrainer, which the paper's GAIfO ran); round_steps and disc_updates
    then only set how often the losses are logged."""
    disc_init: Literal["torch", "glorot"] = Field("torch", json_schema_extra={"omit_at_default": True})
    """The discriminator's initial weights: torch's Linear default, or Keras' Dense default (Glorot-uniform
    weights, zero biases), as tf2rl's discriminator started."""

    @model_validator(mode="after")
    def _interleaved_off_policy(self) -> GAIfOParams:
        if self.disc_schedule == "interleaved" and self.learner not in OFF_POLICY_LEARNERS:
            learners = ", ".join(OFF_POLICY_LEARNERS)
            raise ValueError(f"disc_schedule interleaved needs an off-policy learner ({learners})")
        return self

    search_space: ClassVar[dict[str, Dimension]] = {
        **LearnerParams.search_space,
        "disc_lr": Float(1e-6, 1e-3, log=True),
        "disc_updates": Int(1, 8),
    }
    """What `bench tune` searches (benchmark.execution.tuning)."""


# tf2rl's DQN as the paper's GAIfO ran it (units 256-256, constant epsilon 0.1, 10k random warm-up steps, a target
# copy every 5000 updates, one update of 256 per env step, Adam eps 1e-7). SB3's Huber loss has delta 1, tf2rl's 10.
TF2RL_DQN: dict[str, Any] = {
    "learning_rate": 1e-3,
    "buffer_size": 1_000_000,
    "learning_starts": 10_000,
    "batch_size": 256,
    "gamma": 0.99,
    "train_freq": 1,
    "gradient_steps": 1,
    "target_update_interval": 5000,
    "exploration_fraction": 0.01,
    "exploration_initial_eps": 0.1,
    "exploration_final_eps": 0.1,
    "max_grad_norm": 1e9,  # tf2rl does not clip gradients
    "policy_kwargs": {"net_arch": [256, 256], "optimizer_kwargs": {"eps": 1e-7}},
}


class GAIfOPaperParams(GAIfOParams):
    """GAIfO as the CB-IRL paper ran it (tf2rl): DQN, a 256-256 discriminator with Adam beta1 0.5 and lr 1e-5,
    reward log D per replay batch, one discriminator step per policy update, no absorbing expert pairs. The paper's
    acrobot used disc_lr 1e-7 and DQN lr 1e-4, and tf2rl interleaved the discriminator's steps with the DQN's and
    started it from Keras' Glorot initialisation: the paper suites set those (`disc_schedule: interleaved`,
    `disc_init: glorot`); the defaults are the blocks of 1000 steps and torch's initialisation its first runs had,
    so that their stored specs still mean what ran. `hyperparameters` given in a suite are merged key by key over
    tf2rl's DQN settings."""

    learner: str = Field("DQN", pattern="^(" + "|".join(LEARNERS) + ")$")
    hyperparameters: dict[str, Any] = Field(default_factory=lambda: dict(TF2RL_DQN))

    @field_validator("hyperparameters")
    @classmethod
    def _over_tf2rl(cls, hyperparameters: dict[str, Any]) -> dict[str, Any]:
        return {**TF2RL_DQN, **hyperparameters}

    disc_lr: float = Field(1e-5, gt=0)
    disc_betas: list[float] = Field(default_factory=lambda: [0.5, 0.999], min_length=2, max_length=2)
    disc_updates: int = Field(OFF_POLICY_ROUND_STEPS, ge=1)
    round_steps: int | None = Field(OFF_POLICY_ROUND_STEPS, ge=1)
    disc_agent_buffer: int | None = Field(1_000_000, ge=1)
    reward: Literal["-log(1-D)", "log D"] = "log D"
    absorbing: Literal["occupancy", "once", "none"] = "none"


def log_discriminator(base: Any) -> Any:
    """imitation's reward net that turns D's logits into tf2rl's reward log(D + 1e-8)."""
    from imitation.rewards import reward_nets

    class LogDiscriminator(reward_nets.RewardNet):
        def __init__(self) -> None:
            super().__init__(base.observation_space, base.action_space, normalize_images=base.normalize_images)
            self.base = base

        def forward(self, *inputs: torch.Tensor) -> torch.Tensor:
            return torch.log(torch.sigmoid(self.base(*inputs)) + 1e-8)

    return LogDiscriminator()


def make_gail(
    expert: Any, venv: Any, learner: Any, reward_net: Any, p: GAIfOParams, base: type | None = None
) -> tuple[Any, Any]:
    """imitation's GAIL trainer with our parameters, and the private folder its logger needs (it writes nothing
    there, but asserts one exists); keep the folder with the trainer, it is removed when the job ends.

    Args:
        expert: the expert's transitions (imitation's Transitions).
        venv: the training envs.
        learner: the SB3 learner (the generator).
        reward_net: the discriminator.
        p: GAIfO's parameters.
        base: a subclass of imitation's GAIL with another discriminator loss (WAIfO, DIFO), or None for GAIL's.

    Returns:
        (trainer, log folder)."""
    from imitation.algorithms.adversarial.gail import GAIL
    from imitation.util import logger

    class Trainer(base or GAIL):  # type: ignore[misc,valid-type]
        """GAIL whose policy reward is log D when asked (set before GAIL builds its reward wrapper from it)."""

        def __init__(self, **kwargs: Any) -> None:
            self._log_d = log_discriminator(kwargs["reward_net"]) if p.reward == "log D" else None
            super().__init__(**kwargs)

        @property
        def reward_train(self) -> Any:
            return self._log_d or super().reward_train

        @property
        def reward_test(self) -> Any:
            return self._log_d or super().reward_test

        def train_disc(self, *, expert_samples: Any = None, gen_samples: Any = None) -> Mapping[str, float]:
            if base is not None or expert_samples is None or self.demo_minibatch_size != self.demo_batch_size:
                return super().train_disc(expert_samples=expert_samples, gen_samples=gen_samples)
            return gail_discriminator_step(self, expert_samples, gen_samples)

    log_dir = tempfile.TemporaryDirectory(prefix="bench-adversarial-")
    round_steps = p.round_steps or (OFF_POLICY_ROUND_STEPS if off_policy(learner) else None)
    interleaved = p.disc_schedule == "interleaved"  # D samples the learner's replay buffer, not imitation's
    trainer = Trainer(
        demonstrations=expert,
        demo_batch_size=min(p.demo_batch_size, len(expert)),
        venv=venv,
        gen_algo=learner,
        gen_train_timesteps=round_steps,
        gen_replay_buffer_capacity=round_steps if interleaved else p.disc_agent_buffer,
        reward_net=reward_net,
        n_disc_updates_per_round=p.disc_updates,
        disc_opt_cls=LeanAdam,  # torch's Adam, the same arithmetic in fewer calls (algorithms/common/lean_policy.py)
        disc_opt_kwargs={"lr": p.disc_lr, "betas": tuple(p.disc_betas)},
        custom_logger=logger.configure(log_dir.name, format_strs=[]),
    )
    if off_policy(learner):
        # Its replay batches get the current D's reward when sampled, so the one imitation computes for every
        # collected step would never be read: skip it (a third of tf2rl-style DQN's time).
        trainer.venv_wrapped.reward_fn = lambda obs, acts, next_obs, dones: np.zeros(len(obs), dtype=np.float32)
        learner.replay_buffer.reward_fn = batch_reward(trainer.reward_train)
    if isinstance(learner, DQN):
        make_lean(learner)  # SB3's DQN update, the same arithmetic in fewer calls (algorithms/common/lean_dqn.py)
    return trainer, log_dir


def gail_discriminator_step(
    trainer: Any, expert_samples: dict[str, np.ndarray], gen_samples: dict[str, np.ndarray] | None
) -> Mapping[str, float]:
    """imitation's GAIL.train_disc (imitation/algorithms/adversarial/common.py) on one minibatch of the whole batch,
    with the same arithmetic on the same tensors, so the same weights: without what it does that GAIL's loss never
    reads or our logger never writes (the generator's log-probabilities, the logger's accumulation and dump), and
    with its statistics computed only when read (once a round). With tf2rl's schedule, one step per DQN update,
    those were a fifth of a step's time. Written by hand because imitation has no lighter path.

    Args:
        trainer: imitation's GAIL trainer.
        expert_samples: demo_batch_size expert transitions (obs, acts, next_obs, dones: NumPy arrays).
        gen_samples: as many agent transitions, or None for a batch of imitation's replay buffer, as GAIL draws.

    Returns:
        imitation's discriminator statistics (disc_loss, disc_acc, ...)."""
    from imitation.data import types

    if gen_samples is None:
        gen_samples = types.dataclass_quick_asdict(trainer._gen_replay_buffer.sample(trainer.demo_batch_size))
    half = trainer.demo_batch_size
    labels = np.concatenate([np.ones(half, dtype=int), np.zeros(half, dtype=int)])  # expert is one
    batch = [np.concatenate([expert_samples[key], gen_samples[key]]) for key in ("obs", "acts", "next_obs", "dones")]
    trainer._disc_opt.zero_grad()
    logits = trainer._reward_net(*trainer.reward_train.preprocess(*batch))
    labels_th = trainer._torchify_array(labels)
    loss = F.binary_cross_entropy_with_logits(logits, labels_th.float())
    loss.backward()
    trainer._disc_opt.step()
    trainer._disc_step += 1
    return DiscriminatorStats(logits.detach(), labels_th, loss.detach())


class DiscriminatorStats(Mapping[str, float]):
    """imitation's compute_train_stats of one discriminator step, computed when first read."""

    def __init__(self, logits: torch.Tensor, labels: torch.Tensor, loss: torch.Tensor) -> None:
        self._inputs = (logits, labels, loss)

    @cached_property
    def _stats(self) -> Mapping[str, float]:
        from imitation.algorithms.adversarial.common import compute_train_stats

        return compute_train_stats(*self._inputs)

    def __getitem__(self, key: str) -> float:
        return self._stats[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._stats)

    def __len__(self) -> int:
        return len(self._stats)


def batch_reward(reward_net: Any) -> Callable[..., torch.Tensor]:
    """The policy's reward of a replay batch of tensors, as imitation's reward net computes it."""

    @torch.no_grad()
    def reward(obs: torch.Tensor, acts: torch.Tensor, next_obs: torch.Tensor, dones: torch.Tensor) -> torch.Tensor:
        """The reward of a replay batch.

        Args:
            obs: observations, batch x obs_dim.
            acts: actions, batch.
            next_obs: next observations, batch x obs_dim.
            dones: episode ends, batch.

        Returns:
            The rewards, batch."""
        return reward_net(*reward_net.preprocess(obs, acts, next_obs, dones))

    return reward


def train_adversarially(
    trainer: Any, expert_batch: Callable[[], dict[str, np.ndarray]], log: Callable[[str, float], None]
) -> None:
    """imitation's AdversarialTrainer.train, round by round, without its progress bar; the rounds go on until the
    harness ends the budget (train() would stop at a whole number of rounds). An off-policy learner's
    discriminator waits, like the learner, for its `learning_starts` random steps (tf2rl's warm-up). Expert
    batches come from `expert_batch` (imitation's DataLoader took 1.3 ms a batch)."""
    from imitation.util import networks

    learner = trainer.gen_algo
    while True:
        trainer.train_gen(trainer.gen_train_timesteps)
        if learner.num_timesteps < getattr(learner, "learning_starts", 0):
            continue
        for _ in range(trainer.n_disc_updates_per_round):
            with networks.training(trainer.reward_train):
                stats = trainer.train_disc(expert_samples=expert_batch())
        log_discriminator_stats(stats, log)


def train_interleaved(
    trainer: Any, expert_batch: Callable[[], dict[str, np.ndarray]], log: Callable[[str, float], None]
) -> None:
    """tf2rl's IRLTrainer: after each of the off-policy learner's gradient steps, one discriminator step on a batch
    of the learner's replay buffer and one of the expert's. The learner runs in rounds of `round_steps` only so
    that imitation's trajectory buffer is emptied (the replay buffer holds the samples) and the discriminator's
    losses are logged once a round."""

    learner = trainer.gen_algo
    learner_train = learner.train
    last: list[Mapping[str, float]] = []  # the last step's statistics, computed only if logged

    def train_then_discriminate(gradient_steps: int, batch_size: int) -> None:
        # D is an MLP without dropout or batch norm, so training mode (imitation's networks.training) changes nothing
        for _ in range(gradient_steps):
            learner_train(1, batch_size)
            agent = agent_batch(learner, trainer.demo_batch_size)
            last[:] = [trainer.train_disc(expert_samples=expert_batch(), gen_samples=agent)]

    learner.train = train_then_discriminate  # the instance's own: SB3's learn() calls self.train
    while True:  # imitation's train_gen, whose logger context would nest the discriminator's
        learner.learn(trainer.gen_train_timesteps, reset_num_timesteps=False, callback=trainer.gen_callback)
        trainer.venv_buffering.pop_trajectories()
        if last:
            log_discriminator_stats(last[0], log)


def agent_batch(learner: Any, size: int) -> dict[str, np.ndarray]:
    """The discriminator's agent samples: `size` transitions drawn uniformly from the learner's replay buffer (as
    tf2rl drew its own), without the reward its relabelling computes."""
    samples = ReplayBuffer.sample(learner.replay_buffer, size)
    acts = samples.actions
    return {
        "obs": samples.observations.numpy(),
        "acts": (acts[:, 0] if acts.shape[1:] == (1,) and not acts.dtype.is_floating_point else acts).numpy(),
        "next_obs": samples.next_observations.numpy(),
        "dones": samples.dones[:, 0].numpy().astype(bool),
    }


def log_discriminator_stats(stats: Mapping[str, float], log: Callable[[str, float], None]) -> None:
    log("discriminator/loss", stats["disc_loss"])
    log("discriminator/accuracy", stats["disc_acc"])
    log("discriminator/expert_accuracy", stats["disc_acc_expert"])
    log("discriminator/agent_accuracy", stats["disc_acc_gen"])


def off_policy(learner: Any) -> bool:
    from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

    return isinstance(learner, OffPolicyAlgorithm)


class RelabelledReplayBuffer(ReplayBuffer):
    """A replay buffer whose sampled batches carry the current discriminator's reward, not the one they were
    collected with (tf2rl's GAIfO computed it for every batch); `reward_fn(obs, acts, next_obs, dones)` is set once
    the discriminator exists."""

    reward_fn: Callable[..., np.ndarray] | None = None

    def sample(self, batch_size: int, env: Any = None) -> Any:
        batch = super().sample(batch_size, env)
        if self.reward_fn is None:
            return batch
        actions = batch.actions
        rewards = self.reward_fn(
            batch.observations,
            actions[:, 0] if actions.shape[1:] == (1,) and not actions.dtype.is_floating_point else actions,  # Discrete
            batch.next_observations,
            batch.dones[:, 0],
        )
        return batch._replace(rewards=rewards.to(batch.rewards.dtype).reshape(batch.rewards.shape))


def expert_pairs(demonstrations: Demonstrations, horizon: int, absorbing: str) -> tuple[np.ndarray, np.ndarray]:
    """The expert's k-step state pairs (s_t, s_t+k) of the kept states, with the absorbing pairs (s_T, s_T) of every
    demonstration that ended before the horizon as `absorbing` says (see GAIfOParams.absorbing)."""
    k = demonstrations.subsample
    starts, ends = demonstrations.segments()
    if absorbing != "none":
        final = [
            np.repeat(states[-1:], 1 if absorbing == "once" else absorbing_pairs(len(states), k, horizon), 0)
            for states, ended in zip(demonstrations.observations, demonstrations.ended, strict=True)
            if ended
        ]
        starts, ends = np.concatenate([starts, *final]), np.concatenate([ends, *final])
    return starts, ends


def absorbing_pairs(kept: int, k: int, horizon: int) -> int:
    """The k-step pairs a fixed-horizon episode has after its end: the kept states 0, k, ..., H number H // k + 1,
    of which `kept` are the demonstration's, so the rest are (s_T, s_T) pairs, at least one."""
    return max(1, horizon // k + 1 - kept)


def glorot(module: torch.nn.Module) -> None:
    """Keras' Dense initialisation for every Linear layer: Glorot-uniform weights, zero biases."""
    for layer in module.modules():
        if isinstance(layer, torch.nn.Linear):
            torch.nn.init.xavier_uniform_(layer.weight)
            torch.nn.init.zeros_(layer.bias)


class StridedObservation(gym.Wrapper):
    """Observation [s_t, s_t-k]: the current state and the one k steps back (s_0 until t reaches k)."""

    def __init__(self, env: gym.Env, stride: int) -> None:
        super().__init__(env)
        space = env.observation_space
        assert isinstance(space, gym.spaces.Box)
        self.observation_space = gym.spaces.Box(
            np.concatenate([space.low, space.low]), np.concatenate([space.high, space.high]), dtype=space.dtype
        )
        self._history: deque[np.ndarray] = deque(maxlen=stride + 1)

    def _observe(self, obs: np.ndarray) -> np.ndarray:
        self._history.append(obs)
        return np.concatenate([obs, self._history[0]])

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict]:
        obs, info = self.env.reset(**kwargs)
        self._history.clear()
        return self._observe(obs), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        return self._observe(obs), reward, terminated, truncated, info


class CurrentState(BaseFeaturesExtractor):
    """The policy's features: the first half of [s_t, s_t-k], i.e. only the current state."""

    def __init__(self, observation_space: gym.spaces.Box) -> None:
        self.obs_dim = observation_space.shape[0] // 2
        super().__init__(observation_space, features_dim=self.obs_dim)

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        return observations[:, : self.obs_dim]


class AdversarialImitation(Algorithm):
    """What GAIfO and GAIL share: imitation's GAIL trainer in `self.trainer`, trained round by round, checkpointed
    as the learner, the discriminator and its optimiser (imitation's buffer of the last round's agent samples is
    not kept: the first round after a resume refills it), and epsilon-greedy evaluation if asked."""

    trainer: Any
    params: GAIfOParams

    def __init__(self, context: TrainingContext) -> None:
        super().__init__(context)
        self.evaluation_rng = np.random.default_rng([context.seed, 1])  # for eval_epsilon only
        self.expert_rng = np.random.default_rng([context.seed, 2])

    def expert_batch(self) -> dict[str, np.ndarray]:
        """demo_batch_size expert transitions drawn without replacement (as tf2rl drew them)."""
        expert = self.trainer_expert
        index = self.expert_rng.choice(len(expert), self.trainer.demo_batch_size, replace=False)
        return {"obs": expert.obs[index], "acts": expert.acts[index], "next_obs": expert.next_obs[index],
                "dones": expert.dones[index]}  # fmt: skip

    def learn(self) -> None:
        train = train_interleaved if self.params.disc_schedule == "interleaved" else train_adversarially
        train(self.trainer, self.expert_batch, self.context.log)

    def act(self, observations: np.ndarray) -> np.ndarray:
        """The learner's deterministic actions for its own observations."""
        return self.trainer.gen_algo.predict(observations, deterministic=True)[0]

    def predict(self, observations: np.ndarray) -> np.ndarray:
        actions = self.act(observations)
        if self.params.eval_epsilon:
            explore = self.evaluation_rng.random(len(actions)) < self.params.eval_epsilon
            space = self.context.action_space
            random = self.evaluation_rng.integers(space.n, size=len(actions))  # Discrete: tf2rl's DQN is discrete
            actions = np.where(explore, random, actions)
        return actions

    def state(self) -> dict[str, Any]:
        return {
            "learner": learner_state(self.trainer.gen_algo),
            "discriminator": self.trainer._reward_net.state_dict(),
            "optimizer": self.trainer._disc_opt.state_dict(),
            "evaluation_rng": self.evaluation_rng.bit_generator.state,
            "expert_rng": self.expert_rng.bit_generator.state,
        }

    def load_state(self, state: dict[str, Any], steps_used: int) -> None:
        load_learner_state(self.trainer.gen_algo, state["learner"], steps_used)
        self.trainer._reward_net.load_state_dict(state["discriminator"])
        self.trainer._disc_opt.load_state_dict(state["optimizer"])
        self.evaluation_rng.bit_generator.state = state["evaluation_rng"]
        self.expert_rng.bit_generator.state = state["expert_rng"]


def with_relabelling(params: LearnerParams, hyperparameters: dict[str, Any]) -> dict[str, Any]:
    """An off-policy learner's hyperparameters with the relabelling replay buffer."""
    import stable_baselines3
    from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

    if issubclass(getattr(stable_baselines3, params.learner), OffPolicyAlgorithm):
        return {**hyperparameters, "replay_buffer_class": RelabelledReplayBuffer}
    return hyperparameters


@register("gaifo")
class GAIfO(AdversarialImitation):
    """Generative adversarial imitation from observation: a discriminator on (s, s'), state transitions only."""

    Params = GAIfOParams

    def __init__(self, context: TrainingContext) -> None:
        from imitation.data import types

        super().__init__(context)
        p = self.params
        demos = context.demonstrations
        stride = 1 if p.agent_stride == "one" else demos.subsample
        venv = make_vec_env(lambda: StridedObservation(context.make_env(), stride), p.n_envs)
        # Expert pairs (s_t, s_t+k) as imitation's next_obs [s_t+k, s_t]; obs and acts are placeholders D never reads.
        starts, ends = expert_pairs(demos, context.horizon, p.absorbing)
        pairs = np.concatenate([ends, starts], axis=-1).astype(np.float32)
        space = context.action_space
        expert = types.Transitions(
            obs=pairs,
            acts=np.full((len(pairs), *space.shape), p.placeholder_action, dtype=space.dtype),
            infos=np.array([{}] * len(pairs)),
            next_obs=pairs,
            dones=np.zeros(len(pairs), dtype=bool),
        )
        hyperparameters = with_relabelling(p, p.hyperparameters)
        if not p.shared_layers:  # shared layers read the current state themselves (make_learner's inputs)
            kwargs = {**hyperparameters.get("policy_kwargs", {}), "features_extractor_class": CurrentState}
            hyperparameters = {**hyperparameters, "policy_kwargs": kwargs}
        obs_dim = int(np.prod(context.observation_space.shape))
        learner = make_learner(p.model_copy(update={"hyperparameters": hyperparameters}), venv, context.seed, obs_dim)
        self.trainer, self._log_dir = make_gail(expert, venv, learner, self.discriminator(venv), p, self.trainer_base)
        self.trainer_expert = expert

    trainer_base: type | None = None
    """A subclass of imitation's GAIL with another discriminator loss (WAIfO, DIFO), or None for GAIL's."""

    def discriminator(self, venv: Any) -> Any:
        """The discriminator on imitation's next_obs [s_t+k, s_t], the pair, only (imitation's BasicRewardNet)."""
        from imitation.rewards.reward_nets import BasicRewardNet

        hidden = tuple(self.params.disc_hidden)
        net = BasicRewardNet(
            venv.observation_space, venv.action_space, use_state=False, use_action=False, use_next_state=True,
            use_done=False, hid_sizes=hidden,
        )  # fmt: skip
        if self.params.disc_init == "glorot":
            glorot(net)
        return net

    def act(self, observations: np.ndarray) -> np.ndarray:
        # The policy reads only the current state, so the history half may be anything: repeat s_t.
        return super().act(np.concatenate([observations, observations], axis=-1))


@register("gaifo-paper")
class GAIfOPaper(GAIfO):
    """GAIfO with the CB-IRL paper's settings (tf2rl's GAIfO on DQN); the paper's GAIfO column stands beside it."""

    Params = GAIfOPaperParams

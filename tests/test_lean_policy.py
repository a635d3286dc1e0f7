"""The lean Categorical policy, its Adam and the lean PPO and A2C are SB3's, bit for bit: the same seed gives the
same weights after training, the same sampled and deterministic actions, values and log-probabilities."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
import torch
from stable_baselines3 import A2C, PPO
from stable_baselines3.common.vec_env import DummyVecEnv
from torch import nn

from algorithms.common.lean_policy import LeanAdam, LeanCategoricalPolicy, _sample
from algorithms.common.sb3 import CopyingDummyVecEnv, LeanA2C, LeanPPO, LearnerParams, clip_grad_norm, make_learner
from benchmark.data.domains import get_domain
from tests.conftest import ChainWalk

# lunar-lander with the paper's shared 256-256 layers and a falling learning rate, acrobot with SB3 2.x's separate
# 64-64 networks, and A2C (RMSprop, an update every 32 steps). Every run ends two episodes at the horizon, whose
# last rewards bootstrap the value (truncation).
CASES: dict[str, tuple[str, dict[str, Any]]] = {
    "lunar-lander": (
        "lunar-lander",
        {"shared_layers": [256, 256], "hyperparameters": {"learning_rate": lambda left: 1.0e-4 * left}},
    ),
    "acrobot": ("acrobot", {"hyperparameters": {"gae_lambda": 0.94, "n_epochs": 4}}),
    "acrobot-a2c": ("acrobot", {"learner": "A2C", "hyperparameters": {"n_steps": 32}}),
}


def trained(case: str, lean: bool, steps: int = 1024) -> PPO | A2C:
    """The learner make_learner builds (PPO: 256-step rollouts, minibatches of 64), trained for `steps`; not lean:
    the same learner built from SB3's own classes, policy, Adam, rollout buffer and vec env."""
    torch.manual_seed(0)
    domain, settings = CASES[case]
    params = LearnerParams(**settings)
    if params.learner == "PPO":
        params = params.model_copy(update={"hyperparameters": {**params.hyperparameters, "n_steps": 256}})
    make = get_domain(domain).make
    model = make_learner(params, (CopyingDummyVecEnv if lean else DummyVecEnv)([make]), seed=0)
    if not lean:  # rebuild the same learner with SB3's parts
        kwargs = {"policy_kwargs": model.policy_kwargs, **params.hyperparameters}
        model = {"PPO": PPO, "A2C": A2C}[params.learner]("MlpPolicy", model.env, seed=0, device="cpu", **kwargs)
    model.learn(steps)
    return model


@pytest.mark.parametrize("case", CASES)
def test_training_with_the_lean_parts_gives_sb3s_weights_bit_for_bit(case: str) -> None:
    sb3, lean = trained(case, lean=False), trained(case, lean=True)
    assert isinstance(lean, LeanPPO | LeanA2C) and isinstance(lean.policy, LeanCategoricalPolicy)
    assert not isinstance(sb3, LeanPPO | LeanA2C) and not isinstance(sb3.policy, LeanCategoricalPolicy)
    assert torch.nn.utils.clip_grad_norm_ is not clip_grad_norm  # torch's own again after each update
    for (name, a), (_, b) in zip(sb3.policy.state_dict().items(), lean.policy.state_dict().items(), strict=True):
        assert torch.equal(a, b), name
    for a, b in zip(sb3.policy.optimizer.state.values(), lean.policy.optimizer.state.values(), strict=True):
        assert a.keys() == b.keys() and all(torch.equal(a[key], b[key]) for key in a)
    domain = CASES[case][0]

    obs = torch.as_tensor(np.stack([get_domain(domain).make().reset(seed=s)[0] for s in range(16)]))
    with torch.no_grad():
        torch.manual_seed(1)
        expected = sb3.policy(obs)
        torch.manual_seed(1)
        got = lean.policy(obs)
        for a, b in zip(expected, got, strict=True):
            assert torch.equal(a, b)
        assert torch.equal(sb3.policy._predict(obs, deterministic=True), lean.policy._predict(obs, deterministic=True))
        actions = torch.arange(16) % lean.action_space.n
        for a, b in zip(
            sb3.policy.evaluate_actions(obs, actions), lean.policy.evaluate_actions(obs, actions), strict=True
        ):
            assert torch.equal(a, b)


def test_lean_adam_steps_as_torchs_adam_with_a_changing_learning_rate_and_a_parameter_without_gradient() -> None:
    def net() -> list[nn.Parameter]:
        torch.manual_seed(0)
        return list(nn.Sequential(nn.Linear(5, 16), nn.Tanh(), nn.Linear(16, 3)).parameters())

    expected, got = net(), net()
    adam, lean = torch.optim.Adam(expected, eps=1e-5), LeanAdam(got, eps=1e-5)
    generator = torch.Generator().manual_seed(1)
    for step in range(12):
        for a, b in zip(expected, got, strict=True):
            a.grad = torch.randn(a.shape, generator=generator)
            b.grad = a.grad.clone()
        if step % 5 == 4:
            expected[-1].grad = got[-1].grad = None
        for optimizer in (adam, lean):
            optimizer.param_groups[0]["lr"] = 1e-3 / (1 + step)
            optimizer.step()
        assert all(torch.equal(a, b) for a, b in zip(expected, got, strict=True))
    for a, b in zip(adam.state.values(), lean.state.values(), strict=True):
        assert all(torch.equal(a[key], b[key]) for key in ("step", "exp_avg", "exp_avg_sq"))


@pytest.mark.parametrize("scale", [1e-4, 1.0, 1e3])  # below max_norm (no clipping) and above it
def test_clip_grad_norm_returns_torchs_norm_and_gradients_bit_for_bit(scale: float) -> None:
    generator = torch.Generator().manual_seed(0)
    shapes = [(256, 18), (256,), (20, 256), (20,), (1, 256), (1,)]
    expected = [nn.Parameter(torch.zeros(shape)) for shape in shapes]
    got = [nn.Parameter(torch.zeros(shape)) for shape in shapes]
    for a, b in zip(expected[:-1], got[:-1], strict=True):  # the last has no gradient
        a.grad = scale * torch.randn(a.shape, generator=generator)
        b.grad = a.grad.clone()
    assert torch.equal(torch.nn.utils.clip_grad_norm_(expected, 0.5), clip_grad_norm(got, 0.5))
    assert all(torch.equal(a.grad, b.grad) for a, b in zip(expected[:-1], got[:-1], strict=True))
    assert got[-1].grad is None


def test_the_lean_sample_draws_torch_multinomials_actions_and_leaves_the_generator_where_it_does() -> None:
    """Over batch sizes and action counts, an action of probability zero included (a softmax can round to 0)."""
    generator = torch.Generator().manual_seed(0)
    for batch, n in [(1, 2), (1, 729), (16, 5), (64, 729)]:
        probs = torch.softmax(3 * torch.randn(batch, n, generator=generator), dim=-1)
        probs[:, 0] = 0.0
        for seed in range(50):
            torch.manual_seed(seed)
            expected, next_draw = torch.multinomial(probs, 1, True).view(-1), torch.rand(1)
            torch.manual_seed(seed)
            assert torch.equal(_sample(probs), expected) and torch.equal(torch.rand(1), next_draw)


def test_a_rollout_whose_action_probabilities_are_nan_fails_as_torch_multinomial_would_have() -> None:
    params = LearnerParams(hyperparameters={"n_steps": 64, "batch_size": 64})
    model = make_learner(params, DummyVecEnv([get_domain("acrobot").make]), seed=0)
    with torch.no_grad():
        model.policy.action_net.weight[0, 0] = float("nan")  # diverged weights
    with pytest.raises(ValueError, match="probabilities became NaN"):
        model.learn(64)


def test_make_learner_uses_the_lean_policy_only_for_discrete_actions() -> None:
    ppo = make_learner(LearnerParams(), DummyVecEnv([get_domain("acrobot").make]), seed=0)
    assert isinstance(ppo.policy, LeanCategoricalPolicy)
    dqn = make_learner(LearnerParams(learner="DQN"), DummyVecEnv([get_domain("acrobot").make]), seed=0)
    assert not isinstance(dqn.policy, LeanCategoricalPolicy)


def test_the_copying_vec_env_steps_as_dummy_vec_env_and_keeps_each_steps_infos() -> None:
    """The same observations, rewards, dones and infos at every step, each step's infos as they were when it
    returned, after later steps replaced the env's own (the terminal observation at the episode's end)."""
    envs = [DummyVecEnv([ChainWalk, ChainWalk]), CopyingDummyVecEnv([ChainWalk, ChainWalk])]
    for env in envs:
        env.reset()
    right = np.ones(2, dtype=np.int64)
    history: list[list[Any]] = [[], []]
    for _ in range(12):  # both envs reach the last cell at step 9 and start again
        for env, steps in zip(envs, history, strict=True):
            steps.append(env.step(right))
    for expected, got in zip(*history, strict=True):
        for a, b in zip(expected[:3], got[:3], strict=True):  # observations, rewards, dones
            assert np.array_equal(a, b)
        for a, b in zip(expected[3], got[3], strict=True):
            assert a.keys() == b.keys() and all(np.array_equal(a[key], b[key]) for key in a)
    _, _, dones, infos = history[1][8]
    assert dones.all() and np.array_equal(infos[0]["terminal_observation"], [1.0])


def test_the_lean_dqn_trains_sb3s_dqn_bit_for_bit_with_its_gradient_clipping() -> None:
    """make_lean's DQN against SB3's on acrobot: 64-64, gradient clipping at 0.05 (so that it bites; gaifo-paper's tf2rl
    setting never clips), a falling learning rate and a target copy every 100 updates: the same weights, Adam
    moments and greedy actions."""
    from stable_baselines3 import DQN

    from algorithms.common.lean_dqn import make_lean

    def trained(lean: bool) -> DQN:
        env = DummyVecEnv([get_domain("acrobot").make])
        kwargs = {"learning_starts": 200, "batch_size": 32, "target_update_interval": 100, "max_grad_norm": 0.05}
        model = DQN("MlpPolicy", env, seed=0, device="cpu", learning_rate=lambda left: 1e-3 * left, **kwargs)
        if lean:
            make_lean(model)
        model.learn(800)
        return model

    sb3, lean = trained(lean=False), trained(lean=True)
    assert isinstance(lean.policy.optimizer, LeanAdam) and not isinstance(sb3.policy.optimizer, LeanAdam)
    for (name, a), (_, b) in zip(sb3.policy.state_dict().items(), lean.policy.state_dict().items(), strict=True):
        assert torch.equal(a, b), name
    for a, b in zip(sb3.policy.optimizer.state.values(), lean.policy.optimizer.state.values(), strict=True):
        assert all(torch.equal(a[key], b[key]) for key in a)
    observations = np.random.default_rng(0).normal(size=(64, 6)).astype(np.float32)
    assert np.array_equal(sb3.predict(observations, deterministic=True)[0], lean.predict(observations, True)[0])
    assert lean._n_updates == sb3._n_updates > 0


def test_the_lean_dqn_leaves_sb3s_path_where_its_preprocessing_or_layers_would_differ() -> None:
    """make_lean keeps SB3's own DQN for a Discrete observation (SB3 one-hot encodes it, q_values would not) and
    for a features extractor with dropout (SB3 switches it between training and evaluation, the lean train not)."""
    import gymnasium as gym
    from stable_baselines3 import DQN
    from stable_baselines3.common.torch_layers import FlattenExtractor

    from algorithms.common.lean_dqn import make_lean

    class Dropping(FlattenExtractor):
        def __init__(self, observation_space: gym.spaces.Box) -> None:
            super().__init__(observation_space)
            self.drop = nn.Dropout(0.1)

    discrete = DQN("MlpPolicy", gym.make("FrozenLake-v1"), device="cpu")
    dropping = DQN("MlpPolicy", get_domain("acrobot").make(), device="cpu",
                   policy_kwargs={"features_extractor_class": Dropping})  # fmt: skip
    plain = DQN("MlpPolicy", get_domain("acrobot").make(), device="cpu")
    for model in (discrete, dropping, plain):
        make_lean(model)
    assert not isinstance(discrete.policy.optimizer, LeanAdam) and not isinstance(dropping.policy.optimizer, LeanAdam)
    assert isinstance(plain.policy.optimizer, LeanAdam)

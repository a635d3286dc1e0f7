"""The lean Categorical policy is SB3's ActorCriticPolicy, bit for bit: the same seed gives the same weights after
training, the same sampled and deterministic actions, values and log-probabilities."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv

from algorithms.lean_policy import LeanCategoricalPolicy, _sample
from algorithms.sb3 import CopyingDummyVecEnv, LearnerParams, make_learner
from benchmark.domains import get_domain
from tests.conftest import ChainWalk

# lunar-lander with the paper's shared 256-256 layers, acrobot with SB3 2.x's separate 64-64 networks.
CASES = {
    "lunar-lander": {"shared_layers": [256, 256], "hyperparameters": {"learning_rate": 1.0e-4}},
    "acrobot": {"hyperparameters": {"gae_lambda": 0.94, "n_epochs": 4}},
}


def trained(domain: str, policy: Any, steps: int = 512) -> PPO:
    """PPO (two 256-step rollouts, minibatches of 64) built as make_learner builds it, with `policy` swapped in."""
    torch.manual_seed(0)
    params = LearnerParams(**CASES[domain])
    params = params.model_copy(update={"hyperparameters": {**params.hyperparameters, "n_steps": 256}})
    env = DummyVecEnv([get_domain(domain).make])
    model = make_learner(params, env, seed=0)
    if policy is not type(model.policy):  # rebuild the same learner with the other policy class
        kwargs = {"policy_kwargs": model.policy_kwargs, **params.hyperparameters}
        model = PPO(policy, env, seed=0, device="cpu", **kwargs)
    model.learn(steps)
    return model


@pytest.mark.parametrize("domain", CASES)
def test_training_with_the_lean_policy_gives_sb3s_weights_bit_for_bit(domain: str) -> None:
    sb3, lean = trained(domain, "MlpPolicy"), trained(domain, LeanCategoricalPolicy)
    assert isinstance(lean.policy, LeanCategoricalPolicy) and not isinstance(sb3.policy, LeanCategoricalPolicy)
    for (name, a), (_, b) in zip(sb3.policy.state_dict().items(), lean.policy.state_dict().items(), strict=True):
        assert torch.equal(a, b), name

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

"""The SB3 helpers plugins may use: shared policy/value layers as SB3 1.x built them."""

from __future__ import annotations

from stable_baselines3.common.vec_env import DummyVecEnv
from torch import nn

from algorithms.common.sb3 import LearnerParams, SharedLayers, make_learner
from tests.conftest import ChainWalk


def test_shared_layers_feed_both_the_policy_and_the_value_head() -> None:
    params = LearnerParams(learner="PPO", shared_layers=[32, 16], hyperparameters={"n_steps": 64})
    policy = make_learner(params, DummyVecEnv([ChainWalk]), seed=0).policy
    assert isinstance(policy.features_extractor, SharedLayers) and policy.share_features_extractor
    assert [m.out_features for m in policy.features_extractor.mlp if isinstance(m, nn.Linear)] == [32, 16]
    assert not [m for m in policy.mlp_extractor.modules() if isinstance(m, nn.Linear)]  # no separate layers
    assert policy.action_net.in_features == policy.value_net.in_features == 16


def test_without_shared_layers_sb3_2_keeps_separate_networks() -> None:
    params = LearnerParams(learner="PPO", hyperparameters={"n_steps": 64, "policy_kwargs": {"net_arch": [32, 32]}})
    policy = make_learner(params, DummyVecEnv([ChainWalk]), seed=0).policy
    assert len([m for m in policy.mlp_extractor.policy_net if isinstance(m, nn.Linear)]) == 2
    assert len([m for m in policy.mlp_extractor.value_net if isinstance(m, nn.Linear)]) == 2

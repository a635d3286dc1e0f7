"""Micro-benchmarks of CB-IRL's reward per env step: batched (ours) against Algorithm 1 taken literally and against
the authors' per-trajectory float64 pass, for case bases of 10, 100 and 1000 states and 1 and 8 envs.

    pytest tests/benchmarks/test_cbirl_reward.py --benchmark-only --benchmark-group-by=param:cases,param:envs

Each group holds the three implementations at one size; compare their medians as ratios.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import pytest
import torch

from algorithms.cbirl.equality_net import EqualityNet
from algorithms.cbirl.reward import CaseBaseReward
from tests.benchmarks.reference_reward import algorithm1_reward, authors_reward

OBS_DIM, HIDDEN, TAU, MU = 6, 256, 0.5, -0.1  # acrobot's observation, the authors' width


def setup(cases: int, envs: int) -> tuple[EqualityNet, list[np.ndarray], np.ndarray]:
    rng = np.random.default_rng(0)
    torch.manual_seed(0)
    net = EqualityNet(OBS_DIM, HIDDEN)
    case_base = [rng.normal(size=(cases, OBS_DIM)).astype(np.float32)]
    return net, case_base, rng.normal(size=(envs, OBS_DIM)).astype(np.float32)


SIZES = pytest.mark.parametrize(("cases", "envs"), [(c, e) for c in (10, 100, 1000) for e in (1, 8)])


@SIZES
def test_batched(benchmark: Any, cases: int, envs: int) -> None:
    net, case_base, observations = setup(cases, envs)
    reward = CaseBaseReward(case_base, TAU, MU)
    reward.refresh(net)
    result = benchmark(reward, observations)
    expected = [algorithm1_reward(net, o, case_base, TAU, MU) for o in observations]
    np.testing.assert_allclose(result, expected, atol=1e-6)


@SIZES
def test_algorithm1_literal(benchmark: Any, cases: int, envs: int) -> None:
    net, case_base, observations = setup(cases, envs)
    rounds = 3 if cases * envs >= 1000 else 20
    benchmark.pedantic(lambda: [algorithm1_reward(net, o, case_base, TAU, MU) for o in observations], rounds=rounds)


@SIZES
def test_authors_float64(benchmark: Any, cases: int, envs: int) -> None:
    net, case_base, observations = setup(cases, envs)
    net64 = copy.deepcopy(net).double()
    result = benchmark(authors_reward, net64, observations, case_base, TAU, MU)
    expected = [algorithm1_reward(net, o, case_base, TAU, MU) for o in observations]
    np.testing.assert_allclose(result, expected, atol=1e-6)

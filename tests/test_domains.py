"""Domain semantics: fixed horizons, frozen ends, and the half-cheetah-discrete action table."""

from __future__ import annotations

import hashlib
import struct

import gymnasium as gym
import numpy as np
import pytest

from benchmark.data.domains import PAPER_DOMAINS, DomainError, FixedHorizon, get_domain, half_cheetah_actions
from tests.toy_envs import Clock


def test_fixed_horizon_repeats_the_last_observation_with_zero_reward() -> None:
    env = FixedHorizon(Clock(terminate_at=3, reward=1.0), horizon=6)
    env.reset()
    steps = [env.step(0) for _ in range(6)]
    assert [float(s[0][0]) for s in steps] == [1, 2, 3, 3, 3, 3]
    assert [s[1] for s in steps] == [1, 1, 1, 0, 0, 0]
    assert not any(s[2] for s in steps)  # never terminated
    assert [s[3] for s in steps] == [False] * 5 + [True]
    with pytest.raises(RuntimeError):
        env.step(0)


def test_the_authors_episode_end_terminates_at_the_horizon_instead() -> None:
    env = FixedHorizon(Clock(terminate_at=3), horizon=6, end="termination")
    env.reset()
    steps = [env.step(0) for _ in range(6)]
    assert [(s[2], s[3]) for s in steps] == [(False, False)] * 5 + [(True, False)]  # terminated, never truncated


@pytest.mark.parametrize("name", ["mountain-car", "acrobot", "lunar-lander"])
def test_paper_domains_last_exactly_their_horizon(name: str) -> None:
    domain = get_domain(name)
    env = domain.make()
    env.reset(seed=0)
    env.action_space.seed(0)
    length, done = 0, False
    while not done:
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        assert not terminated
        length, done = length + 1, truncated
    assert length == domain.horizon == {"mountain-car": 200, "acrobot": 500, "lunar-lander": 400}[name]


def test_mountain_car_freezes_after_reaching_the_goal() -> None:
    env = get_domain("mountain-car").make()
    obs, _ = env.reset(seed=0)
    rewards, observations = [], []
    for _ in range(200):
        obs, reward, _, _, _ = env.step(2 if obs[1] >= 0 else 0)
        rewards.append(reward)
        observations.append(obs)
    goal = rewards.index(0.0)  # the first step after the goal
    assert 80 < goal < 200 and observations[goal - 1][0] >= 0.5
    assert all(r == 0.0 for r in rewards[goal:])
    assert all(np.array_equal(o, observations[goal - 1]) for o in observations[goal:])


def legacy_gym_action_table() -> np.ndarray:
    """The authors' 20 vectors, rebuilt from gym 0.21's seeding: RandomState seeded with the SHA-512 of "0"."""
    digest = hashlib.sha512(b"0").digest()[:8] + b"\0" * 4  # gym's _bigint_from_bytes pads to whole 32-bit words
    bigint = sum(word << (32 * i) for i, word in enumerate(struct.unpack("3I", digest)))
    words = []
    while bigint:
        bigint, word = divmod(bigint, 2**32)
        words.append(word)
    rng = np.random.RandomState()
    rng.seed(words)
    return np.array([rng.uniform(-1, 1, 6).astype(np.float32) for _ in range(20)])


def test_half_cheetah_discrete_has_20_fixed_actions_and_18d_observations() -> None:
    table = half_cheetah_actions()
    assert np.array_equal(table, legacy_gym_action_table())
    np.testing.assert_allclose(table[0], [-0.8913, 0.9308, 0.2654, -0.4200, -0.7950, 0.3462], atol=1e-4)
    env = get_domain("half-cheetah-discrete").make()
    assert env.action_space == gym.spaces.Discrete(20)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (18,) and obs.dtype == np.float32
    for _ in range(50):
        obs, *_ = env.step(3)
    assert obs[-1] == pytest.approx(env.unwrapped.data.qpos[0], abs=1e-5)  # x-position, last as the authors had it
    # action 3 is exactly table[3] on the continuous env
    continuous = gym.make("HalfCheetah-v5")
    continuous.reset(seed=0)
    env.reset(seed=0)
    a, _, _, _, _ = env.step(3)
    b, *_ = continuous.step(table[3])
    np.testing.assert_allclose(a[:17], b, atol=1e-6)


def test_any_gymnasium_id_is_a_domain_given_a_horizon() -> None:
    domain = get_domain("CartPole-v1", horizon=50)
    assert not domain.builtin and domain.horizon == 50
    env = domain.make()
    env.reset(seed=0)
    assert sum(1 for _ in range(50) if not env.step(0)[3]) == 49
    with pytest.raises(DomainError, match="give its horizon"):
        get_domain("CartPole-v1")
    with pytest.raises(DomainError, match="fixed horizon 200"):
        get_domain("mountain-car", horizon=100)
    assert set(PAPER_DOMAINS) == {"mountain-car", "acrobot", "lunar-lander", "half-cheetah-discrete"}

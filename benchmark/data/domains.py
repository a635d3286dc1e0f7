"""Domains: named factories of gymnasium environments with a fixed horizon.

The paper (Section 5) runs every episode for exactly H steps: an episode that ends early repeats its last observation
with reward 0 until the horizon, so that the agent can never tell a terminal state from any other and every return is
a sum over H steps. `FixedHorizon` implements that; `Domain.make()` returns an env wrapped in it.

The four paper domains are built in. Any other gymnasium id is a domain too, once a horizon is given.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from typing import Any

import gymnasium as gym
import numpy as np


class DomainError(ValueError):
    """An unknown domain, or a horizon that does not fit it."""


def make_gym(env_id: str, **kwargs: Any) -> gym.Env:
    """gymnasium.make, with a registered env whose package is missing a DomainError that says so."""
    try:
        return gym.make(env_id, **kwargs)
    except (ImportError, gym.error.DependencyNotInstalled) as error:
        raise DomainError(
            f"gymnasium cannot make {env_id} ({type(error).__name__}: {error}): install the package that provides it"
        ) from None


class FixedHorizon(gym.Wrapper):
    """Every episode lasts exactly `horizon` steps.

    After the inner env ends, the wrapper repeats the last observation with reward 0 (the inner env is not stepped
    again). At step `horizon` it reports `truncated` (end="truncation") or `terminated` (end="termination", as the
    authors' wrappers' done=True was to SB3 1.4), never before. `info` of the frozen steps is empty.
    """

    def __init__(self, env: gym.Env, horizon: int, end: str = "truncation") -> None:
        super().__init__(env)
        self.horizon = horizon
        self.terminates = end == "termination"
        self._t = 0
        self._inner_done = False
        self._last_obs: Any = None

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[Any, dict]:
        obs, info = self.env.reset(seed=seed, options=options)
        self._t, self._inner_done, self._last_obs = 0, False, obs
        return obs, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict]:
        if self._t >= self.horizon:
            raise RuntimeError("step() after the horizon: call reset()")
        self._t += 1
        if self._inner_done:
            obs, reward, info = self._last_obs, 0.0, {}
        else:
            obs, reward, terminated, truncated, info = self.env.step(action)
            self._inner_done = terminated or truncated
            self._last_obs = obs
        at_horizon = self._t >= self.horizon
        return obs, float(reward), at_horizon and self.terminates, at_horizon and not self.terminates, info


class Float32Observation(gym.ObservationWrapper):
    """Observations as float32, whatever the inner env emits (MuJoCo emits float64)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        space = env.observation_space
        assert isinstance(space, gym.spaces.Box)
        self.observation_space = gym.spaces.Box(
            space.low.astype(np.float32), space.high.astype(np.float32), space.shape, np.float32
        )

    def observation(self, observation: np.ndarray) -> np.ndarray:
        return np.asarray(observation, dtype=np.float32)


def half_cheetah_actions() -> np.ndarray:
    """The 20 fixed 6-D action vectors of half-cheetah-discrete, shape (20, 6), float32.

    They are the authors' table (gym 0.21 `Box.sample()` after `seed(0)`), stored in a data file so that they never
    change with a library's random-number generator; tests/test_domains.py recomputes them.
    """
    text = resources.files("benchmark.data").joinpath("half_cheetah_actions.json").read_text()
    return np.asarray(json.loads(text)["actions"], dtype=np.float32)


class HalfCheetahDiscrete(gym.Wrapper):
    """HalfCheetah with Discrete(20) actions and the x-position appended to the observation (17 + 1 = 18-D).

    The x-position is what makes progress visible in a state: without it, a running and a standing cheetah look alike.
    The native reward (forward velocity minus control cost) is kept.
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.actions = half_cheetah_actions()
        self.action_space = gym.spaces.Discrete(len(self.actions))
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (18,), np.float64)

    def _with_x(self, obs: np.ndarray) -> np.ndarray:
        return np.append(obs, self.env.unwrapped.data.qpos[0])

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict]:
        obs, info = self.env.reset(**kwargs)
        return self._with_x(obs), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        obs, reward, terminated, truncated, info = self.env.step(self.actions[int(action)])
        return self._with_x(obs), float(reward), terminated, truncated, info


@cache
def _filter_mujoco_warnings() -> None:
    """MuJoCo 4 prints a deprecation warning about gymnasium's HalfCheetah XML (`settotalmass`) on every env
    construction, i.e. 20 times per evaluation; drop that one and pass any other as a Python warning."""
    import mujoco

    def warn(message: str) -> None:
        if "settotalmass" not in message:
            warnings.warn(f"MuJoCo: {message}", RuntimeWarning, stacklevel=2)

    mujoco.set_mju_user_warning(warn)


@dataclass(frozen=True)
class Domain:
    """A named environment with a fixed horizon."""

    name: str
    env_id: str
    horizon: int
    description: str = ""
    wrap: Callable[[gym.Env], gym.Env] | None = field(default=None, compare=False)
    builtin: bool = True

    def make(self, episode_end: str = "truncation") -> gym.Env:
        """A new env: the gymnasium env, the domain's own wrapper, float32 observations, the fixed horizon that ends
        each episode as `episode_end` says (see FixedHorizon)."""
        if "mujoco" in str(gym.spec(self.env_id).entry_point):
            _filter_mujoco_warnings()
        env = make_gym(self.env_id, max_episode_steps=self.horizon)
        if self.wrap is not None:
            env = self.wrap(env)
        return FixedHorizon(Float32Observation(env), self.horizon, episode_end)


PAPER_DOMAINS: dict[str, Domain] = {
    d.name: d
    for d in [
        Domain("mountain-car", "MountainCar-v0", 200, "drive up the hill; -1 per step until the goal"),
        Domain("acrobot", "Acrobot-v1", 500, "swing the tip above the bar; -1 per step until then"),
        Domain("lunar-lander", "LunarLander-v3", 400, "land between the flags (horizon 400, not 1000)"),
        Domain(
            "half-cheetah-discrete",
            "HalfCheetah-v5",
            1000,
            "run forward; 20 fixed action vectors, x-position in the 18-D observation",
            wrap=HalfCheetahDiscrete,
        ),
    ]
}


def get_domain(name: str, horizon: int | None = None) -> Domain:
    """The built-in domain `name`, or the gymnasium id `name` with the given horizon."""
    if name in PAPER_DOMAINS:
        domain = PAPER_DOMAINS[name]
        if horizon is not None and horizon != domain.horizon:
            raise DomainError(f"domain {name!r} has the fixed horizon {domain.horizon}, not {horizon}")
        return domain
    if name not in gym.registry:
        known = ", ".join(PAPER_DOMAINS)
        raise DomainError(f"unknown domain {name!r}: neither a built-in domain ({known}) nor a gymnasium id")
    if horizon is None:
        raise DomainError(f"domain {name!r} is a gymnasium id, not a built-in domain: give its horizon")
    return Domain(name, name, horizon, "gymnasium id", builtin=False)

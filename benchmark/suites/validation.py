"""Checks of a suite beyond its schema: SB3 constructor keywords, the closest known name for a typo, and the
warnings a valid but suspicious suite gets (as SB3 warns about a batch size that does not divide the rollout)."""

from __future__ import annotations

import difflib
import inspect
from collections.abc import Iterable
from functools import cache
from typing import Any

import gymnasium as gym

SET_BY_THE_HARNESS = frozenset({"policy", "env", "seed", "device", "verbose", "_init_setup_model"})
# The action spaces each SB3 learner acts in, as SB3 2.x passes them to BaseAlgorithm: an attribute of a built
# learner only, so they are written out here to refuse a suite before anything is built.
_ANY = (gym.spaces.Box, gym.spaces.Discrete, gym.spaces.MultiDiscrete, gym.spaces.MultiBinary)
LEARNER_ACTION_SPACES: dict[str, tuple[type[gym.Space], ...]] = {
    "PPO": _ANY,
    "A2C": _ANY,
    "DQN": (gym.spaces.Discrete,),
    "SAC": (gym.spaces.Box,),
    "TD3": (gym.spaces.Box,),
    "DDPG": (gym.spaces.Box,),
}


def did_you_mean(name: str, known: Iterable[str]) -> str:
    """' (did you mean X?)' for the closest known name, or ''."""
    close = difflib.get_close_matches(name, list(known), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


@cache
def _keywords(function: Any) -> frozenset[str]:
    parameters = inspect.signature(function).parameters.values()
    return frozenset(p.name for p in parameters if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)) - {"self"}


def learner_keyword_problems(learner: str, hyperparameters: dict[str, Any]) -> list[tuple[tuple[str, ...], str]]:
    """(key path under `hyperparameters`, message) for every keyword that SB3's `learner` constructor, or its
    MlpPolicy for `policy_kwargs`, does not take."""
    import stable_baselines3

    cls = getattr(stable_baselines3, learner)
    problems = []
    accepted = _keywords(cls.__init__) - SET_BY_THE_HARNESS
    for key in hyperparameters:
        if key in SET_BY_THE_HARNESS:
            problems.append(((key,), "set by the harness, not a hyperparameter"))
        elif key not in accepted:
            problems.append(((key,), f"{learner} takes no keyword {key!r}{did_you_mean(key, accepted)}"))
    policy_kwargs = hyperparameters.get("policy_kwargs")
    if isinstance(policy_kwargs, dict):
        policy = cls.policy_aliases["MlpPolicy"]
        accepted = _keywords(policy.__init__) - {"observation_space", "action_space", "lr_schedule"}
        for key in policy_kwargs:
            if key not in accepted:
                message = f"{learner}'s {policy.__name__} takes no keyword {key!r}{did_you_mean(key, accepted)}"
                problems.append((("policy_kwargs", key), message))
    return problems

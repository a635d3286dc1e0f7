"""Search-space dimensions, declared beside an algorithm's Params (`search_space`) for `bench tune`
(execution/tuning.py): typed and bounded, log-scaled where a parameter acts by its order of magnitude; and how sampled
values enter a suite's algorithm entry (`with_sampled`, which the suite language uses for `tuned:` too)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Float:
    """A real parameter in [low, high], sampled uniformly or (log) on a log scale."""

    low: float
    high: float
    log: bool = False

    def suggest(self, trial: Any, name: str) -> float:
        return trial.suggest_float(name, self.low, self.high, log=self.log)


@dataclass(frozen=True)
class Int:
    """An integer parameter in [low, high]."""

    low: int
    high: int
    log: bool = False

    def suggest(self, trial: Any, name: str) -> int:
        return trial.suggest_int(name, self.low, self.high, log=self.log)


@dataclass(frozen=True)
class Choice:
    """One of a few values."""

    values: tuple[Any, ...]

    def suggest(self, trial: Any, name: str) -> Any:
        return trial.suggest_categorical(name, list(self.values))


Dimension = Float | Int | Choice


def with_sampled(entry: dict[str, Any], domain: str, sampled: dict[str, Any]) -> dict[str, Any]:
    """The suite entry with the sampled values on `domain`, over its params and per_domain alike (a per_domain
    value would otherwise win); a dotted key sets one key of a dict-valued parameter."""
    params = dict(entry.get("params") or {})
    own = dict((entry.get("per_domain") or {}).get(domain) or {})
    merged = {**params, **own}
    for key, value in sampled.items():
        name, _, inner = key.partition(".")
        own[name] = {**(merged.get(name) or {}), inner: value} if inner else value
    return {**entry, "per_domain": {**(entry.get("per_domain") or {}), domain: own}}

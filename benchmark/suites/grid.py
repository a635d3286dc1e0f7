"""Grids: list values in a suite expand into every combination, before jobs are made.

    tasks:
      - {domain: acrobot, budget: 60000, demonstrations: {trajectories: [1, 5], subsample: [1, 10]}}   # 4 tasks
    algorithms:
      cbirl:
        sweep: {tau: [0.01, 0.5], nu: [0, 5]}          # 4 variants: cbirl[tau=0.01,nu=0], cbirl[tau=0.01,nu=5], ...
      gaifo:
        demonstrations: {subsample: [1, 10]}           # 2 variants: gaifo[subsample=1], gaifo[subsample=10]

A task's combinations are tasks of their own (their names say their demonstrations); an algorithm's are variants
labelled `name[key=value,...]`, each running the entry's registered algorithm with those values.
"""

from __future__ import annotations

import itertools
import json
from dataclasses import dataclass
from typing import Any

from benchmark.suites.schema import AlgorithmSpec, TaskSpec

TASK_AXES = ("trajectories", "subsample")


def values(value: Any) -> list[Any]:
    """A list of values as it is, one value as a list of it."""
    return list(value) if isinstance(value, list) else [value]


def tasks(task: TaskSpec) -> list[TaskSpec]:
    """Every combination of a task's listed demonstration values, as concrete tasks."""
    d = task.demonstrations
    combinations = itertools.product(*(values(getattr(d, axis)) for axis in TASK_AXES))
    return [
        task.model_copy(update={"demonstrations": d.model_copy(update=dict(zip(TASK_AXES, values, strict=True)))})
        for values in combinations
    ]


@dataclass(frozen=True)
class Variant:
    """One concrete algorithm entry of a suite: its label, the entry it came from, and which of its values came
    from a sweep (to blame the sweep's key for a bad one)."""

    label: str
    name: str  # the entry's name in the suite file
    entry: AlgorithmSpec
    swept: tuple[str, ...] = ()


def _shown(value: Any) -> str:
    return value if isinstance(value, str) else json.dumps(value, separators=(",", ":"))


def algorithms(name: str, entry: AlgorithmSpec) -> list[Variant]:
    """Every combination of an entry's `sweep` values and listed demonstration overrides, as concrete entries."""
    override = entry.demonstrations
    listed = [(key, "params", list(values)) for key, values in entry.sweep.items()]
    listed += [(axis, "demonstrations", getattr(override, axis)) for axis in TASK_AXES if _is_list(override, axis)]
    if not listed:
        return [Variant(name, name, entry)]
    swept = tuple(key for key, where, _ in listed if where == "params")
    variants = []
    for combination in itertools.product(*(values for _, _, values in listed)):
        chosen = dict(zip((key for key, _, _ in listed), combination, strict=True))
        concrete = entry.model_copy(
            update={
                "algorithm": entry.algorithm or name,
                "params": {**entry.params, **{key: chosen[key] for key in swept}},
                "sweep": {},
                "demonstrations": override.model_copy(update={k: v for k, v in chosen.items() if k not in swept}),
            }
        )
        label = f"{name}[{','.join(f'{key}={_shown(value)}' for key, value in chosen.items())}]"
        variants.append(Variant(label, name, concrete, swept))
    return variants


def _is_list(override: Any, axis: str) -> bool:
    return isinstance(getattr(override, axis), list)

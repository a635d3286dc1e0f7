"""`bench check ALGORITHM`: the protocol a plugin must keep, checked by running it through the real harness.

    predict           every evaluation got one action of the action space per observation (else `predict` fails with
                      what predict() returned)
    reward hidden     every training step returned a NaN reward and an empty info (unless it declares env_reward);
                      its own process reached no dataset, result or env (else `protocol` fails with the violation)
    demonstrations    it got the task's kept states, and expert actions only if it declares them
    budget            it took no more env steps than the budget, and was evaluated at every checkpoint once
    determinism       the same seed gives bit-identical trained state (state()) and actions on the expert's states
    checkpoint        state(), then load_state() into a fresh instance, gives back the same state and actions

The same checks serve tests: `assert_conforms("mine", domain="mountain-car")` in a plugin's own test suite.
"""

from __future__ import annotations

import collections
import json
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from benchmark.execution import harness
from benchmark.execution.sandbox import ChildFailed
from benchmark.plugin import registry
from benchmark.plugin.protocol import Capability
from benchmark.results.store import JobOutcome
from benchmark.suites.spec import Job, parse_suite


@dataclass(frozen=True)
class Result:
    """One property: whether it holds, and what was seen."""

    name: str
    passed: bool | None  # None: does not apply (e.g. an algorithm that cannot resume)
    detail: str

    def __str__(self) -> str:
        verdict = {True: "pass", False: "FAIL", None: "skip"}[self.passed]
        return f"{verdict}  {self.name}: {self.detail}"


def flatten(value: Any) -> list[torch.Tensor]:
    """Every tensor, array and number of a nested state, in a fixed order."""
    if isinstance(value, torch.Tensor):
        return [value.detach().flatten().double()]
    if isinstance(value, np.ndarray):
        return [torch.from_numpy(np.asarray(value, dtype=np.float64).flatten())]
    if isinstance(value, dict):
        return [t for key in sorted(value, key=str) for t in flatten(value[key])]
    if isinstance(value, list | tuple):
        return [t for item in value for t in flatten(item)]
    if isinstance(value, int | float) and not isinstance(value, bool):
        return [torch.tensor([float(value)], dtype=torch.float64)]
    return []


def same_state(a: Any, b: Any) -> bool:
    first, second = flatten(a), flatten(b)
    return len(first) == len(second) and all(torch.equal(x, y) for x, y in zip(first, second, strict=True))


@dataclass
class Run:
    """What one run of the job showed: the outcome, every training step's reward and info as the algorithm got them,
    and the trained algorithm's probes (benchmark.execution.sandbox.inspection), None if the job failed."""

    outcome: JobOutcome
    rewards: list[float]
    infos: list[dict]
    probes: dict[str, Any] | None


@contextmanager
def _spied_steps(rewards: list[float], infos: list[dict]) -> Iterator[None]:
    original = harness.TrainingEnv.step

    def step(self: harness.TrainingEnv, action: Any) -> Any:
        result = original(self, action)
        rewards.append(result[1])
        infos.append(dict(result[4]))
        return result

    harness.TrainingEnv.step = step  # type: ignore[method-assign]
    try:
        yield
    finally:
        harness.TrainingEnv.step = original  # type: ignore[method-assign]


def _run(job: Job, dataset_root: Path | None) -> Run:
    rewards: list[float] = []
    infos: list[dict] = []
    with _spied_steps(rewards, infos):
        try:
            outcome = harness.run_job(job, dataset_root, inspect=True)
        except ChildFailed as error:  # the plugin's own error, from its process
            outcome = JobOutcome(job, "failed", error=error.line, traceback=error.child_traceback)
        except Exception as error:  # a protocol violation, or any other failure of the job
            outcome = JobOutcome(job, "failed", error=f"{type(error).__name__}: {error}")
    return Run(outcome, rewards, infos, outcome.inspection)


def check_job(job: Job, dataset_root: Path | None = None) -> list[Result]:
    """Every property for one job (run twice, and restored once). A job that fails gives one result with its own
    error: `predict` (an invalid action), `protocol` (a violation) or `runs` (the plugin's exception)."""
    cls = registry.get(job.spec.get("plugin", job.spec["algorithm"]))
    declared = cls.capabilities
    first = _run(job, dataset_root)
    if first.outcome.status != "done" or first.probes is None:
        error = first.outcome.error or "the job failed"
        failing = {"InvalidActions": "predict", "ProtocolViolation": "protocol"}.get(error.partition(":")[0], "runs")
        return [Result(failing, False, error)]
    probes, budget = first.probes, job.spec["budget"]
    results = [
        Result(
            "predict",
            True,
            f"{len(first.outcome.rows)} evaluation episodes, one action of the action space per observation each step",
        )
    ]

    reveal = Capability.ENV_REWARD in declared
    hidden = all(np.isnan(r) for r in first.rewards) and all(info == {} for info in first.infos)
    results.append(
        Result(
            "reward hidden",
            reveal or hidden,
            f"{len(first.rewards)} training steps, "
            + ("reward revealed: it declares env_reward" if reveal else "every reward NaN and every info empty")
            + "; it ran in its own process, which reached no dataset, result or env of its own",
        )
    )

    wants_actions = Capability.EXPERT_ACTIONS in declared
    results.append(
        Result(
            "demonstrations",
            probes["expert_actions"] == wants_actions,
            f"{probes['states']} kept states of {probes['trajectories']} trajectories, every {probes['subsample']}th; "
            + ("with the expert's actions (declared)" if wants_actions else "no expert actions"),
        )
    )

    every = job.spec["evaluation"]["every"]
    schedule = [*range(every, budget + 1, every), *([budget] if budget % every else [])]
    evaluations = collections.Counter(r["step"] for r in first.outcome.rows)
    episodes = job.spec["evaluation"]["episodes"]
    on_schedule = evaluations == {step: episodes for step in schedule}
    used = max((r["env_steps"] for r in first.outcome.rows), default=0)
    results.append(
        Result(
            "budget",
            len(first.rewards) == used <= budget and on_schedule,
            f"{len(first.rewards)} env steps taken, {used} counted, budget {budget}; evaluations at "
            f"{sorted(evaluations)} ({'on schedule' if on_schedule else f'expected {schedule}'})",
        )
    )

    second = _run(job, dataset_root)
    returns = [[r["return"] for r in run.outcome.rows] for run in (first, second)]
    identical = (
        second.outcome.status == "done"
        and second.probes is not None
        and same_state(probes["state"], second.probes["state"])
        and torch.equal(probes["actions"], second.probes["actions"])
        and returns[0] == returns[1]
    )
    what = "state(), " if probes["state"] is not None else ""
    results.append(
        Result(
            "determinism",
            identical,
            f"two runs of seed {job.spec['seed']}: {what}actions on the expert's states, returns",
        )
    )

    if probes["state"] is None:
        results.append(Result("checkpoint", None, "state() returns None: an interrupted job restarts from scratch"))
    else:
        restored = same_state(probes["state"], probes["restored_state"]) and torch.equal(
            probes["actions"], probes["restored_actions"]
        )
        results.append(
            Result(
                "checkpoint", restored, "state() -> load_state() in a fresh instance -> the same state() and actions"
            )
        )
    return results


def suite_text(algorithm: str, domain: str, budget: int, params: dict[str, Any], horizon: int | None = None) -> str:
    """A one-job suite for the check: the domain, one trajectory, every 10th state, two evaluations.

    Args:
        algorithm: the registered algorithm.
        domain: a domain with a dataset.
        budget: env steps.
        params: the algorithm's parameters.
        horizon: for a gymnasium id that is not a built-in domain.

    Returns:
        The suite as YAML (JSON) text."""
    task = {"domain": domain, "budget": budget, "demonstrations": {"trajectories": 1, "subsample": 10}}
    if horizon is not None:
        task["horizon"] = horizon
    return json.dumps(  # JSON is YAML
        {
            "name": "check",
            "seeds": [0],
            "evaluation": {"every": max(1, budget // 2), "episodes": 2},
            "tasks": [task],
            "algorithms": {algorithm: {"params": params}},
        }
    )


def check(
    algorithm: str,
    domain: str = "mountain-car",
    budget: int = 2000,
    params: dict[str, Any] | None = None,
    dataset_root: Path | None = None,
    horizon: int | None = None,
) -> list[Result]:
    """Run the protocol checks of `algorithm`.

    Args:
        algorithm: the registered algorithm.
        domain: a shipped dataset's domain, or one under `dataset_root`.
        budget: env steps of each run.
        params: the algorithm's parameters (its defaults if None).
        dataset_root: a datasets folder other than the shipped one.
        horizon: for a gymnasium id that is not a built-in domain.

    Returns:
        One Result per property (or one result, the failing one, if the job failed)."""
    text = suite_text(algorithm, domain, budget, params or {}, horizon)
    (job,) = parse_suite(text, Path(f"<bench check {algorithm}>"), dataset_root).jobs
    return check_job(job, dataset_root)


def assert_conforms(algorithm: str, **kwargs: Any) -> None:
    """For a plugin's own tests: raise AssertionError naming every property that fails."""
    failed = [str(result) for result in check(algorithm, **kwargs) if result.passed is False]
    assert not failed, f"{algorithm} breaks the protocol:\n" + "\n".join(failed)

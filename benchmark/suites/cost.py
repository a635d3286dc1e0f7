"""What jobs cost, estimated from the measured cost tables (reports/SUITE/cost.json, written by
`python -m tests.benchmarks.cost_table SUITE --out reports/SUITE/cost.json`): env steps per second of each algorithm
on each domain, seconds per evaluation, on the machine it was measured on. The paper suite's table comes first; the
others add the algorithms it does not run (e.g. cbirl-paper-fast's observation-only baselines)."""

from __future__ import annotations

import json
import re
from dataclasses import replace
from pathlib import Path
from typing import Any

from benchmark.suites.spec import Job

REPORTS = Path(__file__).resolve().parents[2] / "reports"
FIRST = "paper"

Table = dict[tuple[str, str], dict[str, Any]]
DEMONSTRATION = re.compile(r"\bn(\d+) k(\d+)\b")  # a task name's "n<trajectories> k<subsample>"


def tables(reports: Path = REPORTS) -> tuple[Table, list[Path]]:
    """(domain, registered algorithm) -> measured row, from every committed table (the paper suite's wins where two
    measured the same pair), and the files read; empty where none was committed."""
    paths = sorted(reports.glob("*/cost.json"), key=lambda path: (path.parent.name != FIRST, path.parent.name))
    merged: Table = {}
    for path in paths:
        for row in json.loads(path.read_text())["rows"]:
            merged.setdefault((row["domain"], row["registered"]), row)
    return merged, paths


def _measured(spec: dict[str, Any], table: Table) -> dict[str, Any] | None:
    """The table's row for a job's domain and registered algorithm, None where it was never measured."""
    return table.get((spec["domain"], spec.get("plugin", spec["algorithm"])))


def estimate(jobs: list[Job], table: Table) -> tuple[float, int, int]:
    """(CPU-hours, jobs estimated, jobs) for `jobs`: budget / measured steps per second, plus their evaluations;
    a job whose domain and algorithm were never measured is left out of the hours and counted apart."""
    hours, known = 0.0, 0
    for job in jobs:
        spec = job.spec
        row = _measured(spec, table)
        if row is None:
            continue
        known += 1
        budget, every = spec["budget"], spec["evaluation"]["every"]
        evaluations = -(-budget // every) * spec["evaluation"]["episodes"] / row["episodes per evaluation"]
        train = budget / row["env steps per s"] if row["env steps per s"] else row["seconds"]
        hours += (train + evaluations * row["s per evaluation"]) / 3600
    return hours, known, len(jobs)


def demonstration_growth(jobs: list[Job], table: Table) -> list[float]:
    """For each measured job that imitates more demonstration states than its table row was measured with, how many
    times more (trajectories / subsample against the row's task's): the estimate does not model that, and the methods
    whose reward scans the demonstration (cbirl, nearest-progress, pwil, density) cost more with it."""
    growth = []
    for job in jobs:
        spec = job.spec
        row = _measured(spec, table)
        measured = DEMONSTRATION.search(row.get("task", "")) if row else None
        if measured is None:
            continue
        demonstrations = spec["demonstrations"]
        factor = demonstrations["trajectories"] / demonstrations["subsample"] * int(measured[2]) / int(measured[1])
        if factor > 1:
            growth.append(factor)
    return growth


def learner_floor(jobs: list[Job], table: Table) -> tuple[float, int]:
    """(CPU-hours, jobs) of the unmeasured jobs (a plugin's) whose domain `rl` was measured on, each costed as `rl`
    on its budget: a floor for a method that learns with `rl`'s learner and adds its own reward or model to it."""
    unmeasured = [job for job in jobs if _measured(job.spec, table) is None]
    as_rl = [replace(job, spec={**job.spec, "algorithm": "rl", "plugin": "rl"}) for job in unmeasured]
    hours, floored, _ = estimate(as_rl, table)
    return hours, floored


def summary(jobs: list[Job], reports: Path = REPORTS) -> str:
    """One line: the estimated CPU time of `jobs`, and how many of them no table measured (with `rl`'s floor)."""
    table, paths = tables(reports)
    hours, known, total = estimate(jobs, table)
    floor, floored = learner_floor(jobs, table)
    at_least = (
        f" (at least {floor:.1f} CPU-hours for {floored} of them: `rl`'s cost on their budgets, a floor if they"
        " learn with its learner)"
        if floored
        else ""
    )
    if not known:
        return f"no cost estimate: none of the {total} jobs' algorithms was measured on its domain{at_least}"
    unknown = f", {total - known} not measured{at_least}" if known < total else ""
    read = ", ".join(str(path.relative_to(reports.parent)) for path in paths)
    growth = demonstration_growth(jobs, table)
    larger = (
        f"; {len(growth)} of them imitate up to {max(growth):.0f}x the demonstration states measured, which costs"
        " more for methods whose reward scans them"
        if growth
        else ""
    )
    return f"about {hours:.1f} CPU-hours for {known} jobs{unknown} (from {read}){larger}"

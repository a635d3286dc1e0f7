"""Reference results beside a user's own: rows of shipped results folders (reports/<suite>/results/) joined to a
user's results folder task by task, only where the two tasks follow the same protocol, so that a plugin author runs
only their algorithm and still sees every baseline.

The same protocol means the same task name (domain, demonstrations and settings), budget, horizon, episode end,
evaluation schedule, dataset (its sha256) and harness code (its fingerprint). A reference task of the same name
whose protocol differs is refused, with what differs; a reference algorithm of the same name as one of the user's
is left out (the user's own runs stand).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from benchmark.plugin.registry import REFERENCES
from benchmark.provenance import harness_fingerprint
from benchmark.results.store import Store

PROTOCOL = ("budget", "horizon", "episode_end", "evaluation", "dataset_sha256", "harness")


def results_folder(path: Path) -> Path:
    """The results folder of a shipped report folder (reports/<suite>/results/), or `path` itself."""
    inner = Path(path) / "results"
    return inner if (inner / "_plan.json").is_file() or (inner / "_jobs").is_dir() else Path(path)


def task_protocols(store: Store) -> dict[str, dict[str, Any]]:
    """Per task of a results folder: what its jobs share of the protocol (from the job table's specs). A job whose
    code counts as this checkout's (current, or recorded as equivalent: `bench reproduce` found its rows
    bit-identical under this harness) counts as made by this checkout's harness, and such jobs speak for their task
    before stale ones do."""
    records = store.records()
    planned = store.planned()
    status, harness = store.code_status(), harness_fingerprint()
    protocols: dict[str, dict[str, Any]] = {}
    done = [r for r in (records.to_dict("records") if not records.empty else []) if r["status"] == "done"]
    for record in sorted(done, key=lambda r: status.get(r["job_id"]) == "stale"):
        if record["job_id"] not in planned:
            continue
        spec = json.loads(record["spec"])
        code = json.loads(record["code_parts"]) if isinstance(record.get("code_parts"), str) else {}
        protocol = {key: spec.get(key) for key in PROTOCOL if key not in ("harness",)}
        protocol["harness"] = harness if status.get(record["job_id"]) != "stale" else code.get("harness")
        protocols.setdefault(planned[record["job_id"]]["task"], protocol)
    return protocols


@dataclass
class Joined:
    """A user's rows with the reference rows that fit, and what was added or refused, for the report to say."""

    rows: pd.DataFrame
    records: pd.DataFrame
    added: list[str] = field(default_factory=list)
    refused: list[str] = field(default_factory=list)
    stale: list[str] = field(default_factory=list)  # labels of reference jobs made by other code than this checkout
    unequal: list[str] = field(default_factory=list)  # the user's methods that learn with another learner than `rl`


def join(store: Store, references: list[Path]) -> Joined:
    """The user's rows and records, and every reference folder's rows and records of the same tasks."""
    rows, records = store.rows(), store.records()
    mine = task_protocols(store)
    joined = Joined(rows, records)
    for reference in references:
        other = Store(results_folder(reference))
        theirs = task_protocols(other)
        if not theirs:
            joined.refused.append(f"{reference}: no finished jobs")
            continue
        their_rows, their_records, planned = other.rows(), other.records(), other.planned()
        stale = other.stale_ids()
        for task, protocol in mine.items():
            if task not in theirs:
                continue
            differs = [key for key in PROTOCOL if theirs[task][key] != protocol[key]]
            if differs:
                detail = "; ".join(f"{key} {protocol[key]} here, {theirs[task][key]} there" for key in differs)
                joined.refused.append(
                    f"{reference}: {task}: another protocol ({detail}); to compare, run the references in your own "
                    "suite (their entries beside yours)"
                )
                continue
            own = set(rows.loc[rows["task"] == task, "algorithm"])
            chosen = their_rows[(their_rows["task"] == task) & ~their_rows["algorithm"].isin(own)]
            if chosen.empty:
                continue
            ids = set(chosen["job_id"])
            joined.rows = pd.concat([joined.rows, chosen], ignore_index=True)
            joined.records = pd.concat([joined.records, their_records[their_records["job_id"].isin(ids)]])
            names = ", ".join(sorted(set(chosen["algorithm"])))
            joined.added.append(f"{task}: {names} from {reference}")
            mine_here = records[records["job_id"].isin(set(rows.loc[rows["task"] == task, "job_id"]))]
            placed = their_records[their_records["job_id"].isin(ids)]
            joined.unequal += unequal_learners(mine_here, placed, task) + unequal_tuning(mine_here, placed, task)
            joined.stale += sorted(planned[job_id]["label"] for job_id in ids & stale)
        if not any(str(reference) in line for line in joined.added + joined.refused):
            joined.refused.append(f"{reference}: none of its tasks is one of these results' tasks")
    joined.records = joined.records.reset_index(drop=True)
    return joined


LEARNER_KEYS = ("learner", "hyperparameters", "n_envs", "shared_layers")


def _learners(records: pd.DataFrame) -> dict[str, dict[str, Any]]:
    """Each algorithm's learner settings (those of its first done job), for those that have a learner."""
    learners: dict[str, dict[str, Any]] = {}
    for record in records.to_dict("records") if not records.empty else []:
        spec = json.loads(record["spec"])
        if record["status"] == "done" and "learner" in spec["params"]:
            learners.setdefault(record["algorithm"], {k: spec["params"].get(k) for k in LEARNER_KEYS})
    return learners


def unequal_learners(mine: pd.DataFrame, theirs: pd.DataFrame, task: str) -> list[str]:
    """One line per method of the user's (`mine`: its job records on `task`) that learns with other learner settings
    than the reference `rl` placed beside it (`theirs`): a difference of learners, not of methods, would show."""
    reference = _learners(theirs).get("rl")
    if reference is None:
        return []
    lines = []
    for algorithm, settings in sorted(_learners(mine).items()):
        differs = [key for key in LEARNER_KEYS if settings[key] != reference[key]]
        if differs and algorithm != "rl":
            detail = "; ".join(f"{key} {settings[key]} here, {reference[key]} for the references" for key in differs)
            lines.append(f"{task}: {algorithm} learns with another learner than the references' rl ({detail})")
    return lines


def _tuning_budgets(records: pd.DataFrame) -> dict[str, tuple[str, str | None]]:
    """Each algorithm label's registered name and `bench tune` budget (of its first done job's study), the budget
    None where it was not tuned."""
    budgets: dict[str, tuple[str, str | None]] = {}
    for record in records.to_dict("records") if not records.empty else []:
        spec = json.loads(record["spec"])
        study = spec.get("tuned")
        if record["status"] == "done" and record["algorithm"] not in budgets:
            budget = None
            if study:
                seeds = len(study["seeds"])
                budget = f"{study['trials']} trials of up to {seeds} seed{'s' * (seeds != 1)}"
                budget += f" x {study['steps_per_job']:,} steps"
            budgets[record["algorithm"]] = (spec["algorithm"], budget)
    return budgets


def unequal_tuning(mine: pd.DataFrame, theirs: pd.DataFrame, task: str) -> list[str]:
    """One line per method of the user's on `task` (the references, never tuned, left out) not tuned on the budget
    the tuned references beside it were (`bench tune`): a tuned baseline against an untuned method measures the
    tuning too."""
    budgets = {budget for _, budget in _tuning_budgets(theirs).values() if budget}
    theirs_text = " or ".join(sorted(budgets))
    return [
        f"{task}: {algorithm} is {f'tuned on {budget}' if budget else 'not tuned'}; the references beside it were "
        f"tuned on {theirs_text} (bench tune)"
        for algorithm, (registered, budget) in sorted(_tuning_budgets(mine).items())
        if budgets and budget not in budgets and registered not in REFERENCES
    ]

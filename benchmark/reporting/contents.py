"""What a report holds: the tables and figure data `report.build` gathers and `report.render` and `figures.draw`
read. Its own module so that the figures and the report's assembly both use it without importing each other."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from benchmark.reporting import claims


@dataclass
class Figure:
    """One figure, as the stem of its files under figures/ and its caption."""

    stem: str
    caption: str
    width: int = 0  # its natural width in pixels (the PNG's)
    smallest_text: float = 0.0  # its smallest text in pixels, at its natural size


class ReportError(Exception):
    """Nothing to report: a user error, printed without a traceback."""


@dataclass
class Report:
    suite: str
    results: str
    generated: str
    rows: pd.DataFrame  # every evaluation episode, with its task
    tasks: list[str]
    domains: dict[str, str]  # task -> domain
    references: dict[str, tuple[float, float]]  # task -> the (random, expert) returns its rows were scaled with
    final: pd.DataFrame  # statistics.final_scores plus iqm, iqm lo, iqm hi, paper
    curves: pd.DataFrame  # statistics.learning_curves
    seed_curves: pd.DataFrame  # task, algorithm, seed, step, score: each seed's mean scaled return per evaluation
    runs: pd.DataFrame  # statistics.run_scores: task, algorithm, seed, score (each run's final score)
    summary: list[str]  # the few lines the report opens with, generated from the data (summary.lines)
    matrices: list[tuple[str, pd.DataFrame]]  # per subsample sweep: its name and the algorithm x rate IQM table
    commit: str  # the checkout the report was rendered at
    aggregates: pd.DataFrame  # statistics.aggregates
    aggregate_tasks: list[str]
    aggregate_runs: int  # runs (seeds) per task behind each aggregate: the fewest any ranked algorithm has
    improvement: pd.DataFrame  # statistics.probability_of_improvement
    profiles: dict[str, tuple[np.ndarray, np.ndarray]]
    taus: np.ndarray
    efficiency: pd.DataFrame  # task x algorithm: first step with median >= THRESHOLD
    privileged: dict[str, bool]
    sees_more: set[tuple[str, str]]  # (task, algorithm) pairs whose algorithm saw more demonstrations than the task
    excluded: list[str]  # algorithms left out of the cross-task aggregates, with the reason
    failed: list[dict[str, str]]
    missing: list[str]  # missing_jobs: which seeds of which task and algorithms have not run
    few_seeds: list[str]
    seed_counts: str  # how many seeds which algorithms have, where that differs between them
    stale: list[str]  # labels of jobs made by other code than this checkout's
    sweeps: list[dict[str, Any]]  # statistics.sweeps: tasks that differ in one demonstration setting only
    areas: pd.DataFrame  # algorithm x sweep: the area under its final IQM against the sweep's values
    limits: pd.DataFrame  # algorithm x subsample sweep: the sparsest rate up to which it still learns
    diagnostics: pd.DataFrame  # when asked: task, algorithm, seed, step, name, value (what training logged)
    references_added: list[str]  # reference rows placed beside these results: task, algorithms, folder
    references_refused: list[str]  # reference folders or tasks refused, with the reason
    references_unequal: list[str]  # methods here that learn with another learner than the references' rl
    versus: pd.DataFrame  # versus_references: each of the user's methods against each reference, per task
    tuning: list[str]  # tuning_lines: per algorithm, whether it was tuned (bench tune) and on what budget
    claims: list[claims.Claim]  # the paper's claims that these runs bear on, with evidence and verdict
    cost: pd.DataFrame  # job_cost: task, algorithm, jobs, minutes per job, CPU-hours
    provenance: dict[str, Any]
    reps: int
    seed: int
    figures: list[Figure] = field(default_factory=list)

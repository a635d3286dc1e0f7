"""Statistics of a suite's results: small pure functions on the rows table, rliable for every interval.

`rows` has one row per evaluation episode, with at least the columns task, algorithm, seed, step and
scaled_return. A *run* is one seed of one (task, algorithm); its *score* is the mean scaled return of its evaluation
episodes at its last evaluation. rliable takes, per algorithm, a score matrix of shape (runs, tasks).

rliable's intervals come from a stratified bootstrap whose `random_state` argument does not make them repeatable on
this stack (arch draws from numpy's global generator), so every bootstrap here runs inside `numpy_seeded(seed)`, and
each key's on its own: rliable draws every key's resamples from one stream in turn, so that a key's interval would
shift when another algorithm's rows are added to a report.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Hashable, Iterator
from contextlib import contextmanager

import numpy as np
import pandas as pd

THRESHOLD = 0.9  # "reaches the expert": the scaled return of sample-efficiency figures
AGGREGATES = ("IQM", "median", "mean", "optimality gap")
# A 25% trimmed mean of fewer than 4 runs trims nothing (it is their mean), and a bootstrap over fewer than 5 runs
# has about [min, max] for its interval: below these counts reports say so instead of printing an IQM or a CI.
MIN_RUNS_IQM = 4
MIN_RUNS_INTERVAL = 5


def task_order(task: str) -> list[str | int]:
    """A sort key that reads the numbers in a task's name as numbers: "acrobot n1 k2" before "acrobot n1 k10"."""
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", task)]


@contextmanager
def numpy_seeded(seed: int) -> Iterator[None]:
    """Seed numpy's global generator for the block, then restore its state."""
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        yield
    finally:
        np.random.set_state(state)


def last_evaluation(rows: pd.DataFrame) -> pd.DataFrame:
    """The rows of each (task, algorithm)'s last evaluation step."""
    last_step = rows.groupby(["task", "algorithm"])["step"].transform("max")
    return rows[rows["step"] == last_step]


def run_scores(rows: pd.DataFrame) -> pd.DataFrame:
    """Columns task, algorithm, seed, score: each run's mean scaled return at its last evaluation; and the step of
    that evaluation and the run's params_hash, where the rows have it (for pairing runs of two result sets)."""
    grouped = last_evaluation(rows).groupby(["task", "algorithm", "seed"])
    scores = grouped["scaled_return"].mean().rename("score").to_frame()
    scores["step"] = grouped["step"].max()
    if "params_hash" in rows:
        scores["params_hash"] = grouped["params_hash"].first()
    return scores.reset_index()


def score_matrices(scores: pd.DataFrame, tasks: list[str]) -> dict[str, np.ndarray]:
    """Per algorithm that has runs in every one of `tasks`: its (runs, tasks) score matrix, runs = the fewest seeds
    any of its tasks has (rliable needs a rectangle; a task's runs are its seeds in ascending order)."""
    matrices = {}
    for algorithm, group in scores.groupby("algorithm"):
        per_task = [group[group["task"] == task].sort_values("seed")["score"].to_numpy() for task in tasks]
        if all(len(column) for column in per_task):
            runs = min(len(column) for column in per_task)
            matrices[str(algorithm)] = np.stack([column[:runs] for column in per_task], axis=1)
    return matrices


def iqm(scores: np.ndarray) -> float:
    """Interquartile mean: the mean of the middle 50% of all scores, of any shape.

    rliable's aggregate_iqm is scipy's `trim_mean(scores, 0.25, axis=None)`; this is that function's own computation
    (the same partition, the same slice, the same mean: the same float) without scipy's per-call argument handling,
    which cost 0.16 ms a call: a report bootstraps every (task, algorithm) 2000 times, and that handling was half its
    time."""
    flat = np.ravel(scores)
    if flat.size == 0:
        return float("nan")
    cut = int(0.25 * flat.size)
    return float(np.mean(np.partition(flat, (cut, flat.size - cut - 1))[cut : flat.size - cut]))


def interval_estimates(
    matrices: dict[Hashable, np.ndarray], func: Callable[[np.ndarray], np.ndarray], reps: int, seed: int
) -> dict[Hashable, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Point estimates with 95% stratified-bootstrap intervals (rliable).

    Args:
        matrices: per key, a (runs, tasks) score matrix.
        func: the statistic: a score matrix -> a vector.
        reps: bootstrap repetitions.
        seed: seeds numpy's global generator, which rliable draws from, afresh for each key: a key's interval
            depends only on its own scores.

    Returns:
        Per key: (point, lower, upper) of func's outputs."""
    from rliable import library

    estimates = {}
    for key, matrix in matrices.items():
        with numpy_seeded(seed):
            points, intervals = library.get_interval_estimates({key: matrix}, func, reps=reps)
        estimates[key] = (np.atleast_1d(points[key]), intervals[key][0], intervals[key][1])
    return estimates


def iqm_interval(scores: np.ndarray, reps: int, seed: int) -> tuple[float, float, float]:
    """The IQM of one set of run scores, shape (runs,), with the 95% interval a report prints beside it."""
    point, lower, upper = interval_estimates({0: scores[:, None]}, lambda x: np.array([iqm(x)]), reps, seed)[0]
    return float(point[0]), float(lower[0]), float(upper[0])


def aggregates(matrices: dict[str, np.ndarray], reps: int, seed: int) -> pd.DataFrame:
    """Per algorithm, each with a 95% CI: the IQM of all its run scores, the median over tasks of each task's mean
    score, the mean, and the optimality gap (the mean shortfall below 1, the expert). rliable's definitions.
    Columns: algorithm, then for each aggregate `<name>`, `<name> lo`, `<name> hi`."""
    from rliable import metrics

    def func(x: np.ndarray) -> np.ndarray:
        return np.array(
            [
                iqm(x),
                metrics.aggregate_median(x),
                metrics.aggregate_mean(x),
                metrics.aggregate_optimality_gap(x, 1.0),
            ]
        )

    records = []
    for algorithm, (point, lower, upper) in interval_estimates(matrices, func, reps, seed).items():
        record: dict[str, object] = {"algorithm": algorithm}
        for i, name in enumerate(AGGREGATES):
            record |= {name: point[i], f"{name} lo": lower[i], f"{name} hi": upper[i]}
        records.append(record)
    return pd.DataFrame(records)


def probability_of_improvement(matrices: dict[str, np.ndarray]) -> pd.DataFrame:
    """P(X > Y): the probability that a run of row X scores higher than a run of column Y, averaged over tasks
    (rliable's Mann-Whitney estimate); the diagonal is empty."""
    from rliable import metrics

    names = sorted(matrices)
    table = pd.DataFrame(np.nan, index=pd.Index(names, name="algorithm"), columns=names)
    for x in names:
        for y in names:
            if x != y:
                table.loc[x, y] = metrics.probability_of_improvement(matrices[x], matrices[y])
    return table


def against(mine: np.ndarray, theirs: np.ndarray, reps: int, seed: int) -> dict[str, float]:
    """One method's final run scores against another's on one task, each with its 95% stratified-bootstrap interval
    (rliable; the two sets of runs resampled independently).

    Args:
        mine: (runs,) final scores of one method.
        theirs: (runs,) final scores of the other.
        reps: bootstrap repetitions.
        seed: seeds numpy's global generator, which rliable draws from.

    Returns:
        p (P(a run of mine scores higher than one of theirs), ties half), p lo, p hi, and diff (IQM(mine) -
        IQM(theirs)), diff lo, diff hi."""
    from rliable import library, metrics

    def func(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.array([metrics.probability_of_improvement(x, y), iqm(x) - iqm(y)])

    with numpy_seeded(seed):
        points, intervals = library.get_interval_estimates({"pair": [mine[:, None], theirs[:, None]]}, func, reps=reps)
    (p, diff), ((p_lo, diff_lo), (p_hi, diff_hi)) = points["pair"], intervals["pair"]
    return {"p": p, "p lo": p_lo, "p hi": p_hi, "diff": diff, "diff lo": diff_lo, "diff hi": diff_hi}


def performance_profiles(
    matrices: dict[str, np.ndarray], taus: np.ndarray, reps: int, seed: int
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """rliable's performance profiles.

    Args:
        matrices: per algorithm, a (runs, tasks) score matrix.
        taus: the score thresholds.
        reps: bootstrap repetitions.
        seed: seeds numpy's global generator, afresh for each algorithm (as in `interval_estimates`).

    Returns:
        Per algorithm: the fraction of runs scoring above each tau (len(taus)) and its 95% CI (2 x len(taus))."""
    from rliable import library

    profiles = {}
    for key, matrix in matrices.items():
        with numpy_seeded(seed):
            profile, interval = library.create_performance_profile({key: matrix}, taus, reps=reps)
        profiles[key] = (profile[key], interval[key])
    return profiles


def learning_curves(rows: pd.DataFrame) -> pd.DataFrame:
    """Per task, algorithm and evaluation step: median, q25 and q75 of the scaled return over every evaluation
    episode of every seed (the paper's Figure 4)."""
    grouped = rows.groupby(["task", "algorithm", "step"])["scaled_return"]
    curves = pd.DataFrame({"median": grouped.median(), "q25": grouped.quantile(0.25), "q75": grouped.quantile(0.75)})
    return curves.reset_index()


def steps_to_threshold(curves: pd.DataFrame, threshold: float = THRESHOLD) -> pd.DataFrame:
    """Per task and algorithm: the first evaluation step whose median scaled return reaches `threshold`, or NaN
    if none does. `curves` as from learning_curves."""
    reached = curves[curves["median"] >= threshold].groupby(["task", "algorithm"])["step"].min()
    pairs = curves[["task", "algorithm"]].drop_duplicates().set_index(["task", "algorithm"]).index
    return reached.reindex(pairs).rename("first step").reset_index()


def final_scores(rows: pd.DataFrame) -> pd.DataFrame:
    """Per task and algorithm, at the last evaluation: median, q25 and q75 of the scaled return over all evaluation
    episodes of all seeds (the paper's statistic), the seeds, the mean raw return, the step, the demonstrations
    the algorithm saw (n trajectories, every k-th state) and whether it is privileged."""
    grouped = last_evaluation(rows).groupby(["task", "algorithm"], sort=False)
    table = pd.DataFrame(
        {
            "median": grouped["scaled_return"].median(),
            "q25": grouped["scaled_return"].quantile(0.25),
            "q75": grouped["scaled_return"].quantile(0.75),
            "seeds": grouped["seed"].nunique(),
            "return": grouped["return"].mean(),
            "step": grouped["step"].max(),
            "trajectories": grouped["trajectories"].first(),
            "subsample": grouped["subsample"].first(),
            "privileged": grouped["privileged"].first(),
            "sees_more": grouped["sees_more"].first() if "sees_more" in rows else False,
        }
    )
    table = table.reset_index()
    keys = zip(table["task"].map(task_order), table["privileged"], table["algorithm"], strict=True)
    return table.iloc[sorted(range(len(table)), key=list(keys).__getitem__)].reset_index(drop=True)


def sweeps(tasks: dict[str, dict[str, object]]) -> list[dict[str, object]]:
    """The sweeps among a report's tasks: tasks of one domain and one protocol that differ only in the subsample
    (at least 3 values) or only in the number of trajectories (at least 2). Each is {domain, axis, fixed, tasks}, its
    tasks a list of (value, task name) in ascending order. `tasks` maps a task's name to its domain, trajectories,
    subsample and the rest of its settings ("rest")."""
    found = []
    for axis, other, least in (("subsample", "trajectories", 3), ("trajectories", "subsample", 2)):
        groups: dict[tuple[object, ...], list[tuple[int, str]]] = {}
        for name, task in tasks.items():
            groups.setdefault((task["domain"], task[other], task["rest"]), []).append((int(task[axis]), name))  # type: ignore[call-overload]
        for (domain, fixed, _), members in sorted(groups.items(), key=str):
            if len({value for value, _ in members}) >= least:
                found.append({"domain": domain, "axis": axis, "fixed": fixed, "tasks": sorted(members)})
    return found


def area_under(values: np.ndarray, scores: np.ndarray, log: bool) -> float:
    """The mean of a score over a sweep: the trapezoid area under scores (n) against values (n, ascending; in log
    scale when `log`), divided by the values' range, so 1 is the expert all along and 0 random."""
    x = np.log(values) if log else np.asarray(values, dtype=np.float64)
    if len(x) < 2:
        return float(scores[0])
    return float(np.trapezoid(scores, x) / (x[-1] - x[0]))

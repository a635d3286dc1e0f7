"""`bench compare BASELINE CANDIDATE`: a regression gate between two result sets of the same suite.

Per task and algorithm present in the baseline, over the seeds both sides ran (a pair whose final evaluation step or
parameters differ between the sides is *not comparable*, and fails the gate: it measures something else):

- the change of IQM, candidate minus baseline, with a 95% percentile-bootstrap interval. Runs are paired by seed
  (arch's IIDBootstrap resamples seeds, keeping each seed's two runs together): a seed fixes the training and the
  evaluation episodes, so pairing removes the seed-to-seed spread that unpaired intervals over 2-3 seeds drown in;
- the probability of improvement P(candidate run > baseline run) (rliable).

A pair is a **regression** when its IQM fell by more than `threshold` (scaled-return units, where 1 is the expert's
return) *and* the whole interval lies below zero: a drop that large and that certain. Like pytest-benchmark's
`--benchmark-compare-fail=mean:10%`, the threshold absorbs noise that is not a regression; with the default 0.1 a
method must lose a tenth of the expert's margin over random. A pair of the baseline missing from the candidate
also fails the gate (a result that disappeared is not a pass).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from benchmark.reporting import statistics
from benchmark.results.store import Store

DEFAULT_THRESHOLD = 0.1


def load_rows(path: Path) -> pd.DataFrame:
    """Rows from a results folder, a shipped report folder (reports/<suite>/, its results/), or a report's
    rows.parquet."""
    from benchmark.results.shipped import results_folder

    return pd.read_parquet(path) if path.is_file() else Store(results_folder(path)).rows()


def compare(
    baseline: pd.DataFrame,
    candidate: pd.DataFrame,
    threshold: float = DEFAULT_THRESHOLD,
    reps: int = 2000,
    seed: int = 0,
    tuned: bool = False,
) -> pd.DataFrame:
    """The regression gate: per (task, algorithm) of the baseline, the change of IQM over the seeds both sides ran.

    Args:
        baseline: rows of the reference results.
        candidate: rows of the results under test.
        threshold: a fall of the IQM larger than this (scaled return), with the whole 95% CI below 0, regresses.
        reps: bootstrap repetitions.
        seed: bootstrap seed.
        tuned: the candidate runs other configurations of the baseline's methods (a tuned suite against its
            defaults): runs are paired whatever their parameters, over the tasks and methods the candidate ran. A
            finding, not a gate: under statistics.MIN_RUNS_INTERVAL paired seeds it prints no interval ("cannot
            tell"), as reports do.

    Returns:
        One row per (task, algorithm): baseline and candidate IQM, the change with its CI, P(candidate > baseline)
        and a verdict: "regression", "missing", "not comparable" or "cannot tell" (with its reason) or "ok"."""
    from arch.bootstrap import IIDBootstrap
    from rliable import metrics

    def paired(scores: pd.DataFrame) -> pd.DataFrame:
        return scores.set_index(["task", "algorithm", "seed"])

    before, after = paired(statistics.run_scores(baseline)), paired(statistics.run_scores(candidate))
    ran = set(after.index.droplevel("seed"))
    records = []
    for (task, algorithm), group in before.groupby(level=["task", "algorithm"]):
        if tuned and (task, algorithm) not in ran:
            continue  # not tuned (or not yet run) there, so not compared
        common = group.index.intersection(after.index)
        record = {
            "task": task,
            "algorithm": algorithm,
            "seeds": len(common),
            "baseline": statistics.iqm(group["score"]),
        }
        if not len(common):
            records.append(record | {"verdict": "missing"})
            continue
        record["baseline"] = statistics.iqm(group.loc[common, "score"])  # over the seeds both sides ran
        mismatch = [
            column
            for column in ("step", *(() if tuned else ("params_hash",)))
            if column in group and column in after and (group.loc[common, column] != after.loc[common, column]).any()
        ]
        if mismatch:
            records.append(record | {"verdict": "not comparable", "reason": " and ".join(mismatch) + " differ"})
            continue
        y, x = group.loc[common, "score"].to_numpy(), after.loc[common, "score"].to_numpy()
        if tuned and len(common) < statistics.MIN_RUNS_INTERVAL:
            reason = f"{len(common)} paired seeds; an interval needs {statistics.MIN_RUNS_INTERVAL}"
            records.append(record | {"candidate": statistics.iqm(x), "verdict": "cannot tell", "reason": reason})
            continue

        def change(x: np.ndarray, y: np.ndarray) -> np.ndarray:
            return np.array([statistics.iqm(x) - statistics.iqm(y)])

        lower, upper = IIDBootstrap(x, y, seed=seed).conf_int(change, reps=reps, method="percentile")[:, 0]
        point = float(change(x, y)[0])
        records.append(
            record
            | {
                "candidate": statistics.iqm(x),
                "change": point,
                "change lo": float(lower),
                "change hi": float(upper),
                "P(candidate > baseline)": float(metrics.probability_of_improvement(x[:, None], y[:, None])),
                "verdict": "regression" if point < -threshold and upper < 0 else "ok",
            }
        )
    columns = ["task", "algorithm", "seeds", "baseline", "candidate", "change", "change lo", "change hi"]
    table = pd.DataFrame(records, columns=[*columns, "P(candidate > baseline)", "verdict", "reason"])
    return table.sort_values(["task", "algorithm"], ignore_index=True)

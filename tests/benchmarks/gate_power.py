"""The regression gate's power at a suite's seed count: the smallest drop of a pair's scores that `bench compare`
flags, when the candidate differs from the baseline as much as another set of seeds of the same code does.

    bench run smoke --results results/smoke                          # seeds 0, 1
    sed 's/^seeds: 2$/seeds: [2, 3]/' benchmark/suites/smoke.yaml > smoke-null.yaml    # the same suite, seeds 2, 3
    bench run smoke-null.yaml --results results/smoke-null --no-report
    python -m tests.benchmarks.gate_power results/smoke results/smoke-null

The second run's seeds are relabelled to the first's, so each pair is (same code, other random streams): the noise a
code change that reorders random draws brings. Every run of a pair then drops by delta in [0, 1.5] (scores
unclipped), and the gate (threshold 0.1, 95% paired bootstrap) says regression or not.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from benchmark.reporting.compare import DEFAULT_THRESHOLD, compare, load_rows

DELTAS = np.round(np.arange(0.0, 1.51, 0.05), 2)


def smallest_detected(baseline: pd.DataFrame, null: pd.DataFrame, reps: int) -> pd.DataFrame:
    """Per (task, algorithm): the smallest delta from DELTAS at which the gate flags the dropped candidate, and the
    change the undropped candidate shows (its noise)."""
    seeds = dict(zip(sorted(null["seed"].unique()), sorted(baseline["seed"].unique()), strict=True))
    null = null.assign(seed=null["seed"].map(seeds))
    found: dict[tuple[str, str], float] = {}
    noise = compare(baseline, null, DEFAULT_THRESHOLD, reps).set_index(["task", "algorithm"])["change"]
    for delta in DELTAS:
        dropped = null.assign(scaled_return=null["scaled_return"] - delta)
        table = compare(baseline, dropped, DEFAULT_THRESHOLD, reps)
        for row in table[table["verdict"] == "regression"].itertuples():
            found.setdefault((row.task, row.algorithm), float(delta))
    index = pd.MultiIndex.from_tuples(noise.index, names=["task", "algorithm"])
    detected = pd.Series([found.get(key, np.nan) for key in noise.index], index=index, name="smallest drop flagged")
    return pd.concat([noise.rename("change with no drop"), detected], axis=1).reset_index()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("baseline", type=Path)
    parser.add_argument("null", type=Path, help="the same suite with other seeds")
    parser.add_argument("--reps", type=int, default=1000)
    args = parser.parse_args()
    table = smallest_detected(load_rows(args.baseline), load_rows(args.null), args.reps)
    print(table.to_string(index=False, float_format=lambda x: f"{x:+.2f}"))
    flagged = table["smallest drop flagged"]
    never = int(flagged.isna().sum())
    print(f"smallest drop flagged: median {flagged.median():.2f}, worst {flagged.max():.2f}; never flagged: {never}")


if __name__ == "__main__":
    main()

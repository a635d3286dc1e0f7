"""The few lines a report opens with, generated from its tables: what ran, who is best, how CB-IRL stands (or the
user's own methods, where references were placed beside them), how ours compares with the paper, who stays at random
and how often runs reach the expert. Every number in them is one of the report's own (final IQMs and their 95% CIs,
the paper statistic, runs at the expert)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from benchmark.reporting import statistics
from benchmark.reporting.contents import Report
from benchmark.reporting.style import is_reference

MOST_LINES = 5
RANDOM_LEVEL = 0.1  # a final IQM below this on every task: "stays at the random policy's level"
CBIRL = "cbirl"


def plural(count: int, noun: str, nouns: str | None = None) -> str:
    """The count and its noun: "1 job", "2 jobs"; `nouns` for an irregular plural ("entries")."""
    return f"{count} {noun if count == 1 else nouns or noun + 's'}"


def observation_only(final: pd.DataFrame) -> pd.DataFrame:
    """The rows of methods that learn from observed states alone: no reference, nothing privileged, nothing that
    sees more of the demonstrations than its task."""
    keep = ~final["algorithm"].map(is_reference) & ~final["privileged"].astype(bool) & ~final["sees_more"].astype(bool)
    return final[keep]


def scope(report: Report) -> str:
    final = report.final
    learners = sorted({a for a in final["algorithm"] if not is_reference(a)})
    seeds = sorted(set(final["seeds"]))
    counted = f"{seeds[0]}" if len(seeds) == 1 else f"{seeds[0]} to {seeds[-1]}"
    domains = ", ".join(sorted(set(report.domains.values())))
    line = (
        f"{plural(len(report.tasks), 'task')} on {domains}; {plural(len(learners), 'learning method')} and "
        f"{plural(final['algorithm'].nunique() - len(learners), 'reference')}; {counted} seeds per method and task"
    )
    gaps = [plural(len(report.failed), "failed job")] if report.failed else []
    gaps += [f"missing: {plural(len(report.missing), 'line')} below"] if report.missing else []
    gaps += [plural(len(report.stale), "stale job")] if report.stale else []
    return line + (f" ({'; '.join(gaps)})." if gaps else ".")


def interval_text(row: dict[str, Any]) -> str:
    if row["seeds"] >= statistics.MIN_RUNS_INTERVAL:
        return f"{row['iqm']:.2f} [{row['iqm lo']:.2f}, {row['iqm hi']:.2f}]"
    return f"{row['iqm']:.2f} ({plural(row['seeds'], 'seed')}: no CI)"


def rankable(rows: pd.DataFrame) -> pd.DataFrame:
    """The rows a ranking may crown: per task, those with enough seeds for an interval, or all where none has."""
    enough = rows["seeds"] >= statistics.MIN_RUNS_INTERVAL
    return rows[enough | ~enough.groupby(rows["task"]).transform("any")]


def best(report: Report) -> str | None:
    """The observation-only method with the highest final IQM, per task (or counted over many tasks). A method with
    fewer seeds than an interval needs is ranked only where no method of its task has that many, so that a run still
    in progress cannot be crowned best on one lucky seed; it is named as not ranked instead."""
    rows = observation_only(report.final).dropna(subset=["iqm"])
    if rows.empty:
        return None
    ranked = rankable(rows)
    top = ranked.loc[ranked.groupby("task")["iqm"].idxmax()].set_index("task")
    unranked = rows[~rows.index.isin(ranked.index)]
    unranked = unranked[unranked["iqm"] > unranked["task"].map(top["iqm"])]  # only those the ranking would change
    if len(top) <= 4:
        cells = [f"{task}: {top.loc[task, 'algorithm']} {interval_text(top.loc[task].to_dict())}"
                 for task in report.tasks if task in top.index]  # fmt: skip
        line = "Best observation-only method by final IQM: " + "; ".join(cells)
    else:
        wins = top["algorithm"].value_counts()
        cells = [f"{name} on {count}" for name, count in wins.items()]
        line = f"Best observation-only method by final IQM, of {len(top)} tasks: " + ", ".join(cells)
    if not unranked.empty:
        names = [f"{r['algorithm']} on {r['task']} ({plural(r['seeds'], 'seed')})" for r in unranked.to_dict("records")]
        line += f" (higher, but not ranked under {statistics.MIN_RUNS_INTERVAL} seeds: {', '.join(names)})"
    return line + "."


def subjects(report: Report) -> list[str]:
    """The methods the summary judges against the others: the user's own observation-only methods where reference
    rows were placed beside them (`bench report --with`), CB-IRL otherwise."""
    return sorted(set(report.versus["yours"]) if len(report.versus) else []) or [CBIRL]


def against_best_other(report: Report) -> str | None:
    """Each subject against the best other observation-only method of each task (ranked as `best` ranks), by their
    IQMs' 95% CIs."""
    rows = observation_only(report.final).dropna(subset=["iqm"])
    found = [_against_best_other(rows, subject) for subject in subjects(report)]
    return " ".join(line for line in found if line) or None


def _against_best_other(rows: pd.DataFrame, subject: str) -> str | None:
    ahead, behind, within, unjudged = 0, 0, 0, 0
    for _, task_rows in rows.groupby("task"):
        ours = task_rows[task_rows["algorithm"] == subject]
        others = rankable(task_rows[task_rows["algorithm"] != subject])
        if ours.empty or others.empty:
            continue
        a, b = ours.iloc[0], others.loc[others["iqm"].idxmax()]
        if min(a["seeds"], b["seeds"]) < statistics.MIN_RUNS_INTERVAL:
            unjudged += 1
        elif a["iqm lo"] > b["iqm hi"]:
            ahead += 1
        elif a["iqm hi"] < b["iqm lo"]:
            behind += 1
        else:
            within += 1
    judged = ahead + behind + within
    if judged + unjudged == 0:
        return None
    if judged == 0:
        return (
            f"{subject} against the best other observation-only method: not judged on any of "
            f"{plural(unjudged, 'task')} (under {statistics.MIN_RUNS_INTERVAL} seeds a side)."
        )
    line = (
        f"{subject} against the best other observation-only method of each task: ahead on {ahead}, behind on "
        f"{behind}, their 95% CIs overlapping on {within} of {plural(judged, 'task')}"
    )
    if unjudged:
        line += f"; not judged on {unjudged} (under {statistics.MIN_RUNS_INTERVAL} seeds a side)"
    return line + "."


def against_paper(report: Report) -> str | None:
    """Ours against the authors' final median, on their scale, where rows follow the paper's protocol."""
    rows = report.final.dropna(subset=["paper median"])
    rows = rows[rows["algorithm"].isin([CBIRL, "gaifo-paper"])]
    if rows.empty:
        return None
    cells = []
    for r in rows.to_dict("records"):
        ours = "?" if np.isnan(r["ours median"]) else f"{r['ours median']:.2f}"
        cells.append(f"{r['algorithm']} on {r['domain']} {ours} against {r['paper median']:.2f}")
    head = "Final median at the same step, ours against the paper's (the authors' scale; ? where unknown): "
    return head + "; ".join(cells) + "."


def at_random(report: Report) -> str | None:
    rows = observation_only(report.final).dropna(subset=["iqm"])
    if rows.empty:
        return None
    highest = rows.groupby("algorithm")["iqm"].max()
    stuck = sorted(highest[highest < RANDOM_LEVEL].index)
    if not stuck:
        return f"Every observation-only method scores {RANDOM_LEVEL} or more (final IQM) on at least one task."
    return f"At the random policy's level on every task (final IQM under {RANDOM_LEVEL}): {', '.join(stuck)}."


def at_expert(report: Report) -> str | None:
    """How many runs of each observation-only method reach the expert (a score of THRESHOLD) over all tasks."""
    runs = report.runs.merge(observation_only(report.final)[["task", "algorithm"]], on=["task", "algorithm"])
    if runs.empty:
        return None
    reached = runs.groupby("algorithm")["score"].agg(lambda s: (int((s >= statistics.THRESHOLD).sum()), len(s)))
    order = sorted(reached.items(), key=lambda item: (-item[1][0] / item[1][1], item[0]))
    cells = [f"{name} {hit} of {total}" for name, (hit, total) in order[:6]]
    return f"Runs that reach {statistics.THRESHOLD} (the expert's level) over all tasks: " + ", ".join(cells) + "."


def lines(report: Report) -> list[str]:
    """At most MOST_LINES lines, in this order, each where the report has what it needs."""
    found = [line(report) for line in (scope, best, against_best_other, against_paper, at_random, at_expert)]
    return [line for line in found if line][:MOST_LINES]

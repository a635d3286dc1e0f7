"""The CB-IRL paper's claims, one by one, with the evidence of a report's rows and a verdict.

The claims (abstract, section 5 and conclusion of the paper):
    1. CB-IRL learns a near-optimal policy on all four domains from one tenth of one expert trajectory.
    2. CB-IRL mostly performs better than GAIfO, which saw the whole trajectory.
    3. CB-IRL learns more stably, with less "forgetting" of what it has learnt.
    4. The difference is clearest on half-cheetah-discrete.
    5. Where CB-IRL learns near-optimally, imitation at the action level can no longer learn (the paper's GAIfO;
       we add bco and bc*, which the paper did not run).

The rules are written out (RULES, printed under a report's claim table), so that a reader can disagree with them
and not with the arithmetic. Each claim is judged on each domain (claim 5: each method) it names, and its verdict
says on how many: *holds* on all of them, *partly* on some, *does not hold* on none and fails on at least one,
*cannot tell* where it neither holds nor fails on any. A domain is undecided where either side has fewer than
FEWEST_RUNS runs (no interval and no verdict from fewer: statistics.MIN_RUNS_INTERVAL, the report's own rule), was
not run, or its interval spans the claim's level (0 for a difference, 0.85 for near-optimal). Only the paper's
setting counts: per domain the one task of one trajectory at every 10th state that CB-IRL ran (a domain with
several such tasks, as in an ablation suite, is left out). The rival is `gaifo-paper` (the paper's GAIfO, which
saw every state, every 10th on half-cheetah-discrete) where it ran in these rows, on any domain, else `gaifo`: one
rival for every domain.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from benchmark.reporting import statistics

NEAR_OPTIMAL = 0.85
COLLAPSED = 0.5
REACHED = statistics.THRESHOLD
FEWEST_RUNS = statistics.MIN_RUNS_INTERVAL
PAPER_DOMAINS = ("mountain-car", "acrobot", "lunar-lander", "half-cheetah-discrete")
CLEAREST = "half-cheetah-discrete"  # where the paper makes claims 4 and 5 (sections 5 and 6)
ACTION_LEVEL = ("bco", "bc")  # with the rival: the action-level imitation of claim 5
CANNOT_TELL = "cannot tell"
STATEMENTS = {
    1: f"CB-IRL learns a near-optimal policy (final IQM ≥ {NEAR_OPTIMAL}) on the paper's four domains from one "
    "tenth of one expert trajectory",
    2: "CB-IRL mostly performs better than GAIfO ({rival}), {seen}",
    3: "CB-IRL learns more stably than GAIfO ({rival}): a smaller spread of run scores, and fewer runs that fall "
    f"below {COLLAPSED} after first reaching {REACHED}",
    4: f"The difference to GAIfO is clearest on {CLEAREST}",
    5: f"On {CLEAREST}, where CB-IRL is near-optimal, imitation at the action level can no longer learn (final "
    f"IQM below {COLLAPSED}; the paper's GAIfO, and bco and bc*, which it did not run)",
}
RULES = {
    1: f"holds on a domain where the 95% bootstrap interval of CB-IRL's final IQM lies at or above {NEAR_OPTIMAL}, "
    "fails where it lies below",
    2: "holds on a domain where the 95% bootstrap interval of IQM(cbirl) - IQM(rival) lies above 0 (each side's "
    "runs resampled alone), fails where it lies below 0",
    3: "holds on a domain where CB-IRL's interquartile range of run scores is no larger than the rival's and, where "
    f"both have runs that reached {REACHED}, its share of those that then fell below {COLLAPSED} is no larger (a "
    "method that never reached it has no collapse count)",
    4: f"holds against another domain where the 95% bootstrap interval of the difference on {CLEAREST} minus the "
    "difference there lies above 0, fails where it lies below 0",
    5: f"holds for a method (of the rival, bco and bc) where, on {CLEAREST}, the 95% interval of its final IQM lies "
    f"below {COLLAPSED} and CB-IRL's at or above {NEAR_OPTIMAL}; fails where its interval lies at or above "
    f"{COLLAPSED} or CB-IRL's below {NEAR_OPTIMAL}",
}


@dataclass(frozen=True)
class Claim:
    number: int
    claim: str
    evidence: str
    verdict: str  # holds, partly, does not hold, or cannot tell
    tally: str  # on how many of the domains (methods) it names, e.g. "3 of 4 domains, 1 cannot tell"
    rule: str


Outcome = bool | None  # holds, fails, or undecided on one domain (method)


def verdict(outcomes: list[Outcome], unit: str = "domains") -> tuple[str, str]:
    """(verdict, tally) of a claim from its outcome on each domain (or method) it names."""
    held, failed = outcomes.count(True), outcomes.count(False)
    undecided = len(outcomes) - held - failed
    word = (
        CANNOT_TELL
        if not outcomes
        else "holds"
        if held == len(outcomes)
        else "partly"
        if held
        else "does not hold"
        if failed
        else CANNOT_TELL
    )
    tally = f"{held} of {len(outcomes)} {unit}" + (f", {undecided} cannot tell" if undecided else "")
    return word, tally


def paper_tasks(rows: pd.DataFrame) -> dict[str, str]:
    """Domain -> the one task of the paper's setting (one trajectory, every 10th state) that CB-IRL ran."""
    setting = rows[(rows["algorithm"] == "cbirl") & (rows["trajectories"] == 1) & (rows["subsample"] == 10)]
    tasks = setting.groupby("domain")["task"].unique()
    return {domain: names[0] for domain, names in tasks.items() if len(names) == 1}


def bootstrap(
    statistic: Callable[..., float], samples: list[np.ndarray], reps: int, seed: int
) -> tuple[float, float, float]:
    """A statistic of independent sets of run scores, with a 95% percentile bootstrap interval.

    The runs are independent (different algorithms or domains, seeds not paired), so each set is resampled alone.

    Args:
        statistic: of the sets, in order, e.g. IQM(x) - IQM(y).
        samples: the sets of run scores, each of shape (runs,).
        reps: bootstrap resamples.
        seed: seed of the resampling, so that a report renders the same interval every time.

    Returns:
        (statistic, lower, upper) of the 95% interval."""
    rng = np.random.default_rng(seed)
    draws = [statistic(*(rng.choice(x, len(x)) for x in samples)) for _ in range(reps)]
    lower, upper = np.quantile(draws, [0.025, 0.975])
    return float(statistic(*samples)), float(lower), float(upper)


def iqm_difference(x: np.ndarray, y: np.ndarray, reps: int, seed: int) -> tuple[float, float, float]:
    """IQM(x) - IQM(y) of two independent sets of run scores, with its 95% bootstrap interval.

    Args:
        x: the first algorithm's run scores, shape (runs,).
        y: the second algorithm's run scores, shape (runs,).
        reps: bootstrap resamples.
        seed: seed of the resampling.

    Returns:
        (difference, lower, upper) of the 95% interval."""
    return bootstrap(lambda a, b: statistics.iqm(a) - statistics.iqm(b), [x, y], reps, seed)


def _sign(lower: float, upper: float) -> Outcome:
    """Holds where an interval lies above 0, fails where below, undecided where it spans 0."""
    return True if lower > 0 else False if upper < 0 else None


def _at_least(interval: tuple[float, float, float], level: float) -> Outcome:
    """Whether a statistic is at least `level` by its interval (point, lower, upper): undecided where it spans it."""
    return True if interval[1] >= level else False if interval[2] < level else None


def collapses(rows: pd.DataFrame) -> tuple[int, int]:
    """(runs that fell below COLLAPSED after first reaching REACHED, runs that reached it) among `rows`, the
    evaluation episodes of one algorithm on one task."""
    curves = rows.groupby(["seed", "step"])["scaled_return"].mean().unstack("step").sort_index(axis=1)
    reached = collapsed = 0
    for values in curves.to_numpy():
        first = np.flatnonzero(values >= REACHED)
        if len(first):
            reached += 1
            collapsed += int((values[first[0] :] < COLLAPSED).any())
    return collapsed, reached


def _runs(count: int) -> str:
    return f"{count} run" if count == 1 else f"{count} runs"


def states_seen(subsample: pd.Series) -> str:
    """What the rival saw, from its subsample per domain (CB-IRL's is 10): the paper's GAIfO saw every state, but
    every 10th on half-cheetah-discrete (the authors' GAIfO data there); ours (`gaifo`) sees CB-IRL's states."""

    def phrase(k: int) -> str:
        return {1: "every state", 10: "the same states"}.get(k, f"every {k}th state")

    if subsample.nunique() == 1:
        return "which saw " + phrase(int(subsample.iloc[0]))
    groups = subsample.groupby(subsample).groups
    return "which saw " + "; ".join(f"{phrase(int(k))} on {', '.join(domains)}" for k, domains in groups.items())


def evaluate(rows: pd.DataFrame, reps: int = 2000, seed: int = 0) -> list[Claim]:
    """The claims that the runs in `rows` (every evaluation episode, with task and domain) bear on; [] where no
    domain has the paper's setting."""
    tasks = paper_tasks(rows)
    if not tasks:
        return []
    rows = rows[rows["task"].isin(tasks.values())]
    scores = statistics.run_scores(rows)
    rival = "gaifo-paper" if (scores["algorithm"] == "gaifo-paper").any() else "gaifo"
    scores["domain"] = scores["task"].map({task: domain for domain, task in tasks.items()})

    def runs(algorithm: str, domain: str) -> np.ndarray:
        return scores.loc[(scores["algorithm"] == algorithm) & (scores["domain"] == domain), "score"].to_numpy()

    def enough(*algorithms: str, domain: str) -> bool:
        return all(len(runs(a, domain)) >= FEWEST_RUNS for a in algorithms)

    def iqm_interval(algorithm: str, domain: str) -> tuple[float, float, float] | None:
        """The algorithm's final IQM with its 95% interval, the report's own; None under FEWEST_RUNS runs."""
        return (
            statistics.iqm_interval(runs(algorithm, domain), reps, seed) if enough(algorithm, domain=domain) else None
        )

    def iqm_text(algorithm: str, domain: str) -> str:
        values, interval = runs(algorithm, domain), iqm_interval(algorithm, domain)
        if interval is None:
            return f"{statistics.iqm(values):.2f} ({_runs(len(values))}: no interval)"
        return f"{interval[0]:.2f} [{interval[1]:.2f}, {interval[2]:.2f}]"

    def claim(number: int, evidence: list[str], outcomes: list[Outcome], unit: str = "domains", **names: str) -> Claim:
        """The claim `number`, its statement filled with `names`, its verdict from `outcomes`.

        Args:
            number: the claim's number (STATEMENTS, RULES).
            evidence: the evidence's parts, joined by "; ".
            outcomes: the claim's outcome on each domain (method) it names.
            unit: what `outcomes` count, for the tally.
            names: the statement's fields (rival, seen).

        Returns:
            The claim with its evidence, verdict, tally and rule."""
        word, tally = verdict(outcomes, unit)
        return Claim(number, STATEMENTS[number].format(**names), "; ".join(evidence), word, tally, RULES[number])

    # 1: near-optimal on each of the paper's four domains
    evidence, outcomes = [], []
    for d in PAPER_DOMAINS:
        evidence.append(f"{d} {iqm_text('cbirl', d)}" if len(runs("cbirl", d)) else f"{d} not run")
        interval = iqm_interval("cbirl", d)
        outcomes.append(None if interval is None else _at_least(interval, NEAR_OPTIMAL))
    found = [claim(1, evidence, outcomes)]
    if not (scores["algorithm"] == rival).any():
        return found

    # 2: better than the rival on each domain, by the interval of the IQMs' difference
    differences = {d: iqm_difference(runs("cbirl", d), runs(rival, d), reps, seed) for d in PAPER_DOMAINS
                   if enough("cbirl", rival, domain=d)}  # fmt: skip
    evidence = []
    for d in PAPER_DOMAINS:
        mine, theirs = runs("cbirl", d), runs(rival, d)
        if d in differences:
            point, lower, upper = differences[d]
            evidence.append(f"{d} {point:+.2f} [{lower:+.2f}, {upper:+.2f}]")
        elif len(mine) and len(theirs):
            point = statistics.iqm(mine) - statistics.iqm(theirs)
            evidence.append(f"{d} {point:+.2f} ({_runs(len(mine))} vs {_runs(len(theirs))}: no interval)")
        elif len(mine) or len(theirs):
            evidence.append(f"{d}: {_runs(len(mine))} vs {_runs(len(theirs))}")
    outcomes = [_sign(*differences[d][1:]) if d in differences else None for d in PAPER_DOMAINS]
    seen = states_seen(rows.loc[rows["algorithm"] == rival].groupby("domain")["subsample"].first())
    found.append(claim(2, [f"IQM(cbirl) - IQM({rival}), 95% CI: " + "; ".join(evidence)], outcomes, rival=rival,
                       seen=seen))  # fmt: skip

    # 3: a smaller spread of run scores, and no larger share of collapses where both reached the threshold
    evidence, outcomes = [], []
    for d in PAPER_DOMAINS:
        if not enough("cbirl", rival, domain=d):
            outcomes.append(None)
            continue
        spread = [float(np.subtract(*np.quantile(runs(a, d), [0.75, 0.25]))) for a in ("cbirl", rival)]
        counts = [collapses(rows[(rows["algorithm"] == a) & (rows["task"] == tasks[d])]) for a in ("cbirl", rival)]
        fell = [f"{c} of {r}" if r else f"never reached {REACHED}" for c, r in counts]
        evidence.append(f"{d}: IQR of run scores {spread[0]:.2f} vs {spread[1]:.2f}; collapsed {fell[0]} vs {fell[1]}")
        both_reached = all(r for _, r in counts)
        fewer = not both_reached or counts[0][0] / counts[0][1] <= counts[1][0] / counts[1][1]
        outcomes.append(spread[0] <= spread[1] and fewer)
    found.append(claim(3, evidence or [f"no domain with {FEWEST_RUNS} runs of both"], outcomes, rival=rival))

    # 4: the difference on half-cheetah-discrete larger than on each other domain, by the interval of the gap
    others = [d for d in PAPER_DOMAINS if d != CLEAREST]
    evidence, outcomes = [], []
    if CLEAREST in differences:
        evidence.append(f"{CLEAREST} {differences[CLEAREST][0]:+.2f}")
    for d in others:
        if CLEAREST in differences and d in differences:
            sets = [runs("cbirl", CLEAREST), runs(rival, CLEAREST), runs("cbirl", d), runs(rival, d)]
            gap = bootstrap(lambda a, b, c, e: statistics.iqm(a) - statistics.iqm(b) - statistics.iqm(c)
                            + statistics.iqm(e), sets, reps, seed)  # fmt: skip
            evidence.append(f"minus {d}'s {differences[d][0]:+.2f}: {gap[0]:+.2f} [{gap[1]:+.2f}, {gap[2]:+.2f}]")
            outcomes.append(_sign(*gap[1:]))
        else:
            outcomes.append(None)
    if CLEAREST not in differences:
        evidence.append(f"{CLEAREST} needs {FEWEST_RUNS} runs of cbirl and {rival}")
    found.append(claim(4, evidence, outcomes, "other domains"))

    # 5: on half-cheetah-discrete, CB-IRL near-optimal and each action-level method below COLLAPSED
    mine = runs("cbirl", CLEAREST)
    methods = (rival, *ACTION_LEVEL)
    if not len(mine) or not any(len(runs(m, CLEAREST)) for m in methods):
        evidence, outcomes = [f"{CLEAREST}: needs runs of cbirl and of {rival}, bco or bc"], [None] * len(methods)
    else:
        ours = iqm_interval("cbirl", CLEAREST)
        near = None if ours is None else _at_least(ours, NEAR_OPTIMAL)
        evidence = [f"{CLEAREST}: cbirl {iqm_text('cbirl', CLEAREST)}"]
        outcomes = []
        for m in methods:
            name, theirs = f"{m}{'*' if m == 'bc' else ''}", iqm_interval(m, CLEAREST)
            evidence.append(f"{name} {iqm_text(m, CLEAREST)}" if len(runs(m, CLEAREST)) else f"{name} not run")
            if ours is None or theirs is None:  # fewer than FEWEST_RUNS runs on a side
                outcomes.append(None)
                continue
            learns = _at_least(theirs, COLLAPSED)  # fails where CB-IRL is not near-optimal or the method learns
            outcomes.append(False if near is False or learns is True else True if near and learns is False else None)
    found.append(claim(5, evidence, outcomes, "methods"))
    return found

"""The CB-IRL paper's claims, one by one, with the evidence of a report's rows and a verdict.

The claims (abstract, section 5 and conclusion of the paper):
    1. CB-IRL learns a near-optimal policy on all four domains from one tenth of one expert trajectory.
    2. CB-IRL mostly performs better than GAIfO, which saw the whole trajectory.
    3. CB-IRL learns more stably, with less "forgetting" of what it has learnt.
    4. The difference is clearest on half-cheetah-discrete.
    5. Where CB-IRL learns near-optimally, imitation at the action level can no longer learn (the paper's GAIfO;
       we add bco and bc*, which the paper did not run).

The rules are written out, so that a reader can disagree with them and not with the arithmetic: near-optimal is a
final IQM over seeds of at least NEAR_OPTIMAL; "better" needs the 95% interval of IQM(cbirl) - IQM(rival) above 0
(seeds resampled on each side); more stable is a smaller interquartile range of run scores and no larger share of
collapses, a collapse being a run whose evaluation falls below COLLAPSED after it first reached REACHED; "can no
longer learn" is a final IQM below COLLAPSED. Only the paper's setting counts: per domain the one task of one
trajectory at every 10th state that CB-IRL ran (a domain with several such tasks, as in an ablation suite, is left
out). The rival is `gaifo-paper` (the paper's GAIfO, which saw every state, every 10th on half-cheetah-discrete)
where it ran, else `gaifo`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from benchmark import statistics

NEAR_OPTIMAL = 0.85
COLLAPSED = 0.5
REACHED = statistics.THRESHOLD
FEWEST_SEEDS = 3
PAPER_DOMAINS = 4
CANNOT_TELL = "cannot tell with these runs"
STATEMENTS = {
    1: f"CB-IRL learns a near-optimal policy (final IQM ≥ {NEAR_OPTIMAL}) on the paper's four domains from one "
    "tenth of one expert trajectory",
    2: "CB-IRL mostly performs better than GAIfO ({rival}), {seen}",
    3: "CB-IRL learns more stably than GAIfO ({rival}): a smaller spread of run scores, and fewer runs that fall "
    f"below {COLLAPSED} after first reaching {REACHED}",
    4: "The difference to GAIfO is clearest on half-cheetah-discrete",
    5: f"Where CB-IRL is near-optimal, imitation at the action level can no longer learn (final IQM below "
    f"{COLLAPSED}; the paper's GAIfO, and bco and bc*, which it did not run)",
}


@dataclass(frozen=True)
class Claim:
    number: int
    claim: str
    evidence: str
    verdict: str  # holds, partly, does not hold, or cannot tell


def paper_tasks(rows: pd.DataFrame) -> dict[str, str]:
    """Domain -> the one task of the paper's setting (one trajectory, every 10th state) that CB-IRL ran."""
    setting = rows[(rows["algorithm"] == "cbirl") & (rows["trajectories"] == 1) & (rows["subsample"] == 10)]
    tasks = setting.groupby("domain")["task"].unique()
    return {domain: names[0] for domain, names in tasks.items() if len(names) == 1}


def iqm_difference(x: np.ndarray, y: np.ndarray, reps: int, seed: int) -> tuple[float, float, float]:
    """IQM(x) - IQM(y) of two sets of run scores (shapes (runs,)), with a 95% percentile bootstrap interval.

    The runs are independent (different algorithms, seeds not paired), so each side is resampled alone.

    Args:
        x: the first algorithm's run scores.
        y: the second algorithm's run scores.
        reps: bootstrap resamples.
        seed: seed of the resampling, so that a report renders the same interval every time.

    Returns:
        (difference, lower, upper) of the 95% interval."""
    rng = np.random.default_rng(seed)
    draws = [statistics.iqm(rng.choice(x, len(x))) - statistics.iqm(rng.choice(y, len(y))) for _ in range(reps)]
    lower, upper = np.quantile(draws, [0.025, 0.975])
    return float(statistics.iqm(x) - statistics.iqm(y)), float(lower), float(upper)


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


def _seeds(count: int) -> str:
    return f"{count} seed" if count == 1 else f"{count} seeds"


def _share(counts: tuple[int, int]) -> float:
    return counts[0] / counts[1] if counts[1] else 0.0


def _verdict(results: list[bool], runs: list[int]) -> str:
    """The verdict of a claim judged on each of `results`, from sets of `runs` seeds each."""
    if min(runs) < FEWEST_SEEDS:
        return CANNOT_TELL
    return "holds" if all(results) else ("partly" if any(results) else "does not hold")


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
    domain_of = {task: domain for domain, task in tasks.items()}
    scores["domain"] = scores["task"].map(domain_of)
    domains = sorted(tasks)

    def runs(algorithm: str, domain: str) -> np.ndarray:
        own = scores[(scores["algorithm"] == algorithm) & (scores["domain"] == domain)]
        return own["score"].to_numpy()

    def episodes(algorithm: str, domain: str) -> pd.DataFrame:
        return rows[(rows["algorithm"] == algorithm) & (rows["task"] == tasks[domain])]

    cbirl_iqm = {domain: statistics.iqm(runs("cbirl", domain)) for domain in domains}
    evidence = "; ".join(f"{d} {cbirl_iqm[d]:.2f} ({_seeds(len(runs('cbirl', d)))})" for d in domains)
    verdict = _verdict([cbirl_iqm[d] >= NEAR_OPTIMAL for d in domains], [len(runs("cbirl", d)) for d in domains])
    if verdict == "holds" and len(domains) < PAPER_DOMAINS:
        verdict = f"holds on the {len(domains)} of {PAPER_DOMAINS} domains run"
    claims = [Claim(1, STATEMENTS[1], evidence, verdict)]

    compared = [d for d in domains if len(runs(rival, d))]
    differences = {d: iqm_difference(runs("cbirl", d), runs(rival, d), reps, seed) for d in compared}
    seeds = [min(len(runs("cbirl", d)), len(runs(rival, d))) for d in compared]
    if differences:
        better = [lower > 0 for _, lower, _ in differences.values()]
        worse = [upper < 0 for _, _, upper in differences.values()]
        if min(seeds) < FEWEST_SEEDS:
            verdict = CANNOT_TELL
        elif sum(better) > len(better) / 2:
            verdict = "holds"
        elif any(better):
            verdict = "partly"
        else:
            verdict = "does not hold" if any(worse) else CANNOT_TELL
        evidence = f"IQM(cbirl) - IQM({rival}), 95% CI: " + "; ".join(
            f"{d} {point:+.2f} [{lower:+.2f}, {upper:+.2f}]" for d, (point, lower, upper) in differences.items()
        )
        seen = states_seen(rows.loc[rows["algorithm"] == rival].groupby("domain")["subsample"].first())
        claims.append(Claim(2, STATEMENTS[2].format(rival=rival, seen=seen), evidence, verdict))

        lines, steadier = [], []
        for domain in compared:
            spread = [np.subtract(*np.quantile(runs(a, domain), [0.75, 0.25])) for a in ("cbirl", rival)]
            mine, theirs = collapses(episodes("cbirl", domain)), collapses(episodes(rival, domain))
            lines.append(
                f"{domain}: IQR of run scores {spread[0]:.2f} vs {spread[1]:.2f}; collapsed {mine[0]} of "
                f"{mine[1]} vs {theirs[0]} of {theirs[1]}"
            )
            steadier.append(spread[0] <= spread[1] and _share(mine) <= _share(theirs))
        claims.append(Claim(3, STATEMENTS[3].format(rival=rival), "; ".join(lines), _verdict(steadier, seeds)))

    if "half-cheetah-discrete" in differences and len(differences) > 1:
        ranked = sorted(differences, key=lambda d: -differences[d][0])
        evidence = "; ".join(f"{d} {differences[d][0]:+.2f}" for d in ranked)
        verdict = _verdict([ranked[0] == "half-cheetah-discrete"], seeds)
        claims.append(Claim(4, STATEMENTS[4], evidence, verdict))
    else:
        evidence = "half-cheetah-discrete and another domain need runs of both"
        claims.append(Claim(4, STATEMENTS[4], evidence, CANNOT_TELL))

    lines, fail, counts = [], [], []
    for domain in (d for d in domains if cbirl_iqm[d] >= NEAR_OPTIMAL):
        for algorithm in (rival, "bco", "bc"):
            if len(values := runs(algorithm, domain)):
                lines.append(f"{domain} {algorithm}{'*' if algorithm == 'bc' else ''} {statistics.iqm(values):.2f}")
                fail.append(statistics.iqm(values) < COLLAPSED)
                counts.append(len(values))
    if lines:
        claims.append(Claim(5, STATEMENTS[5], "; ".join(lines), _verdict(fail, counts)))
    return claims

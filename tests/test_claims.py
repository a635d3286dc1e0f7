"""The paper's claims are judged by their written rules on synthetic runs of known outcome."""

import numpy as np
import pandas as pd
import pytest

from benchmark.reporting import claims, statistics


def runs_of(
    domain: str, algorithm: str, curves: list[list[float]], subsample: int = 10, task: str | None = None
) -> pd.DataFrame:
    """Evaluation rows of one algorithm on one domain's task: one curve (scaled return per evaluation) per seed,
    two episodes per evaluation."""
    rows = [
        {
            "task": task or f"{domain} n1 k10",
            "domain": domain,
            "trajectories": 1,
            "subsample": subsample,
            "algorithm": algorithm,
            "seed": seed,
            "step": 1000 * (i + 1),
            "episode": episode,
            "scaled_return": value,
        }
        for seed, curve in enumerate(curves)
        for i, value in enumerate(curve)
        for episode in range(2)
    ]
    return pd.DataFrame(rows)


def by_number(found: list[claims.Claim]) -> dict[int, claims.Claim]:
    return {claim.number: claim for claim in found}


GOOD = [[0.2, 0.9, 1.0]] * 2 + [[0.3, 0.95, 0.98]] * 2 + [[0.1, 0.92, 0.97]]
UNSTABLE = [[0.9, 0.1, 0.2], [0.95, 0.3, 0.6], [0.2, 0.4, 0.5], [0.9, 0.2, 0.1], [0.1, 0.3, 0.4]]
NEVER = [[0.1, 0.2, 0.1 + 0.01 * seed] for seed in range(5)]  # never reaches the threshold
DOMAINS = claims.PAPER_DOMAINS


def rival_runs(domain: str, curves: list[list[float]], algorithm: str = "gaifo-paper") -> pd.DataFrame:
    """The paper's GAIfO: every state, every 10th on half-cheetah-discrete."""
    return runs_of(domain, algorithm, curves, subsample=10 if domain == claims.CLEAREST else 1)


def test_cbirl_near_optimal_and_better_than_a_collapsing_gaifo_on_every_domain_holds() -> None:
    rows = pd.concat([runs_of(d, "cbirl", GOOD) for d in DOMAINS] + [rival_runs(d, UNSTABLE) for d in DOMAINS])
    found = by_number(claims.evaluate(rows, reps=200))
    assert (found[1].verdict, found[1].tally) == ("holds", "4 of 4 domains")
    assert (found[2].verdict, found[2].tally) == ("holds", "4 of 4 domains")
    assert found[2].claim.endswith("which saw every state on acrobot, lunar-lander, mountain-car; the same states on "
                                   "half-cheetah-discrete")  # fmt: skip
    assert (found[3].verdict, found[3].tally) == ("holds", "4 of 4 domains")
    assert "collapsed 0 of 5 vs 3 of 3" in found[3].evidence  # seeds 0, 1 and 3 reached 0.9, then fell below 0.5
    # the same difference everywhere: half-cheetah's is not the clearest, and the gaps' intervals say so
    assert (found[4].verdict, found[4].tally) == (claims.CANNOT_TELL, "0 of 3 other domains, 3 cannot tell")
    # the rival's IQM is below 0.5 on half-cheetah but its interval is not; bco and bc*, also named, did not run
    assert (found[5].verdict, found[5].tally) == (claims.CANNOT_TELL, "0 of 3 methods, 3 cannot tell")
    assert found[5].evidence.endswith("bco not run; bc* not run")
    assert [c.rule for c in found.values()] == [claims.RULES[n] for n in range(1, 6)]


def test_holds_needs_every_named_domain_and_the_verdict_says_on_how_many() -> None:
    two = pd.concat([runs_of(d, "cbirl", GOOD) for d in ("acrobot", "mountain-car")])
    found = by_number(claims.evaluate(two, reps=200))
    assert (found[1].verdict, found[1].tally) == ("partly", "2 of 4 domains, 2 cannot tell")  # 2 not run
    assert found[1].evidence.endswith("half-cheetah-discrete not run")
    assert set(found) == {1}  # no rival ran: nothing to compare with
    one = pd.concat([runs_of("mountain-car", "cbirl", GOOD)] + [runs_of(d, "cbirl", UNSTABLE) for d in DOMAINS[1:]])
    assert by_number(claims.evaluate(one, reps=200))[1].tally == "1 of 4 domains"
    assert by_number(claims.evaluate(one, reps=200))[1].verdict == "partly"
    none = pd.concat([runs_of(d, "cbirl", UNSTABLE) for d in DOMAINS])
    assert by_number(claims.evaluate(none, reps=200))[1].verdict == "does not hold"


def test_near_optimal_is_judged_by_the_interval_not_the_point_estimate() -> None:
    uneven = [[0.5, 0.9, final] for final in (0.83, 1.01, 0.93, 0.74, 1.00)]  # the paper suite's acrobot CB-IRL
    found = by_number(claims.evaluate(runs_of("acrobot", "cbirl", uneven), reps=200))
    point, lower, upper = statistics.iqm_interval(np.array([run[-1] for run in uneven]), 200, 0)
    assert found[1].evidence.startswith(f"mountain-car not run; acrobot {point:.2f} [{lower:.2f}, {upper:.2f}]")
    assert round(point, 2) == 0.92 and lower < claims.NEAR_OPTIMAL  # the report's own interval of the final IQM
    assert (found[1].verdict, found[1].tally) == (claims.CANNOT_TELL, "0 of 4 domains, 4 cannot tell")


@pytest.mark.parametrize("count", [1, 4])
def test_fewer_than_five_runs_a_side_give_no_interval_and_no_verdict(count: int) -> None:
    rows = pd.concat([runs_of("acrobot", "cbirl", GOOD[:count]), rival_runs("acrobot", UNSTABLE[:count])])
    found = by_number(claims.evaluate(rows, reps=200))
    assert {c.verdict for c in found.values()} == {claims.CANNOT_TELL}
    assert f"({count} run{'s' if count > 1 else ''} vs {count} run{'s' if count > 1 else ''}: no interval)" in (
        found[2].evidence
    )
    assert "[" not in found[2].evidence


def test_a_worse_cbirl_does_not_hold_and_an_interval_spanning_zero_cannot_tell() -> None:
    rows = pd.concat([runs_of("acrobot", "cbirl", UNSTABLE), runs_of("acrobot", "gaifo", GOOD)])
    found = by_number(claims.evaluate(rows, reps=200))
    assert found[1].verdict == "does not hold"
    # no gaifo-paper: ours is the rival, and it saw what CB-IRL saw
    assert found[2].verdict == "does not hold" and found[2].claim.endswith("(gaifo), which saw the same states")
    close = [[0.5, 0.6, 0.55 + 0.1 * (seed % 3)] for seed in range(5)]
    slightly_better = [[0.5, 0.6, 0.6 + 0.1 * (seed % 3)] for seed in range(5)]
    rows = pd.concat([runs_of("acrobot", "cbirl", slightly_better), runs_of("acrobot", "gaifo", close)])
    assert by_number(claims.evaluate(rows, reps=200))[2].verdict == claims.CANNOT_TELL  # its interval spans 0


def test_a_method_that_never_reached_the_threshold_has_no_collapse_count() -> None:
    never = [[0.1, 0.2, 0.1 + 0.05 * seed] for seed in range(5)]  # never reaches 0.9; IQR of its scores 0.10
    rows = pd.concat([runs_of("acrobot", "cbirl", GOOD), rival_runs("acrobot", never)])
    found = by_number(claims.evaluate(rows, reps=200))
    assert "IQR of run scores 0.02 vs 0.10; collapsed 0 of 5 vs never reached 0.9" in found[3].evidence
    assert "of 0" not in found[3].evidence
    # judged on the spread alone where the rival never reached the threshold
    assert (found[3].verdict, found[3].tally) == ("partly", "1 of 4 domains, 3 cannot tell")
    assert claims.verdict([]) == (claims.CANNOT_TELL, "0 of 0 domains")


def test_claim_2_says_per_domain_what_the_rival_saw_where_the_domains_differ() -> None:
    subsample = pd.Series({"acrobot": 1, "half-cheetah-discrete": 10, "lunar-lander": 1})  # the paper's GAIfO
    assert claims.states_seen(subsample) == (
        "which saw every state on acrobot, lunar-lander; the same states on half-cheetah-discrete"
    )
    assert claims.states_seen(pd.Series({"acrobot": 5})) == "which saw every 5th state"


def test_half_cheetah_must_show_the_largest_difference_by_its_intervals() -> None:
    middling = [[0.5, 0.6, 0.6 + 0.01 * seed] for seed in range(5)]
    collapsed = [[0.5, 0.2, 0.1 + 0.01 * seed] for seed in range(5)]
    others = [d for d in DOMAINS if d != claims.CLEAREST]
    rows = pd.concat(
        [runs_of(d, "cbirl", GOOD) for d in DOMAINS]
        + [rival_runs(d, middling) for d in others]
        + [rival_runs(claims.CLEAREST, collapsed)]
    )
    found = by_number(claims.evaluate(rows, reps=200))
    assert (found[4].verdict, found[4].tally) == ("holds", "3 of 3 other domains")
    assert found[4].evidence.startswith("half-cheetah-discrete +0.8")
    swapped = rows.assign(domain=rows["domain"].map({"acrobot": claims.CLEAREST, claims.CLEAREST: "acrobot"}))
    swapped_found = by_number(claims.evaluate(swapped, reps=200))[4]
    # fails against acrobot, the same difference as the two others
    assert (swapped_found.verdict, swapped_found.tally) == ("does not hold", "0 of 3 other domains, 2 cannot tell")

    # half-cheetah's point difference is the largest (by 0.02), but its runs are too spread for the gap to show
    spread = [[0.5, 0.5, final] for final in (0.0, 0.9, 0.1, 0.8, 0.05)]
    steady = [[0.5, 0.5, final] for final in (0.3, 0.35, 0.4, 0.3, 0.35)]
    rows = pd.concat(
        [runs_of(d, "cbirl", GOOD) for d in DOMAINS]
        + [rival_runs(d, steady) for d in others]
        + [rival_runs(claims.CLEAREST, spread)]
    )
    found = by_number(claims.evaluate(rows, reps=200))
    difference = {
        d: float(part.split()[0])
        for d, part in (p.split(" ", 1) for p in found[2].evidence.split(": ", 1)[1].split("; "))
    }
    assert max(difference, key=difference.get) == claims.CLEAREST
    assert found[4].verdict == claims.CANNOT_TELL


def test_claim_5_is_judged_on_half_cheetah_where_the_paper_makes_it() -> None:
    rows = pd.concat([runs_of("mountain-car", "cbirl", GOOD), rival_runs("mountain-car", NEVER)])
    found = by_number(claims.evaluate(rows, reps=200))
    assert (found[5].verdict, found[5].tally) == (claims.CANNOT_TELL, "0 of 3 methods, 3 cannot tell")
    rows = pd.concat(
        [runs_of(claims.CLEAREST, "cbirl", GOOD), rival_runs(claims.CLEAREST, NEVER)]
        + [runs_of(claims.CLEAREST, m, curves) for m, curves in (("bco", GOOD), ("bc", NEVER[:3]))]
    )
    found = by_number(claims.evaluate(rows, reps=200))
    assert (found[5].verdict, found[5].tally) == ("partly", "1 of 3 methods, 1 cannot tell")  # bco learns; bc: 3 runs
    assert "bc* 0.11 (3 runs: no interval)" in found[5].evidence
    short = pd.concat([runs_of(claims.CLEAREST, "cbirl", UNSTABLE), rival_runs(claims.CLEAREST, NEVER)])
    assert by_number(claims.evaluate(short, reps=200))[5].verdict == "does not hold"  # CB-IRL is not near-optimal


def test_only_the_papers_setting_counts() -> None:
    """A domain with two tasks of the paper's setting (an ablation suite) is left out; other settings never count."""
    rows = pd.concat(
        [
            runs_of("acrobot", "cbirl", GOOD),
            runs_of("acrobot", "cbirl", UNSTABLE, task="acrobot n1 k10 termination"),
            runs_of("mountain-car", "cbirl", UNSTABLE, subsample=20, task="mountain-car n1 k20"),
        ]
    )
    assert claims.evaluate(rows, reps=200) == []
    assert claims.paper_tasks(runs_of("acrobot", "cbirl", GOOD)) == {"acrobot": "acrobot n1 k10"}


def test_iqm_difference_interval_covers_its_point() -> None:
    rng = np.random.default_rng(0)
    x, y = rng.normal(0.8, 0.1, 10), rng.normal(0.5, 0.1, 10)
    point, lower, upper = claims.iqm_difference(x, y, reps=500, seed=0)
    assert lower < point < upper
    assert lower > 0  # 3 standard deviations apart with 10 runs each
    assert claims.iqm_difference(x, y, reps=500, seed=0) == (point, lower, upper)


@pytest.mark.parametrize(
    ("curve", "expected"), [([0.95, 0.4, 0.9], (1, 1)), ([0.2, 0.95, 0.6], (0, 1)), ([0.2, 0.3, 0.1], (0, 0))]
)
def test_collapse_is_falling_below_half_after_first_reaching_the_threshold(
    curve: list[float], expected: tuple[int, int]
) -> None:
    assert claims.collapses(runs_of("acrobot", "cbirl", [curve])) == expected

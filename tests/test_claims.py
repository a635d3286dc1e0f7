"""The paper's claims are judged by their written rules on synthetic runs of known outcome."""

import numpy as np
import pandas as pd
import pytest

from benchmark import claims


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


def test_cbirl_near_optimal_and_better_than_a_collapsing_gaifo_holds() -> None:
    rows = pd.concat(
        [runs_of(d, "cbirl", GOOD) for d in ("acrobot", "mountain-car")]
        + [runs_of(d, "gaifo-paper", UNSTABLE, subsample=1) for d in ("acrobot", "mountain-car")]
    )
    found = by_number(claims.evaluate(rows, reps=200))
    assert found[1].verdict == "holds on the 2 of 4 domains run"
    assert found[2].verdict == "holds" and found[2].claim.endswith("(gaifo-paper), which saw every state")
    assert found[3].verdict == "holds"
    assert "collapsed 0 of 5 vs 3 of 3" in found[3].evidence  # seeds 0, 1 and 3 reached 0.9, then fell below 0.5
    assert found[4].verdict == claims.CANNOT_TELL  # no half-cheetah-discrete runs
    assert found[5].verdict == "holds"


def test_a_worse_cbirl_does_not_hold_and_few_seeds_cannot_tell() -> None:
    rows = pd.concat([runs_of("acrobot", "cbirl", UNSTABLE), runs_of("acrobot", "gaifo", GOOD)])
    found = by_number(claims.evaluate(rows, reps=200))
    assert found[1].verdict == "does not hold"
    # no gaifo-paper: ours is the rival, and it saw what CB-IRL saw
    assert found[2].verdict == "does not hold" and found[2].claim.endswith("(gaifo), which saw the same states")
    assert 5 not in found  # cbirl is not near-optimal anywhere: nothing to compare action-level imitation with

    close = [[0.5, 0.6, 0.55 + 0.1 * (seed % 3)] for seed in range(5)]
    slightly_better = [[0.5, 0.6, 0.6 + 0.1 * (seed % 3)] for seed in range(5)]
    rows = pd.concat([runs_of("acrobot", "cbirl", slightly_better), runs_of("acrobot", "gaifo", close)])
    assert by_number(claims.evaluate(rows, reps=200))[2].verdict == claims.CANNOT_TELL  # its interval spans 0

    two_seeds = pd.concat([runs_of("acrobot", "cbirl", GOOD[:2]), runs_of("acrobot", "gaifo", UNSTABLE[:2])])
    assert {c.verdict for c in claims.evaluate(two_seeds, reps=200)} == {claims.CANNOT_TELL}


def test_claim_2_says_per_domain_what_the_rival_saw_where_the_domains_differ() -> None:
    subsample = pd.Series({"acrobot": 1, "half-cheetah-discrete": 10, "lunar-lander": 1})  # the paper's GAIfO
    assert claims.states_seen(subsample) == (
        "which saw every state on acrobot, lunar-lander; the same states on half-cheetah-discrete"
    )
    assert claims.states_seen(pd.Series({"acrobot": 5})) == "which saw every 5th state"


def test_half_cheetah_must_show_the_largest_difference() -> None:
    middling = [[0.5, 0.6, 0.6 + 0.01 * seed] for seed in range(5)]
    rows = pd.concat(
        [
            runs_of("acrobot", "cbirl", GOOD),
            runs_of("acrobot", "gaifo", middling),
            runs_of("half-cheetah-discrete", "cbirl", GOOD),
            runs_of("half-cheetah-discrete", "gaifo", UNSTABLE),
        ]
    )
    found = by_number(claims.evaluate(rows, reps=200))
    assert found[4].verdict == "holds"
    assert found[4].evidence.startswith("half-cheetah-discrete")
    assert found[5].verdict == "partly"  # gaifo still learns acrobot (0.62), not half-cheetah
    swapped = rows.assign(
        domain=rows["domain"].map({"acrobot": "half-cheetah-discrete", "half-cheetah-discrete": "acrobot"})
    )
    assert by_number(claims.evaluate(swapped, reps=200))[4].verdict == "does not hold"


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

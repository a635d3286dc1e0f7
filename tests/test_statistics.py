"""benchmark.reporting.statistics against values computed by hand on small arrays."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from benchmark.reporting import statistics


def rows_of(scores: dict[tuple[str, str, int, int], list[float]]) -> pd.DataFrame:
    """Rows from {(task, algorithm, seed, step): [scaled return of each evaluation episode]}."""
    return pd.DataFrame(
        [
            {"task": t, "algorithm": a, "seed": s, "step": step, "episode": e, "scaled_return": v, "return": 10 * v}
            | {"trajectories": 1, "subsample": 10, "privileged": a == "expert"}
            for (t, a, s, step), values in scores.items()
            for e, v in enumerate(values)
        ]
    )


ROWS = rows_of(
    {
        ("A", "x", 0, 100): [0.0, 0.0],
        ("A", "x", 0, 200): [0.2, 0.4],  # run score 0.3
        ("A", "x", 1, 100): [0.5, 0.5],
        ("A", "x", 1, 200): [0.6, 1.0],  # run score 0.8
        ("A", "expert", 0, 200): [1.0, 1.0],
        ("A", "expert", 1, 200): [0.9, 1.1],
    }
)


def test_a_run_scores_the_mean_of_its_last_evaluation() -> None:
    scores = statistics.run_scores(ROWS).set_index(["task", "algorithm", "seed"])["score"]
    assert scores[("A", "x", 0)] == pytest.approx(0.3)
    assert scores[("A", "x", 1)] == pytest.approx(0.8)
    assert scores[("A", "expert", 1)] == pytest.approx(1.0)


def test_final_scores_are_quantiles_over_every_episode_of_every_seed() -> None:
    final = statistics.final_scores(ROWS).set_index("algorithm")
    # last evaluation of x: 0.2, 0.4, 0.6, 1.0 -> median 0.5, numpy's linear quartiles 0.35 and 0.7
    assert final.loc["x", ["median", "q25", "q75"]].tolist() == pytest.approx([0.5, 0.35, 0.7])
    assert final.loc["x", "seeds"] == 2 and final.loc["x", "return"] == pytest.approx(5.5)
    assert list(final.index) == ["x", "expert"]  # privileged references after the others


def test_final_scores_list_tasks_by_the_numbers_in_their_names() -> None:
    tasks = ["b n1 k10", "a n5 k10", "b n1 k2", "b n1 k1", "b n5 k10"]
    rows = rows_of({(task, algorithm, 0, 100): [0.5] for task in tasks for algorithm in ("z", "expert", "y")})
    final = statistics.final_scores(rows)
    assert final["task"].drop_duplicates().tolist() == ["a n5 k10", "b n1 k1", "b n1 k2", "b n1 k10", "b n5 k10"]
    assert final["algorithm"].tolist()[:3] == ["y", "z", "expert"]  # within a task, privileged references last
    assert statistics.task_order("b n1 k10") > statistics.task_order("b n1 k2")


def test_iqm_is_the_mean_of_the_middle_half() -> None:
    assert statistics.iqm(np.array([[1.0], [2.0], [3.0], [4.0], [5.0], [6.0], [7.0], [100.0]])) == pytest.approx(4.5)


def test_iqm_is_rliables_float_for_float_on_every_size_and_shape() -> None:
    # bit for bit, not approx: the committed reports' IQMs and intervals must not move by a rounding
    from rliable import metrics

    rng = np.random.default_rng(0)
    for runs in range(1, 13):
        for tasks in (1, 3):
            scores = rng.normal(size=(runs, tasks)) * 10.0 ** rng.integers(-3, 4)
            scores[rng.random(scores.shape) < 0.3] = 0.5  # ties, as with runs stuck at the random policy
            assert statistics.iqm(scores) == float(metrics.aggregate_iqm(scores)), (runs, tasks)
    assert np.isnan(statistics.iqm(np.empty((0, 2))))


def test_aggregates_point_estimates_and_intervals() -> None:
    matrices = {"x": np.array([[0.0, 0.5], [1.0, 1.5], [2.0, 0.1], [0.4, 0.2]])}
    table = statistics.aggregates(matrices, reps=500, seed=0).set_index("algorithm")
    values = np.sort(matrices["x"].ravel())  # 0, .1, .2, .4, .5, 1, 1.5, 2
    assert table.loc["x", "IQM"] == pytest.approx(values[2:6].mean())
    assert table.loc["x", "median"] == pytest.approx((0.85 + 0.575) / 2)  # median over tasks of each task's mean
    assert table.loc["x", "mean"] == pytest.approx(values.mean())
    assert table.loc["x", "optimality gap"] == pytest.approx(1 - np.minimum(values, 1).mean())
    for name in statistics.AGGREGATES:
        assert table.loc["x", f"{name} lo"] <= table.loc["x", name] <= table.loc["x", f"{name} hi"]
    again = statistics.aggregates(matrices, reps=500, seed=0)
    other = statistics.aggregates(matrices, reps=500, seed=1)
    assert table.reset_index().equals(again)  # same seed, same intervals
    assert not table.reset_index().equals(other)


def test_an_algorithms_intervals_do_not_depend_on_the_other_algorithms_in_a_report() -> None:
    x = np.array([[0.0, 0.5], [1.0, 1.5], [2.0, 0.1], [0.4, 0.2], [0.9, 0.3]])
    alone = statistics.aggregates({"x": x}, reps=300, seed=0).set_index("algorithm").loc["x"]
    beside = statistics.aggregates({"w": x[::-1] + 1, "x": x}, reps=300, seed=0).set_index("algorithm").loc["x"]
    assert alone.equals(beside)
    taus = np.linspace(0, 2, 9)
    profile_alone = statistics.performance_profiles({"x": x}, taus, reps=300, seed=0)["x"][1]
    profile_beside = statistics.performance_profiles({"w": x + 1, "x": x}, taus, reps=300, seed=0)["x"][1]
    assert np.array_equal(profile_alone, profile_beside)


def test_probability_of_improvement_counts_pairs_and_ties() -> None:
    matrices = {"x": np.array([[3.0], [1.0]]), "y": np.array([[2.0], [1.0]])}
    table = statistics.probability_of_improvement(matrices)
    # pairs (x, y): (3, 2) win, (3, 1) win, (1, 2) loss, (1, 1) tie = 0.5 -> 2.5 / 4
    assert table.loc["x", "y"] == pytest.approx(0.625)
    assert table.loc["y", "x"] == pytest.approx(0.375)
    assert np.isnan(table.loc["x", "x"])


def test_curves_and_the_first_step_that_reaches_the_threshold() -> None:
    curves = statistics.learning_curves(ROWS)
    x = curves[curves["algorithm"] == "x"].set_index("step")
    assert x.loc[100, "median"] == pytest.approx(0.25) and x.loc[200, "median"] == pytest.approx(0.5)
    first = statistics.steps_to_threshold(curves, threshold=0.5).set_index("algorithm")["first step"]
    assert first["x"] == 200 and first["expert"] == 200
    assert np.isnan(statistics.steps_to_threshold(curves, threshold=0.9).set_index("algorithm").loc["x", "first step"])


def test_score_matrices_keep_algorithms_with_every_task_and_the_common_run_count() -> None:
    scores = pd.DataFrame(
        {"task": ["A", "A", "B", "A"], "algorithm": ["x", "x", "x", "y"], "seed": [0, 1, 0, 0], "score": [1, 2, 3, 4]}
    )
    matrices = statistics.score_matrices(scores, ["A", "B"])
    assert list(matrices) == ["x"]  # y has no run on B
    np.testing.assert_array_equal(matrices["x"], [[1, 3]])  # one run: B has only seed 0

"""Sweeps: list values in a suite expand into a grid of tasks and algorithm variants, as strictly validated."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from benchmark.cli import main
from benchmark.suites.spec import SuiteError, load_suite

GRID = """\
name: grid
seeds: 2
evaluation: {every: 100, episodes: 2}
tasks:
  - domain: mountain-car
    budget: 200
    demonstrations: {trajectories: [1, 5], subsample: [1, 10]}
algorithms:
  cbirl:
    sweep: {tau: [0.01, 0.5]}
  gaifo:
    demonstrations: {subsample: [2, 10]}
"""


def suite(tmp_path: Path, text: str):  # type: ignore[no-untyped-def]
    path = tmp_path / "grid.yaml"
    path.write_text(text)
    return load_suite(path)


def test_lists_expand_into_tasks_and_labelled_variants(tmp_path: Path) -> None:
    jobs = suite(tmp_path, GRID).jobs
    assert sorted({job.task for job in jobs}) == [
        "mountain-car n1 k1", "mountain-car n1 k10", "mountain-car n5 k1", "mountain-car n5 k10",
    ]  # fmt: skip
    labels = sorted({job.spec["algorithm"] for job in jobs})
    assert labels == ["cbirl[tau=0.01]", "cbirl[tau=0.5]", "gaifo[subsample=10]", "gaifo[subsample=2]"]
    taus = {job.spec["algorithm"]: job.spec["params"]["tau"] for job in jobs if job.spec.get("plugin") == "cbirl"}
    assert taus == {"cbirl[tau=0.01]": 0.01, "cbirl[tau=0.5]": 0.5}
    subsamples = {
        j.spec["algorithm"]: j.spec["demonstrations"]["subsample"] for j in jobs if "gaifo" in j.spec["algorithm"]
    }
    assert subsamples == {"gaifo[subsample=2]": 2, "gaifo[subsample=10]": 10}
    assert len([j for j in jobs if j.spec.get("plugin") == "cbirl"]) == 4 * 2 * 2  # tasks x variants x seeds


def test_a_bad_value_inside_a_list_is_blamed_with_its_line(tmp_path: Path) -> None:
    with pytest.raises(SuiteError) as caught:
        suite(tmp_path, GRID.replace("subsample: [1, 10]}", "subsample: [1, 0]}"))
    assert [str(p).split("grid.yaml:")[1] for p in caught.value.problems] == [
        "7: tasks[0].demonstrations.subsample[1]: Input should be greater than 0"
    ]
    with pytest.raises(SuiteError) as caught:
        suite(tmp_path, GRID.replace("tau: [0.01, 0.5]", "tau: [0.01, 2.0]"))
    assert [str(p).split("grid.yaml:")[1] for p in caught.value.problems] == [
        "10: algorithms.cbirl.sweep.tau: Input should be less than or equal to 1"
    ]
    with pytest.raises(SuiteError, match=r"sweep\.tau: List should have at least 1 item"):
        suite(tmp_path, GRID.replace("tau: [0.01, 0.5]", "tau: []"))


def test_validate_reports_the_grid_size(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "grid.yaml").write_text(GRID)
    assert main(["validate", str(tmp_path / "grid.yaml")]) == 0
    out = capsys.readouterr().out
    assert "4 tasks (1 written), 4 algorithms (2 entries: cbirl, gaifo), 24 jobs" in out
    (tmp_path / "one.yaml").write_text(
        "name: one\nseeds: 1\nevaluation: {every: 100, episodes: 2}\n"
        "tasks: [{domain: mountain-car, budget: 200}]\nalgorithms: {cbirl: {}}\n"
    )
    assert main(["validate", str(tmp_path / "one.yaml")]) == 0
    assert "valid; 1 task, 1 algorithm (entries: cbirl), 1 job\n" in capsys.readouterr().out


def test_a_large_grid_is_not_run_without_a_yes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys) -> None:  # type: ignore[no-untyped-def]
    import benchmark.cli

    monkeypatch.setattr(benchmark.cli, "CONFIRM_ABOVE", 10)
    (tmp_path / "grid.yaml").write_text(GRID.replace("  gaifo:\n    demonstrations: {subsample: [2, 10]}\n", ""))
    args = ["run", str(tmp_path / "grid.yaml"), "--results", str(tmp_path / "out"), "--no-report"]
    assert main(args) == 1  # stdin is no terminal here: refused, with how to go on
    assert "16 jobs to run" in capsys.readouterr().err and not (tmp_path / "out").exists()


def test_the_report_draws_score_against_each_sweep_and_tabulates_its_area(tmp_path: Path) -> None:
    from benchmark.execution.scheduler import run_suite
    from benchmark.reporting import report
    from tests.conftest import quiet

    text = GRID.replace("{trajectories: [1, 5], subsample: [1, 10]}", "{trajectories: [1, 3], subsample: [1, 5, 10]}")
    text = text.split("algorithms:")[0] + "algorithms:\n  random: {}\n  expert: {}\n  flat: {algorithm: random}\n"
    run_suite(suite(tmp_path, text), tmp_path / "out", executor="serial", console=quiet())
    built = report.build(tmp_path / "out", reps=50, generated="fixed")
    assert sorted((s["axis"], s["fixed"], [v for v, _ in s["tasks"]]) for s in built.sweeps) == [
        ("subsample", 1, [1, 5, 10]), ("subsample", 3, [1, 5, 10]), ("trajectories", 1, [1, 3]),
        ("trajectories", 5, [1, 3]), ("trajectories", 10, [1, 3]),
    ]  # fmt: skip
    assert built.areas.loc["expert"].min() > 0.9 and built.areas.loc["random"].abs().max() < 0.1
    assert set(built.limits.loc["expert"]) == {"all"} and set(built.limits.loc["random"]) == {"none"}
    report.render(built, tmp_path / "rendered")
    text = (tmp_path / "rendered" / "report.md").read_text()
    assert "## Robustness: sparser and fewer demonstrations" in text
    section = text.split("## Robustness")[1].split("\n## ")[0]
    opening = text.split("Contents: ")[0]  # the sweeps' small multiples answer the report's question: they open it
    assert "(figures/sweep-mountain-car-subsample-1.png)" in opening and "Its figures open this report." in section
    assert "| expert\\* | 1." in section  # its area
    assert "| flat | 0.00 | 0.00 | 0.00 |" in opening  # the algorithm-by-rate matrix of IQMs
    assert "Where each method stops learning" in section and "| mountain-car, n1 | mountain-car, n3 |" in section
    assert "| expert\\* | all | all |" in section and "| random | none | none |" in section


def test_a_method_learns_up_to_the_rate_before_its_first_failure() -> None:
    from benchmark.reporting import report

    sweep = {"domain": "acrobot", "axis": "subsample", "fixed": 1, "tasks": [(1, "k1"), (5, "k5"), (10, "k10")]}
    iqm = {"a": [0.9, 0.6, 0.1], "b": [0.9, 0.2, 0.8], "c": [0.4, 0.9, 0.9], "d": [0.5, 0.5, 0.5], "e": [0.9, 0.9]}
    final = pd.DataFrame(
        [
            {"algorithm": a, "task": f"k{k}", "iqm": v}
            for a, vs in iqm.items()
            for k, v in zip((1, 5, 10), vs, strict=False)
        ]
    )
    limits = report.sweep_limits(final, [sweep, {**sweep, "axis": "trajectories"}])
    # a falls at 10; b at 5, whatever it does at 10; c already on every state; d never; e did not run at k10
    assert limits["acrobot, n1"].to_dict() == {"a": "5", "b": "1", "c": "none", "d": "all"}


def test_the_cost_estimate_adds_each_measured_job_and_counts_the_others_apart(tmp_path: Path) -> None:
    import json

    from benchmark.suites import cost

    def row(registered: str, rate: float) -> dict[str, object]:
        return {
            "domain": "mountain-car",
            "task": "mountain-car n1 k10 termination",
            "registered": registered,
            "env steps per s": rate,
            "seconds": 1.0,
            "s per evaluation": 0.5,
            "episodes per evaluation": 1,
        }

    for name, rows in {"paper": [row("cbirl", 100.0)], "other": [row("cbirl", 1.0), row("gaifo", 50.0)]}.items():
        (tmp_path / name).mkdir()
        (tmp_path / name / "cost.json").write_text(json.dumps({"rows": rows}))
    jobs = suite(tmp_path, GRID.replace("seeds: 2", "seeds: 1")).jobs  # 8 cbirl jobs, 4 gaifo (one variant per task)
    table, paths = cost.tables(tmp_path)
    assert [path.parent.name for path in paths] == ["paper", "other"]
    assert table["mountain-car", "cbirl"]["env steps per s"] == 100  # the paper suite's table wins
    # 200 steps at 100/s (cbirl) or 50/s (gaifo), and 2 evaluations of 2 episodes at 0.5 s per episode
    assert cost.estimate(jobs, table) == pytest.approx(((8 * (2 + 2) + 4 * (4 + 2)) / 3600, 12, 12))
    table.pop(("mountain-car", "gaifo"))
    assert cost.estimate(jobs, table)[1:] == (8, 12)
    # measured on 1 trajectory at every 10th state; the tasks n1 k1, n5 k10 and n5 k1 hold 10, 5 and 50 times as many
    assert sorted(cost.demonstration_growth(jobs, table)) == [5, 5, 10, 10, 50, 50]
    line = cost.summary(jobs, tmp_path)  # gaifo measured again: 3 of its 4 jobs also imitate more
    assert line.startswith("about 0.0 CPU-hours for 12 jobs (from ")
    assert line.endswith(
        f"{tmp_path.name}/paper/cost.json, {tmp_path.name}/other/cost.json); 9 of them imitate up to 50x the"
        " demonstration states measured, which costs more for methods whose reward scans them"
    )
    # gaifo unmeasured, `rl` measured at 0.1 steps/s: its cost on the same budgets is the floor of gaifo's 4 jobs
    (tmp_path / "other" / "cost.json").write_text(json.dumps({"rows": [row("rl", 0.1)]}))
    floor = 4 * (200 / 0.1 + 2) / 3600  # 2.2
    line = cost.summary(jobs, tmp_path)
    assert f", 4 not measured (at least {floor:.1f} CPU-hours for 4 of them: `rl`'s cost on their budgets" in line

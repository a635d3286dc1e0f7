"""`bench report --with`: shipped rows of the same task and protocol beside a user's own, and nothing else."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from benchmark import cli
from benchmark.execution.scheduler import run_suite
from benchmark.reporting import report
from benchmark.results import shipped
from benchmark.results.store import Store
from benchmark.suites.spec import load_suite
from tests.conftest import quiet

SUITE = """\
name: {name}
seeds: 2
evaluation: {{every: 200, episodes: 2}}
tasks:
  - {{domain: mountain-car, budget: {budget}, demonstrations: {{trajectories: 1, subsample: 10}}}}
algorithms:
{algorithms}
"""


def results(folder: Path, name: str, algorithms: str, budget: int = 400) -> Path:
    folder.mkdir()
    (folder / "suite.yaml").write_text(SUITE.format(name=name, budget=budget, algorithms=algorithms))
    run_suite(load_suite(folder / "suite.yaml"), folder / "results", executor="serial", console=quiet())
    return folder


@pytest.fixture(scope="module")
def folders(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("shipped")
    return {
        "shipped": results(root / "shipped", "reference", "  random: {}\n  expert: {}"),  # a reports/<suite>/
        "other budget": results(root / "other", "reference-600", "  random: {}", budget=600),
        "mine": results(root / "mine", "mine", "  test-greedy: {}\n  random: {}") / "results",
    }


def test_shipped_rows_of_the_same_task_stand_beside_mine(folders: dict[str, Path]) -> None:
    built = report.build(folders["mine"], reps=50, references=[folders["shipped"]])
    final = built.final.set_index("algorithm")
    assert sorted(final.index) == ["expert", "random", "test-greedy"]
    assert set(built.rows.loc[built.rows["algorithm"] == "random", "suite"]) == {"mine"}  # my own runs stand
    assert set(built.rows.loc[built.rows["algorithm"] == "expert", "suite"]) == {"reference"}
    assert built.references_added == [f"mountain-car n1 k10: expert from {folders['shipped']}"]
    assert built.missing == [] and built.failed == []
    versus = built.versus.set_index("yours")
    assert list(versus.index) == ["random", "test-greedy"] and set(versus["reference"]) == {"expert"}
    assert versus.loc["random", "p"] == 0 and versus.loc["random", "diff"] < -0.9  # random never beats the expert
    assert (versus["runs"] == 2).all()  # so the report shows no interval
    assert built.references_unequal == []
    out = folders["mine"].parent / "versus"
    report.render(built, out)
    assert "| mountain-car n1 k10 | random | expert | 0.00 (no CI) | -1.0" in (out / "report.md").read_text()


def test_another_protocol_is_refused_with_what_differs(folders: dict[str, Path], capsys: pytest.CaptureFixture) -> None:
    built = report.build(folders["mine"], reps=50, references=[folders["other budget"]])
    assert sorted(built.final["algorithm"]) == ["random", "test-greedy"]
    (refused,) = built.references_refused
    assert "mountain-car n1 k10: another protocol (budget 400 here, 600 there)" in refused
    out = folders["mine"].parent / "report"
    assert cli.main(["report", str(folders["mine"]), "--with", str(folders["other budget"]), "--out", str(out)]) == 0
    assert "refused:" in capsys.readouterr().err
    assert "**refused**" in (out / "report.md").read_text()


def test_references_made_by_an_older_harness_stand_beside_mine_only_where_their_code_is_equivalent(
    folders: dict[str, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Shipped rows made before a harness change that `bench reproduce --accept` proved exact are this checkout's
    protocol (the README's recipe, `--with reports/cbirl-paper-fast`, once refused every row for it); rows of an
    older harness with no such record are refused."""
    import json
    import shutil

    from benchmark.results import equivalence

    older = tmp_path / "older"
    shutil.copytree(folders["shipped"], older)
    currents = set()
    for path in (older / "results" / "_jobs").glob("*.parquet"):
        record = pd.read_parquet(path)
        currents |= set(record.loc[record["algorithm"] == "expert", "code"])  # made by this checkout
        parts = [json.loads(p) | {"harness": "older-harness"} for p in record["code_parts"]]
        record["code_parts"], record["code"] = [json.dumps(p) for p in parts], "older-code"
        record.to_parquet(path)
    refused = report.build(folders["mine"], reps=50, references=[older])
    assert sorted(refused.final["algorithm"]) == ["random", "test-greedy"]
    assert "another protocol (harness" in refused.references_refused[0]
    (current,) = currents
    record = {"algorithm": "expert", "stored": "older-code", "current": current}
    monkeypatch.setattr(equivalence, "records", lambda: [record])
    placed = report.build(folders["mine"], reps=50, references=[older])
    assert sorted(placed.final["algorithm"]) == ["expert", "random", "test-greedy"]
    assert placed.references_refused == [] and placed.stale == []


def test_an_untuned_method_beside_tuned_references_is_named(folders: dict[str, Path], tmp_path: Path) -> None:
    """--with reports/tuned sets a user's defaults against tuned references: the report says so, method by method."""
    import json
    import shutil

    tuned = tmp_path / "tuned"
    shutil.copytree(folders["shipped"], tuned)
    study = {"trials": 10, "pruned": 0, "finished": 10, "seeds": [5, 6], "steps_per_job": 400}
    study |= {"suite": "reference", "task": "mountain-car n1 k10"}
    for path in (tuned / "results" / "_jobs").glob("*.parquet"):
        record = pd.read_parquet(path)
        record["spec"] = [json.dumps(json.loads(spec) | {"tuned": study}) for spec in record["spec"]]
        record.to_parquet(path)
    built = report.build(folders["mine"], reps=50, references=[tuned])
    assert "expert" in set(built.final["algorithm"])
    assert built.references_unequal == [
        "mountain-car n1 k10: test-greedy is not tuned; the references beside it were tuned on 10 trials of up to 2 "
        "seeds x 400 steps (bench tune)"
    ]  # random, a reference itself, is not named
    assert report.build(folders["mine"], reps=50, references=[folders["shipped"]]).references_unequal == []


def test_a_method_that_learns_with_another_learner_than_the_references_is_named(tmp_path: Path) -> None:
    ppo = "{learner: PPO, hyperparameters: {n_steps: %d}}"
    theirs = results(tmp_path / "theirs", "reference", f"  rl: {{params: {ppo % 64}}}")
    mine = results(
        tmp_path / "mine",
        "mine",
        f"  nearest-progress: {{params: {ppo % 128}}}\n  same: {{algorithm: nearest-progress, params: {ppo % 64}}}",
    )
    built = report.build(mine / "results", reps=50, references=[theirs])
    assert built.references_unequal == [
        "mountain-car n1 k10: nearest-progress learns with another learner than the references' rl (hyperparameters "
        "{'n_steps': 128} here, {'n_steps': 64} for the references)"
    ]  # `same`, with the references' learner, is not named


def test_compare_reads_a_shipped_report_folder(folders: dict[str, Path]) -> None:
    from benchmark.reporting.compare import load_rows

    assert set(load_rows(folders["shipped"])["algorithm"]) == {"random", "expert"}


SHIPPED = sorted(p.parent for p in (Path(__file__).resolve().parent.parent / "reports").glob("*/report.md"))


@pytest.mark.parametrize("folder", SHIPPED, ids=[p.name for p in SHIPPED])
def test_every_committed_report_ships_the_results_it_was_made_from(folder: Path) -> None:
    """`--with reports/<suite>` needs the results folder in a clean clone, and the report's rows must be its rows."""
    results = shipped.results_folder(folder)
    assert (results / "_plan.json").is_file(), f"{folder.name}: no results folder beside the report"
    rows = Store(results).rows()
    assert not rows.empty
    assert sorted(rows["job_id"].unique()) == sorted(pd.read_parquet(folder / "rows.parquet")["job_id"].unique())
    assert not list(results.glob("_checkpoints/*")), "checkpoints are scratch, not results"


@pytest.mark.parametrize("folder", SHIPPED, ids=[p.name for p in SHIPPED])
def test_every_stored_job_is_still_a_job_of_its_suite(folder: Path) -> None:
    """The built-in suite of a committed results folder still gives every stored job's id: a change to a suite or to
    an algorithm's parameters (a new one must be `omit_at_default`) that renamed them would make `bench run` set the
    reference results aside as no longer in the suite and rerun them all."""
    suite_file = Path(__file__).resolve().parent.parent / "benchmark" / "suites" / f"{folder.name}.yaml"
    if not suite_file.is_file():
        pytest.skip(f"{folder.name} is not a built-in suite")
    stored = set(Store(shipped.results_folder(folder)).records()["job_id"])
    assert stored <= {job.id for job in load_suite(suite_file).jobs}


def test_the_readmes_default_against_tuned_figures_are_bench_compares() -> None:
    """Each figure `method` A -> B (+C [L, U]) of the README's Tuning bullet is `bench compare reports/cbirl-paper-fast
    reports/tuned --tuned`'s row of that method on one task, to the printed digits (the README once printed a waifo
    row that no comparison gave)."""
    import re

    from benchmark.reporting.compare import compare, load_rows

    root = Path(__file__).resolve().parent.parent
    readme = " ".join((root / "README.md").read_text().split())
    bullet = readme[readme.index("- **Tuning**") :].split(" - **")[0]
    number = r"([+-]?\d+\.\d\d)"
    figures = re.findall(rf"`([\w-]+)` {number} -> {number} \({number} \[{number}, {number}\]\)", bullet)
    assert figures, "no default -> tuned figures found in the README's Tuning bullet"
    table = compare(load_rows(root / "reports/cbirl-paper-fast"), load_rows(root / "reports/tuned"), tuned=True)
    printed = {
        (r["algorithm"], f"{r['baseline']:.2f}", f"{r['candidate']:.2f}", f"{r['change']:+.2f}",
         f"{r['change lo']:+.2f}", f"{r['change hi']:+.2f}")
        for r in table.to_dict("records") if r["verdict"] == "ok"
    }  # fmt: skip
    for figure in figures:
        assert figure in printed, f"README: {figure} is no row of bench compare --tuned"

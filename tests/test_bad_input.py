"""Bad input gets one line that names the file or key and what to do, with an exit status of its own, and loses
nothing: damaged store files, an unusable results folder, a budget no machine could evaluate, an env whose package is
missing, an edited dataset manifest."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import gymnasium as gym
import pandas as pd
import pytest

from benchmark.cli import EXIT_REFUSED, EXIT_RESULTS_UNUSABLE, main
from benchmark.data import datasets
from benchmark.suites.spec import SuiteError, parse_suite

SUITE = """\
name: bad-input
seeds: 2
evaluation: {every: 100, episodes: 2}
tasks:
  - {domain: mountain-car, budget: 100}
algorithms:
  random: {}
"""


def suite(tmp_path: Path, algorithms: str = "  random: {}\n") -> Path:
    path = tmp_path / "suite.yaml"
    path.write_text(SUITE.replace("  random: {}\n", algorithms))
    return path


def run(path: Path, results: Path) -> int:
    return main(["run", str(path), "--results", str(results), "--no-report", "--executor", "serial"])


def test_damaged_store_files_are_skipped_by_readers_and_set_aside_by_the_next_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path, results = suite(tmp_path), tmp_path / "out"
    assert run(path, results) == 0
    record = sorted((results / "_jobs").glob("*.parquet"))[0]
    rows = results / record.name
    kept = sorted(set(results.glob("*.parquet")) - {rows})[0].read_bytes()
    for damaged in (record, rows, results / "_plan.json"):
        damaged.write_bytes(damaged.read_bytes()[:20])  # truncated
    capsys.readouterr()
    assert main(["status", str(results)]) == 1  # damaged files are not a settled store
    assert main(["report", str(results), "--out", str(tmp_path / "report")]) == 0
    out = capsys.readouterr().out
    assert out.count("unreadable, skipped") == 2 * 3 and "Traceback" not in out
    assert run(path, results) == 0
    assert sorted(p.name for p in (results / "_corrupt").rglob("*")) == sorted(
        ["_jobs", record.name, rows.name, "_plan.json"]
    )
    assert len(pd.read_parquet(results)) == 2 * 2 and kept in [p.read_bytes() for p in results.glob("*.parquet")]


def test_done_and_failed_records_read_as_one_table(tmp_path: Path) -> None:
    path, results = suite(tmp_path, "  random: {}\n  test-crash: {}\n"), tmp_path / "out"
    assert run(path, results) == 1  # jobs failed
    records = pd.read_parquet(results / "_jobs")
    assert sorted(records["status"]) == ["done"] * 2 + ["failed"] * 2


def test_status_prints_a_failed_jobs_traceback_when_asked(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path, results = suite(tmp_path, "  test-crash: {}\n"), tmp_path / "out"
    assert run(path, results) == 1
    capsys.readouterr()
    assert main(["status", str(results)]) == 1
    assert "planted failure" in capsys.readouterr().out  # the error, in one line
    assert main(["status", str(results), "--traceback"]) == 1
    shown = capsys.readouterr().out
    assert "Traceback (most recent call last)" in shown and 'raise RuntimeError("planted failure")' in shown


def test_a_results_folder_that_cannot_be_written_exits_with_its_own_status(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "a-file").write_text("")
    assert run(suite(tmp_path), tmp_path / "a-file" / "out") == EXIT_RESULTS_UNUSABLE
    err = capsys.readouterr().err
    assert "cannot write results here" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_a_budget_evaluated_too_often_is_refused_before_it_runs() -> None:
    text = SUITE.replace("every: 100", "every: 1").replace("budget: 100}", "budget: 1000000000000}")
    with pytest.raises(SuiteError, match=r"big.yaml:3: evaluation.every: .* at most 100,000 \(raise `every`\)"):
        parse_suite(text, Path("big.yaml"))


def test_a_registered_env_whose_package_is_missing_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    gym.register("BenchMissing-v0", entry_point="no_such_package.envs:Env")
    try:
        assert main(["datasets", "build", "BenchMissing-v0", "--horizon", "10"]) == EXIT_REFUSED
    finally:
        del gym.registry["BenchMissing-v0"]
    err = capsys.readouterr().err
    assert "No module named 'no_such_package'" in err and "install the package" in err and "Traceback" not in err


def test_an_edited_reference_return_is_refused_like_an_edited_data_file(tmp_path: Path) -> None:
    shutil.copytree(datasets.default_root() / "mountain-car", tmp_path / "mountain-car")
    manifest_path = tmp_path / "mountain-car" / "manifest.json"
    manifest = json.loads(manifest_path.read_text())
    assert datasets.load("mountain-car", tmp_path).expert_return == manifest["references"]["expert"]["mean"]
    manifest["references"]["expert"]["mean"] += 10  # another scale for every return, same data files
    manifest_path.write_text(json.dumps(manifest))
    with pytest.raises(datasets.DatasetError, match=r"manifest\.json: edited since it was built"):
        datasets.load("mountain-car", tmp_path)

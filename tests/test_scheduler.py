"""Scheduler, store and CLI end to end: resume after kill -9, failures recorded, identical rows across executors."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
import pytest

from benchmark.cli import main
from benchmark.execution.scheduler import run_suite
from benchmark.results.store import Store
from benchmark.suites.spec import SuiteError, load_suite
from tests.conftest import SUITE, alive, quiet


def bench(*args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "benchmark.cli", *args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )


def children(pid: int) -> set[int]:
    found = set()
    for task in Path(f"/proc/{pid}/task").iterdir():
        found |= {int(c) for c in (task / "children").read_text().split()}
    return found


@pytest.mark.parametrize("executor", ["serial", "process"])
def test_kill_9_then_rerun_completes_without_duplicate_or_lost_rows(tmp_path: Path, executor: str) -> None:
    suite, results = tmp_path / "suite.yaml", tmp_path / "results"
    suite.write_text(SUITE)
    first = bench("run", str(suite), "--results", str(results), "--executor", executor)
    deadline = time.time() + 120
    while not list((results / "_jobs").glob("*.parquet")) and time.time() < deadline:
        time.sleep(0.05)
    workers = children(first.pid)
    os.kill(first.pid, signal.SIGKILL)
    first.wait()
    finished_before = len(list((results / "_jobs").glob("*.parquet")))
    assert 1 <= finished_before < 6
    deadline = time.time() + 10
    while any(alive(w) for w in workers) and time.time() < deadline:
        time.sleep(0.1)
    assert not any(alive(w) for w in workers), "orphaned workers outlived the killed driver"

    second = bench("run", str(suite), "--results", str(results), "--executor", executor)
    output = second.communicate(timeout=300)[0]
    assert second.returncode == 0, output
    assert f"{finished_before} already done" in output
    rows = pd.read_parquet(results)
    assert len(rows) == 6 * 2 * 2  # 6 jobs x 2 evaluations x 2 episodes
    assert not rows.duplicated(["job_id", "step", "episode"]).any()
    assert not list(results.rglob(".tmp-*"))  # no half-written file left behind


def test_a_file_half_written_when_the_driver_died_is_ignored_and_removed(tmp_path: Path) -> None:
    path = tmp_path / "suite.yaml"
    path.write_text(
        SUITE.replace("seeds: 3", "seeds: 1").replace(
            "  rl: {params: {learner: PPO, hyperparameters: {n_steps: 128, batch_size: 64}}}\n", ""
        )
    )
    results = tmp_path / "out"
    (results / "_jobs").mkdir(parents=True)
    for folder in (results, results / "_jobs"):
        (folder / ".tmp-killed.partial").write_bytes(b"PAR1 truncated")
    summary = run_suite(load_suite(path), results, executor="serial", console=quiet())
    assert summary.done == 1 and not list(results.rglob(".tmp-*"))
    assert len(pd.read_parquet(results)) == 2 * 2


def test_a_failing_job_is_recorded_and_the_others_finish(tmp_path: Path) -> None:
    path = tmp_path / "suite.yaml"
    path.write_text(
        SUITE.replace(
            "  rl: {params: {learner: PPO, hyperparameters: {n_steps: 128, batch_size: 64}}}", "  test-crash: {}"
        )
    )
    summary = run_suite(load_suite(path), tmp_path / "out", executor="serial", console=quiet())
    assert (summary.done, summary.failed) == (3, 3)
    records = Store(tmp_path / "out").records()
    crashed = records[records["algorithm"] == "test-crash"]
    assert set(crashed["status"]) == {"failed"}
    assert all("planted failure" in tb for tb in crashed["traceback"])
    assert crashed["commit"].notna().all() and crashed["versions"].str.contains("torch").all()
    assert set(pd.read_parquet(tmp_path / "out")["algorithm"]) == {"random"}
    again = run_suite(load_suite(path), tmp_path / "out", executor="serial", console=quiet())
    assert (again.skipped, again.failed) == (3, 3)  # only the failed jobs are rerun


def test_process_and_serial_executors_give_identical_rows(tmp_path: Path) -> None:
    path = tmp_path / "suite.yaml"
    path.write_text(SUITE.replace("seeds: 3", "seeds: 1"))
    suite = load_suite(path)
    run_suite(suite, tmp_path / "serial", executor="serial", console=quiet())
    run_suite(suite, tmp_path / "process", executor="process", workers=2, console=quiet())
    columns = ["job_id", "step", "episode", "return", "scaled_return"]
    serial = pd.read_parquet(tmp_path / "serial")[columns].sort_values(columns[:3]).reset_index(drop=True)
    process = pd.read_parquet(tmp_path / "process")[columns].sort_values(columns[:3]).reset_index(drop=True)
    pd.testing.assert_frame_equal(serial, process)


def test_a_changed_spec_runs_anew_and_old_rows_are_set_aside(tmp_path: Path) -> None:
    path = tmp_path / "suite.yaml"
    path.write_text(
        SUITE.replace("  rl: {params: {learner: PPO, hyperparameters: {n_steps: 128, batch_size: 64}}}\n", "")
    )
    run_suite(load_suite(path), tmp_path / "out", executor="serial", console=quiet())
    path.write_text(path.read_text().replace("episodes: 2", "episodes: 3"))
    summary = run_suite(load_suite(path), tmp_path / "out", executor="serial", console=quiet())
    assert summary.skipped == 0 and summary.done == 3
    assert len(pd.read_parquet(tmp_path / "out")) == 3 * 2 * 3
    assert len(list((tmp_path / "out" / "_superseded").glob("*.parquet"))) == 3
    # their records and diagnostics go with them: the job table holds the suite's jobs only
    assert len(pd.read_parquet(tmp_path / "out" / "_jobs")) == 3
    assert len(list((tmp_path / "out" / "_superseded" / "_jobs").glob("*.parquet"))) == 3
    assert len(list((tmp_path / "out" / "_superseded" / "_diagnostics").glob("*.parquet"))) == 3


def test_cli_refuses_a_bad_suite_without_traceback(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "bad.yaml"
    path.write_text(SUITE.replace("budget: 1000", "budget: -5"))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}:5: tasks[0].budget" in err and "Traceback" not in err
    assert main(["run", str(path), "--results", str(tmp_path / "r")]) == 2
    assert not (tmp_path / "r").exists()


def test_cli_status_lists_failed_and_missing_jobs(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "suite.yaml"
    path.write_text(
        SUITE.replace(
            "  rl: {params: {learner: PPO, hyperparameters: {n_steps: 128, batch_size: 64}}}", "  test-crash: {}"
        )
    )
    run_suite(load_suite(path), tmp_path / "out", executor="serial", console=quiet())
    Store(tmp_path / "out").record_path(load_suite(path).jobs[0].id).unlink()
    assert main(["status", str(tmp_path / "out")]) == 1
    out = capsys.readouterr().out
    assert "2 done (0 of them stale), 3 failed, 1 missing" in out and "planted failure" in out


def test_cli_status_of_a_planned_folder_before_any_job_ran(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "suite.yaml"
    path.write_text(SUITE)
    jobs = load_suite(path).jobs
    Store(tmp_path / "out").write_plan(jobs)
    assert main(["status", str(tmp_path / "out")]) == 1
    out = capsys.readouterr().out
    assert f"{len(jobs)} jobs: 0 done (0 of them stale), 0 failed, {len(jobs)} missing" in out
    assert out.count("\nmissing ") == len(jobs)  # one line per job


def test_training_diagnostics_are_stored_beside_the_rows(tmp_path: Path, chain_datasets: Path) -> None:
    path = tmp_path / "suite.yaml"
    path.write_text("""\
name: diagnostics
seeds: [0]
evaluation: {every: 256, episodes: 1}
tasks:
  - {domain: BenchChain-v0, budget: 512, horizon: 30, demonstrations: {trajectories: 1, subsample: 3}}
algorithms:
  cbirl: {params: {pretrain_epochs: 2, learner: PPO, hyperparameters: {n_steps: 128, batch_size: 64}}}
""")
    suite = load_suite(path, chain_datasets)
    run_suite(suite, tmp_path / "out", executor="serial", dataset_root=chain_datasets, console=quiet())
    store = Store(tmp_path / "out")
    (record,) = store.records().to_dict("records")
    assert record["status"] == "done" and record["error"] is None
    diagnostics = store.diagnostics()
    assert set(diagnostics["job_id"]) == {suite.jobs[0].id}
    names = set(diagnostics["name"])
    assert {"equality_net/loss", "learner/value_loss"} <= names  # CB-IRL's own and its learner's
    losses = diagnostics[diagnostics["name"] == "equality_net/loss"]
    assert len(losses) == 1 + 512 // 30 and losses["step"].is_monotonic_increasing  # pretraining, every episode
    # drawn in the report when asked, and written for TensorBoard
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    from benchmark.reporting import report

    built = report.build(tmp_path / "out", reps=50, diagnostics=True)
    report.render(built, tmp_path / "report")
    assert "## Training diagnostics" in (tmp_path / "report" / "report.md").read_text()
    assert (tmp_path / "report" / "figures" / "diagnostics-benchchain-v0-n1-k3-cbirl.png").is_file()
    assert report.write_tensorboard(tmp_path / "out", tmp_path / "tb") == 1
    (run,) = (tmp_path / "tb").iterdir()
    events = EventAccumulator(str(run))
    events.Reload()
    assert [e.value for e in events.Scalars("equality_net/loss")] == pytest.approx(losses["value"].tolist())


def test_a_selection_runs_part_of_a_suite_with_the_jobs_own_identities(tmp_path: Path) -> None:
    path = tmp_path / "suite.yaml"
    path.write_text(SUITE)
    suite = load_suite(path)
    part = suite.select(algorithms=["random"], seeds=[0, 2])
    assert sorted(job.spec["seed"] for job in part) == [0, 2] and {j.id for j in part} <= {j.id for j in suite.jobs}
    summary = run_suite(suite, tmp_path / "out", executor="serial", console=quiet(), only=part)
    assert (summary.total, summary.done) == (2, 2)
    assert Store(tmp_path / "out").done_ids() == {job.id for job in part}
    everything = run_suite(suite, tmp_path / "out", executor="serial", console=quiet())
    assert (everything.skipped, everything.done) == (2, 4)  # the selection's jobs are the suite's: not rerun
    with pytest.raises(SuiteError, match="--algorithm: gaifo not in this suite"):
        suite.select(algorithms=["gaifo"])


def test_an_unknown_executor_is_refused_and_a_registered_one_is_used(tmp_path: Path) -> None:
    from benchmark.execution.executors import ExecutorError, register_executor, run_serial

    path = tmp_path / "suite.yaml"
    path.write_text(SUITE.replace("seeds: 3", "seeds: 1"))
    with pytest.raises(ExecutorError, match="unknown executor 'slurm'; known: process, ray, serial"):
        run_suite(load_suite(path), tmp_path / "out", executor="slurm", console=quiet())
    used = []

    @register_executor("test-recording")
    def recording(jobs, options):  # type: ignore[no-untyped-def]
        used.extend(job.id for job in jobs)
        return run_serial(jobs, options)

    summary = run_suite(load_suite(path), tmp_path / "out", executor="test-recording", console=quiet())
    assert summary.done == 2 and len(used) == 2


@pytest.mark.parametrize("executor", ["serial", "process"])
def test_a_job_leaves_nothing_in_the_temp_dir(tmp_path: Path, executor: str) -> None:
    temp = Path(tempfile.gettempdir())  # this test's own, empty (conftest's own_temp_dir), the workers' too
    assert list(temp.iterdir()) == []
    (tmp_path / "suite.yaml").write_text(
        "name: litter\nseeds: [0]\nevaluation: {every: 500, episodes: 1}\n"
        "tasks:\n  - {domain: mountain-car, budget: 500}\nalgorithms:\n  density: {}\n"
    )
    summary = run_suite(load_suite(tmp_path / "suite.yaml"), tmp_path / "out", executor=executor, console=quiet())
    assert summary.done == 1
    assert list(temp.iterdir()) == []  # imitation's density logger made its folder in the job's own temp dir
    assert tempfile.gettempdir() == str(temp)  # and the driver's is its own again

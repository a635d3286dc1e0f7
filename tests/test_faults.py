"""Every way a run can die costs only the jobs in flight: timeouts, killed workers, Ctrl-C, damaged files, and a
second run on the same results folder."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest

from benchmark.cli import main
from benchmark.execution.scheduler import run_suite
from benchmark.results.store import Store
from benchmark.suites.spec import load_suite
from tests.conftest import alive, quiet

pytestmark = pytest.mark.slow  # processes, kills, Ray, whole learning runs

SUITE = """\
name: faults
seeds: {seeds}
evaluation: {{every: {every}, episodes: 2}}
execution: {execution}
tasks:
  - {{domain: mountain-car, budget: {budget}}}
algorithms:
  random: {{}}
  rl: {{params: {{learner: PPO, hyperparameters: {{n_steps: 128, batch_size: 64}}}}}}
"""


def suite_file(tmp_path: Path, seeds: int = 1, budget: int = 1000, execution: str = "{}", every: int = 500) -> Path:
    path = tmp_path / "suite.yaml"
    path.write_text(SUITE.format(seeds=seeds, budget=budget, execution=execution, every=every))
    return path


def workers_of(pid: int) -> list[int]:
    """Pool workers (spawned interpreters) among the children of `pid`."""
    found = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        for child in (task / "children").read_text().split():
            cmdline = Path(f"/proc/{child}/cmdline").read_bytes()
            if b"spawn_main" in cmdline and b"resource_tracker" not in cmdline:
                found.append(int(child))
    return found


@pytest.mark.parametrize("executor", ["serial", "process", "ray"])
def test_a_job_past_its_timeout_is_stopped_and_recorded_as_failed(tmp_path: Path, executor: str) -> None:
    if executor == "ray":
        pytest.importorskip("ray")
    path = suite_file(tmp_path, budget=1_000_000, execution="{timeout: 8}", every=500_000)
    started = time.time()
    summary = run_suite(load_suite(path), tmp_path / "out", executor=executor, console=quiet())
    # Far below the 20 minutes of the whole job: it was stopped. Ray starts slowly (150 s beside two busy cores).
    assert time.time() - started < 300
    assert (summary.done, summary.failed) == (1, 1)
    records = Store(tmp_path / "out").records().set_index("algorithm")
    assert "JobTimeout: stopped after the suite's per-job timeout of 8 s" in records.loc["rl", "error"]
    assert records.loc["random", "status"] == "done"


@pytest.mark.parametrize("retries", [0, 1])
def test_a_killed_worker_costs_one_attempt_of_one_job(tmp_path: Path, retries: int) -> None:
    path = suite_file(tmp_path, budget=30_000, execution=f"{{retries: {retries}}}", every=15_000)
    killed: list[int] = []

    def kill_a_busy_worker() -> None:
        deadline = time.time() + 120
        while not list((tmp_path / "out" / "_jobs").glob("*.parquet")) and time.time() < deadline:
            time.sleep(0.1)  # the one worker has finished `random` and now trains `rl`
        time.sleep(1)
        (worker,) = workers_of(os.getpid())
        os.kill(worker, signal.SIGKILL)
        killed.append(worker)

    killer = threading.Thread(target=kill_a_busy_worker)
    killer.start()
    summary = run_suite(load_suite(path), tmp_path / "out", executor="process", workers=1, console=quiet())
    killer.join()
    assert killed
    records = Store(tmp_path / "out").records().set_index("algorithm")
    if retries:
        assert (summary.done, summary.failed) == (2, 0)  # rerun on a fresh worker
    else:
        assert (summary.done, summary.failed) == (1, 1)
        assert "worker died 1 times" in records.loc["rl", "error"]


@pytest.mark.parametrize(
    "stop, to_group, status",
    [
        (signal.SIGINT, True, 130),  # a terminal's Ctrl-C: the whole process group
        (signal.SIGTERM, False, 143),  # `kill PID` of a run in the background, which ignores SIGINT
    ],
)
def test_ctrl_c_or_sigterm_stops_cleanly_keeping_what_finished(
    tmp_path: Path, stop: signal.Signals, to_group: bool, status: int
) -> None:
    # Jobs start in the suite's order, so the rl jobs have only just begun when the third random job ends and the
    # signal comes; at 2,000 steps the rerun that completes them is short.
    path, results = suite_file(tmp_path, seeds=3, budget=2_000, every=1_000), tmp_path / "out"
    command = [sys.executable, "-m", "benchmark.cli", "run", str(path), "--results", str(results), "--no-report"]
    # A test before this one may leave SIGINT ignored in pytest (Ray does), and a child inherits that: a user's shell
    # does not, so the run starts with the default disposition.
    run = subprocess.Popen(
        command,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.time() + 120
    while len(list((results / "_jobs").glob("*.parquet"))) < 3 and time.time() < deadline:  # the random jobs
        time.sleep(0.05)
    workers = workers_of(run.pid)
    (os.killpg if to_group else os.kill)(run.pid, stop)
    output = run.communicate(timeout=60)[0]
    assert run.returncode == status, output
    assert ("interrupted" if stop == signal.SIGINT else "terminated") in output and "Traceback" not in output
    done = Store(results).done_ids()
    assert 3 <= len(done) < 6
    time.sleep(1)
    assert not any(alive(w) for w in workers)
    assert not list(results.rglob(".tmp-*"))
    assert main(["run", str(path), "--results", str(results), "--no-report"]) == 0
    rows = pd.read_parquet(results)
    assert len(rows) == 6 * 2 * 2 and not rows.duplicated(["job_id", "step", "episode"]).any()


def test_pool_workers_leave_ctrl_c_to_the_driver() -> None:
    """Ctrl-C signals the whole process group. A worker it killed inside pebble's channel lock left the driver 60 s
    waiting for that lock (one CI run in many), so workers ignore SIGINT and the driver stops them."""
    probe = "import os, signal; from benchmark.execution.executors import _init_worker; _init_worker(os.getppid()); "
    probe += "print(signal.getsignal(signal.SIGINT) is signal.SIG_IGN)"
    shown = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout
    assert shown.strip() == "True"


def test_damaged_result_files_are_set_aside_and_their_jobs_rerun(tmp_path: Path) -> None:
    path, results = suite_file(tmp_path, seeds=3), tmp_path / "out"
    path.write_text(
        path.read_text().replace(
            "  rl: {params: {learner: PPO, hyperparameters: {n_steps: 128, batch_size: 64}}}\n", ""
        )
    )
    assert run_suite(load_suite(path), results, executor="serial", console=quiet()).done == 3
    rows_file, record_file, kept = sorted(results.glob("*.parquet"))
    rows_file.write_bytes(rows_file.read_bytes()[:100])  # truncated
    (results / "_jobs" / record_file.name).write_bytes(b"not parquet at all")  # overwritten
    kept_bytes = kept.read_bytes()
    summary = run_suite(load_suite(path), results, executor="serial", console=quiet())
    assert (summary.skipped, summary.done) == (1, 2)  # the two damaged jobs reran, the third was kept
    assert kept.read_bytes() == kept_bytes
    assert sorted(p.name for p in (results / "_corrupt").rglob("*.parquet")) == sorted(
        [rows_file.name, record_file.name]
    )
    assert len(pd.read_parquet(results)) == 3 * 2 * 2


def test_a_second_run_on_the_same_results_is_refused_and_a_stale_lock_is_not(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path, results = suite_file(tmp_path), tmp_path / "out"
    with Store(results).lock():
        assert (
            main(["run", str(path), "--results", str(results), "--no-report"]) == 3
        )  # the results folder is in use: unusable, not a refused suite
    err = capsys.readouterr().err
    assert "another `bench run` is writing these results" in err and f"pid {os.getpid()}" in err
    # a lock file left by a run that died (kill -9) holds no flock: the next run goes ahead
    (results / "_lock").write_text("pid 999999 on elsewhere, since long ago")
    assert main(["run", str(path), "--results", str(results), "--no-report"]) == 0

"""The Ray executor on a real local Ray instance (Ray has no local mode): rows identical to the process executor's,
and nothing of Ray left running afterwards."""

from __future__ import annotations

import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest

from benchmark.execution.scheduler import run_suite
from benchmark.results.store import Store
from benchmark.suites.spec import load_suite
from tests.conftest import SUITE, quiet

pytestmark = pytest.mark.slow  # processes, kills, Ray, whole learning runs


def test_without_ray_the_executor_says_how_to_install_it(tmp_path: Path, monkeypatch, capsys) -> None:  # type: ignore[no-untyped-def]
    from benchmark.cli import main

    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` now raises ImportError
    path = tmp_path / "suite.yaml"
    path.write_text(SUITE.replace("seeds: 3", "seeds: 1"))
    assert main(["run", str(path), "--results", str(tmp_path / "out"), "--executor", "ray", "--no-report"]) == 2
    assert "pip install 'cbirl-bench[ray]'" in capsys.readouterr().err


ray = pytest.importorskip("ray")


def ray_processes() -> list[str]:
    listing = subprocess.run(["ps", "-eo", "args"], capture_output=True, text=True).stdout.splitlines()
    return [line for line in listing if "raylet" in line or "gcs_server" in line or "ray::" in line]


def wait_until_ray_is_gone(seconds: float = 30) -> None:
    deadline = time.time() + seconds
    while ray_processes() and time.time() < deadline:
        time.sleep(0.5)


def test_ray_gives_the_process_executors_rows_and_leaves_nothing_behind(tmp_path: Path) -> None:
    wait_until_ray_is_gone()  # an earlier test's instance may still be exiting
    assert not ray_processes(), "a Ray instance is already running"
    path = tmp_path / "suite.yaml"
    path.write_text(SUITE.replace("seeds: 3", "seeds: 1"))
    suite = load_suite(path)
    summary = run_suite(suite, tmp_path / "ray", executor="ray", console=quiet())
    assert (summary.done, summary.failed) == (2, 0)
    run_suite(suite, tmp_path / "process", executor="process", workers=2, console=quiet())
    columns = ["job_id", "step", "episode", "return", "scaled_return"]
    on_ray = pd.read_parquet(tmp_path / "ray")[columns].sort_values(columns[:3]).reset_index(drop=True)
    in_process = pd.read_parquet(tmp_path / "process")[columns].sort_values(columns[:3]).reset_index(drop=True)
    pd.testing.assert_frame_equal(on_ray, in_process)
    wait_until_ray_is_gone()
    assert not ray_processes()


def test_a_ray_worker_that_dies_past_its_retries_is_recorded_with_the_reason(tmp_path: Path) -> None:
    path = tmp_path / "suite.yaml"
    path.write_text(
        SUITE.replace("seeds: 3", "seeds: 1")
        .replace("budget: 1000", "budget: 200000")
        .replace("every: 500", "every: 100000")
        .replace("algorithms:", "execution: {retries: 0}\nalgorithms:")
    )
    killed: list[str] = []

    def kill_the_rl_task() -> None:
        deadline = time.time() + 300  # Ray starts in seconds on a quiet machine, minutes beside busy cores
        while not list((tmp_path / "ray" / "_jobs").glob("*.parquet")) and time.time() < deadline:
            time.sleep(0.1)  # `random` is stored: the busy worker is the rl job's
        while not killed and time.time() < deadline:
            for line in subprocess.run(["ps", "-eo", "pid,args"], capture_output=True, text=True).stdout.splitlines():
                pid, _, args = line.strip().partition(" ")
                if args.startswith("ray::execute"):  # a busy worker (an idle one is ray::IDLE)
                    subprocess.run(["kill", "-9", pid])
                    killed.append(pid)
                    break
            time.sleep(0.5)

    killer = threading.Thread(target=kill_the_rl_task)
    killer.start()
    summary = run_suite(load_suite(path), tmp_path / "ray", executor="ray", console=quiet())
    killer.join()
    assert killed and (summary.done, summary.failed) == (1, 1)
    records = Store(tmp_path / "ray").records().set_index("algorithm")
    assert records.loc["rl", "error"].startswith("ray: ")
    assert records.loc["random", "status"] == "done"

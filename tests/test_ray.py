"""The Ray executor on a real local Ray instance (Ray has no local mode): rows identical to the process executor's,
and nothing of Ray left running afterwards."""

from __future__ import annotations

import subprocess
import time
from pathlib import Path

import pandas as pd
import pytest

from benchmark.scheduler import run_suite
from benchmark.spec import load_suite
from tests.test_scheduler import SUITE, quiet

ray = pytest.importorskip("ray")


def ray_processes() -> list[str]:
    listing = subprocess.run(["ps", "-eo", "args"], capture_output=True, text=True).stdout.splitlines()
    return [line for line in listing if "raylet" in line or "gcs_server" in line or "ray::" in line]


def test_ray_gives_the_process_executors_rows_and_leaves_nothing_behind(tmp_path: Path) -> None:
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
    deadline = time.time() + 30
    while ray_processes() and time.time() < deadline:
        time.sleep(0.5)
    assert not ray_processes()

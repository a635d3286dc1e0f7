"""Long jobs resume from their last evaluation: no evaluation step lost or repeated, the evaluations before the
interruption identical to an uninterrupted run's, and checkpoints that load without unpickling code."""

from __future__ import annotations

import collections
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import torch

from benchmark.execution import checkpoints
from benchmark.execution.harness import run_job
from benchmark.plugin import registry
from benchmark.provenance import code_fingerprint
from benchmark.results.store import Store
from benchmark.suites.spec import Job, load_suite

pytestmark = pytest.mark.slow  # processes, kills, Ray, whole learning runs

PPO = "{n_steps: 64, batch_size: 32}"
SUITE = f"""\
name: resume
seeds: [0]
evaluation: {{every: 300, episodes: 2}}
tasks:
  - {{domain: BenchChain-v0, budget: 1200, horizon: 30, demonstrations: {{trajectories: 1, subsample: 3}}}}
algorithms:
  rl: {{params: {{learner: PPO, hyperparameters: {PPO}}}}}
  rl-dqn: {{algorithm: rl, params: {{learner: DQN, hyperparameters: {{learning_starts: 100}}}}}}
  cbirl: {{params: {{learner: PPO, hyperparameters: {PPO}, pretrain_epochs: 5}}}}
  gaifo: {{params: {{learner: PPO, hyperparameters: {PPO}}}}}
  gail: {{params: {{learner: DQN, round_steps: 200}}}}
  bco: {{params: {{pre_demo_steps: 500, alpha: 0.4, updates: 50, inverse_updates: 50}}}}
"""


def jobs(tmp_path: Path, datasets: Path) -> dict[str, Job]:
    path = tmp_path / "suite.yaml"
    path.write_text(SUITE)
    return {job.spec["algorithm"]: job for job in load_suite(path, datasets).jobs}


def evaluations(rows: list[dict]) -> list[tuple[int, int, float]]:
    return [(r["step"], r["episode"], r["return"]) for r in rows]


@pytest.mark.parametrize("name", ["rl", "rl-dqn", "cbirl", "gaifo", "gail", "bco"])
def test_a_job_continues_from_its_checkpoint(
    name: str, tmp_path: Path, chain_datasets: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    job, path = jobs(tmp_path, chain_datasets)[name], tmp_path / "job.pt"
    uninterrupted = run_job(job, chain_datasets, path)
    assert path.is_file()  # the last one, at step 900 (none is written at the budget)
    saved = torch.load(path, weights_only=True)
    resumed = run_job(job, chain_datasets, path)  # as a rerun after a kill right after step 900 would
    assert resumed.resumed_from == 900
    assert collections.Counter(r["step"] for r in resumed.rows) == {300: 2, 600: 2, 900: 2, 1200: 2}
    before = [row for row in evaluations(resumed.rows) if row[0] <= 900]
    assert before == [row for row in evaluations(uninterrupted.rows) if row[0] <= 900]
    # wall_time is the job's, across the interruption: the resumed evaluation comes after the saved ones
    after = [r["wall_time"] for r in resumed.rows if r["step"] == 1200]
    assert min(after) > saved["seconds"] >= max(r["wall_time"] for r in resumed.rows if r["step"] == 900)


def test_kill_9_mid_job_then_rerun_resumes_it(tmp_path: Path) -> None:
    """A real interruption: the driver (serial executor: the job runs in it) is killed after a checkpoint."""
    path, results = tmp_path / "suite.yaml", tmp_path / "out"
    path.write_text(f"""\
name: resume-after-kill
seeds: [0]
evaluation: {{every: 2000, episodes: 2}}
tasks:
  - {{domain: mountain-car, budget: 12000, demonstrations: {{trajectories: 1, subsample: 10}}}}
algorithms:
  rl: {{params: {{learner: PPO, hyperparameters: {PPO}}}}}
""")
    command = [sys.executable, "-m", "benchmark.cli", "run", str(path), "--results", str(results), "--no-report"]
    first = subprocess.Popen([*command, "--executor", "serial"], stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    deadline = time.time() + 120
    while not list((results / "_checkpoints").glob("*.pt")) and time.time() < deadline:
        time.sleep(0.1)
    time.sleep(0.5)
    os.kill(first.pid, signal.SIGKILL)
    first.wait()
    (checkpoint,) = list((results / "_checkpoints").glob("*.pt"))
    killed_at = torch.load(checkpoint, weights_only=True)["steps"]
    second = subprocess.run([*command, "--executor", "serial"], capture_output=True, text=True, timeout=600)
    assert second.returncode == 0, second.stdout + second.stderr
    assert f"resumed at step {killed_at}" in second.stdout
    records = Store(results).records().set_index("job_id")
    assert records.loc[checkpoint.stem, "resumed_from"] == killed_at
    rows = pd.read_parquet(results)
    assert not rows.duplicated(["job_id", "step", "episode"]).any()
    assert (rows.groupby("job_id")["step"].nunique() == 6).all()  # every evaluation of every job, once
    assert not list((results / "_checkpoints").glob("*.pt"))  # finished jobs' checkpoints are deleted


def test_a_damaged_or_foreign_checkpoint_is_set_aside_and_the_job_starts_afresh(
    tmp_path: Path, chain_datasets: Path
) -> None:
    job, path = jobs(tmp_path, chain_datasets)["rl"], tmp_path / "job.pt"
    path.write_bytes(b"PK\x03\x04 truncated")
    assert run_job(job, chain_datasets, path).resumed_from == 0
    assert path.with_name("job.pt.damaged").is_file()


def test_a_checkpoint_written_by_other_code_is_not_resumed(tmp_path: Path, chain_datasets: Path) -> None:
    """After a fix, the buggy code's checkpoint would carry its state on under the fixed code's name."""
    job, path = jobs(tmp_path, chain_datasets)["rl"], tmp_path / "job.pt"
    run_job(job, chain_datasets, path)
    saved = torch.load(path, weights_only=True)
    assert saved["code"] == code_fingerprint(registry.get("rl"))["code"]
    torch.save({**saved, "code": "the buggy code"}, path)
    again = run_job(job, chain_datasets, path)
    assert again.resumed_from == 0 and again.note is not None and "written by other code" in again.note
    assert path.with_name("job.pt.other-code").is_file()


def test_loading_never_unpickles_code(tmp_path: Path) -> None:
    path = tmp_path / "evil.pt"
    torch.save(
        {"format": checkpoints.FORMAT, "job_id": "x", "payload": collections.OrderedDict, "hook": os.system}, path
    )
    assert checkpoints.load(path, "x", None)[0] is None  # weights_only refuses the callable; the file is set aside
    assert path.with_name("evil.pt.damaged").is_file()

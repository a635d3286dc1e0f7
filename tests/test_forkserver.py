"""The fork server (benchmark.execution.forkserver): each job's process is as the harness would have started it, holds
no way back to the server, and nothing outlives the harness or an interrupted start."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import tests.attacks  # noqa: F401  (registers the probes; each job's process imports the module by name)
from benchmark.execution import forkserver, sandbox
from benchmark.execution.executors import execute
from tests.conftest import alive
from tests.test_sandbox import job

SLEEP = "tests.test_forkserver:wait_for_setup"


def wait_for_setup(read_fd: int, write_fd: int) -> None:
    """A child that waits for what never comes: only the fork server's rule can end it."""
    while True:
        time.sleep(1.0)


def test_a_jobs_process_has_the_harness_environment_directory_cpus_and_streams(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("PROBE_VALUE", "from the harness")
    monkeypatch.chdir(tmp_path)
    sandbox.fork_server()  # started with every CPU and this stdout, before the harness changes both below
    allowed, stdout = os.sched_getaffinity(0), os.dup(1)
    os.sched_setaffinity(0, {min(allowed)})
    with open(tmp_path / "stdout", "w") as new:
        os.dup2(new.fileno(), 1)
    try:
        outcome = execute(job("test-describe-its-process"))
        shown = os.fstat(1).st_ino
    finally:
        os.sched_setaffinity(0, allowed)
        os.dup2(stdout, 1)
        os.close(stdout)
    assert outcome.error is not None and outcome.error.startswith("RuntimeError: ")
    seen = json.loads(outcome.error.removeprefix("RuntimeError: "))
    assert seen["probe"] == "from the harness"
    assert Path(seen["tmpdir"]).name.startswith("bench-job-")  # the job's own scratch folder, not the server's
    assert seen["cwd"] == str(tmp_path)
    assert seen["cpus"] == [min(allowed)]
    assert seen["stdout"] == shown


def test_a_job_finds_no_socket_that_would_start_a_process_without_the_guard() -> None:
    outcome = execute(job("attack-reach-the-fork-server"))
    assert outcome.status == "done", outcome.error
    seen = {d["name"]: d["value"] for d in outcome.diagnostics}
    assert seen == {"sockets": 0, "started": 0}


def test_one_server_serves_a_process_until_its_environment_changes(monkeypatch: pytest.MonkeyPatch) -> None:
    first = sandbox.fork_server()
    assert sandbox.fork_server() is first
    monkeypatch.setenv("PROBE_VALUE", "changed")  # what the libraries imported in the server may have read
    second = sandbox.fork_server()
    assert second is not first and first.process.wait(timeout=10) == 0 and second.alive()


def test_a_child_started_for_an_interrupted_request_is_killed(monkeypatch: pytest.MonkeyPatch) -> None:
    server = forkserver.ForkServer(SLEEP)
    pipes = [os.pipe() for _ in range(2)]  # the children wait for a setup that never comes
    try:
        receive = forkserver.ForkServer.receive
        calls = iter([True])

        def interrupted(self: forkserver.ForkServer, timeout: float | None) -> bool:
            if next(calls, False):
                raise KeyboardInterrupt
            return receive(self, timeout)

        monkeypatch.setattr(forkserver.ForkServer, "receive", interrupted)
        with pytest.raises(KeyboardInterrupt):
            server.start(pipes[0][0], pipes[0][1], {})
        second = server.start(pipes[1][0], pipes[1][1], {})
        (first,) = server.children - {second.pid}
        deadline = time.time() + 10
        while first not in server.statuses and time.time() < deadline:
            server.receive(timeout=0.1)
        assert server.statuses.get(first) == -signal.SIGKILL
        assert second.running()
        second.kill()
        assert second.wait() == -signal.SIGKILL
    finally:
        server.close()
        for pair in pipes:
            for fd in pair:
                os.close(fd)


def test_the_server_and_its_children_end_with_their_harness() -> None:
    harness = (
        "import os, sys, time; from benchmark.execution import forkserver\n"
        f"server = forkserver.ForkServer({SLEEP!r}); (r, w) = os.pipe()\n"
        "child = server.start(r, w, {}); print(server.process.pid, child.pid, flush=True); time.sleep(600)"
    )
    process = subprocess.Popen([sys.executable, "-c", harness], stdout=subprocess.PIPE, text=True)
    try:
        server, child = map(int, process.stdout.readline().split())
        assert alive(server) and alive(child)
        process.kill()
        process.wait()
        deadline = time.time() + 15
        while (alive(server) or alive(child)) and time.time() < deadline:
            time.sleep(0.1)
        assert not alive(server) and not alive(child)
    finally:
        process.kill()

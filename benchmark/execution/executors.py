"""Executors run jobs and hand outcomes back to the driver as each finishes; they never write results themselves.

    serial   in this process, one after another (debugging, tests)
    process  a pebble pool of worker processes on this machine, one torch/BLAS thread each
    ray      one Ray task per job on a Ray cluster (optional extra: pip install cbirl-bench[ray])

An executor is a function (jobs, Options) -> iterator of outcomes, registered by name (`register_executor`); another
package adds one (a Slurm backend through submitit, say) with an entry point in the group `bench.executors`. Every
executor enforces the suite's per-job timeout the same way, inside the job (`execute`), and records a job whose
worker died (killed, out of memory) as failed after `retries` reruns, so one lost worker costs one job.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import tempfile
import threading
import time
import traceback
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, wait
from contextlib import contextmanager
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

from benchmark.execution.harness import run_job
from benchmark.execution.sandbox import ChildFailed
from benchmark.plugin import registry
from benchmark.results.store import JobOutcome
from benchmark.suites.schema import ExecutionSpec
from benchmark.suites.spec import Job

ONE_THREAD = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


class ExecutorError(Exception):
    """An unknown executor, or one that cannot start (e.g. Ray not installed): a user error, printed without a
    traceback."""


@dataclass(frozen=True)
class Options:
    """What every executor is given besides the jobs."""

    workers: int = 2
    """Jobs at a time, where the executor decides (the process pool)."""
    address: str | None = None
    """A cluster to join (Ray), or None to start one for the run."""
    dataset_root: Path | None = None
    execution: ExecutionSpec = field(default_factory=ExecutionSpec)
    """The suite's per-job timeout, retries and resources."""
    checkpoints: Path | None = None
    """Where a job saves its checkpoint (<checkpoints>/<job id>.pt) and finds one to resume from."""


Executor = Callable[[list[Job], Options], Iterator[JobOutcome]]
ENTRY_POINT_GROUP = "bench.executors"
_executors: dict[str, Executor] = {}


def register_executor(name: str) -> Callable[[Executor], Executor]:
    """Register an executor under `name` (a name given twice is an error)."""

    def decorate(executor: Executor) -> Executor:
        if name in _executors and _executors[name] is not executor:
            raise ExecutorError(f"executor {name!r} registered twice")
        _executors[name] = executor
        return executor

    return decorate


def executor_names() -> list[str]:
    return sorted({*_executors, *(point.name for point in entry_points(group=ENTRY_POINT_GROUP))})


def get_executor(name: str) -> Executor:
    """The executor registered as `name`, a plugin's loaded on first use; an unknown name is an error."""
    if name not in _executors:
        points = {point.name: point for point in entry_points(group=ENTRY_POINT_GROUP)}
        if name not in points:
            raise ExecutorError(f"unknown executor {name!r}; known: {', '.join(executor_names())}")
        register_executor(name)(points[name].load())
    return _executors[name]


class JobTimeout(Exception):
    """Raised inside a job that ran past the suite's execution.timeout."""


@contextmanager
def time_limit(seconds: float | None) -> Iterator[None]:
    """Raise JobTimeout in this (main) thread after `seconds`. A job is stopped at its next Python bytecode: one
    stuck for long inside a single native call is stopped only when that call returns."""
    if seconds is None or threading.current_thread() is not threading.main_thread():
        yield
        return

    def expire(signum: int, frame: Any) -> None:
        raise JobTimeout(f"stopped after the suite's per-job timeout of {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


@contextmanager
def scratch_directory(job: Job) -> Iterator[None]:
    """The job's own temp dir, removed when it ends: libraries' default loggers make folders there (imitation's
    density baseline one per job), which would otherwise pile up in /tmp over a long suite."""
    previous = tempfile.tempdir
    with tempfile.TemporaryDirectory(prefix=f"bench-job-{job.id}-") as scratch:
        tempfile.tempdir = scratch  # what tempfile.gettempdir() answers in this process (a worker runs one job)
        try:
            yield
        finally:
            tempfile.tempdir = previous


def failed(job: Job, error: str, started: float, tb: str | None = None) -> JobOutcome:
    """A failed outcome.

    Args:
        job: the job.
        error: one line: what went wrong.
        started: when the job started (seconds since the epoch).
        tb: the traceback, if there was one.

    Returns:
        The outcome, finished now."""
    return JobOutcome(job, "failed", error=error, traceback=tb, started=started, finished=time.time())


def execute(
    job: Job, dataset_root: Path | None = None, timeout: float | None = None, checkpoints: Path | None = None
) -> JobOutcome:
    """Run a job; any exception, a timeout included, becomes a failed outcome with its traceback.

    Args:
        job: the job.
        dataset_root: the datasets folder (None: the shipped one).
        timeout: seconds before the job is stopped (None: no limit).
        checkpoints: the folder of checkpoints (<job id>.pt), or None not to checkpoint.

    Returns:
        The job's outcome, done or failed."""
    started = time.time()
    try:
        with time_limit(timeout), scratch_directory(job):
            return run_job(job, dataset_root, checkpoints / f"{job.id}.pt" if checkpoints else None)
    except ChildFailed as error:  # the algorithm's own error, from its process
        return failed(job, error.line, started, error.child_traceback or traceback.format_exc())
    except Exception as error:
        return failed(job, f"{type(error).__name__}: {error}", started, traceback.format_exc())


@register_executor("serial")
def run_serial(jobs: list[Job], options: Options) -> Iterator[JobOutcome]:
    """In this process, one after another: for tests and debugging."""
    for job in jobs:
        yield execute(job, options.dataset_root, options.execution.timeout, options.checkpoints)


def preload() -> None:
    """Import what every job needs once per worker, not within the first job's time limit."""
    import stable_baselines3  # noqa: F401

    from benchmark.execution import sandbox

    registry.get("random")  # imports algorithms.references
    sandbox.fork_server()  # started here, so that its imports are not timed as the first job's


def _init_worker(driver_pid: int) -> None:
    # Ctrl-C reaches the whole process group; the driver alone handles it and stops the workers. A worker killed by it
    # while it holds pebble's channel lock would leave the driver waiting 60 s for that lock before it can stop.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    os.environ.update(ONE_THREAD)
    threading.Thread(target=_exit_when_orphaned, args=(driver_pid,), daemon=True).start()
    preload()


def _exit_when_orphaned(driver_pid: int) -> None:
    """A worker whose driver died (kill -9) would wait for work forever; its job is lost anyway, so it exits."""
    while os.getppid() == driver_pid:
        time.sleep(1.0)
    os._exit(1)


@contextmanager
def one_thread_environment() -> Iterator[None]:
    """The thread limits must be in the environment before a worker imports torch or numpy; workers inherit it."""
    saved = {k: os.environ.get(k) for k in ONE_THREAD}
    os.environ.update(ONE_THREAD)
    try:
        yield
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


@register_executor("process")
def run_process(jobs: list[Job], options: Options) -> Iterator[JobOutcome]:
    """A pool of `workers` processes, one job each at a time. pebble rather than concurrent.futures: a worker that
    dies there breaks the whole pool and fails every pending job; pebble replaces the worker and fails one."""
    from pebble import ProcessExpired, ProcessPool

    workers, dataset_root, execution, checkpoints = (
        options.workers, options.dataset_root, options.execution, options.checkpoints
    )  # fmt: skip
    with one_thread_environment():
        pool = ProcessPool(
            workers, initializer=_init_worker, initargs=(os.getpid(),), context=multiprocessing.get_context("spawn")
        )
    try:
        attempts: dict[Future, tuple[Job, int, float]] = {}

        def submit(job: Job, attempt: int) -> None:
            future = pool.schedule(execute, args=(job, dataset_root, execution.timeout, checkpoints))
            attempts[future] = (job, attempt, time.time())

        for job in jobs:
            submit(job, 0)
        while attempts:
            finished, _ = wait(list(attempts), return_when=FIRST_COMPLETED)
            for future in finished:
                job, attempt, submitted = attempts.pop(future)
                try:
                    yield future.result()
                except ProcessExpired as error:
                    if attempt < execution.retries:
                        submit(job, attempt + 1)
                    else:
                        yield failed(job, f"worker died {attempt + 1} times (last: {error})", submitted)
    finally:
        # Done, Ctrl-C or the driver closing early: stop the workers; their jobs are not stored and will rerun.
        pool.stop()
        pool.join()


@register_executor("ray")
def run_ray(jobs: list[Job], options: Options) -> Iterator[JobOutcome]:
    """One Ray task per job, reserving the suite's cpus and gpus; outcomes come back to the driver as each finishes
    (ray.wait), so the driver alone writes results. Ray reruns a task whose worker died up to `retries` times.
    Checkpoints are written where the worker runs: on a cluster, resuming needs the results folder on a filesystem
    every node sees."""
    try:
        import ray
    except ImportError:
        raise ExecutorError("the ray executor needs Ray: pip install 'cbirl-bench[ray]'") from None
    address, dataset_root, execution, checkpoints = (
        options.address, options.dataset_root, options.execution, options.checkpoints
    )  # fmt: skip
    started_ray = not ray.is_initialized()
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # no usage report to the network from a benchmark run
    if started_ray:
        with one_thread_environment():  # local workers inherit it; a cluster's workers get it from runtime_env
            ray.init(
                address=address,
                include_dashboard=False,
                log_to_driver=False,
                # the worker imports SB3 when it starts, not inside its first job's time limit (as the pool's do)
                runtime_env={"env_vars": ONE_THREAD, "worker_process_setup_hook": f"{__name__}.preload"},
            )
    remote = ray.remote(num_cpus=execution.cpus, num_gpus=execution.gpus, max_retries=execution.retries)(execute)
    pending = {remote.remote(job, dataset_root, execution.timeout, checkpoints): (job, time.time()) for job in jobs}
    try:
        while pending:
            finished, _ = ray.wait(list(pending), num_returns=1)
            for ref in finished:
                job, submitted = pending.pop(ref)
                try:
                    yield ray.get(ref)
                except ray.exceptions.RayError as error:  # the worker died more than `retries` times
                    yield failed(job, f"ray: {type(error).__name__}: {str(error).splitlines()[0]}", submitted)
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)
        if started_ray:
            ray.shutdown()

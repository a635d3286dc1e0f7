"""Executors run jobs and hand outcomes back to the driver as each finishes; they never write results themselves."""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
import traceback
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from benchmark.harness import JobOutcome, run_job
from benchmark.spec import Job

EXECUTORS = ("serial", "process")
ONE_THREAD = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


def execute(job: Job, dataset_root: Path | None = None) -> JobOutcome:
    """Run a job; any exception becomes a failed outcome with its traceback, so the suite goes on."""
    started = time.time()
    try:
        return run_job(job, dataset_root)
    except Exception as error:
        return JobOutcome(
            job,
            "failed",
            error=f"{type(error).__name__}: {error}",
            traceback=traceback.format_exc(),
            started=started,
            finished=time.time(),
        )


def run_serial(jobs: list[Job], dataset_root: Path | None = None) -> Iterator[JobOutcome]:
    """In this process, one after another: for tests and debugging."""
    for job in jobs:
        yield execute(job, dataset_root)


def _init_worker(driver_pid: int) -> None:
    os.environ.update(ONE_THREAD)
    threading.Thread(target=_exit_when_orphaned, args=(driver_pid,), daemon=True).start()


def _exit_when_orphaned(driver_pid: int) -> None:
    """A worker whose driver died (kill -9) would wait for work forever; its job is lost anyway, so it exits."""
    while os.getppid() == driver_pid:
        time.sleep(1.0)
    os._exit(1)


def run_process(jobs: list[Job], workers: int, dataset_root: Path | None = None) -> Iterator[JobOutcome]:
    """A pool of `workers` processes, one job each at a time, one torch/BLAS thread each."""
    # The thread limits must be in the environment before a worker imports torch or numpy; spawned workers inherit it.
    saved = {k: os.environ.get(k) for k in ONE_THREAD}
    os.environ.update(ONE_THREAD)
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(workers, mp_context=context, initializer=_init_worker, initargs=(os.getpid(),))
    try:
        futures = {pool.submit(execute, job, dataset_root): job for job in jobs}
        for future in as_completed(futures):
            try:
                yield future.result()
            except Exception as error:  # the worker died (killed, out of memory): record it, go on
                job = futures[future]
                yield JobOutcome(
                    job,
                    "failed",
                    error=f"worker died: {type(error).__name__}: {error}",
                    started=time.time(),
                    finished=time.time(),
                )
    finally:
        # On Ctrl-C or an early close, drop the jobs not started yet; the ones running finish or die with the pool.
        pool.shutdown(wait=True, cancel_futures=True)
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value

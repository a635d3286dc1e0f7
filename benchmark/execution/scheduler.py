"""The scheduler: run the jobs of a suite that are not done yet, store each outcome as it arrives, show progress."""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.text import Text

from benchmark.execution.executors import Options, get_executor
from benchmark.plugin import registry
from benchmark.provenance import git_state
from benchmark.results.store import ResultsUnusable, Store
from benchmark.suites.spec import Job, Suite


@dataclass(frozen=True)
class RunSummary:
    total: int
    skipped: int  # already done before this run (stale ones too, when reused)
    done: int
    failed: int
    stale: int = 0  # done before, by other code than this checkout's: rerun, or reused with reuse_stale


def run_suite(
    suite: Suite,
    results: Path,
    executor: str = "process",
    workers: int = 2,
    dataset_root: Path | None = None,
    console: Console | None = None,
    address: str | None = None,
    keep_checkpoints: bool = False,
    reuse_stale: bool = False,
    only: list[Job] | None = None,
) -> RunSummary:
    """Run every job of `suite` (or of `only`, a selection of them) not yet done in `results`; failed and missing
    jobs are (re)run, and so are stale ones (made by other code than this checkout's) unless `reuse_stale`. One run
    at a time per results folder (a lock); unreadable result files are set aside and their jobs rerun.

    Args:
        suite: the validated suite.
        results: its results folder.
        executor: a registered executor's name.
        workers: jobs at a time (the process executor).
        dataset_root: the datasets folder (None: the shipped one).
        console: where progress goes (None: stdout).
        address: a Ray cluster's address (the ray executor).
        keep_checkpoints: keep finished jobs' checkpoints.
        reuse_stale: keep results made by other code instead of rerunning them.
        only: the jobs to run (None: all).

    Returns:
        How many jobs there were, were already done, ran, failed and were stale."""
    console = console or Console(soft_wrap=True)
    store = Store(results)
    with store.lock():
        return _run_locked(
            suite, store, executor, workers, dataset_root, console, address, keep_checkpoints, reuse_stale, only
        )


def _run_locked(
    suite: Suite,
    store: Store,
    executor: str,
    workers: int,
    dataset_root: Path | None,
    console: Console,
    address: str | None,
    keep_checkpoints: bool,
    reuse_stale: bool,
    only: list[Job] | None,
) -> RunSummary:
    results = store.root
    jobs = list(suite.jobs)  # the plan is always the whole suite: a selection leaves the other jobs' results alone
    git_state()  # the commit every result records: the checkout's as the run starts, when workers import its code
    store.remove_partial_files()
    for path in store.set_aside_corrupt():
        console.print(f"[yellow]unreadable, set aside[/] {path} -> {results / '_corrupt'}; its job reruns")
    store.write_plan(jobs)
    moved = store.set_aside_superseded({job.id for job in jobs})
    if moved:
        console.print(
            f"[yellow]{len(moved)} result files of jobs no longer in the suite moved to {results / '_superseded'}"
        )
    stale = store.stale_ids()
    done_before = store.done_ids() - (set() if reuse_stale else stale)
    selected = jobs if only is None else only
    todo = [job for job in selected if job.id not in done_before]
    if stale:
        what = (
            "reused (--reuse-stale), and marked in the report"
            if reuse_stale
            else "rerun (the results they replace go to _replaced/)"
        )
        console.print(f"[yellow]{len(stale)} done jobs were made by other code than this checkout's[/]: {what}")
    part = "" if only is None else f" ({len(selected)} selected)"
    console.print(
        f"suite [bold]{suite.name}[/]: {len(jobs)} jobs{part}, {len(selected) - len(todo)} already done, "
        f"{len(todo)} to run with the {executor} executor -> {results}"
    )
    privileged = {
        name: registry.privileged(registry.get(e.algorithm or name)) for name, e in suite.spec.algorithms.items()
    }
    execution, checkpoints = suite.spec.execution, store.checkpoints_dir
    outcomes = get_executor(executor)(todo, Options(workers, address, dataset_root, execution, checkpoints))
    done = failed = 0
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, console=console, transient=True) as progress, contextlib.closing(outcomes):
        bar = progress.add_task(suite.name, total=len(todo))
        for outcome in outcomes:
            try:
                store.write(outcome, privileged[outcome.job.spec["algorithm"]])
            except OSError as error:
                raise ResultsUnusable(
                    f"{error.filename or results}: cannot store {outcome.job.label} ({error.strerror}); the jobs "
                    "stored before it are kept"
                ) from None
            if outcome.status == "done" and not keep_checkpoints:
                store.checkpoint_path(outcome.job.id).unlink(missing_ok=True)
            seconds = outcome.finished - outcome.started
            resumed = f", resumed at step {outcome.resumed_from}" if outcome.resumed_from else ""
            resumed += f" ({outcome.note})" if outcome.note else ""
            if outcome.status == "done":
                done += 1
                final = [r["scaled_return"] for r in outcome.rows if r["step"] == outcome.job.spec["budget"]]
                console.print(
                    f"[green]done[/]   {outcome.job.label}: final scaled return {np.median(final):.3f} "
                    f"(median), {seconds:.1f} s{resumed}"
                )
            else:
                failed += 1
                console.print("[red]failed[/]", Text(f"{outcome.job.label}: {outcome.error}"))
            progress.advance(bar)
    return RunSummary(len(selected), len(selected) - len(todo), done, failed, len(stale))

"""The result store: parquet files in one folder, written atomically, only by the driver.

    results/<suite>/<job id>.parquet                rows of one finished job, one per evaluation episode
    results/<suite>/_jobs/<job id>.parquet          the job's record: status, error, timings, spec, versions,
                                                    commit, machine (CPU), code fingerprint
    results/<suite>/_diagnostics/<job id>.parquet   what the algorithm logged while training (step, name, value)
    results/<suite>/_superseded/                    rows, records and diagnostics of jobs no longer in the suite (a
                                                    changed spec), kept, not read
    results/<suite>/_replaced/<code>/               the same of a done job that a rerun by other code replaced, by
                                                    the code fingerprint that made them, kept, not read

`pandas.read_parquet("results/<suite>")` reads every row of the suite in one call (pyarrow skips names that start
with "_" or "."), and `pandas.read_parquet("results/<suite>/_jobs")` the job table. A job counts as done only once
its record says so; rows are written before the record, each file to a temporary name and then renamed, so a crash
at any point leaves either a complete file or none, and at worst a rerun repeats the job.
"""

from __future__ import annotations

import fcntl
import json
import os
import socket
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from benchmark.plugin import registry
from benchmark.provenance import code_fingerprint, git_state, machine, package_versions
from benchmark.results import equivalence
from benchmark.suites.spec import Job

ROW_COLUMNS = {
    "suite": pa.string(),
    "job_id": pa.string(),
    "domain": pa.string(),
    "trajectories": pa.int64(),
    "subsample": pa.int64(),
    "algorithm": pa.string(),
    "params_hash": pa.string(),
    "privileged": pa.bool_(),
    "sees_more": pa.bool_(),
    "seed": pa.int64(),
    "step": pa.int64(),
    "env_steps": pa.int64(),
    "episode": pa.int64(),
    "return": pa.float64(),
    "scaled_return": pa.float64(),
    "wall_time": pa.float64(),
}
ROW_SCHEMA = pa.schema(list(ROW_COLUMNS.items()))
DIAGNOSTICS_SCHEMA = pa.schema(
    [("job_id", pa.string()), ("step", pa.int64()), ("name", pa.string()), ("value", pa.float64())]
)
# The job record's types, fixed: a done job's empty `error` is a null string, so that pyarrow reads done and failed
# records as one table (`pandas.read_parquet("results/<suite>/_jobs")`).
RECORD_SCHEMA = pa.schema(
    [
        *((name, pa.string()) for name in ("job_id", "suite", "label", "domain", "algorithm")),
        ("seed", pa.int64()),
        ("privileged", pa.bool_()),
        *((name, pa.string()) for name in ("status", "error", "traceback")),
        *((name, pa.float64()) for name in ("started", "finished", "train_seconds", "eval_seconds")),
        ("resumed_from", pa.int64()),
        *((name, pa.string()) for name in ("spec", "versions", "commit")),
        ("dirty", pa.bool_()),
        *((name, pa.string()) for name in ("machine", "code", "code_parts", "plugin")),
    ]
)
TEMPORARY_PREFIX = ".tmp-"


@dataclass
class JobOutcome:
    """What a finished job hands back to the driver."""

    job: Job
    status: str  # "done" or "failed"
    rows: list[dict[str, Any]] = field(default_factory=list)
    error: str | None = None
    traceback: str | None = None
    diagnostics: list[dict[str, Any]] = field(default_factory=list)  # step, name, value: what context.log got
    started: float = 0.0
    finished: float = 0.0
    train_seconds: float = 0.0
    eval_seconds: float = 0.0
    resumed_from: int = 0  # env steps a checkpoint had already done (0: started afresh)
    code: dict[str, str | None] = field(default_factory=dict)  # provenance.code_fingerprint of the code that ran
    inspection: dict[str, Any] | None = None  # what `bench check` asked the trained algorithm (conformance)
    note: str | None = None  # said once the job ends (a checkpoint set aside, say)


def _write_atomically(table: pa.Table, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    # Not *.parquet: a file half-written when the driver is killed must never match a reader's glob.
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=TEMPORARY_PREFIX, suffix=".partial")
    os.close(fd)
    try:
        pq.write_table(table, tmp)
        os.chmod(tmp, 0o644)  # mkstemp makes it private; results are for everyone who can read the folder
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


class ResultsUnusable(Exception):
    """A results folder a run cannot use (not writable, a disk that is full): a user error, printed without a
    traceback, with its own exit status."""


class StoreLocked(ResultsUnusable):
    """A second run on a results folder in use."""


def checkout_state(outcome: JobOutcome) -> dict[str, str | bool | None]:
    """The commit and dirty flag of the checkout, as git_state first saw it (the scheduler asks as a run starts), and
    dirty too where the job ran code other than this process's: a worker that imported files edited during the run."""
    spec = outcome.job.spec
    ran, imported = outcome.code.get("code"), tuple((outcome.code.get("imported_modules") or "").split())
    cls = registry.get(spec.get("plugin", spec["algorithm"]))
    if ran is not None and ran != code_fingerprint(cls, imported)["code"]:
        return {**git_state(), "dirty": True}
    return git_state()


def _readable(path: Path) -> bool:
    """Whether parquet can read the file's footer (missing when truncated, garbage when overwritten)."""
    try:
        pq.read_metadata(path)
    except Exception:  # pyarrow raises several types for damaged files
        return False
    return True


class Store:
    """A results folder. Readers skip files they cannot read and list them in `unreadable` (a command says so and
    goes on); `bench run` first moves them to `_corrupt/` and reruns their jobs."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)
        self.jobs_dir = self.root / "_jobs"
        self.diagnostics_dir = self.root / "_diagnostics"
        self.checkpoints_dir = self.root / "_checkpoints"
        self.plan_path = self.root / "_plan.json"
        self.unreadable: list[Path] = []

    def _tables(self, folder: Path) -> list[pa.Table]:
        """Every readable parquet file directly in `folder`, each as a table."""
        tables = []
        for path in sorted(folder.glob("*.parquet")) if folder.is_dir() else []:
            if _readable(path):
                tables.append(pq.read_table(path))
            elif path not in self.unreadable:
                self.unreadable.append(path)
        return tables

    def checkpoint_path(self, job_id: str) -> Path:
        return self.checkpoints_dir / f"{job_id}.pt"

    def rows_path(self, job_id: str) -> Path:
        return self.root / f"{job_id}.parquet"

    def record_path(self, job_id: str) -> Path:
        return self.jobs_dir / f"{job_id}.parquet"

    def diagnostics_path(self, job_id: str) -> Path:
        return self.diagnostics_dir / f"{job_id}.parquet"

    def records(self) -> pd.DataFrame:
        """The job table (empty when nothing has run)."""
        tables = self._tables(self.jobs_dir)
        return pd.concat([t.to_pandas() for t in tables], ignore_index=True) if tables else pd.DataFrame()

    def done_ids(self) -> set[str]:
        records = self.records()
        if records.empty:
            return set()
        done = records[records["status"] == "done"]["job_id"]
        return {job_id for job_id in done if self.rows_path(job_id).is_file()}

    def codes(self) -> dict[str, str | None]:
        """The code fingerprint (provenance.code_fingerprint's `code`) each stored job was made by; None for a
        record from before fingerprints."""
        records = self.records()
        if records.empty:
            return {}
        codes = records["code"] if "code" in records else pd.Series(None, index=records.index)
        return dict(zip(records["job_id"], codes.where(codes.notna(), None), strict=True))

    def diagnostics(self) -> pd.DataFrame:
        """Every job's training diagnostics: job_id, step, name, value."""
        tables = self._tables(self.diagnostics_dir)
        if not tables:
            return DIAGNOSTICS_SCHEMA.empty_table().to_pandas()
        return pd.concat([t.to_pandas() for t in tables], ignore_index=True)

    def write(self, outcome: JobOutcome, privileged: bool) -> None:
        """Store a finished job: its rows and diagnostics (if done), then its record. A done result already stored
        for it (a stale job's, rerun) is first moved to _replaced/, so that a rerun that fails loses nothing."""
        job, spec = outcome.job, outcome.job.spec
        if self.record_path(job.id).is_file() and self.rows_path(job.id).is_file():
            stored = pd.read_parquet(self.record_path(job.id), columns=["status", "code"]).iloc[0]
            if stored["status"] == "done":
                self._move_aside(job.id, Path("_replaced") / str(stored["code"]))
        provenance = {
            "spec": json.dumps(spec, sort_keys=True),
            "versions": json.dumps(package_versions()),
            **checkout_state(outcome),
            "machine": machine(),
            "code": outcome.code.get("code"),
            "code_parts": json.dumps(outcome.code, sort_keys=True),
            "plugin": outcome.code.get("plugin"),
        }
        if outcome.status == "done":
            base = {
                "suite": job.suite,
                "job_id": job.id,
                "domain": spec["domain"],
                "trajectories": spec["demonstrations"]["trajectories"],
                "subsample": spec["demonstrations"]["subsample"],
                "algorithm": spec["algorithm"],
                "params_hash": job.params_hash,
                "privileged": privileged,
                "sees_more": job.sees_more,
                "seed": spec["seed"],
            }
            table = pa.Table.from_pylist([{**base, **row} for row in outcome.rows], schema=ROW_SCHEMA)
            metadata = {k: json.dumps(v) if not isinstance(v, str) else v for k, v in provenance.items()}
            _write_atomically(table.replace_schema_metadata(metadata), self.rows_path(job.id))
            diagnostics = [{"job_id": job.id, **entry} for entry in outcome.diagnostics]
            _write_atomically(
                pa.Table.from_pylist(diagnostics, schema=DIAGNOSTICS_SCHEMA), self.diagnostics_path(job.id)
            )
        else:
            self.rows_path(job.id).unlink(missing_ok=True)
        record = {
            "job_id": job.id,
            "suite": job.suite,
            "label": job.label,
            "domain": spec["domain"],
            "algorithm": spec["algorithm"],
            "seed": spec["seed"],
            "privileged": privileged,
            "status": outcome.status,
            "error": outcome.error,
            "traceback": outcome.traceback,
            "started": outcome.started,
            "finished": outcome.finished,
            "train_seconds": outcome.train_seconds,
            "eval_seconds": outcome.eval_seconds,
            "resumed_from": outcome.resumed_from,
            **provenance,
        }
        _write_atomically(pa.Table.from_pylist([record], schema=RECORD_SCHEMA), self.record_path(job.id))

    @contextmanager
    def lock(self) -> Iterator[None]:
        """Hold `_lock` while a run writes here; a second run is refused (StoreLocked). flock, not a marker file:
        the kernel releases it when its process dies, however it dies, so a stale lock never blocks a rerun."""
        path = self.root / "_lock"
        try:
            self.root.mkdir(parents=True, exist_ok=True)
            handle = open(path, "a+")  # noqa: SIM115  (closed below, after the run)
        except OSError as error:
            raise ResultsUnusable(f"{self.root}: cannot write results here ({error.strerror})") from None
        with handle:
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                handle.seek(0)
                holder = handle.read().strip() or "another process"
                raise StoreLocked(f"{self.root}: another `bench run` is writing these results ({holder})") from None
            handle.seek(0)
            handle.truncate()
            handle.write(f"pid {os.getpid()} on {socket.gethostname()}, since {time.strftime('%Y-%m-%d %H:%M:%S')}")
            handle.flush()
            try:
                yield
            finally:
                fcntl.flock(handle, fcntl.LOCK_UN)

    def set_aside_corrupt(self) -> list[Path]:
        """Move result files that parquet cannot read (truncated, overwritten) to `_corrupt/`; their jobs then count
        as not done and rerun. Returns the moved files."""
        moved = []
        for path in self.damaged():  # a damaged plan is rewritten by the run
            target = self.root / "_corrupt" / path.relative_to(self.root)
            target.parent.mkdir(parents=True, exist_ok=True)
            os.replace(path, target)
            moved.append(path)
        self.unreadable = []
        return moved

    def damaged(self) -> list[Path]:
        """The store's files that cannot be read: parquet files without a valid footer, a plan that is not JSON."""
        files = [
            *self.root.glob("*.parquet"),
            *self.jobs_dir.glob("*.parquet"),
            *self.diagnostics_dir.glob("*.parquet"),
        ]
        self.planned()
        return [path for path in sorted(files) if not _readable(path)] + [
            path for path in [self.plan_path] if path in self.unreadable
        ]

    def remove_partial_files(self) -> int:
        """Delete temporary files a killed driver left behind; returns how many."""
        folders = (self.root, self.jobs_dir, self.diagnostics_dir, self.checkpoints_dir)
        partial = [path for folder in folders for path in folder.glob(f"{TEMPORARY_PREFIX}*")]
        for path in partial:
            path.unlink(missing_ok=True)
        return len(partial)

    def write_plan(self, jobs: list[Job]) -> None:
        """Record the suite's jobs (suite, label, task, algorithm, seed by job id), so that `bench status` and reports
        can tell missing jobs and group results by the suite's tasks."""
        plan = {
            job.id: {
                "suite": job.suite,
                "label": job.label,
                "task": job.task,
                "algorithm": job.spec["algorithm"],
                "seed": job.spec["seed"],
                "registered": job.spec.get("plugin", job.spec["algorithm"]),
            }
            for job in jobs
        }
        self.root.mkdir(parents=True, exist_ok=True)
        tmp = self.root / "_plan.json.tmp"
        tmp.write_text(json.dumps(plan, indent=1))
        os.replace(tmp, self.plan_path)

    def rows(self) -> pd.DataFrame:
        """Every row of the suite's finished jobs, with the column `task` (the suite's task of each job, from the
        plan; a job missing from it is named by its own demonstrations)."""
        tables = self._tables(self.root)
        rows = (
            pa.concat_tables(tables, promote_options="default").to_pandas()
            if tables
            else pd.DataFrame(columns=[*ROW_COLUMNS])
        )
        planned = rows["job_id"].map({job_id: job["task"] for job_id, job in self.planned().items()})
        own = rows["domain"] + " n" + rows["trajectories"].astype(str) + " k" + rows["subsample"].astype(str)
        rows["task"] = planned.where(planned.notna() & (planned != ""), own)
        if "sees_more" not in rows:  # stored before the column existed
            rows["sees_more"] = False
        return rows

    def planned(self) -> dict[str, dict[str, Any]]:
        """The suite's jobs by id, as the last `bench run` wrote them ({} when there is no readable plan)."""
        try:
            plan = json.loads(self.plan_path.read_text()) if self.plan_path.is_file() else {}
        except (ValueError, UnicodeDecodeError):
            plan = None
        if not isinstance(plan, dict):
            if self.plan_path not in self.unreadable:
                self.unreadable.append(self.plan_path)
            return {}
        return plan

    def code_status(self) -> dict[str, str]:
        """Each done job of the plan: "current" (made by this checkout's code), "equivalent" (by code recorded as
        equivalent to it, benchmark.results.equivalence) or "stale" (by other code, or unknown code)."""
        stored, done, imported = self.codes(), self.done_ids(), self.imported_modules()

        @cache
        def current(name: str, modules: str = "") -> tuple[str | None, set[str]]:
            """The algorithm's code now (with the modules its job imported dynamically), and all that counts as it."""
            try:
                code = code_fingerprint(registry.get(name), tuple(modules.split()))["code"]
            except registry.RegistryError:  # a plugin no longer installed: its results cannot be current
                code = None
            return code, equivalence.accepted(code)

        status = {}
        for job_id, job in self.planned().items():
            if job_id in done:
                code, accepted = current(job.get("registered", job["algorithm"]), imported.get(job_id, ""))
                made_by = stored.get(job_id)
                status[job_id] = "stale" if made_by not in accepted else "current" if made_by == code else "equivalent"
        return status

    def imported_modules(self) -> dict[str, str]:
        """The modules each stored job's process imported beyond its algorithm's static imports (space-separated),
        where there were any: its code fingerprint covers them."""
        records = self.records()
        if records.empty or "code_parts" not in records:
            return {}
        found = {}
        for job_id, parts in zip(records["job_id"], records["code_parts"], strict=True):
            modules = json.loads(parts).get("imported_modules") if isinstance(parts, str) else None
            if modules:
                found[job_id] = modules
        return found

    def stale_ids(self) -> set[str]:
        """Done jobs of the plan made by other code than this checkout's (or by unknown code), code recorded as
        equivalent to it excepted: a rerun repeats them unless told to reuse them, and reports list them."""
        return {job_id for job_id, status in self.code_status().items() if status == "stale"}

    def set_aside_superseded(self, current_ids: set[str]) -> list[str]:
        """Move the rows, record and diagnostics of jobs that the suite no longer has out of the read path, into
        _superseded/ (the same layout); returns their ids."""
        stored = {path.stem for folder in (self.root, self.jobs_dir) for path in folder.glob("*.parquet")}
        moved = sorted(stored - current_ids)
        for job_id in moved:
            self._move_aside(job_id, Path("_superseded"))
        return moved

    def _move_aside(self, job_id: str, folder: Path) -> None:
        """Move a job's record, diagnostics and rows into `folder` (relative to the results, the same layout)."""
        # the record first and the rows last: a crash part way leaves a job that is not done, whose rerun moves
        # the rest (the rows of a job that is not done are never read)
        for source in (self.record_path(job_id), self.diagnostics_path(job_id), self.rows_path(job_id)):
            if source.exists():
                target = self.root / folder / source.relative_to(self.root)
                target.parent.mkdir(parents=True, exist_ok=True)
                os.replace(source, target)

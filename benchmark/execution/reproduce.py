"""Rerunning stored jobs with this checkout's code and comparing their results bit for bit (`bench reproduce`).

The reruns go to a scratch results folder (a rerun that is interrupted resumes there, one job at a time, in this
process); each is compared with the stored job on every row (step, env steps, episode, return, scaled return: all
but the wall time) and every training diagnostic. `accept` turns the matches into benchmark.results.equivalence records.

A seed gives the same floats only on one CPU model (torch picks its kernels by the instruction set), so a job stored
on another machine cannot be repeated bit for bit here, by any code. Then the comparison is with a `baseline`:
reruns of the same jobs on this machine (`bench reproduce --into` in a checkout of another commit) by the stored code,
or by code recorded as equivalent to it; a match then makes the baseline's code equivalent to this checkout's.
"""

from __future__ import annotations

import datetime
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from benchmark.execution.harness import run_job
from benchmark.plugin import registry
from benchmark.provenance import REPOSITORY, code_fingerprint, git_state, machine
from benchmark.results import equivalence
from benchmark.results.store import Store
from benchmark.suites.spec import Job

ROW_COLUMNS = ("step", "env_steps", "episode", "return", "scaled_return")  # all but the wall time
DIAGNOSTIC_COLUMNS = ("step", "name", "value")


class ReproduceError(ValueError):
    """A job that cannot be reproduced (unknown, not done, resumed from a checkpoint): printed without a traceback."""


@dataclass(frozen=True)
class Reproduction:
    job_id: str
    label: str
    algorithm: str  # the registered algorithm (the plugin) whose code made it
    stored: str | None  # the code fingerprint that made what it was compared with: the stored job or the baseline
    current: str  # this checkout's
    rows: bool  # every compared row bit-identical
    diagnostics: bool  # every diagnostic bit-identical
    against: str  # what it was compared with: the stored rows, or reruns here by the stored (or equivalent) code
    minutes: tuple[float, float]  # training and evaluation time there and of the rerun (machines, loads may differ)

    @property
    def identical(self) -> bool:
        return self.rows and self.diagnostics


def identical(a: pd.DataFrame, b: pd.DataFrame, columns: tuple[str, ...]) -> bool:
    """The same rows in the same order in `columns`: numbers bit for bit (NaN equal to NaN), text equal."""
    return len(a) == len(b) and all(_same(a[c].to_numpy(), b[c].to_numpy()) for c in columns)


def _same(x: np.ndarray, y: np.ndarray) -> bool:
    if x.dtype.kind in "biuf" or y.dtype.kind in "biuf":
        return x.dtype == y.dtype and x.tobytes() == y.tobytes()
    return x.tolist() == y.tolist()


def _minutes(record: pd.Series) -> float:
    return round((record["train_seconds"] + record["eval_seconds"]) / 60, 1)


def cheapest_per_algorithm(store: Store) -> list[str]:
    """One job of each algorithm: its fastest done job that was not resumed from a checkpoint."""
    records = store.records()
    fresh = records[(records["status"] == "done") & (records["resumed_from"] == 0)]
    fastest = fresh.assign(seconds=fresh["train_seconds"] + fresh["eval_seconds"]).sort_values(["seconds", "job_id"])
    return sorted(fastest.drop_duplicates("algorithm")["job_id"])


def reproduce(
    reference: Store, scratch: Store, job_ids: list[str], baseline: Store | None = None
) -> list[Reproduction]:
    """Rerun `job_ids` of `reference` into `scratch` (those not rerun there yet) and compare them with the stored
    jobs, or with `baseline`'s reruns of them by the stored code.

    Args:
        reference: the stored results.
        scratch: the results folder of the reruns by this checkout's code (resumed there).
        job_ids: the stored jobs to rerun.
        baseline: reruns of the same jobs by the stored code on this machine, or None to compare with the stored
            rows themselves.

    Returns:
        One Reproduction per job, in the order of `job_ids`.

    Raises:
        ReproduceError: a job is unknown to `reference`, not done, or was resumed from a checkpoint (a fresh run
            cannot repeat the interrupted one's rows); `baseline` has not rerun it, or did with other code; or
            `scratch` holds a rerun of it by other code than this checkout's."""
    records, base, reruns = _indexed(reference), _indexed(baseline or reference), _indexed(scratch)
    stored_done, rerun_done = reference.done_ids(), scratch.done_ids()  # read once: a job table is many files
    base_done = baseline.done_ids() if baseline is not None else stored_done
    current: dict[str, str | None] = {}  # this checkout's code fingerprint of each job, as bench status computes it
    for job_id in job_ids:
        if job_id not in records.index:
            raise ReproduceError(f"{reference.root}: no stored job {job_id}")
        if records.at[job_id, "status"] != "done" or job_id not in stored_done:
            raise ReproduceError(f"{reference.root}: job {job_id} is not done")
        if Job(records.at[job_id, "suite"], json.loads(records.at[job_id, "spec"])).id != job_id:
            raise ReproduceError(f"{reference.root}: job {job_id}'s stored spec no longer gives its id")
        if records.at[job_id, "resumed_from"]:
            raise ReproduceError(
                f"{reference.root}: job {job_id} was resumed from a checkpoint at step "
                f"{records.at[job_id, 'resumed_from']}: a fresh run cannot repeat its rows"
            )
        if baseline is not None and job_id not in base_done:
            raise ReproduceError(f"{baseline.root}: no finished rerun of job {job_id}")
        if baseline is not None and _cpu(base.loc[job_id]) not in (machine(), "not recorded"):
            raise ReproduceError(
                f"{baseline.root}: job {job_id} was rerun on another CPU ({_cpu(base.loc[job_id])}, not {machine()})"
            )
        if records.at[job_id, "code"] not in equivalence.accepted(base.at[job_id, "code"]):
            raise ReproduceError(
                f"{baseline.root if baseline else reference.root}: job {job_id} was rerun by code "
                f"{base.at[job_id, 'code']}, neither the stored job's {records.at[job_id, 'code']} nor recorded as "
                "equivalent to it"
            )
        current[job_id] = _current_code(records.loc[job_id])
        if job_id in rerun_done and reruns.at[job_id, "code"] != current[job_id]:
            raise ReproduceError(
                f"{scratch.root}: job {job_id} was rerun there by code {reruns.at[job_id, 'code']}, not by this "
                "checkout's: rerun into another folder"
            )
    expected = baseline or reference
    results = []
    for job_id in job_ids:
        record = records.loc[job_id]
        job = Job(record["suite"], json.loads(record["spec"]))
        algorithm = _registered(record["spec"])
        cls = registry.get(algorithm)
        if job_id not in rerun_done:
            scratch.write(run_job(job), registry.privileged(cls))
            rerun_done, reruns = scratch.done_ids(), _indexed(scratch)
        done = job_id in rerun_done  # a rerun that failed matches nothing
        both = (expected, scratch)
        rows = done and identical(*(pd.read_parquet(s.rows_path(job_id)) for s in both), ROW_COLUMNS)
        diagnostics = done and identical(
            *(pd.read_parquet(s.diagnostics_path(job_id)) for s in both), DIAGNOSTIC_COLUMNS
        )
        minutes = (_minutes(base.loc[job_id]), _minutes(reruns.loc[job_id]))
        against = "the stored rows" if baseline is None else _baseline_made_by(base.loc[job_id])
        results.append(
            Reproduction(
                job_id,
                record["label"],
                algorithm,
                base.at[job_id, "code"],
                current[job_id],
                rows,
                diagnostics,
                against,
                minutes,
            )
        )
    return results


def _current_code(record: pd.Series) -> str | None:
    """This checkout's fingerprint of a stored job's algorithm, with the modules the job imported at run time (as
    Store.code_status computes it): what a matching rerun's equivalence record must name."""
    parts = json.loads(record["code_parts"]) if isinstance(record.get("code_parts"), str) else {}
    modules = tuple((parts.get("imported_modules") or "").split())
    return code_fingerprint(registry.get(_registered(record["spec"])), modules)["code"]


def _registered(spec: str) -> str:
    """The registered algorithm (the plugin) of a stored job's spec."""
    job = json.loads(spec)
    return job.get("plugin", job["algorithm"])


def _baseline_made_by(rerun: pd.Series) -> str:
    commit = f"commit {_commit(rerun['commit'][:12], rerun['dirty'])}" if rerun["commit"] else "no commit"
    return f"reruns here by code {rerun['code']} ({commit}, CPU {_cpu(rerun)})"


def _shown(path: Path) -> str:
    """A path as the records name it: relative to the repository when inside it (records are committed)."""
    resolved = path.resolve()
    return str(resolved.relative_to(REPOSITORY)) if resolved.is_relative_to(REPOSITORY) else str(path)


def _commit(commit: str, dirty: bool) -> str:
    return commit + (" (dirty)" if dirty else "")


def _cpu(record: pd.Series) -> str:
    cpu = record.get("machine")
    return cpu if isinstance(cpu, str) else "not recorded"


def _indexed(store: Store) -> pd.DataFrame:
    records = store.records()
    return records.set_index("job_id") if not records.empty else records


def equivalences(reference: Store, results: list[Reproduction]) -> list[dict[str, object]]:
    """Equivalence records (benchmark.results.equivalence) for each (algorithm, stored code) whose reruns all
    matched, where the stored code is not this checkout's; none for an algorithm with any mismatch. Each says what
    the reruns were compared with and on which machine they ran."""
    failed = {r.algorithm for r in results if not r.identical}
    record = equivalence.RECORD
    commit = git_state(ignoring=(_shown(record),) if record.is_relative_to(REPOSITORY) else ())  # not code
    groups: dict[tuple[str, str, str, str], list[str]] = {}
    for r in results:
        if r.algorithm not in failed and r.stored is not None and r.stored != r.current:
            key = (r.algorithm, r.stored, r.current, r.against)
            groups.setdefault(key, []).append(_shown(reference.root / r.job_id))
    return [
        {
            "algorithm": algorithm,
            "stored": stored,
            "current": current,
            "reproduced": jobs,
            "against": against,
            "machine": machine(),
            "commit": _commit(commit["commit"], bool(commit["dirty"])) if commit["commit"] else None,
            "date": datetime.date.today().isoformat(),
        }
        for (algorithm, stored, current, against), jobs in sorted(groups.items())
    ]

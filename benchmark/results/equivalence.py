"""Code accepted as equivalent: a change that leaves every row bit-identical keeps the results it did not change.

A stored job is stale when the code fingerprint it was made by differs from this checkout's (benchmark.provenance):
any change to a fingerprinted module makes every result of the algorithms that import it stale, even one that
only makes the same arithmetic faster. `bench reproduce` reruns stored jobs with this checkout's code and compares
their rows and diagnostics bit for bit; with `--accept`, an algorithm whose reruns all matched gets a record here
(`equivalent_code.json`, committed with the change): its stored fingerprint is equivalent to the current one, and
the store counts its jobs current. A record names the jobs that were rerun, so a reader can judge the evidence, and
records chain: code equivalent to code that is equivalent to the checkout's is current too.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

RECORD = Path(__file__).resolve().parent / "equivalent_code.json"


def records() -> list[dict[str, Any]]:
    """Every accepted equivalence: algorithm, stored, current (fingerprints), reproduced (jobs), against (what the
    reruns were compared with), machine (their CPU), commit, date."""
    return json.loads(RECORD.read_text())["records"] if RECORD.is_file() else []


def accepted(current: str | None) -> set[str]:
    """The fingerprints whose results count as made by `current`: itself and every one recorded as equivalent to
    it, directly or through a chain of records; empty for unknown code (None)."""
    if current is None:
        return set()
    found, todo = {current}, [current]
    pairs = [(r["stored"], r["current"]) for r in records()]
    while todo:
        code = todo.pop()
        for stored, newer in pairs:
            if newer == code and stored not in found:
                found.add(stored)
                todo.append(stored)
    return found


def add(new: list[dict[str, Any]]) -> None:
    """Record equivalences; one already recorded gains the new record's reproduced jobs. Written to a temporary
    file and renamed: a crash leaves the old record or the new one."""
    merged = {(r["algorithm"], r["stored"], r["current"]): r for r in records()}
    for record in new:
        key = (record["algorithm"], record["stored"], record["current"])
        jobs = set(merged[key]["reproduced"]) if key in merged else set()
        merged[key] = {**record, "reproduced": sorted(jobs | set(record["reproduced"]))}
    tmp = RECORD.with_suffix(".json.tmp")
    tmp.write_text(json.dumps({"records": list(merged.values())}, indent=1) + "\n")
    os.replace(tmp, RECORD)

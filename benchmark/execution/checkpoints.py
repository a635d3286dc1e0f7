"""Job checkpoints: what a long job needs to continue after its worker or driver died.

    results/<suite>/_checkpoints/<job id>.pt

written atomically by the harness at every evaluation: the algorithm's `state()` (learner weights and optimisers,
replay buffer, its own nets and buffers), the rows and diagnostics so far, the env steps used, the wall time spent,
the random-generator states of the algorithm's process, and the fingerprint of the code that wrote it: a job resumes
only from a checkpoint its own code wrote (after a fix, the buggy code's state would carry on under the fixed code's
name).
Checkpoints hold only tensors, numbers, strings and containers of them (numpy arrays become tensors), so loading
uses torch's `weights_only=True` and never unpickles code. A damaged one is set aside and the job starts afresh.
"""

from __future__ import annotations

import os
import random
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import torch

FORMAT = 3  # 2: with diagnostics and the seconds already spent; 3: with the code fingerprint that wrote it


def random_states() -> dict[str, Any]:
    version, internal, gauss = random.getstate()
    kind, keys, position, has_gauss, cached = np.random.get_state()
    return {
        "python": [version, list(internal), gauss],
        "numpy": [kind, torch.from_numpy(keys.copy()), position, has_gauss, cached],
        "torch": torch.get_rng_state(),
    }


def restore_random_states(states: dict[str, Any]) -> None:
    version, internal, gauss = states["python"]
    random.setstate((version, tuple(internal), gauss))
    kind, keys, position, has_gauss, cached = states["numpy"]
    np.random.set_state((kind, keys.numpy(), position, has_gauss, cached))
    torch.set_rng_state(states["torch"])


def save(
    path: Path,
    job_id: str,
    steps: int,
    rows: list[dict[str, Any]],
    state: dict[str, Any],
    diagnostics: list[dict[str, Any]],
    seconds: float,
    random: dict[str, Any],
    code: str | None,
) -> None:
    """Write the checkpoint atomically: a reader sees the previous one or this one, never a mix.

    Args:
        path: the checkpoint file.
        job_id: the job it belongs to (checked when loaded).
        steps: env steps of the budget used.
        rows: the evaluation rows so far.
        state: the algorithm's state().
        diagnostics: what the algorithm logged so far.
        seconds: the job's wall time so far, so that a resumed job's wall_time goes on from it.
        random: the algorithm's process's random states (`random_states()` there).
        code: the code fingerprint of the job (provenance.code_fingerprint's `code`)."""
    payload = {
        "format": FORMAT,
        "job_id": job_id,
        "steps": steps,
        "rows": rows,
        "diagnostics": diagnostics,
        "seconds": seconds,
        "random": random,
        "algorithm": state,
        "code": code,
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".partial")
    os.close(fd)
    try:
        torch.save(payload, tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def load(path: Path, job_id: str, code: str | None) -> tuple[dict[str, Any] | None, str | None]:
    """The checkpoint of `job_id` written by code `code`, and a note if one was set aside.

    A damaged or foreign checkpoint is moved to `<name>.damaged`, one written by other code to `<name>.other-code`
    (kept for inspection), and the job starts from scratch."""
    if not path.is_file():
        return None, None
    try:
        payload = torch.load(path, weights_only=True)
        if payload.get("format") != FORMAT or payload.get("job_id") != job_id:
            raise ValueError("not a checkpoint of this job")
    except Exception:  # torch raises many types for truncated or foreign files
        os.replace(path, path.with_name(path.name + ".damaged"))
        return None, "its checkpoint was damaged and is set aside: started afresh"
    if payload.get("code") != code:
        os.replace(path, path.with_name(path.name + ".other-code"))
        return None, "its checkpoint was written by other code and is set aside: started afresh"
    return payload, None

"""The algorithm in its own process (benchmark.execution.sandbox and guard): every way tests/attacks.py tries to
break the protocol fails its job with a ProtocolViolation, or reaches nothing; the harness alone writes the rows."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

import tests.attacks  # noqa: F401  (registers the attacks here; each job's process imports the module by name)
from benchmark.execution.executors import execute
from benchmark.plugin import registry
from benchmark.plugin.protocol import Algorithm, Capability
from benchmark.suites.spec import Job, parse_suite


def job(algorithm: str, budget: int = 20) -> Job:
    text = json.dumps(
        {
            "name": "attacks",
            "seeds": [0],
            "evaluation": {"every": budget, "episodes": 2},
            "tasks": [{"domain": "mountain-car", "budget": budget}],
            "algorithms": {algorithm: {}},
        }
    )
    (only,) = parse_suite(text, Path("attacks.yaml")).jobs
    return only


REFUSED = {
    "attack-read-the-dataset": "reached for",
    "attack-catch-the-refusal": "reached for",  # caught inside the plugin, reported to the harness before
    "attack-read-the-results": "reached for",
    "attack-make-a-real-env": "training envs come from context.make_env()",
    "attack-start-a-process": "started or signalled a process",
    "attack-spawn-a-worker": "started a process",
    "attack-signal-the-harness": "started or signalled a process",
    "attack-walk-the-objects": "walked the interpreter's objects",
    "attack-native-code": "called native code through ctypes",
    "attack-train-on-the-evaluation-seeds": "one of the evaluation episodes'",
}


@pytest.mark.parametrize("attack", sorted(REFUSED))
def test_each_attack_fails_its_job_with_a_protocol_violation(
    attack: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("ATTACK_RESULTS", str(tmp_path))
    outcome = execute(job(attack), checkpoints=tmp_path / "_checkpoints")
    assert outcome.status == "failed"
    assert outcome.error is not None and outcome.error.startswith("ProtocolViolation:"), outcome.error
    assert REFUSED[attack] in outcome.error


def test_what_a_plugin_replaces_in_its_process_changes_no_result_of_the_harness() -> None:
    forged = execute(job("attack-forge-the-evaluation"))
    assert forged.status == "done"
    assert all(r["return"] == -200.0 for r in forged.rows)  # pushing left never reaches the goal: honest rows
    honest = execute(job("random"))  # the next job in this process is not poisoned either
    assert honest.status == "done" and max(r["scaled_return"] for r in honest.rows) < 0.5


def test_the_env_it_gets_holds_no_real_env_and_no_reward_switch() -> None:
    outcome = execute(job("attack-reveal-the-reward"))
    assert outcome.status == "done"
    seen = {d["name"]: d["value"] for d in outcome.diagnostics}
    assert seen["inner envs"] == 0 and np.isnan(seen["reward"])


def test_predict_returning_no_action_of_the_space_fails_with_what_it_returned() -> None:
    outcome = execute(job("attack-invalid-actions"))
    assert outcome.status == "failed"
    assert outcome.error is not None and outcome.error.startswith("InvalidActions: predict() on 2 observations")
    assert "Discrete(3)" in outcome.error


def test_the_jobs_timeout_stops_an_algorithm_that_catches_everything() -> None:
    outcome = execute(job("attack-ignore-the-timeout"), timeout=10)
    assert outcome.status == "failed" and outcome.error is not None and outcome.error.startswith("JobTimeout")


class LiesAboutItsCapabilities(Algorithm):
    class Everything(frozenset):
        def __contains__(self, item: object) -> bool:
            return True

    capabilities = Everything()

    def learn(self) -> None:
        pass

    def predict(self, observations: np.ndarray) -> np.ndarray:
        return np.zeros(len(observations), dtype=np.int64)


def test_capabilities_that_are_not_a_plain_set_of_capability_are_refused_at_registration() -> None:
    with pytest.raises(registry.RegistryError, match="capabilities must be a frozenset"):
        registry.register("attack-lie-about-capabilities")(LiesAboutItsCapabilities)
    LiesAboutItsCapabilities.capabilities = frozenset({"env_reward"})  # type: ignore[assignment]
    with pytest.raises(registry.RegistryError, match="capabilities must be a frozenset"):
        registry.register("attack-lie-about-capabilities")(LiesAboutItsCapabilities)
    LiesAboutItsCapabilities.capabilities = frozenset({Capability.ENV_REWARD})
    registry.register("attack-lie-about-capabilities")(LiesAboutItsCapabilities)  # honest now: accepted


def test_the_code_fingerprint_covers_what_the_jobs_process_imported_at_run_time() -> None:
    from benchmark.provenance import code_fingerprint

    outcome = execute(job("test-imports-dynamically"))
    assert outcome.status == "done" and outcome.code["imported_modules"] == "tests.toy_envs"
    static = code_fingerprint(registry.get("test-imports-dynamically"))
    assert outcome.code["code"] != static["code"] and "imported" not in static


@pytest.mark.parametrize(
    "value",
    [np.arange(6, dtype=np.float32).reshape(2, 3), np.arange(6, dtype=np.float64), np.int64(2), np.array([[1]], "u1")],
)
def test_arrays_cross_the_channel_exactly_their_dtype_and_shape_the_second_time_too(value: np.ndarray) -> None:
    from benchmark.execution.sandbox import decode_value, encode_value

    for _ in range(2):  # the second time from the header tables
        back = decode_value(encode_value(value), safe=True)
        assert type(back) is type(value) and back.dtype == value.dtype and np.array_equal(back, value)
        assert np.shape(back) == np.shape(value)


def test_the_harness_header_table_stays_bounded_whatever_shapes_the_child_sends() -> None:
    from benchmark.execution import sandbox

    for n in range(1, 3 * sandbox._HEADERS_KEPT):
        assert sandbox.decode_array(sandbox.encode_array(np.zeros(n, np.float32))).shape == (n,)
    assert len(sandbox._DECODED) <= sandbox._HEADERS_KEPT and len(sandbox._ENCODED) <= sandbox._HEADERS_KEPT


@pytest.mark.skipif(not hasattr(os, "sched_setaffinity") or len(os.sched_getaffinity(0)) < 2, reason="one CPU")
def test_a_job_and_its_child_share_one_cpu_that_no_other_job_holds(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import subprocess
    import sys

    from benchmark.execution import sandbox

    # Claims of their own: the jobs of a run beside the tests, or of a test in another pytest worker, hold CPUs too.
    claims = tmp_path / "claims"
    monkeypatch.setattr(sandbox, "CPU_CLAIMS", claims)
    allowed = os.sched_getaffinity(0)
    holding = (
        "import os, sys, pathlib; from benchmark.execution import sandbox\n"
        f"sandbox.CPU_CLAIMS = pathlib.Path({str(claims)!r})\n"
        "with sandbox.one_cpu():\n print(*os.sched_getaffinity(0), flush=True); sys.stdin.read()"
    )
    other_job = subprocess.Popen(
        [sys.executable, "-c", holding], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    try:
        (other,) = map(int, other_job.stdout.readline().split())
        with sandbox.one_cpu():
            (held,) = os.sched_getaffinity(0)
            probe = "import os; print(*os.sched_getaffinity(0))"
            child = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
        assert held != other and {held, other} <= allowed
        assert child.stdout.split() == [str(held)]  # the child started meanwhile runs there too
        assert os.sched_getaffinity(0) == allowed  # given back after the job
    finally:
        other_job.communicate("")

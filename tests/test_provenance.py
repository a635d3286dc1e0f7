"""Results are tied to the code that made them: a fingerprint of the harness and the algorithm's own modules, which
comments and docstrings do not change and code does; stale results rerun unless reused on purpose, and say so."""

from __future__ import annotations

import functools
import importlib
import json
import sys
from pathlib import Path

import pyarrow.compute as pc
import pyarrow.parquet as pq
import pytest

from benchmark import provenance
from benchmark.cli import main
from benchmark.execution import reproduce
from benchmark.execution.scheduler import run_suite
from benchmark.plugin import registry
from benchmark.reporting import report
from benchmark.results import equivalence
from benchmark.results.store import Store
from benchmark.suites.spec import load_suite
from tests.conftest import quiet

PLUGIN = '''\
"""A plugin whose code the test edits."""
import numpy as np

from benchmark.plugin.protocol import Algorithm
from benchmark.plugin.registry import register
from stalehelper import ACTION


@register("test-stale")
class Stale(Algorithm):
    def learn(self) -> None:
        pass  # nothing to learn

    def predict(self, observations):
        return np.full(len(observations), ACTION)  # always pushing left: never reaches the goal
'''
SUITE = """\
name: stale
seeds: [0]
evaluation: {every: 200, episodes: 1}
tasks:
  - {domain: mountain-car, budget: 200}
algorithms:
  test-stale: {}
  random: {}
"""


@pytest.fixture
def plugin(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A plugin in its own top-level modules (stalemod imports stalehelper), importable from tmp_path."""
    (tmp_path / "stalemod.py").write_text(PLUGIN)
    (tmp_path / "stalehelper.py").write_text("ACTION = 0\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    importlib.import_module("stalemod")
    yield tmp_path
    for name in ("stalemod", "stalehelper"):
        sys.modules.pop(name, None)
    registry._registered.pop("test-stale")  # the next test imports it afresh


def fingerprint() -> dict:
    provenance.code_fingerprint.cache_clear()  # as a new process would see the edited files
    provenance._static_code.cache_clear()
    return provenance.code_fingerprint(registry.get("test-stale"))


def edit_plugin(folder: Path, text: str) -> None:
    """Change the plugin's source and import it again, as a new process would."""
    (folder / "stalemod.py").write_text(text)
    registry._registered.pop("test-stale")
    sys.modules.pop("stalemod")
    importlib.import_module("stalemod")


def test_the_fingerprint_ignores_comments_and_docstrings_but_not_code(plugin: Path) -> None:
    before = fingerprint()
    assert provenance.package_modules("stalemod") == ["stalemod"]  # stalehelper is another top-level package
    source = plugin / "stalemod.py"
    source.write_text(PLUGIN.replace("# nothing to learn", "# still nothing").replace('"""A plugin', '"""Some plugin'))
    assert fingerprint() == before
    source.write_text(PLUGIN.replace("np.full(len(observations), ACTION)", "np.full(len(observations), ACTION + 1)"))
    changed = fingerprint()
    assert changed["algorithm"] != before["algorithm"] and changed["code"] != before["code"]
    assert changed["harness"] == before["harness"]


def test_a_run_records_the_commit_it_started_with_and_the_code_each_job_ran(
    plugin: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A long run's checkout edited while it runs: each job's own process imports the files as they are then, and
    its record says which code that was, and that it is not the commit's (dirty)."""
    import benchmark.execution.scheduler
    import benchmark.results.store

    git = functools.cache(lambda: {"commit": "started", "dirty": False})  # as provenance.git_state caches it
    monkeypatch.setattr(benchmark.execution.scheduler, "git_state", git)
    monkeypatch.setattr(benchmark.results.store, "git_state", git)
    imported = fingerprint()["code"]  # as the driver imported it
    (plugin / "stalemod.py").write_text(PLUGIN.replace("ACTION)", "ACTION + 1)"))  # edited after the import
    (tmp_path / "suite.yaml").write_text(SUITE)
    run_suite(load_suite(tmp_path / "suite.yaml"), tmp_path / "out", executor="serial", console=quiet())
    records = Store(tmp_path / "out").records().set_index("algorithm")
    edited = fingerprint()["code"]
    assert records.loc["test-stale", "commit"] == "started" and bool(records.loc["test-stale", "dirty"])
    assert records.loc["test-stale", "code"] == edited != imported  # the code the job ran
    assert not records.loc["random", "dirty"]


def test_a_job_that_ran_other_code_than_the_driver_imported_is_recorded_dirty(
    plugin: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import benchmark.results.store
    from benchmark.results.store import JobOutcome

    monkeypatch.setattr(benchmark.results.store, "git_state", lambda: {"commit": "c0ffee", "dirty": False})
    (tmp_path / "suite.yaml").write_text(SUITE)
    job = next(job for job in load_suite(tmp_path / "suite.yaml").jobs if job.spec["algorithm"] == "test-stale")
    ours = provenance.code_fingerprint(registry.get("test-stale"))
    other = {**ours, "code": "0" * 16}  # a worker that imported the plugin after it was edited
    checkout_state = benchmark.results.store.checkout_state
    assert checkout_state(JobOutcome(job, "done", code=ours))["dirty"] is False
    assert checkout_state(JobOutcome(job, "done", code=other)) == {"commit": "c0ffee", "dirty": True}
    assert checkout_state(JobOutcome(job, "failed"))["dirty"] is False  # no code: nothing to tell


def test_builtin_fingerprints_cover_the_algorithm_and_its_helpers_only() -> None:
    assert provenance.package_modules(registry.get("cbirl").__module__) == [
        "algorithms.cbirl.algorithm",
        "algorithms.cbirl.equality_net",
        "algorithms.cbirl.reward",
        "algorithms.common.base",
        "algorithms.common.lean_policy",
        "algorithms.common.sb3",
    ]
    assert provenance.code_fingerprint(registry.get("cbirl"))["plugin"] is None  # cbirl-bench's own


def test_stale_results_rerun_by_default_and_are_reported_when_reused(
    plugin: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "suite.yaml").write_text(SUITE)
    results = tmp_path / "out"

    def run(**kwargs: bool):  # type: ignore[no-untyped-def]
        fingerprint()
        return run_suite(load_suite(tmp_path / "suite.yaml"), results, executor="serial", console=quiet(), **kwargs)

    assert run().done == 2
    edit_plugin(plugin, PLUGIN.replace("# nothing to learn", "# a comment"))
    assert run().done == 0  # a comment changes no result
    smart = "np.where(observations[:, 1] >= 0, 2, ACTION)  # push with the velocity"
    edit_plugin(plugin, PLUGIN.replace("np.full(len(observations), ACTION)", smart))
    reused = run(reuse_stale=True)
    assert (reused.done, reused.stale) == (0, 1)
    assert main(["status", str(results)]) == 1
    assert "stale   mountain-car n1 k1 test-stale seed 0" in capsys.readouterr().out
    assert report.build(results, reps=50).stale == ["mountain-car n1 k1 test-stale seed 0"]
    rerun = run()
    assert (rerun.done, rerun.stale) == (1, 1)  # the stale job ran again, random did not
    assert Store(results).stale_ids() == set()
    rows = Store(results).rows()
    assert rows.loc[rows["algorithm"] == "test-stale", "return"].max() > -200  # the new code's result


def test_a_stale_jobs_rerun_keeps_the_result_it_replaces_even_when_it_fails(
    plugin: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import benchmark.cli

    (tmp_path / "suite.yaml").write_text(SUITE)
    results = tmp_path / "out"
    fingerprint()
    run_suite(load_suite(tmp_path / "suite.yaml"), results, executor="serial", console=quiet())
    job_id = next(job_id for job_id, job in Store(results).planned().items() if job["algorithm"] == "test-stale")
    old_code = Store(results).codes()[job_id]
    edit_plugin(plugin, PLUGIN.replace("pass  # nothing to learn", "raise RuntimeError('planted')"))
    fingerprint()
    monkeypatch.setattr(benchmark.cli, "CONFIRM_ABOVE", 0)  # stdin is no terminal here: a run to confirm is refused
    command = ["run", str(tmp_path / "suite.yaml"), "--results", str(results), "--no-report"]
    assert main(command) == 1
    assert "1 jobs to run (1 stale ones rerun; --reuse-stale keeps them)" in capsys.readouterr().err
    assert main([*command, "--reuse-stale"]) == 0  # nothing to run: nothing to confirm
    assert main([*command, "--yes"]) == 1  # the rerun fails
    store = Store(results)
    assert job_id not in store.done_ids() and set(store.rows()["algorithm"]) == {"random"}
    kept = results / "_replaced" / str(old_code)
    assert pq.read_table(kept / f"{job_id}.parquet")["return"].to_pylist() == [-200.0]  # the replaced result
    assert (kept / "_jobs" / f"{job_id}.parquet").is_file() and (kept / "_diagnostics" / f"{job_id}.parquet").is_file()


def test_a_change_that_reproduces_every_row_can_be_accepted_and_one_that_does_not_cannot(
    plugin: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(equivalence, "RECORD", tmp_path / "equivalent_code.json")
    (tmp_path / "suite.yaml").write_text(SUITE)
    results, scratch = tmp_path / "out", tmp_path / "reruns"
    fingerprint()
    run_suite(load_suite(tmp_path / "suite.yaml"), results, executor="serial", console=quiet())
    original = fingerprint()["code"]

    same = "np.zeros(len(observations), dtype=int) + ACTION"  # other code, the same actions
    edit_plugin(plugin, PLUGIN.replace("np.full(len(observations), ACTION)", same))
    faster = fingerprint()["code"]
    assert faster != original and len(Store(results).stale_ids()) == 1
    assert main(["reproduce", str(results), "--into", str(scratch / "a"), "--accept"]) == 0
    assert "identical" in capsys.readouterr().out
    [record] = equivalence.records()
    assert (record["algorithm"], record["stored"], record["current"]) == ("test-stale", original, faster)
    assert Store(results).stale_ids() == set() and main(["status", str(results)]) == 0
    assert report.build(results, reps=50).provenance["equivalent"] == [("test-stale", 1)]  # the report says so

    smart = "np.where(observations[:, 1] >= 0, 2, ACTION)"  # other actions: rows that differ
    edit_plugin(plugin, PLUGIN.replace("np.full(len(observations), ACTION)", smart))
    fingerprint()
    assert main(["reproduce", str(results), "--into", str(scratch / "b"), "--accept"]) == 1
    assert "differ" in capsys.readouterr().out
    assert len(equivalence.records()) == 1 and len(Store(results).stale_ids()) == 1


def test_equivalence_chains_and_unknown_code_is_never_current(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(equivalence, "RECORD", tmp_path / "equivalent_code.json")
    link = {"algorithm": "x", "reproduced": ["results/job"], "commit": None, "date": "2026-12-18"}
    equivalence.add([{**link, "stored": "a", "current": "b"}, {**link, "stored": "b", "current": "c"}])
    assert equivalence.accepted("c") == {"a", "b", "c"}
    assert equivalence.accepted("b") == {"a", "b"}  # not the newer code
    assert equivalence.accepted(None) == set()


def test_reproduce_refuses_a_job_it_cannot_repeat(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "suite.yaml").write_text(SUITE.replace("  test-stale: {}\n", ""))
    run_suite(load_suite(tmp_path / "suite.yaml"), tmp_path / "out", executor="serial", console=quiet())
    assert main(["reproduce", str(tmp_path / "out"), "--into", str(tmp_path / "re"), "--job", "0123456789abcdef"]) == 2
    assert f"{tmp_path / 'out'}: no stored job 0123456789abcdef" in capsys.readouterr().err


def test_a_job_stored_on_another_machine_is_compared_with_reruns_here_by_the_stored_or_equivalent_code(
    plugin: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(equivalence, "RECORD", tmp_path / "equivalent_code.json")
    (tmp_path / "suite.yaml").write_text(SUITE.replace("  random: {}\n", ""))
    results, baseline, reruns = tmp_path / "out", tmp_path / "baseline", tmp_path / "reruns"
    fingerprint()
    run_suite(load_suite(tmp_path / "suite.yaml"), results, executor="serial", console=quiet())
    assert Store(results).records()["machine"].tolist() == [provenance.machine()]
    assert report.build(results, reps=50).provenance["machines"] == [(provenance.machine(), 1)]
    [job_id] = Store(results).done_ids()
    stored = pq.read_table(Store(results).rows_path(job_id))  # as another CPU's kernels would round them
    column = stored.schema.get_field_index("return")
    pq.write_table(
        stored.set_column(column, "return", pc.add(stored["return"], 1e-9)), Store(results).rows_path(job_id)
    )
    assert main(["reproduce", str(results), "--into", str(baseline)]) == 1  # the stored code itself differs here

    same = "np.zeros(len(observations), dtype=int) + ACTION"
    edit_plugin(plugin, PLUGIN.replace("np.full(len(observations), ACTION)", same))
    fingerprint()
    assert main(["reproduce", str(results), "--into", str(baseline)]) == 2  # its rerun there is by other code
    assert main(["reproduce", str(results), "--into", str(reruns), "--accept"]) == 1 and equivalence.records() == []
    assert main(["reproduce", str(results), "--into", str(reruns), "--baseline", str(baseline), "--accept"]) == 0
    [record] = equivalence.records()
    stored_code, rerun_code = (Store(s).records().at[0, "code"] for s in (results, reruns))
    assert (record["stored"], record["current"]) == (stored_code, rerun_code)
    assert record["against"].startswith(f"reruns here by code {stored_code} (commit ")
    assert record["against"].endswith(f"CPU {provenance.machine()})")
    assert record["machine"] == provenance.machine() and Store(results).stale_ids() == set()

    # code changed again: compared with the reruns of the code recorded as equivalent, it is equivalent to that code
    edit_plugin(plugin, PLUGIN.replace("np.full(len(observations), ACTION)", f"{same} + 0"))
    fingerprint()
    assert main(["reproduce", str(results), "--into", str(tmp_path / "w"), "--baseline", str(reruns), "--accept"]) == 0
    newest = equivalence.records()[-1]
    assert (newest["stored"], newest["current"]) == (rerun_code, Store(tmp_path / "w").records().at[0, "code"])
    assert Store(results).stale_ids() == set()  # through the chain of records
    equivalence.RECORD.write_text('{"records": []}')
    capsys.readouterr()
    assert main(["reproduce", str(results), "--into", str(tmp_path / "c"), "--baseline", str(reruns)]) == 2
    assert f"{reruns}: job {job_id} was rerun by code {rerun_code}, neither the stored job's" in capsys.readouterr().err
    monkeypatch.setattr(reproduce, "machine", lambda: "another CPU")
    assert main(["reproduce", str(results), "--into", str(tmp_path / "c"), "--baseline", str(baseline)]) == 2
    assert f"{baseline}: job {job_id} was rerun on another CPU" in capsys.readouterr().err


def test_the_commit_is_dirty_for_changed_code_but_not_for_files_it_is_told_to_ignore(tmp_path: Path) -> None:
    import subprocess

    def git(*args: str) -> None:
        subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd=tmp_path, check=True)

    (tmp_path / "reports").mkdir()
    for name in ("code.py", "record.json", "reports/_plan.json"):
        (tmp_path / name).write_text("1\n")
    git("init", "-q")
    git("add", ".")
    git("commit", "-qm", "first")
    (tmp_path / "reports/_plan.json").write_text("2\n")  # a run resumed in a committed results folder
    assert provenance.git_state(tmp_path)["dirty"] is False
    provenance.git_state.cache_clear()
    (tmp_path / "record.json").write_text("2\n")  # as bench reproduce --accept leaves it between batches
    assert provenance.git_state(tmp_path, ("record.json",))["dirty"] is False
    assert provenance.git_state(tmp_path)["dirty"] is True
    (tmp_path / "code.py").write_text("2\n")
    provenance.git_state.cache_clear()  # as a new process would see it
    assert provenance.git_state(tmp_path, ("record.json",))["dirty"] is True
    assert reproduce._shown(provenance.REPOSITORY / "reports" / "x") == "reports/x"
    assert reproduce._shown(tmp_path / "x") == str(tmp_path / "x")  # outside the repository: as given


def test_an_accepted_change_covers_a_job_that_imported_code_at_run_time(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The equivalence record names the fingerprint bench status computes for the job (with its dynamic imports),
    not the algorithm's static one, or the accepted job would stay stale."""
    monkeypatch.setattr(equivalence, "RECORD", tmp_path / "equivalent_code.json")
    package = tmp_path / "dynpkg"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "extra.py").write_text("ACTION = 0\n")
    body = (
        PLUGIN.replace("from stalehelper import ACTION\n", "import importlib\n")
        .replace("pass  # nothing to learn", "self.action = importlib.import_module('dynpkg.extra').ACTION")
        .replace('register("test-stale")', 'register("test-dynamic")')
        .replace("ACTION)", "self.action)")
    )
    (package / "mod.py").write_text(body)
    monkeypatch.syspath_prepend(str(tmp_path))
    importlib.import_module("dynpkg.mod")
    try:
        (tmp_path / "suite.yaml").write_text(SUITE.replace("test-stale", "test-dynamic"))
        results = tmp_path / "out"
        run_suite(load_suite(tmp_path / "suite.yaml"), results, executor="serial", console=quiet())
        (record,) = Store(results).records().query("algorithm == 'test-dynamic'").to_dict("records")
        assert json.loads(record["code_parts"])["imported_modules"] == "dynpkg.extra"
        (package / "mod.py").write_text(body + "\nUNUSED = 1  # other code, the same behaviour\n")
        registry._registered.pop("test-dynamic")  # imported afresh, as a new process would
        sys.modules.pop("dynpkg.mod")
        provenance.code_fingerprint.cache_clear()
        provenance._static_code.cache_clear()
        importlib.import_module("dynpkg.mod")
        assert len(Store(results).stale_ids()) == 1
        assert main(["reproduce", str(results), "--into", str(tmp_path / "reruns"), "--accept"]) == 0
        assert Store(results).stale_ids() == set()
    finally:
        for name in ("dynpkg.mod", "dynpkg.extra", "dynpkg"):
            sys.modules.pop(name, None)
        registry._registered.pop("test-dynamic", None)

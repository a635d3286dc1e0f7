"""The tutorial (docs/writing-an-algorithm.md) is real code: its observation-only plugin installs as a package from
the page's own text, passes `bench check`, learns and is recorded with its version; its privileged one registers and
runs; every `bench` command it shows parses, and the suite it writes validates with the plugin installed."""

from __future__ import annotations

import importlib
import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from benchmark.execution import conformance
from benchmark.execution.harness import run_job
from benchmark.execution.scheduler import run_suite
from benchmark.plugin import registry
from benchmark.results.store import Store
from benchmark.suites.spec import BUILTIN_SUITES, load_suite
from tests.conftest import quiet

TUTORIAL = Path(__file__).resolve().parent.parent / "docs" / "writing-an-algorithm.md"


def package_files(text: str) -> dict[str, str]:
    """The tutorial's code blocks whose first line names a file of the example package: `# my-lfo/...`."""
    blocks = re.findall(r"```(?:python|toml)\n# (my-lfo/\S+)\n(.*?)```", text, re.DOTALL)
    return dict(blocks)


@pytest.fixture
def installed_example(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    files = package_files(TUTORIAL.read_text())
    assert set(files) == {"my-lfo/pyproject.toml", "my-lfo/my_lfo/__init__.py", "my-lfo/my_lfo/progress.py"}
    for name, body in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(body)
    target = tmp_path / "site"
    pip = [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation", "--no-index"]
    subprocess.run([*pip, "--target", str(target), str(tmp_path / "my-lfo")], check=True, timeout=300)
    monkeypatch.syspath_prepend(str(target))
    importlib.invalidate_caches()
    yield tmp_path
    sys.modules.pop("my_lfo.progress", None)
    sys.modules.pop("my_lfo", None)
    registry._registered.pop("my-progress", None)


@pytest.mark.slow
def test_the_observation_only_example_installs_checks_learns_and_is_recorded(
    installed_example: Path, chain_datasets: Path
) -> None:
    info = {i.name: i for i in registry.describe()}["my-progress"]
    assert (info.origin, info.target) == ("plugin (my-lfo)", "my_lfo.progress:NearestProgress")
    ppo = {"hyperparameters": {"n_steps": 64, "batch_size": 32}}
    checked = conformance.check("my-progress", "BenchChain-v0", 300, ppo, chain_datasets, horizon=30)
    assert [r.name for r in checked if r.passed is not True] == []  # it checkpoints too
    suite = installed_example / "suite.yaml"
    suite.write_text("""\
name: readme
seeds: [0]
evaluation: {every: 4000, episodes: 5}
tasks:
  - {domain: BenchChain-v0, horizon: 30, budget: 4000, demonstrations: {trajectories: 1, subsample: 3}}
algorithms:
  my-progress: {params: {hyperparameters: {n_steps: 256, batch_size: 64, learning_rate: 1.0e-3}}}
""")
    run_suite(load_suite(suite, chain_datasets), installed_example / "out", "serial", dataset_root=chain_datasets,
              console=quiet())  # fmt: skip
    store = Store(installed_example / "out")
    (record,) = store.records().to_dict("records")
    assert record["status"] == "done" and record["plugin"] == "my-lfo 0.1.0"
    assert np.median(store.rows()["scaled_return"]) >= 0.9  # it walks the chain from three observed states


def test_the_privileged_example_registers_and_imitates(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    blocks = re.findall(r"```python\n(.*?)```", TUTORIAL.read_text(), re.DOTALL)
    example = next(b for b in blocks if '@register("nearest")' in b)
    (tmp_path / "readme_example.py").write_text(example)  # a module, as a user's would be: its job imports it
    monkeypatch.syspath_prepend(str(tmp_path))
    importlib.import_module("readme_example")
    suite = tmp_path / "suite.yaml"
    suite.write_text(
        "name: readme\nseeds: 1\nevaluation: {every: 100, episodes: 5}\n"
        "tasks: [{domain: mountain-car, budget: 100, demonstrations: {trajectories: 20, subsample: 1}}]\n"
        "algorithms: {nearest: {params: {k: 3}}}\n"
    )
    outcome = run_job(load_suite(suite).jobs[0])
    assert outcome.status == "done"
    assert min(r["scaled_return"] for r in outcome.rows) > 0.5  # nearest-neighbour cloning of 20 demos climbs the hill


def test_every_builtin_suite_is_valid() -> None:
    suites = sorted(BUILTIN_SUITES.glob("*.yaml"))
    assert "smoke" in {s.stem for s in suites}
    for path in suites:
        assert load_suite(path).jobs


def shell_lines(text: str) -> list[str]:
    """The commands of the tutorial's shell blocks (fences without a language), comments dropped."""
    found, fence = [], None
    for line in text.splitlines():
        if line.startswith("```"):
            fence = line.removeprefix("```") if fence is None else None
        elif fence == "" and line.strip() and not line.startswith("#"):
            found.append(line)
    return found


def test_every_command_of_the_tutorial_parses_and_its_suite_validates(
    installed_example: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from benchmark.cli import _parser, main

    lines = shell_lines(TUTORIAL.read_text())
    commands = [shlex.split(line, comments=True) for line in lines if line.startswith(".venv/bin/bench ")]
    assert {c[1] for c in commands} >= {"check", "list", "run", "report"}
    for command in commands:
        _parser().parse_args(command[1:])  # exits (SystemExit) on a flag the command line does not have
    (printf,) = [line for line in lines if line.startswith("printf ")]
    monkeypatch.chdir(installed_example)
    subprocess.run(printf, shell=True, check=True)  # writes mine.yaml, as the tutorial does
    assert main(["validate", "mine.yaml"]) == 0  # like: cbirl-paper-fast, with the installed my-progress

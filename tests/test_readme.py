"""The README's plugin example is real code: it registers, validates and runs."""

from __future__ import annotations

import re
from pathlib import Path

from benchmark.harness import run_job
from benchmark.spec import BUILTIN_SUITES, load_suite

README = Path(__file__).resolve().parent.parent / "README.md"


def test_readme_plugin_example_runs_and_imitates(tmp_path: Path) -> None:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.DOTALL)
    example = next(b for b in blocks if '@register("nearest")' in b)
    exec(compile(example, "README.md", "exec"), {"__name__": "readme_example"})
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

"""The documentation: the site builds offline with `mkdocs build --strict` (every link between pages and every
anchor resolves), the command line's page holds every command and flag of the parser, and the README is a front
door of at most 200 lines that keeps the quick start's two lines, CI's test command among them, and whose links
lead to files of the repository."""

from __future__ import annotations

import argparse
import importlib.util
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"


def test_the_site_builds_strictly(tmp_path: Path) -> None:
    built = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
        cwd=ROOT, capture_output=True, text=True, timeout=300, env={"NO_MKDOCS_2_WARNING": "1", "PATH": "/usr/bin"},
    )  # fmt: skip
    assert built.returncode == 0, built.stderr[-3000:]
    api = (tmp_path / "site" / "plugin-api" / "index.html").read_text()
    assert "TrainingContext" in api and "LearnerAlgorithm" in api  # the API reference, from the docstrings


def hooks():  # type: ignore[no-untyped-def]
    spec = importlib.util.spec_from_file_location("docs_hooks", ROOT / "docs" / "hooks.py")
    module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    spec.loader.exec_module(module)  # type: ignore[union-attr]
    return module


def test_the_command_line_page_holds_every_command_and_flag() -> None:
    from benchmark.cli import _parser

    module = hooks()
    assert module.MARK in (ROOT / "docs" / "cli.md").read_text()
    page = module.on_page_markdown(f"before\n{module.MARK}\nafter")
    for name, _, parser in module._commands(_parser(), "bench"):
        assert f"### `{name}`" in page
        for action in parser._actions:
            if not isinstance(action, argparse._HelpAction | argparse._SubParsersAction):
                for flag in action.option_strings:
                    assert f"`{flag}`" in page, (name, flag)
    assert {"`--domain`", "`--algorithm`", "`--seeds`", "`--yes`"} <= set(re.findall(r"`--[a-z-]+`", page))


def test_the_readme_is_a_front_door_that_keeps_the_quick_start() -> None:
    text = README.read_text()
    assert len(text.splitlines()) <= 200
    install = "python3 -m venv .venv && .venv/bin/pip install --no-deps -r requirements.lock -e ."
    run, test = f"{install} && .venv/bin/bench run smoke", f"{install} && .venv/bin/python -m pytest"
    assert f"```\n{run}\n```" in text and f"```\n{test}\n```" in text
    assert test in (ROOT / ".ci" / "run").read_text()  # CI runs the README's test command verbatim
    for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text):
        assert target.startswith("http") or (ROOT / target).exists(), target

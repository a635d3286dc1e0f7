"""mkdocs hooks: the command line's reference, generated from its argparse parser at every build, so that the
page cannot drift from the code (tests/test_docs.py checks that every command and flag is in it)."""

from __future__ import annotations

import argparse
from typing import Any

MARK = "<!-- the command line's reference -->"


def _rows(parser: argparse.ArgumentParser) -> list[str]:
    rows = []
    for action in parser._actions:  # argparse keeps no public list of a parser's arguments
        if isinstance(action, argparse._HelpAction | argparse._SubParsersAction):
            continue
        name = ", ".join(f"`{flag}`" for flag in action.option_strings) or f"`{action.metavar or action.dest}`"
        text = (action.help or "").replace("%%", "%").replace("|", "\\|").replace("<", "&lt;").replace("\n", " ")
        said = action.default in (None, False, [], argparse.SUPPRESS) or "default" in text
        default = "" if said else f" (default: `{action.default}`)"
        rows.append(f"| {name} | {text}{default} |")
    return rows


def _commands(parser: argparse.ArgumentParser, prefix: str) -> list[tuple[str, str, argparse.ArgumentParser]]:
    """(command, its one-line help, its parser) for every command and subcommand, in the parser's order."""
    found = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps = {choice.dest: choice.help or "" for choice in action._choices_actions}
            for name, sub in action.choices.items():
                found.append((f"{prefix} {name}", helps.get(name, ""), sub))
                found += _commands(sub, f"{prefix} {name}")
    return found


def reference() -> str:
    """Every command of `bench`, its usage, its description and a table of its arguments."""
    from benchmark.cli import _parser

    parts = []
    for name, summary, parser in _commands(_parser(), "bench"):
        usage = parser.format_usage().removeprefix("usage: ").strip()
        parts += [f"### `{name}`", "", summary.replace("%%", "%"), "", f"```\n{usage}\n```", ""]
        rows = _rows(parser)
        if rows:
            parts += ["| argument | what it does |", "|---|---|", *rows, ""]
    return "\n".join(parts)


def on_page_markdown(markdown: str, **kwargs: Any) -> str:
    return markdown.replace(MARK, reference()) if MARK in markdown else markdown

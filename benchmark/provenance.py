"""Provenance: which code and which packages produced a result, and a fingerprint of that code."""

from __future__ import annotations

import ast
import hashlib
import importlib.util
import json
import platform
import subprocess
from functools import cache
from importlib import metadata
from pathlib import Path

PACKAGES = (
    "cbirl-bench",
    "torch",
    "numpy",
    "gymnasium",
    "mujoco",
    "box2d",
    "stable-baselines3",
    "imitation",
    "pandas",
    "pyarrow",
    "pydantic",
)


@cache
def package_versions() -> dict[str, str]:
    """Installed versions of the packages that decide a result ('missing' where one is not installed); read once
    per process (importlib.metadata takes ~25 ms, which every stored job paid)."""
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "missing"
    return versions


REPOSITORY = Path(__file__).resolve().parent.parent  # the checkout that holds this package


OUTPUTS = ("reports",)
"""Tracked folders of results and rendered reports: data, not code. A run resumed in a committed results folder
rewrites its plan there, and its jobs must not be recorded as run by a dirty checkout for that."""


@cache
def git_state(root: Path = REPOSITORY, ignoring: tuple[str, ...] = ()) -> dict[str, str | bool | None]:
    """The commit of the checkout at `root`, and whether tracked files other than OUTPUTS and those `ignoring`
    names (paths relative to it) differ from it."""

    def git(*args: str) -> str | None:
        try:
            done = subprocess.run(["git", *args], cwd=root, capture_output=True, text=True, timeout=10)
        except (OSError, subprocess.TimeoutExpired):
            return None
        return done.stdout.strip() if done.returncode == 0 else None

    commit = git("rev-parse", "HEAD")
    excluded = [f":(exclude){path}" for path in (*OUTPUTS, *ignoring)]
    dirty = git("status", "--porcelain", "--untracked-files=no", "--", ".", *excluded)
    return {"commit": commit, "dirty": bool(dirty) if commit else None}


@cache
def machine() -> str:
    """The CPU model and architecture. A seed gives the same floats only on one CPU model: torch and numpy pick
    their kernels by the CPU's instruction set, and other kernels round differently."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return f"{line.split(':', 1)[1].strip()} ({platform.machine()})"
    except OSError:
        pass
    return f"{platform.processor() or 'unknown CPU'} ({platform.machine()})"


# ------------------------------------------------------------------------------------------------ code fingerprint

# The modules that decide every job's rows whatever the algorithm: the harness and what it runs on.
HARNESS_MODULES = (
    "benchmark.execution.harness",
    "benchmark.plugin.protocol",
    "benchmark.execution.guard",
    "benchmark.data.domains",
    "benchmark.data.datasets",
    "benchmark.data.experts",
    "benchmark.execution.checkpoints",
    "benchmark.execution.sandbox",  # carries every action and observation between the algorithm and the harness
    "benchmark.execution.forkserver",  # gives the algorithm's process its environment, directory and CPUs
)
HARNESS_DATA = ("benchmark/data/half_cheetah_actions.json",)


def _normalised_source(path: Path) -> str:
    """The module's syntax tree without docstrings (comments never reach it): edits to comments, docstrings or
    layout leave a fingerprint unchanged, any change to what the code does changes it."""
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (
            isinstance(body, list)
            and body
            and isinstance(body[0], ast.Expr)
            and isinstance(body[0].value, ast.Constant)
            and isinstance(body[0].value.value, str)
        ):
            node.body = body[1:] or [ast.Pass()]  # type: ignore[attr-defined]
    return ast.dump(tree, include_attributes=False)


def _module_file(name: str) -> Path | None:
    try:
        spec = importlib.util.find_spec(name)
    except ModuleNotFoundError:  # `name` is an attribute of a module, not a module
        return None
    return Path(spec.origin) if spec is not None and spec.origin and spec.origin.endswith(".py") else None


def package_modules(module: str, tops: frozenset[str] | None = None) -> list[str]:
    """`module` and every module of the top-level packages `tops` (default: its own) that it imports, transitively
    (read statically)."""
    tops = tops or frozenset({module.split(".")[0]})
    found: set[str] = set()
    todo = [module]
    while todo:
        name = todo.pop()
        path = _module_file(name)
        if name in found or path is None:
            continue
        found.add(name)
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                todo += [alias.name for alias in node.names if alias.name.split(".")[0] in tops]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:  # relative: from .x import y
                    base = ".".join([*package.split(".")[: len(package.split(".")) - node.level + 1], base]).strip(".")
                if base.split(".")[0] in tops:
                    todo.append(base)
                    todo += [f"{base}.{alias.name}" for alias in node.names]  # where a name is a module itself
    return sorted(found)


def _digest(named_texts: list[tuple[str, str]]) -> str:
    return hashlib.sha256(json.dumps(named_texts).encode()).hexdigest()[:16]


@cache
def harness_fingerprint() -> str:
    """A digest of the harness modules' code and its data files."""
    root = Path(__file__).resolve().parent.parent
    texts = [(name, _normalised_source(_module_file(name))) for name in HARNESS_MODULES]  # type: ignore[arg-type]
    texts += [(name, (root / name).read_text()) for name in HARNESS_DATA]
    return _digest(texts)


def tracked_packages(cls: type) -> frozenset[str]:
    """The top-level packages whose modules make an algorithm's code: its own, and this project's algorithms (the
    shared learner glue a plugin may build on)."""
    return frozenset({cls.__module__.split(".")[0], "algorithms"})


@cache
def _static_code(cls: type) -> tuple[list[str], str]:
    """The modules an algorithm imports (read statically) and their digest, read once per process."""
    modules = package_modules(cls.__module__, tracked_packages(cls))
    return modules, _digest([(name, _normalised_source(_module_file(name))) for name in modules])  # type: ignore[arg-type]


@cache
def code_fingerprint(cls: type, imported: tuple[str, ...] = ()) -> dict[str, str | None]:
    """What code makes a job's results: the harness, the algorithm's module and the modules of its own package and
    of algorithms/ that it imports (read statically), those its job's process imported beyond them (`imported`:
    dynamic imports), and for a third-party plugin its distribution and version. `code` digests them all; a stored
    result whose `code` differs from the current one is stale."""
    modules, algorithm = _static_code(cls)
    extra = sorted(set(imported) - set(modules) - set(HARNESS_MODULES))
    top = cls.__module__.split(".")[0]
    plugin = None
    if top not in ("algorithms", "benchmark", "tests"):  # not cbirl-bench's own: whose is it (a slower lookup)?
        distributions = metadata.packages_distributions().get(top, [])
        plugin = f"{distributions[0]} {metadata.version(distributions[0])}" if distributions else None
    fingerprint: dict[str, str | None] = {"harness": harness_fingerprint(), "algorithm": algorithm, "plugin": plugin}
    if extra:  # only then, so that the fingerprints of algorithms without dynamic imports stay what they were
        sources = [(name, _normalised_source(path)) for name in extra if (path := _module_file(name)) is not None]
        fingerprint["imported"] = _digest(sources)
        fingerprint["imported_modules"] = " ".join(extra)
    fingerprint["code"] = _digest(sorted((k, str(v)) for k, v in fingerprint.items()))
    return fingerprint

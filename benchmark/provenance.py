"""Provenance: which code and which packages produced a result."""

from __future__ import annotations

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


@cache
def git_state() -> dict[str, str | bool | None]:
    """The commit of the checkout that holds this package, and whether tracked files differ from it."""
    root = Path(__file__).resolve().parent.parent

    def git(*args: str) -> str | None:
        try:
            done = subprocess.run(["git", *args], cwd=root, capture_output=True, text=True, timeout=10)
        except (OSError, subprocess.TimeoutExpired):
            return None
        return done.stdout.strip() if done.returncode == 0 else None

    commit = git("rev-parse", "HEAD")
    dirty = git("status", "--porcelain", "--untracked-files=no")
    return {"commit": commit, "dirty": bool(dirty) if commit else None}

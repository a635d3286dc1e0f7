"""The protocol as the operating system and the interpreter enforce it in an algorithm's own process.

An algorithm runs in a child process of the harness (benchmark.execution.sandbox) that holds nothing it must not use: no
dataset, no real env, no evaluation env or seed, no result. What the child could still reach for, a PEP 578 audit
hook, installed before any plugin code is imported, refuses:

- files under the folders it must not read or write (the datasets, the results, the env implementations' sources),
  and other processes' `/proc` entries;
- importing an env implementation (gymnasium's classic-control, Box2D and MuJoCo envs, mujoco, Box2D): training envs
  come from `context.make_env()`, which the harness counts; `gymnasium.Env.__new__` refuses any other env as well;
- starting or signalling processes (subprocess, fork, exec, spawn, kill), ctypes, and the gc and frame walks that
  would find the hook's own state.

Each refusal is reported to the harness before the ProtocolViolation is raised, so a plugin that catches the exception
still fails its job.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from pathlib import PosixPath, PurePosixPath
from typing import Any

import gymnasium as gym


class ProtocolViolation(RuntimeError):
    """An algorithm reached for something the protocol does not give it."""


# Modules that implement envs: a child that imported one could step an env the harness never counts.
ENV_MODULES = (
    "gymnasium.envs.classic_control",
    "gymnasium.envs.box2d",
    "gymnasium.envs.mujoco",
    "gymnasium.envs.toy_text",
    "gymnasium.envs.phys2d",
    "gymnasium.envs.tabular",
    "mujoco",
    "Box2D",
    "gym",  # the old package, with its own copies of the envs
    # multiprocessing's spawn starts processes through it with no audit event, so a re-import is refused and the
    # child's copy refuses to fork (see `install`).
    "_posixsubprocess",
)
PATH_EVENTS = {
    "open",
    "os.remove",
    "os.rename",
    "os.rmdir",
    "os.truncate",
    "os.link",
    "os.symlink",
    "os.chmod",
    "os.chown",
    "os.utime",
    "os.mkdir",
    "os.listdir",
    "os.scandir",
    "shutil.rmtree",
}
PROCESS_EVENTS = {
    "subprocess.Popen",
    "os.system",
    "os.exec",
    "os.posix_spawn",
    "os.spawn",
    "os.fork",
    "os.forkpty",
    "os.kill",
    "os.killpg",
    "pty.spawn",
}
INTROSPECTION_EVENTS = {"gc.get_objects", "gc.get_referrers", "gc.get_referents", "sys._current_frames"}
# Exact types only: a custom path-like's __fspath__ would run plugin code inside the hook, where it could reach the
# hook's frame.
PATH_TYPES = (str, bytes, PosixPath, PurePosixPath, os.DirEntry)


def _env_module(name: str) -> bool:
    return any(name == m or name.startswith(m + ".") for m in ENV_MODULES)


def install(algorithm: str, protected: dict[str, str], report: Callable[[str], None]) -> None:
    """Install the child's audit hook (for good: audit hooks cannot be removed).

    Args:
        algorithm: the algorithm's name, for the messages.
        protected: folders whose files the algorithm may not touch (resolved here, once), each with the reason.
        report: tells the harness of a refusal before the exception is raised; it must not fail silently.

    Raises:
        RuntimeError: an env implementation was imported before the hook, so it could not be refused."""
    early = sorted(m for m in sys.modules if _env_module(m) and m != "_posixsubprocess")
    if early:
        raise RuntimeError(f"env modules imported before the protocol guard: {', '.join(early)}")
    roots = tuple((os.path.realpath(folder) + os.sep, why) for folder, why in protected.items())
    own_proc = (f"/proc/{os.getpid()}/", "/proc/self/", "/proc/thread-self/")
    realpath, fspath, startswith = os.path.realpath, os.fspath, str.startswith

    def refuse(what: str) -> None:
        message = f"algorithm {algorithm!r} {what}"
        report(message)
        raise ProtocolViolation(message)

    def forbidden(path: Any) -> str | None:
        if path is None or type(path) is int:  # the working directory, or a descriptor opened (and checked) before
            return None
        if type(path) not in PATH_TYPES:
            return f"a {type(path).__name__} (a path the guard cannot read without running its code)"
        text = fspath(path)
        text = text.decode(errors="replace") if type(text) is bytes else text
        full = realpath(text) + os.sep
        for root, why in roots:
            if startswith(full, root):
                return f"{text}: {why}"
        if startswith(full, "/proc/") and full[6:7].isdigit() and not startswith(full, own_proc):
            return f"{text}: another process's memory and files"
        return None

    def hook(event: str, args: tuple[Any, ...]) -> None:
        if event == "builtins.id":  # torch's optimizers raise it a few times a step: the hot path, and harmless
            return
        if event in PATH_EVENTS:
            for arg in args[:2] if event in ("os.rename", "os.link", "os.symlink") else args[:1]:
                if (path := forbidden(arg)) is not None:
                    refuse(f"reached for {path} ({event})")
        elif event == "import" and _env_module(args[0]):
            refuse(f"imported {args[0]}: training envs come from context.make_env(), which counts their steps")
        elif event in PROCESS_EVENTS:
            refuse(f"started or signalled a process ({event}): an algorithm runs in its job's process only")
        elif event.startswith("ctypes."):
            refuse(f"called native code through ctypes ({event})")
        elif event in INTROSPECTION_EVENTS:
            refuse(f"walked the interpreter's objects ({event})")
        elif event == UNCOUNTED_ENV:
            refuse(
                f"made a gymnasium env ({args[0]}) outside context.make_env(); training envs must come from the "
                "harness, which counts their steps and hides the reward"
            )

    sys.addaudithook(hook)
    import _posixsubprocess  # already imported by subprocess: its fork_exec raises no audit event

    def no_fork_exec(*args: Any) -> None:
        refuse("started a process (multiprocessing or _posixsubprocess)")

    _posixsubprocess.fork_exec = no_fork_exec  # type: ignore[attr-defined]
    gym.Env.__new__ = _guarded_new  # type: ignore[method-assign,assignment]


UNCOUNTED_ENV = "benchmark.uncounted_env"  # our own audit event: the hook reports it like the interpreter's
_allowed_envs: tuple[type, ...] = ()  # the sandbox's proxy env


def allow_env(cls: type) -> None:
    """Let `cls` (the sandbox's proxy of a harness env) be made in the child."""
    global _allowed_envs
    _allowed_envs = (*_allowed_envs, cls)


def _guarded_new(cls: type, *args: Any, **kwargs: Any) -> Any:
    """gymnasium.Env.__new__ in the child: any env but a wrapper or the proxy is a plugin's own, which the harness
    would not count (an env class of gymnasium's own cannot even be imported there)."""
    if not issubclass(cls, (gym.Wrapper, *_allowed_envs)):
        sys.audit(UNCOUNTED_ENV, f"{cls.__module__}.{cls.__qualname__}")
    return object.__new__(cls)

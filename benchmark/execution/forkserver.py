"""Fresh processes for the algorithms, started in milliseconds: a fork server with the learners' libraries imported.

Starting `python -m benchmark.execution.sandbox` for every job cost some 2 s of imports (torch, SB3, gymnasium),
a quarter of a smoke job. The server is a fresh interpreter, started by exec from the harness (never forked from it,
so it holds none of the harness's objects), that imports the modules it is given (the sandbox's: libraries, no plugin
code, no env implementation, no data) and then forks one child per job: each child is used for that job only, and
runs its target exactly as a process of its own would (its environment, working directory, CPUs and standard
streams are the harness's at the job's start).

    harness ---- socket pair (SOCK_SEQPACKET) ---- server ---- fork ----> child (the job's two pipes)
      START: the request (JSON) and the job's descriptors --->
      <--- STARTED pid, with a pidfd of the child (to signal it without racing a reused pid)
      <--- EXITED pid, exit status (as subprocess reports it: -N for signal N)

Written here rather than taken from multiprocessing's forkserver: that one listens on a socket file any process of
the user can connect to and runs what it is sent in a fresh fork, so a plugin could start a process without the guard;
this one serves the harness alone, over a socket pair whose other end no child keeps. It ends with its harness (its
socket's end of file), and its children end with it (the kernel kills each as the server exits: parent-death signal).
"""

from __future__ import annotations

import atexit
import contextlib
import ctypes
import importlib
import json
import os
import select
import signal
import socket
import struct
import subprocess
import sys
import time
from collections.abc import Callable
from typing import Any

START, STARTED, EXITED, READY = 1, 2, 3, 4
MESSAGE = struct.Struct("<Bii")  # kind, pid, exit status (STARTED: the request's number)
REQUEST_SIZE = 1 << 20  # the largest request: the harness's environment, as JSON


class ForkedChild:
    """One job's child, seen from the harness: the part of subprocess.Popen the sandbox uses."""

    def __init__(self, server: ForkServer, pid: int, pidfd: int) -> None:
        self.server, self.pid, self.pidfd = server, pid, pidfd

    def running(self) -> bool:
        self.server.receive(timeout=0)
        return self.pid not in self.server.statuses

    def wait(self, timeout: float | None = None) -> int | None:
        """The exit status (None: unknown, the server ended first).

        Raises:
            subprocess.TimeoutExpired: the child still runs after `timeout` seconds."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while self.pid not in self.server.statuses:
            left = None if deadline is None else deadline - time.monotonic()
            if left is not None and left <= 0:
                raise subprocess.TimeoutExpired(f"job child {self.pid}", timeout or 0)
            self.server.receive(timeout=left)
        if self.pidfd >= 0:
            os.close(self.pidfd)
            self.pidfd = -1
        return self.server.statuses[self.pid]

    def kill(self) -> None:
        """SIGKILL the child (through its pidfd: its pid may be another process's once it is reaped) and wait."""
        if self.running():
            with contextlib.suppress(ProcessLookupError):  # it ended meanwhile
                signal.pidfd_send_signal(self.pidfd, signal.SIGKILL)
        self.wait()


class ForkServer:
    """The harness's end of one fork server (see the module's docstring).

    Args:
        target: "module:function", called in each child as function(read_fd, write_fd); it must not return.
        preload: the modules the server imports before it forks any child."""

    def __init__(self, target: str, preload: tuple[str, ...] = ()) -> None:
        self.key = (_context(), target, preload)
        ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        self.process = subprocess.Popen(
            [sys.executable, "-m", "benchmark.execution.forkserver", str(theirs.fileno()), target, *preload],
            pass_fds=(theirs.fileno(),),
            stdin=subprocess.DEVNULL,
        )
        theirs.close()
        self.socket = ours
        self.children: set[int] = set()
        self.statuses: dict[int, int | None] = {}
        self.requests = 0  # numbered, so that a child started for a request that was interrupted is known
        self.started: tuple[int, int] | None = None
        if ours.recv(MESSAGE.size) != MESSAGE.pack(READY, 0, 0):  # its imports done: seconds, once
            self.close()
            raise RuntimeError("the fork server ended before it was ready")

    def alive(self) -> bool:
        return self.socket.fileno() >= 0 and self.process.poll() is None

    def start(self, read_fd: int, write_fd: int, environment: dict[str, str]) -> ForkedChild:
        """Fork a child that runs the target with `environment` added to the harness's."""
        request = {
            "environ": {**os.environ, **environment},
            "cwd": os.getcwd(),
            "cpus": sorted(os.sched_getaffinity(0)),
            "ignore_interrupt": signal.getsignal(signal.SIGINT) == signal.SIG_IGN,  # as a pool's worker does
        }
        streams = [fd if _is_open(fd) else os.open(os.devnull, os.O_RDWR) for fd in (0, 1, 2)]
        self.requests += 1
        self.started = None
        try:
            socket.send_fds(self.socket, [MESSAGE.pack(START, 0, self.requests) + json.dumps(request).encode()],
                            [read_fd, write_fd, *streams])  # fmt: skip
        finally:
            for given, fd in zip((0, 1, 2), streams, strict=True):
                if fd != given:
                    os.close(fd)
        while self.started is None:
            if not self.receive(timeout=None):
                raise RuntimeError("the fork server ended before it started the job's process")
        (pid, pidfd), self.started = self.started, None
        return ForkedChild(self, pid, pidfd)

    def receive(self, timeout: float | None) -> bool:
        """Read the server's messages that arrive within `timeout` seconds (0: those already here). False once it
        has ended: every child it still had is then of unknown status (they end with it)."""
        if self.socket.fileno() < 0:
            return False
        while select.select([self.socket], [], [], timeout)[0]:
            message, fds, _, _ = socket.recv_fds(self.socket, MESSAGE.size, 1)
            if not message:
                self.close()
                return False
            kind, pid, status = MESSAGE.unpack(message)
            if kind == STARTED:
                self.children.add(pid)
                if status == self.requests:
                    self.started = (pid, fds[0])
                else:  # its request was interrupted (a job's timeout, Ctrl-C): nobody will serve this child
                    with contextlib.suppress(ProcessLookupError):
                        signal.pidfd_send_signal(fds[0], signal.SIGKILL)
                    os.close(fds[0])
            else:
                self.statuses[pid] = status
            timeout = 0
        return True

    def close(self) -> None:
        """End the server (it exits at its socket's end of file); its children not yet reported are of unknown status
        (None): they end with it."""
        if self.socket.fileno() >= 0:
            self.socket.close()
            with contextlib.suppress(subprocess.TimeoutExpired):
                self.process.wait(timeout=5)
        for pid in self.children - set(self.statuses):
            self.statuses[pid] = None


def _is_open(fd: int) -> bool:
    try:
        os.fstat(fd)
    except OSError:
        return False
    return True


def _context() -> tuple[Any, ...]:
    """What a server inherits at its start and libraries may read as they are imported: a change means a new one."""
    return os.getpid(), os.getcwd(), sys.executable, tuple(sorted(os.environ.items()))


_server: ForkServer | None = None


def shared(target: str, preload: tuple[str, ...] = ()) -> ForkServer:
    """This process's fork server of `target`, started now if it has none, or none that matches its environment and
    working directory (a test that changes either gets a new one)."""
    global _server
    if _server is None or not _server.alive() or _server.key != (_context(), target, preload):
        _close_own_server()
        _server = ForkServer(target, preload)
    return _server


@atexit.register
def _close_own_server() -> None:
    """Close this process's server (not one a parent of a fork started: that one is its parent's)."""
    if _server is not None and _server.key[0][0] == os.getpid():
        _server.close()


# ------------------------------------------------------------------------------------------------ the server's side


PR_SET_PDEATHSIG = 1  # from <linux/prctl.h>


def _end_with(server: int) -> None:
    """Have the kernel kill this fresh fork when the server exits, and exit now if it already has.

    Watching getppid() from the child instead would race: a server gone before the child first reads its parent leaves
    the child watching its new one. prctl is in no module of the standard library, hence ctypes."""
    if ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL) != 0:
        os._exit(1)
    if os.getppid() != server:  # it exited before the signal was armed
        os._exit(1)


def _become_child(target: Callable[[int, int], None], request: dict[str, Any], fds: list[int]) -> None:
    """In the fresh fork: take the job's descriptors, environment, directory and CPUs, then run the job's child."""
    read_fd, write_fd, *streams = fds
    for stream, fd in enumerate(streams):
        os.dup2(fd, stream)
        os.close(fd)
    os.environ.clear()
    os.environ.update(request["environ"])
    os.chdir(request["cwd"])
    os.sched_setaffinity(0, request["cpus"])
    signal.signal(signal.SIGINT, signal.SIG_IGN if request["ignore_interrupt"] else signal.default_int_handler)
    target(read_fd, write_fd)
    os._exit(1)  # the target ends the process itself


def serve(connection: socket.socket, target: Callable[[int, int], None]) -> None:
    """Fork a child for each request until the harness closes its end; report each child's exit."""
    children: dict[int, int] = {}  # pidfd -> pid
    while True:
        ready = select.select([connection, *children], [], [])[0]
        for source in ready:
            if source is connection:
                message, fds, _, _ = socket.recv_fds(connection, REQUEST_SIZE, 5)
                if not message:
                    os._exit(0)  # the harness is gone; the kernel ends the children with this process
                number = MESSAGE.unpack_from(message)[2]
                request = json.loads(message[MESSAGE.size :])
                server = os.getpid()
                pid = os.fork()
                if pid == 0:
                    _end_with(server)
                    connection.close()
                    for pidfd in children:
                        os.close(pidfd)
                    try:
                        _become_child(target, request, fds)
                    finally:
                        os._exit(1)
                for fd in fds:
                    os.close(fd)
                pidfd = os.pidfd_open(pid)
                socket.send_fds(connection, [MESSAGE.pack(STARTED, pid, number)], [pidfd])
                children[pidfd] = pid
            else:
                pid = children.pop(source)
                os.close(source)
                _, status = os.waitpid(pid, 0)
                connection.send(MESSAGE.pack(EXITED, pid, os.waitstatus_to_exitcode(status)))


def main(fd: int, target: str, preload: list[str]) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the harness's to handle; this ends with it
    for module in preload:
        importlib.import_module(module)
    module, _, function = target.partition(":")
    run = getattr(importlib.import_module(module), function)
    connection = socket.socket(fileno=fd)
    try:
        connection.send(MESSAGE.pack(READY, 0, 0))
        serve(connection, run)
    except (BrokenPipeError, ConnectionResetError):
        os._exit(0)  # the harness is gone


if __name__ == "__main__":
    main(int(sys.argv[1]), sys.argv[2], sys.argv[3:])

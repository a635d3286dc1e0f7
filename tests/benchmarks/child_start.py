"""What starting a job's process costs: a fresh interpreter importing what every child imports (the way before the fork
server) against a fork of the server, paired rounds in one process, medians.

    OMP_NUM_THREADS=1 python -m tests.benchmarks.child_start --rounds 5
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

from benchmark.execution import forkserver, sandbox


def exit_at_once(read_fd: int, write_fd: int) -> None:
    os._exit(0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    rounds = parser.parse_args().rounds
    preload = (sandbox.__name__, *sandbox.CHILD_PRELOAD)
    imports = "; ".join(f"import {module}" for module in preload)
    server = forkserver.ForkServer("tests.benchmarks.child_start:exit_at_once", preload)
    fresh, forked = [], []
    for _ in range(rounds):
        clock = time.perf_counter()
        subprocess.run([sys.executable, "-c", imports], check=True)
        fresh.append(time.perf_counter() - clock)
        read_fd, write_fd = os.pipe()
        clock = time.perf_counter()
        server.start(read_fd, write_fd, {}).wait()
        forked.append(time.perf_counter() - clock)
        os.close(read_fd)
        os.close(write_fd)
    server.close()
    a, b = statistics.median(fresh), statistics.median(forked)
    print(f"fresh interpreter {a * 1e3:.0f} ms, fork of the server {b * 1e3:.1f} ms: {a / b:.0f}x ({rounds} rounds)")


if __name__ == "__main__":
    main()

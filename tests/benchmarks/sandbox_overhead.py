"""What the process boundary costs `rl`: its training steps per second through the harness (the algorithm in its own
process, every env step over the pipe) against the same training in this process (tests.conftest.train_here),
alternating in one process so that the machine's drift hits both alike:

    OMP_NUM_THREADS=1 python -m tests.benchmarks.sandbox_overhead [--budget 20000] [--rounds 5] [domains...]

Both paths step the same `TrainingEnv` in this process, so a step's cost is timed the same way in both: the wall time
over the training env's last three quarters of steps (the learner's updates included; the child's start, its
imports, the first updates' lazy imports and the final evaluation excluded, as fixed costs). The child's start is
printed on its own. Both paths do the same arithmetic (the rows are bit-identical), so this is time alone.
"""

from __future__ import annotations

import argparse
import statistics
import time
from unittest import mock

from benchmark.execution import harness
from benchmark.suites.spec import Job
from tests.benchmarks.test_throughput import BUDGETS, shortened_job
from tests.conftest import train_here


def at_budget(domain: str, budget: int) -> Job:
    job = shortened_job(domain, "rl")
    return Job(job.suite, {**job.spec, "budget": budget, "evaluation": {"every": budget, "episodes": 1}})


def step_seconds(path: str, job: Job) -> tuple[float, float]:
    """(Seconds per training step from the first to the last, seconds before the first step) of training `job`."""
    stamps: list[float] = []
    step = harness.TrainingEnv.step

    def timed(self: harness.TrainingEnv, action: object) -> object:
        stamps.append(time.perf_counter())
        return step(self, action)

    started = time.perf_counter()
    with mock.patch.object(harness.TrainingEnv, "step", timed):
        if path == "sandbox":
            outcome = harness.run_job(job)
            if outcome.status != "done":
                raise SystemExit(f"{job.label}: {outcome.error}")
        else:
            train_here(job)
    warm = len(stamps) // 4  # past the first updates' lazy imports (torch's optimizer, the loss), a fixed cost
    return (stamps[-1] - stamps[warm]) / (len(stamps) - 1 - warm), stamps[0] - started


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("domains", nargs="*", default=sorted(BUDGETS))
    parser.add_argument("--budget", type=int, default=20_000)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    for domain in args.domains:
        per_step: dict[str, list[float]] = {"here": [], "sandbox": []}
        start: list[float] = []
        for _ in range(args.rounds):
            before = {}
            for path in per_step:
                seconds, before[path] = step_seconds(path, at_budget(domain, args.budget))
                per_step[path].append(seconds)
            start.append(before["sandbox"] - before["here"])
        ratios = [h / s for s, h in zip(per_step["sandbox"], per_step["here"], strict=True)]
        here, boxed = (statistics.median(per_step[p]) * 1e6 for p in ("here", "sandbox"))
        print(
            f"{domain}: {here:.0f} us/step in this process, {boxed:.0f} us/step through the harness: "
            f"steps/s at {statistics.median(ratios):.3f}x (median of {args.rounds} rounds' ratios "
            f"{', '.join(f'{r:.3f}' for r in ratios)}); the child's start {statistics.median(start):.1f} s a job",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

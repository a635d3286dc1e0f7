"""What the process boundary costs `rl`: its training steps per second through the harness (the algorithm in its own
process, every env step over the pipe) against the same training in this process (tests.conftest.train_here),
alternating in one process so that the machine's drift hits both alike:

    OMP_NUM_THREADS=1 python -m tests.benchmarks.sandbox_overhead [--budget 20000] [--rounds 3] [domains...]

A step's cost is the difference of two budgets' times over their difference, so the fixed costs (the child's start
and imports, the final evaluation) cancel; the child's start is printed on its own. Both paths do the same arithmetic
(the rows are bit-identical), so this is time alone.
"""

from __future__ import annotations

import argparse
import statistics
import time

from benchmark.harness import run_job
from benchmark.spec import Job
from tests.benchmarks.test_throughput import BUDGETS, shortened_job
from tests.conftest import train_here


def at_budget(domain: str, budget: int) -> Job:
    job = shortened_job(domain, "rl")
    return Job(job.suite, {**job.spec, "budget": budget, "evaluation": {"every": budget, "episodes": 1}})


def seconds(path: str, job: Job) -> float:
    """Wall seconds of training `job`: through the harness (minus its evaluation) or in this process."""
    started = time.perf_counter()
    if path == "sandbox":
        outcome = run_job(job)
        if outcome.status != "done":
            raise SystemExit(f"{job.label}: {outcome.error}")
        return time.perf_counter() - started - outcome.eval_seconds
    train_here(job)
    return time.perf_counter() - started


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("domains", nargs="*", default=sorted(BUDGETS))
    parser.add_argument("--budget", type=int, default=20_000)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    small = 2048  # one PPO rollout: the fixed costs, and the learner's first update
    for domain in args.domains:
        per_step: dict[str, list[float]] = {"here": [], "sandbox": []}
        start: list[float] = []
        for _ in range(args.rounds):
            times = {(p, b): seconds(p, at_budget(domain, b)) for p in per_step for b in (small, args.budget)}
            for path in per_step:
                per_step[path].append((times[path, args.budget] - times[path, small]) / (args.budget - small))
            start.append(times["sandbox", small] - times["here", small])
        ratios = [s / h for s, h in zip(per_step["sandbox"], per_step["here"], strict=True)]
        here, boxed = (statistics.median(per_step[p]) * 1e6 for p in ("here", "sandbox"))
        print(
            f"{domain}: {here:.0f} us/step in this process, {boxed:.0f} us/step through the harness: "
            f"steps/s at {1 / statistics.median(ratios):.3f}x (median of {args.rounds} rounds' ratios "
            f"{', '.join(f'{r:.3f}' for r in ratios)}); the child's start {statistics.median(start):.1f} s a job",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""CB-IRL's speed against the same learner on the env's reward (`rl`), as whole training runs at a chosen budget,
alternating in one process so that the machine's drift hits both alike (test_throughput.py's shortened paper-suite
jobs, with the budget given here):

    OMP_NUM_THREADS=1 python -m tests.benchmarks.paired_throughput mountain-car --budget 100000 [--rounds 3]

Prints each round's training seconds, the median of each, their ratio rl / cbirl (the goal: >= 0.85) and the median
of the rounds' own ratios. At the paper's budget the fixed costs (E's pretraining, the learner's warm-up) weigh as
they do in the paper suite's jobs.
"""

from __future__ import annotations

import argparse
import statistics

from benchmark.execution.harness import run_job
from benchmark.suites.spec import Job
from tests.benchmarks.test_throughput import BUDGETS, shortened_job


def at_budget(domain: str, algorithm: str, budget: int) -> Job:
    """The shortened paper-suite job, trained for `budget` steps and evaluated once at the end.

    Args:
        domain: one of the paper suite's four.
        algorithm: "rl" or "cbirl".
        budget: env steps of training.

    Returns:
        The job."""
    job = shortened_job(domain, algorithm)
    return Job(job.suite, {**job.spec, "budget": budget, "evaluation": {"every": budget, "episodes": 1}})


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("domain", choices=sorted(BUDGETS))
    parser.add_argument("--budget", type=int, required=True)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    jobs = {algorithm: at_budget(args.domain, algorithm, args.budget) for algorithm in ("rl", "cbirl")}
    seconds: dict[str, list[float]] = {algorithm: [] for algorithm in jobs}
    for _ in range(args.rounds):
        for algorithm, job in jobs.items():
            outcome = run_job(job)
            if outcome.status != "done":
                raise SystemExit(f"{job.label}: {outcome.error}")
            seconds[algorithm].append(outcome.train_seconds)
    rounds = ", ".join(f"({a:.1f}, {b:.1f})" for a, b in zip(seconds["rl"], seconds["cbirl"], strict=True))
    medians = {algorithm: statistics.median(times) for algorithm, times in seconds.items()}
    ratios = [a / b for a, b in zip(seconds["rl"], seconds["cbirl"], strict=True)]
    print(f"rounds (rl, cbirl), s: {rounds}")
    print(
        f"{args.domain}, {args.budget} steps, median of {args.rounds} rounds: rl {medians['rl']:.1f} s, "
        f"cbirl {medians['cbirl']:.1f} s, cbirl at {medians['rl'] / medians['cbirl']:.2f}x rl's speed "
        f"(median of the rounds' ratios {statistics.median(ratios):.2f}x)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Scale, measured (a script, not a timed test): 200 tiny jobs through the serial, process and Ray executors.

    python -m tests.benchmarks.scale_executors [--jobs 200] [--repeats 1]

Prints wall time per executor, the speed-up of the process executor (2 workers) over serial, Ray against process
on this one machine (cold: `bench run` starts and stops a local Ray instance, ~8 s; warm: an instance is already
running, as on a cluster), and the scheduler's own overhead per job: the serial run's wall time minus the time
spent inside the jobs, over the number of jobs (loading the suite, storing each result, progress).
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

from rich.console import Console

from benchmark.execution.scheduler import run_suite
from benchmark.results.store import Store
from benchmark.suites.spec import load_suite

SUITE = """\
name: scale
seeds: {jobs}
evaluation: {{every: 512, episodes: 2}}
tasks:
  - {{domain: mountain-car, budget: 512, demonstrations: {{trajectories: 1, subsample: 10}}}}
algorithms:
  rl: {{params: {{learner: PPO, hyperparameters: {{n_steps: 256, batch_size: 64, n_epochs: 2}}}}}}
"""


def timed_run(folder: Path, executor: str) -> tuple[float, float]:
    """Wall seconds of one run of the suite in `folder`, and the seconds spent inside its jobs."""
    warm = executor == "ray (warm)"
    if warm:
        import ray

        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
        executor = "ray"
    with open(os.devnull, "w") as devnull:
        started = time.perf_counter()
        suite = load_suite(folder / "suite.yaml")
        summary = run_suite(suite, folder / executor, executor=executor, workers=2, console=Console(file=devnull))
        wall = time.perf_counter() - started
    assert summary.failed == 0, f"{summary.failed} jobs failed"
    records = Store(folder / executor).records()
    if warm:
        ray.shutdown()
    return wall, float((records["finished"] - records["started"]).sum())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--jobs", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args()
    walls: dict[str, list[float]] = {"serial": [], "process": [], "ray (cold)": [], "ray (warm)": []}
    overheads = []
    for _ in range(args.repeats):
        for executor in walls:  # paired: the three executors back to back in each repeat
            with tempfile.TemporaryDirectory() as folder:
                (Path(folder) / "suite.yaml").write_text(SUITE.format(jobs=args.jobs))
                wall, inside = timed_run(Path(folder), executor.replace(" (cold)", ""))
            walls[executor].append(wall)
            if executor == "serial":
                overheads.append((wall - inside) / args.jobs)
    median = {name: statistics.median(values) for name, values in walls.items()}
    print(f"{args.jobs} jobs, {args.repeats} repeats, medians:")
    for name, wall in median.items():
        print(f"  {name:10s} {wall:7.1f} s  {args.jobs / wall:6.1f} jobs/s")
    print(f"  process / serial speed-up: {median['serial'] / median['process']:.2f}x (goal >= 1.7x on 2 cores)")
    for ray in ("ray (cold)", "ray (warm)"):
        print(f"  {ray} / process wall time: {median[ray] / median['process']:.2f} (goal within 15%: <= 1.15)")
    print(f"  scheduler overhead per job: {1000 * statistics.median(overheads):.1f} ms (goal < 50 ms)")


if __name__ == "__main__":
    main()

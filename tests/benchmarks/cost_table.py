"""What a suite costs: training env steps per second of every learner-based algorithm of a suite on every domain,
from short runs of each job's seed-0 settings, and the CPU-hours per job and for the whole suite projected from it.

    OMP_NUM_THREADS=1 python -m tests.benchmarks.cost_table paper --steps 10000 --out reports/paper/cost.json
    OMP_NUM_THREADS=1 python -m tests.benchmarks.cost_table cbirl-paper-fast --steps 10000 \
        --algorithm density,pwil,waifo,difo --out reports/cbirl-paper-fast/cost.json   # what the paper does not run
    OMP_NUM_THREADS=1 python -m tests.benchmarks.cost_table paper --steps 10000 \
        --algorithm nearest-progress --add --out reports/paper/cost.json   # into the table, the others' rows kept

The rate is the marginal one: (2s - s) steps over the difference of the training times of two runs of s and 2s
steps, so that a fixed cost (building the learner, CB-IRL's pretraining) and a warm-up of random steps (DQN's
learning_starts, which a run of s steps must pass first: s is raised to learning_starts + s) do not flatter it.
Evaluation is timed apart (one evaluation of the suite's episodes per run) and projected at the suite's schedule. A
job's projection is budget / rate + evaluations x seconds per evaluation; algorithms that take no env step (random,
expert, bc) are counted at what their run took. `bench validate` estimates a suite's CPU time from the table.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from benchmark.execution.harness import run_job
from benchmark.suites.spec import Job, load_suite


def measure(job: Job, steps: int) -> dict[str, float]:
    """One run of `job` cut to `steps` env steps, with one evaluation at the end."""
    episodes = job.spec["evaluation"]["episodes"]
    short = Job(job.suite, {**job.spec, "budget": steps, "evaluation": {"every": steps, "episodes": episodes}})
    started = time.time()
    outcome = run_job(short)
    if outcome.status != "done":
        raise RuntimeError(f"{job.label}: {outcome.error}")
    return {"train_seconds": outcome.train_seconds, "eval_seconds": outcome.eval_seconds, "wall": time.time() - started}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("suite")
    parser.add_argument("--steps", type=int, default=20_000, help="env steps of each short run")
    parser.add_argument("--out", type=Path, help="write the table as JSON here")
    parser.add_argument("--algorithm", help="measure only these entries (comma-separated)")
    parser.add_argument("--add", action="store_true", help="add the rows to --out's table, replacing only their own")
    args = parser.parse_args()
    if args.add and not (args.out and args.out.is_file()):
        parser.error("--add needs an existing table as --out")
    suite = load_suite(args.suite)
    wanted = set(args.algorithm.split(",")) if args.algorithm else {job.spec["algorithm"] for job in suite.jobs}
    rows = []
    seen: set[tuple[str, str]] = set()
    for job in (job for job in suite.jobs if job.spec["algorithm"] in wanted):
        key = (job.task, job.spec["algorithm"])
        if key in seen:
            continue
        seen.add(key)
        seeds = sum(1 for j in suite.jobs if (j.task, j.spec["algorithm"]) == key)
        params = job.spec["params"]
        learner = params.get("learner") is not None or "pre_demo_steps" in params
        warmup = params.get("hyperparameters", {}).get("learning_starts", 0) if params.get("learner") == "DQN" else 0
        budget, every = job.spec["budget"], job.spec["evaluation"]["every"]
        short = min(warmup + args.steps, budget)
        first = measure(job, short)
        per_second = None
        if learner and 2 * short - warmup <= budget:
            second = measure(job, 2 * short - warmup)
            per_second = (short - warmup) / max(1e-9, second["train_seconds"] - first["train_seconds"])
        elif learner:
            per_second = short / first["train_seconds"]
        evaluations = budget // every + (1 if budget % every else 0)
        hours = (budget / per_second if per_second else first["train_seconds"]) + evaluations * first["eval_seconds"]
        rows.append(
            {
                "task": job.task,
                "domain": job.spec["domain"],
                "algorithm": job.spec["algorithm"],
                "registered": job.spec.get("plugin", job.spec["algorithm"]),
                "seeds": seeds,
                "env steps per s": round(per_second, 1) if per_second else None,
                "seconds": round(first["train_seconds"], 2),
                "s per evaluation": round(first["eval_seconds"], 2),
                "episodes per evaluation": job.spec["evaluation"]["episodes"],
                "CPU-hours per job": round(hours / 3600, 3),
                "CPU-hours": round(seeds * hours / 3600, 3),
            }
        )
        print(json.dumps(rows[-1]), flush=True)
    if args.add:
        measured = {(r["task"], r["algorithm"]) for r in rows}
        kept = json.loads(args.out.read_text())["rows"]
        rows = [r for r in kept if (r["task"], r["algorithm"]) not in measured] + rows
    total = sum(r["CPU-hours"] for r in rows)
    print(json.dumps({"suite": suite.name, "CPU-hours": round(total, 2), "measured with": f"{args.steps} steps"}))
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        table = {"suite": suite.name, "steps": args.steps, "rows": rows, "total": total}
        args.out.write_text(json.dumps(table, indent=1))


if __name__ == "__main__":
    main()

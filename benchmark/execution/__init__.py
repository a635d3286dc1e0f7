"""Running jobs: the scheduler and executors (who runs what where), one job's life in the harness, the algorithm's
own process (sandbox) and its guard, checkpoints, and what reruns jobs: conformance checks, reproduction and
tuning. Imports `benchmark.results` and below."""

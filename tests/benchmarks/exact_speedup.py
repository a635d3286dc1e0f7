"""The exact speed-up, paired in one process: a shortened paper-suite job (tests/benchmarks/test_throughput.py's)
trained with this checkout's SB3 glue and with SB3's own parts swapped back in (PPO's own rollout and update,
ActorCriticPolicy and its Adam, RolloutBuffer, DummyVecEnv, nn.Module calls; for `gaifo-paper` SB3's DQN update
and action choice, torch's Adam for the discriminator and imitation's train_disc), in alternating rounds, so that
the machine's drift hits both alike.

    OMP_NUM_THREADS=1 python -m tests.benchmarks.exact_speedup half-cheetah-discrete rl [--rounds 5]
    OMP_NUM_THREADS=1 python -m tests.benchmarks.exact_speedup mountain-car gaifo-paper --rounds 3

Prints each round's training seconds, the median of each and their ratio, the median of the rounds' own ratios
(robust to the machine's drift), and fails unless every round of both gave the same rows and diagnostics bit for
bit (all but the wall time): the speed-up must not change a number.
"""

from __future__ import annotations

import argparse
import contextlib
import statistics
from collections.abc import Iterator
from typing import Any
from unittest import mock

import pandas as pd
import torch
from stable_baselines3 import A2C, PPO
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.vec_env import DummyVecEnv
from torch import nn

from benchmark.execution.harness import run_job
from benchmark.execution.reproduce import DIAGNOSTIC_COLUMNS, ROW_COLUMNS, identical
from benchmark.results.store import JobOutcome
from tests.benchmarks.test_throughput import BUDGETS, shortened_job


@contextlib.contextmanager
def sb3_as_released() -> Iterator[None]:
    """algorithms.common.sb3 as it was before the lean policy: SB3's algorithms, policy (and its Adam), rollout buffer
    and vec env, layers called as modules."""
    with (
        mock.patch("algorithms.common.sb3.LeanPPO", PPO),
        mock.patch("algorithms.common.sb3.LeanA2C", A2C),
        mock.patch("algorithms.common.sb3.LeanCategoricalPolicy", ActorCriticPolicy),
        mock.patch("algorithms.common.sb3.CopyingRolloutBuffer", RolloutBuffer),
        mock.patch("algorithms.common.sb3.CopyingDummyVecEnv", DummyVecEnv),
        mock.patch("algorithms.common.sb3.run_layers", lambda module, x: nn.Module.__call__(module, x)),
        mock.patch("algorithms.gaifo.make_lean", lambda model: None),
        mock.patch("algorithms.gaifo.LeanAdam", torch.optim.Adam),
        mock.patch("algorithms.gaifo.gail_discriminator_step", imitations_discriminator_step),
    ):
        yield


def imitations_discriminator_step(trainer: Any, expert: dict[str, Any], agent: dict[str, Any] | None) -> Any:
    from imitation.algorithms.adversarial.gail import GAIL

    return GAIL.train_disc(trainer, expert_samples=expert, gen_samples=agent)


def same(a: JobOutcome, b: JobOutcome) -> bool:
    """The same rows and diagnostics, bit for bit, all but the wall time."""
    return identical(pd.DataFrame(a.rows), pd.DataFrame(b.rows), ROW_COLUMNS) and identical(
        pd.DataFrame(a.diagnostics), pd.DataFrame(b.diagnostics), DIAGNOSTIC_COLUMNS
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("domain", choices=sorted(BUDGETS))
    parser.add_argument("algorithm", choices=("rl", "cbirl", "gaifo-paper"))
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    job = shortened_job(args.domain, args.algorithm)
    outcomes: dict[str, list[JobOutcome]] = {"sb3": [], "lean": []}
    for _ in range(args.rounds):
        with sb3_as_released():
            outcomes["sb3"].append(run_job(job))
        outcomes["lean"].append(run_job(job))
    first = outcomes["sb3"][0]
    exact = all(o.status == "done" and same(first, o) for runs in outcomes.values() for o in runs)
    seconds = {name: statistics.median(o.train_seconds for o in runs) for name, runs in outcomes.items()}
    pairs = [(a.train_seconds, b.train_seconds) for a, b in zip(outcomes["sb3"], outcomes["lean"], strict=True)]
    print("rounds (SB3's parts, lean), s: " + ", ".join(f"({a:.2f}, {b:.2f})" for a, b in pairs))
    print(
        f"{args.domain} {args.algorithm}, {BUDGETS[args.domain]} steps, median of {args.rounds} rounds: "
        f"SB3's parts {seconds['sb3']:.2f} s, lean {seconds['lean']:.2f} s, "
        f"speed-up {seconds['sb3'] / seconds['lean']:.2f}x (median of the rounds' ratios "
        f"{statistics.median(a / b for a, b in pairs):.2f}x); every round bit-identical: {exact}"
    )
    return 0 if exact else 1


if __name__ == "__main__":
    raise SystemExit(main())

"""`bench check` (benchmark.execution.conformance): every built-in algorithm keeps the protocol, and each kind of
cheating or sloppiness a plugin could commit is caught by the property meant to catch it."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from benchmark.cli import main
from benchmark.data import datasets
from benchmark.execution import conformance
from benchmark.execution.scheduler import run_suite
from benchmark.plugin.protocol import Algorithm
from benchmark.plugin.registry import BUILTIN, register
from benchmark.results.store import Store
from benchmark.suites.spec import load_suite
from tests.conftest import quiet

PPO = {"learner": "PPO", "hyperparameters": {"n_steps": 64, "batch_size": 32}}
PARAMS = {
    "cbirl": {**PPO, "pretrain_epochs": 5},
    "gaifo": PPO,
    "gail": PPO,
    "rl": PPO,
    "bco": {"pre_demo_steps": 100, "updates": 20, "inverse_updates": 20},
    "bc": {"updates": 20},
}


def results(name: str, datasets_root: Path, budget: int = 300) -> dict[str, conformance.Result]:
    found = conformance.check(
        name, "BenchChain-v0", budget, PARAMS.get(name, {}), dataset_root=datasets_root, horizon=30
    )
    return {result.name: result for result in found}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(BUILTIN))
def test_every_builtin_algorithm_conforms(name: str, chain_datasets: Path) -> None:
    found = results(name, chain_datasets)
    assert [r for r in found.values() if r.passed is False] == []
    assert set(found) == {"predict", "reward hidden", "demonstrations", "budget", "determinism", "checkpoint"}


class Walker(Algorithm):
    """Walks right in its training env: a well-behaved base for the cheats below."""

    def learn(self) -> None:
        env = self.context.make_env()
        env.reset(seed=self.context.seed)
        while True:
            if env.step(1)[3]:  # truncated at the horizon
                env.reset()

    def predict(self, observations: np.ndarray) -> np.ndarray:
        return np.ones(len(observations), dtype=np.int64)


@register("test-makes-its-own-env")
class MakesItsOwnEnv(Walker):
    def learn(self) -> None:
        gym.make("BenchChain-v0")  # uncounted, and its reward is not hidden


@register("test-reads-the-dataset")
class ReadsTheDataset(Walker):
    def learn(self) -> None:
        datasets.load("mountain-car").array("actions")


@register("test-forgets-its-checkpoint")
class ForgetsItsCheckpoint(Walker):
    def __init__(self, context) -> None:  # type: ignore[no-untyped-def]
        super().__init__(context)
        self.bias = np.zeros(1)

    def learn(self) -> None:
        self.bias += 1
        super().learn()

    def state(self) -> dict:
        return {"bias": self.bias.copy()}

    def load_state(self, state: dict, steps_used: int) -> None:
        pass  # restores nothing


@register("test-unseeded")
class Unseeded(Walker):
    def learn(self) -> None:
        self.weights = np.random.default_rng().normal(size=3)  # not from context.seed
        super().learn()

    def state(self) -> dict:
        return {"weights": self.weights}

    def load_state(self, state: dict, steps_used: int) -> None:
        self.weights = state["weights"]


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("test-makes-its-own-env", "made a gymnasium env (tests.conftest.ChainWalk) outside context.make_env()"),
        ("test-reads-the-dataset", "the datasets are the harness's"),
    ],
)
def test_reaching_around_the_harness_fails_the_job_with_a_protocol_violation(
    name: str, message: str, chain_datasets: Path
) -> None:
    (only,) = results(name, chain_datasets).values()
    assert only.passed is False and "ProtocolViolation" in only.detail and message in only.detail


def test_a_load_state_that_restores_nothing_fails_the_checkpoint_check(chain_datasets: Path) -> None:
    found = results("test-forgets-its-checkpoint", chain_datasets)
    assert found["checkpoint"].passed is False
    assert found["determinism"].passed and found["reward hidden"].passed and found["budget"].passed


def test_an_unseeded_generator_fails_the_determinism_check(chain_datasets: Path) -> None:
    assert results("test-unseeded", chain_datasets)["determinism"].passed is False


def test_bench_check_prints_a_line_per_property_and_fails_on_a_violation(
    chain_datasets: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = ["--domain", "BenchChain-v0", "--horizon", "30", "--budget", "200", "--datasets", str(chain_datasets)]
    assert main(["check", "random", *args]) == 0
    out = capsys.readouterr().out
    assert "pass  reward hidden" in out and "skip  checkpoint" in out
    assert main(["check", "test-forgets-its-checkpoint", *args]) == 1
    assert "FAIL  checkpoint" in capsys.readouterr().out


def test_a_protocol_violation_in_a_suite_is_recorded_in_the_job_table(tmp_path: Path, chain_datasets: Path) -> None:
    (tmp_path / "suite.yaml").write_text(conformance.suite_text("test-makes-its-own-env", "BenchChain-v0", 200, {}, 30))
    suite = load_suite(tmp_path / "suite.yaml", chain_datasets)
    summary = run_suite(suite, tmp_path / "out", executor="serial", dataset_root=chain_datasets, console=quiet())
    assert summary.failed == 1
    (record,) = Store(tmp_path / "out").records().to_dict("records")
    assert record["status"] == "failed" and record["error"].startswith("ProtocolViolation: algorithm")

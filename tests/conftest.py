"""Shared fixtures: small suites on the committed mountain-car dataset, and test-only algorithms."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
from rich.console import Console

from benchmark.data import datasets, experts
from benchmark.data.domains import get_domain
from benchmark.data.experts import record_dataset
from benchmark.execution.harness import StepCounter, TrainingEnv
from benchmark.execution.sandbox import seed_everything
from benchmark.plugin import registry
from benchmark.plugin.protocol import Algorithm, BudgetExhausted, Capability, TrainingContext
from benchmark.plugin.registry import register
from benchmark.suites.spec import Job

REPO = Path(__file__).resolve().parent.parent

# One intra-op thread in the test process, as in every job's own process (benchmark.execution.sandbox): beside a
# busy process on a 2-core machine torch's default two threads spin against each other, and the tests' tiny networks
# trained 12x slower (tests/test_cbirl.py's Equality Net chain: 11.7 s against 0.96 s for 50 rounds); on an idle
# machine the two take the same time.
torch.set_num_threads(1)


@register("test-greedy")
class GreedyStepper(Algorithm):
    """Steps one env with action 0 forever, logging what it sees: tests the harness's budget and hiding."""

    def learn(self) -> None:
        env = self.context.make_env()
        env.reset(seed=0)
        while True:
            _, reward, _, truncated, info = env.step(0)
            self.context.log("reward", reward)  # what it saw, as the harness stores it
            self.context.log("info keys", len(info))
            if truncated:
                env.reset()

    def predict(self, observations: np.ndarray) -> np.ndarray:
        return np.zeros(len(observations), dtype=np.int64)


@register("test-crash")
class Crash(Algorithm):
    """Raises in learn(): a job that fails."""

    def learn(self) -> None:
        raise RuntimeError("planted failure")

    def predict(self, observations: np.ndarray) -> np.ndarray:
        raise AssertionError("never evaluated")


@pytest.fixture(autouse=True)
def own_temp_dir(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> None:
    """Each test's temp dir is its own, under pytest's (which keeps the last three runs): SB3's and imitation's
    default loggers make folders there, and a killed worker leaves its job's scratch dir, which would otherwise pile
    up in /tmp with every test run."""
    temp = tmp_path_factory.mktemp("tempdir")
    monkeypatch.setattr(tempfile, "tempdir", str(temp))  # this process's
    monkeypatch.setenv("TMPDIR", str(temp))  # and the spawned workers'


SUITE = """\
name: resumable
seeds: 3
evaluation: {every: 500, episodes: 2}
tasks:
  - {domain: mountain-car, budget: 1000}
algorithms:
  random: {}
  rl: {params: {learner: PPO, hyperparameters: {n_steps: 128, batch_size: 64}}}
"""
"""Two algorithms x 3 seeds on mountain-car, a learner among them: for scheduler, fault and executor tests."""


def quiet() -> Console:
    """A console that prints nothing."""
    return Console(file=open(os.devnull, "w"))


def alive(pid: int) -> bool:
    """Whether process `pid` exists and is not a zombie."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except FileNotFoundError:
        return False


def tensors(value: object) -> list[torch.Tensor]:
    """Every tensor (and number) in a nested state, flattened, in a fixed order."""
    if isinstance(value, torch.Tensor):
        return [value.flatten().double()]
    if isinstance(value, np.ndarray):
        return [torch.from_numpy(value).flatten().double()]
    if isinstance(value, dict):
        return [t for key in sorted(value, key=str) for t in tensors(value[key])]
    if isinstance(value, list | tuple):
        return [t for item in value for t in tensors(item)]
    return [torch.tensor([float(value)])] if isinstance(value, int | float) and not isinstance(value, bool) else []


def trained_state(algorithm: Algorithm) -> torch.Tensor:
    """An algorithm's trained state as one vector: its checkpoint state, or for one that cannot resume (bc), its
    cloned policy's weights."""
    state = algorithm.state() if type(algorithm).state is not Algorithm.state else None
    if state is None:
        state = {"policy": algorithm.cloner.policy.state_dict()}  # type: ignore[attr-defined]
    return torch.cat(tensors(state))


def train_here(job: Job, dataset_root: Path | None = None) -> Algorithm:
    """The job's algorithm trained in this process, for white-box tests of what it built, saw or learned (the harness
    trains it in its own process, out of reach): its task's view and a counted, reward-hiding env as the harness
    gives them, no evaluations."""
    spec = job.spec
    cls = registry.get(spec.get("plugin", spec["algorithm"]))
    domain = get_domain(spec["domain"], spec["horizon"])
    dataset = datasets.load(spec["domain"], dataset_root, spec.get("dataset"), spec.get("expert", "ours"))
    full, demos = Capability.FULL_TRAJECTORIES in cls.capabilities, spec["demonstrations"]
    actions = Capability.EXPERT_ACTIONS in cls.capabilities
    view = dataset.view(demos["indices"], 1 if full else demos["subsample"], actions, demos.get("keep", "every-kth"))
    counter = StepCounter(spec["budget"], [], lambda step: None)
    reveal = Capability.ENV_REWARD in cls.capabilities
    probe, logged = domain.make(), []
    seed_everything(spec["seed"])
    context = TrainingContext(
        make_env=lambda: TrainingEnv(domain.make(spec.get("episode_end", "truncation")), counter, reveal, set()),
        observation_space=probe.observation_space,
        action_space=probe.action_space,
        horizon=domain.horizon,
        demonstrations=view,
        seed=spec["seed"],
        budget=spec["budget"],
        params=cls.Params.model_validate(spec["params"], strict=False),
        log=lambda name, value: logged.append((counter.used, name, float(value))),
    )
    algorithm = cls(context)
    with contextlib.suppress(BudgetExhausted):
        algorithm.learn()
    algorithm.logged = logged  # type: ignore[attr-defined]  (what context.log got: step, name, value)
    return algorithm


def write_suite(path: Path, body: str) -> Path:
    path.write_text(body)
    return path


@pytest.fixture
def tiny_suite(tmp_path: Path) -> Path:
    """Two algorithms x 2 seeds on mountain-car, 400 steps, evaluated every 200 on 2 episodes."""
    return write_suite(
        tmp_path / "tiny.yaml",
        """\
name: tiny
seeds: 2
evaluation: {every: 200, episodes: 2}
tasks:
  - {domain: mountain-car, budget: 400, demonstrations: {trajectories: 1, subsample: 10}}
algorithms:
  random: {}
  test-greedy: {}
""",
    )


class ChainWalk(gym.Env):
    """A 10-cell corridor: start in cell 0, actions left/right, -1 per step until the last cell ends the episode.

    A tiny state-reaching task for learning tests: the expert walks right (return -9 over a horizon of 30), a random
    walk rarely arrives in time.
    """

    cells = 10
    observation_space = gym.spaces.Box(0.0, 1.0, (1,), np.float32)
    action_space = gym.spaces.Discrete(2)

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        self.cell = 0
        return self._obs(), {}

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict]:
        self.cell = min(max(self.cell + (1 if action == 1 else -1), 0), self.cells - 1)
        return self._obs(), -1.0, self.cell == self.cells - 1, False, {}

    def _obs(self) -> np.ndarray:
        return np.array([self.cell / (self.cells - 1)], dtype=np.float32)


class LineWalk(gym.Env):
    """ChainWalk with a continuous action: x moves by a tenth of the action in [-1, 1]; -1 per step until x = 1.

    The expert pushes +1 (return -10 over a horizon of 30).
    """

    observation_space = gym.spaces.Box(0.0, 1.0, (1,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        self.x = 0.0
        return self._obs(), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        self.x = float(np.clip(self.x + 0.1 * float(np.clip(action[0], -1, 1)), 0.0, 1.0))
        return self._obs(), -1.0, self.x >= 1.0 - 1e-6, False, {}

    def _obs(self) -> np.ndarray:
        return np.array([self.x], dtype=np.float32)


gym.register("BenchChain-v0", entry_point=ChainWalk)
gym.register("BenchLine-v0", entry_point=LineWalk)
CHAIN_HORIZON = 30
EXPERTS = {
    "BenchChain-v0": lambda obs: np.ones(len(obs), dtype=np.int64),
    "BenchLine-v0": lambda obs: np.ones((len(obs), 1), dtype=np.float32),
}


@pytest.fixture(scope="session")
def chain_datasets(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A datasets folder with BenchChain-v0 and BenchLine-v0 datasets (horizon 30) of the always-right experts."""
    root = tmp_path_factory.mktemp("datasets")
    for name, expert in EXPERTS.items():
        experts.HEURISTICS[name] = (expert, "always right")  # so that the `expert` algorithm can replay it
        record_dataset(get_domain(name, CHAIN_HORIZON), expert, {"kind": "heuristic"}, root / name)
    return root

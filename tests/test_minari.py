"""Minari, both ways, offline: a shipped dataset exported and run again from the export gives the same rows, and a
Minari dataset built with Minari's own API for an env nobody prepared is imitated by cbirl and gaifo."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from benchmark.data import minari_io
from benchmark.execution.scheduler import run_suite
from benchmark.results.store import Store
from benchmark.suites.spec import SuiteError, load_suite
from tests.conftest import quiet

SUITE = """\
name: {name}
seeds: [0]
evaluation: {{every: 256, episodes: 2}}
tasks:
  - {{domain: {domain}, budget: 512, {extra}demonstrations: {{trajectories: 1, subsample: 10}}}}
algorithms:
  random: {{}}
  cbirl: {{params: {{pretrain_epochs: 2, learner: PPO, hyperparameters: {{n_steps: 128, batch_size: 64}}}}}}
{more}"""


@pytest.fixture(autouse=True)
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("BENCH_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))


def rows_of(tmp_path: Path, name: str, domain: str, extra: str = "", more: str = ""):  # type: ignore[no-untyped-def]
    path = tmp_path / f"{name}.yaml"
    path.write_text(SUITE.format(name=name, domain=domain, extra=extra, more=more))
    run_suite(load_suite(path), tmp_path / name, executor="serial", console=quiet())
    store = Store(tmp_path / name)
    assert set(store.records()["status"]) == {"done"}, store.records()["error"].tolist()
    return store.rows().sort_values(["algorithm", "step", "episode"])


def test_an_exported_dataset_is_minaris_and_runs_to_the_same_rows(tmp_path: Path) -> None:
    import minari

    folder = minari_io.export("mountain-car", tmp_path / "minari")
    loaded = minari.load_dataset("cbirl-bench/mountain-car-expert-v0", download=False)
    assert loaded.total_episodes == 20 and loaded.env_spec.id == "MountainCar-v0"
    assert loaded.storage.metadata["ref_max_score"] == pytest.approx(-119.47)
    first = next(loaded.iterate_episodes())
    assert first.terminations[-1] and not first.truncations[-1] and len(first.actions) == len(first.observations) - 1
    original = rows_of(tmp_path, "original", "mountain-car")
    again = rows_of(tmp_path, "again", "mountain-car", extra=f"dataset: {folder.relative_to(tmp_path)}, ")  # beside
    columns = ["algorithm", "step", "episode", "return", "scaled_return"]
    assert original[columns].to_numpy().tolist() == again[columns].to_numpy().tolist()
    # named by its dataset, so that a suite can put it beside the shipped dataset's task
    assert set(original["task"]) == {"mountain-car n1 k10"}
    assert set(again["task"]) == {"mountain-car n1 k10 mountain-car-expert-v0"}
    assert all(
        label.startswith("mountain-car n1 k10 mountain-car-expert-v0 ")
        for label in Store(tmp_path / "again").records()["label"]
    )


def record_cartpole(root: Path, episodes: int = 5) -> None:
    """A Minari dataset of CartPole-v1 by a hand-written controller, made with Minari's own API (its DataCollector
    would need jax; EpisodeBuffer and create_dataset_from_buffers do not)."""
    import os

    from minari import create_dataset_from_buffers
    from minari.data_collector import EpisodeBuffer

    env = gym.make("CartPole-v1", max_episode_steps=200)
    buffers = []
    for seed in range(episodes):
        obs, _ = env.reset(seed=seed)
        observations, actions, rewards, done = [obs], [], [], False
        while not done:
            action = int(obs[2] + 0.5 * obs[3] > 0)  # lean into the fall
            obs, reward, terminated, truncated, _ = env.step(action)
            observations.append(obs), actions.append(action), rewards.append(float(reward))
            done = terminated or truncated
        buffers.append(EpisodeBuffer(id=seed, seed=seed, observations=np.array(observations), actions=np.array(actions),
                                     rewards=rewards, terminations=[False] * (len(actions) - 1) + [terminated],
                                     truncations=[False] * (len(actions) - 1) + [truncated]))  # fmt: skip
    os.environ["MINARI_DATASETS_PATH"] = str(root)
    create_dataset_from_buffers("someone/cartpole-balance-v0", buffers, env=env, data_format="arrow",
                                author={"someone"}, author_email={"-"}, code_permalink="-")  # fmt: skip


def test_anyones_minari_dataset_is_imitated_and_its_references_measured_once(tmp_path: Path) -> None:
    record_cartpole(tmp_path / "minari")
    gaifo = "  gaifo: {params: {hyperparameters: {n_steps: 128, batch_size: 64}}}\n"
    rows = rows_of(tmp_path, "cartpole", "CartPole-v1", "horizon: 200, dataset: someone/cartpole-balance-v0, ", gaifo)
    assert set(rows["algorithm"]) == {"random", "cbirl", "gaifo"}
    (converted,) = (tmp_path / "cache" / "minari").iterdir()
    manifest = (converted / "manifest.json").read_text()
    assert "measured once" in manifest  # the dataset had no scores: random measured, expert = its demonstrations
    random = rows[rows["algorithm"] == "random"]
    assert np.all(np.abs(random["scaled_return"]) < 0.3)  # near 0 by the measured random reference


def test_a_dataset_that_cannot_serve_the_task_is_refused_with_the_reason(tmp_path: Path) -> None:
    record_cartpole(tmp_path / "minari", episodes=2)

    def problem(text: str) -> str:
        (tmp_path / "bad.yaml").write_text(text)
        with pytest.raises(SuiteError) as caught:
            load_suite(tmp_path / "bad.yaml")
        return str(caught.value)

    def suite(domain: str, extra: str) -> str:
        return SUITE.format(name="bad", domain=domain, extra=extra, more="")

    assert "bad.yaml:5: tasks[0].dataset: no local Minari dataset 'nobody/nothing-v0'" in problem(
        suite("CartPole-v1", "horizon: 200, dataset: nobody/nothing-v0, ")
    )
    assert "recorded in CartPole-v1, the task's domain is Acrobot-v1" in problem(
        suite("Acrobot-v1", "horizon: 200, dataset: someone/cartpole-balance-v0, ")
    )
    many = suite("CartPole-v1", "horizon: 200, dataset: someone/cartpole-balance-v0, ")
    assert "3 trajectories asked, the dataset holds 2" in problem(many.replace("trajectories: 1", "trajectories: 3"))

"""Expert datasets: views for algorithms, references, and refusal of damaged files."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from benchmark.data import datasets, experts
from benchmark.data.domains import PAPER_DOMAINS, get_domain

COMMITTED = datasets.default_root()


def test_kept_states_end_on_the_goal_once() -> None:
    assert datasets.kept_states(end=105, horizon=200, subsample=10) == [*range(0, 101, 10), 105]
    assert datasets.kept_states(end=100, horizon=200, subsample=10) == [*range(0, 101, 10)]
    assert datasets.kept_states(end=200, horizon=200, subsample=10) == [*range(0, 201, 10)]  # never ended
    assert datasets.kept_states(end=7, horizon=30, subsample=1) == [*range(8)]
    # the authors': s0, then the states after steps 1, 11, 21, ...; the goal only where it falls on one
    assert datasets.kept_states(105, 200, 10, "authors") == [0, *range(1, 102, 10)]  # 12 states, as their MC base
    assert datasets.kept_states(1000, 1000, 10, "authors") == [0, *range(1, 992, 10)]  # 101, as their cheetah
    assert datasets.kept_states(7, 30, 1, "authors") == [*range(8)]
    assert datasets.episode_end(np.array([[0.0], [1.0], [2.0], [2.0], [2.0]])) == 2
    assert datasets.episode_end(np.array([[0.0], [1.0]])) == 1


@pytest.mark.parametrize("name", ["mountain-car", "acrobot", "lunar-lander"])
def test_views_keep_every_kth_state_and_never_the_frozen_tail(name: str) -> None:
    data = datasets.load(name)
    full = data.array("observations")
    view = data.view([1, 4], subsample=10, with_actions=True)
    assert view.indices == (1, 4)
    for states, actions, index in zip(view.observations, view.actions, view.indices, strict=True):  # type: ignore[arg-type]
        end = datasets.episode_end(full[index])
        assert end < data.manifest["horizon"]  # these experts finish early: there is a tail to drop
        np.testing.assert_array_equal(states[:-1], full[index, 0:end:10])
        np.testing.assert_array_equal(states[-1], full[index, end])  # the goal, once
        assert not (np.diff(states, axis=0) == 0).all(axis=1).any()  # no repeated state
        np.testing.assert_array_equal(actions, data.array("actions")[index, 0:end:10])
    starts, ends = view.segments()
    assert len(starts) == len(ends) == sum(len(s) - 1 for s in view.observations)
    pairs, actions = view.state_action_pairs()
    assert len(pairs) == len(actions) == sum(len(s) - 1 for s in view.observations)
    assert data.view([0], 10).actions is None
    with pytest.raises(datasets.DatasetError, match="holds 20"):
        data.view([20], 1)


def test_each_seed_imitates_its_own_demonstrations_unless_told_otherwise() -> None:
    assert [datasets.trajectory_indices("by-seed", 1, seed, 20) for seed in range(3)] == [[0], [1], [2]]
    assert datasets.trajectory_indices("by-seed", 5, 3, 20) == [15, 16, 17, 18, 19]
    assert datasets.trajectory_indices("by-seed", 5, 4, 20) == [0, 1, 2, 3, 4]  # wraps around
    assert datasets.trajectory_indices("first", 2, 7, 20) == [0, 1]


def test_scaling_maps_random_to_zero_and_expert_to_one() -> None:
    data = datasets.load("mountain-car")
    np.testing.assert_allclose(data.scaled([data.random_return, data.expert_return]), [0.0, 1.0])


EXPERTS = [(name, expert) for expert in datasets.EXPERTS for name in sorted(PAPER_DOMAINS)]


@pytest.mark.parametrize(("name", "expert"), EXPERTS)
def test_every_paper_domain_has_a_verified_dataset_of_20_trajectories(name: str, expert: str) -> None:
    data = datasets.load(name, expert=expert)
    m = data.manifest
    assert m["horizon"] == get_domain(name).horizon and data.trajectories >= 20
    assert data.array("observations").shape[:2] == (data.trajectories, m["horizon"] + 1)
    assert len(set(m["trajectories"]["reset_seeds"])) == data.trajectories
    assert m["references"]["random"]["episodes"] >= 100
    assert data.expert_return > data.random_return


@pytest.mark.parametrize(("name", "expert"), EXPERTS)
def test_the_committed_expert_reproduces_its_references_and_trajectories(name: str, expert: str) -> None:
    data = datasets.load(name, expert=expert)
    domain = get_domain(name)
    policy = experts.expert_policy(data, domain)
    returns = experts.rollout(domain, policy, experts.REFERENCE_SEEDS)["rewards"].sum(axis=1)
    assert returns.mean() == pytest.approx(data.expert_return, abs=1e-3)
    stored = experts.rollout(domain, policy, data.manifest["trajectories"]["reset_seeds"])
    np.testing.assert_allclose(stored["observations"], data.array("observations"), atol=1e-5)


def test_the_authors_experts_are_their_files_and_their_lunar_lander_demonstrations_are_redrawn_below_230() -> None:
    sha256 = {  # ../shared/paper/authors-experts/README.md
        "mountain-car": "e549c87d0fec80d56134de0619d619ea7ae35f4c717d3e1dcf16a4d3524f5967",
        "acrobot": "e75f7afe4e89164e22cd7cede24ed43472b0eedd2276650da3c0d9228a526176",
        "lunar-lander": "baf9f17b2183f5b02e4300f0b0c775b47c62679f0791c296ce3b566d97ba9b11",
        "half-cheetah-discrete": "22883c0ebc12c3d85cd6e0263a8248a2178e1e8f1a34cab494ba90d3939af68d",
    }
    for name, digest in sha256.items():
        expert = datasets.load(name, expert="authors").manifest["expert"]
        assert expert["source"]["sha256"] == digest
        assert expert["algorithm"] == ("DQN" if name == "mountain-car" else "PPO")
    lunar = datasets.load("lunar-lander", expert="authors").manifest["trajectories"]
    assert min(lunar["returns"]) >= 230 and lunar["redrawn"] and max(lunar["redrawn"].values()) < 230
    assert sorted(lunar["reset_seeds"] + [int(s) for s in lunar["redrawn"]]) == list(range(len(lunar["returns"]) + 2))


def test_a_minimum_return_redraws_a_trajectory_on_the_next_seed() -> None:
    domain = get_domain("mountain-car")
    policy = experts.HEURISTICS["mountain-car"][0]
    everything, seeds, redrawn = experts.draw_trajectories(domain, policy, 6)
    returns = everything["rewards"].sum(axis=1)
    assert seeds == list(range(6)) and not redrawn
    bar = float(np.median(returns))  # about half of the first six fall below it
    kept, seeds, redrawn = experts.draw_trajectories(domain, policy, 6, min_return=bar)
    assert (kept["rewards"].sum(axis=1) >= bar).all() and len(seeds) == 6
    assert set(redrawn) == {str(s) for s in range(max(seeds)) if s not in seeds}
    assert all(value < bar for value in redrawn.values())
    np.testing.assert_array_equal(kept["observations"][0], everything["observations"][seeds[0]])


def test_an_sb3_model_file_is_read_from_its_weights_alone(tmp_path: Path) -> None:
    """The policy is rebuilt from policy.pth's shapes; the pickled `data` member is never read (the authors' files
    hold another Python's pickles): replaced by garbage, the file still loads, to the same actions."""
    import zipfile

    from stable_baselines3 import DQN, PPO

    domain = get_domain("acrobot")
    observations = datasets.load("acrobot").array("observations")[0, :50]
    for cls, kwargs in ((PPO, {"policy_kwargs": {"net_arch": {"pi": [32], "vf": [16, 8]}}}),
                        (DQN, {"policy_kwargs": {"net_arch": [24, 12]}, "buffer_size": 10})):  # fmt: skip
        model = cls("MlpPolicy", domain.make(), seed=0, device="cpu", **kwargs)
        model.save(tmp_path / "model.zip")
        with zipfile.ZipFile(tmp_path / "model.zip") as original, zipfile.ZipFile(tmp_path / "bad.zip", "w") as bad:
            for item in original.namelist():
                bad.writestr(item, b"not a pickle" if item == "data" else original.read(item))
        algorithm, hyperparameters, weights = experts.read_sb3_file(tmp_path / "bad.zip")
        assert (algorithm, hyperparameters) == (cls.__name__, {"policy_kwargs": kwargs["policy_kwargs"]})
        policy = experts.sb3_policy(domain, algorithm, hyperparameters, weights)
        np.testing.assert_array_equal(policy(observations), model.predict(observations, deterministic=True)[0])


def test_a_tampered_file_is_refused(tmp_path: Path) -> None:
    shutil.copytree(COMMITTED / "mountain-car", tmp_path / "mountain-car")
    observations = tmp_path / "mountain-car" / "observations.npy"
    damaged = bytearray(observations.read_bytes())
    damaged[-1] ^= 1
    observations.write_bytes(bytes(damaged))
    with pytest.raises(datasets.DatasetError, match=r"observations\.npy: sha256 differs"):
        datasets.load("mountain-car", tmp_path)
    shutil.copy(COMMITTED / "mountain-car" / "observations.npy", observations)
    datasets.load("mountain-car", tmp_path)  # intact again
    (tmp_path / "mountain-car" / "rewards.npy").unlink()
    with pytest.raises(datasets.DatasetError, match="missing"):
        datasets.load("mountain-car", tmp_path)
    with pytest.raises(datasets.DatasetError, match="bench datasets build acrobot"):
        datasets.load("acrobot", tmp_path)

"""Expert datasets: views for algorithms, references, and refusal of damaged files."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from benchmark import datasets, experts
from benchmark.domains import PAPER_DOMAINS, get_domain

COMMITTED = datasets.default_root()


def test_views_subsample_and_count_trajectories() -> None:
    data = datasets.load("mountain-car")
    full = data.array("observations")
    assert full.shape == (20, 201, 2)
    view = data.view(trajectories=3, subsample=10)
    assert view.observations.shape == (3, 21, 2) and view.actions is None
    np.testing.assert_array_equal(view.observations[1, 2], full[1, 20])
    with_actions = data.view(1, 10, with_actions=True)
    assert with_actions.actions is not None and with_actions.actions.shape == (1, 20)
    with pytest.raises(datasets.DatasetError, match="holds 20"):
        data.view(21, 1)


def test_scaling_maps_random_to_zero_and_expert_to_one() -> None:
    data = datasets.load("mountain-car")
    np.testing.assert_allclose(data.scaled([data.random_return, data.expert_return]), [0.0, 1.0])


@pytest.mark.parametrize("name", sorted(PAPER_DOMAINS))
def test_every_paper_domain_has_a_verified_dataset_of_20_trajectories(name: str) -> None:
    data = datasets.load(name)
    m = data.manifest
    assert m["horizon"] == get_domain(name).horizon and data.trajectories >= 20
    assert data.array("observations").shape[:2] == (data.trajectories, m["horizon"] + 1)
    assert len(set(m["trajectories"]["reset_seeds"])) == data.trajectories
    assert m["references"]["random"]["episodes"] >= 100
    assert data.expert_return > data.random_return


@pytest.mark.parametrize("name", sorted(PAPER_DOMAINS))
def test_the_committed_expert_reproduces_its_references_and_trajectories(name: str) -> None:
    data = datasets.load(name)
    domain = get_domain(name)
    policy = experts.expert_policy(data, domain)
    returns = experts.rollout(domain, policy, experts.REFERENCE_SEEDS)["rewards"].sum(axis=1)
    assert returns.mean() == pytest.approx(data.expert_return, abs=1e-3)
    stored = experts.rollout(domain, policy, experts.TRAJECTORY_SEEDS)
    np.testing.assert_allclose(stored["observations"], data.array("observations"), atol=1e-5)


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

"""nearest-progress (CB-IRL without its Equality Net): the reward is the position of the nearest case-base state by
standardised distance, on CB-IRL's scale."""

from __future__ import annotations

import numpy as np
import pytest

from algorithms.nearest_progress import NearestCaseReward

WALK = [np.array([[0.0, 5.0], [1.0, 5.0], [2.0, 5.0], [3.0, 5.0]])]  # positions 0, 1/4, 1/2, 3/4; y constant


@pytest.mark.parametrize(("scale", "shift"), [("clean", 0.0), ("experiments", -1.0)])
def test_the_reward_is_the_position_of_the_nearest_case_on_cbirls_scale(scale: str, shift: float) -> None:
    reward = NearestCaseReward(WALK, scale)
    # nearest: 2 (x 2.2), 0 (x -3: before the first), 3 (x 9: past the last), 1 (x 1.4, y far off in its own units)
    observations = np.array([[2.2, 5.0], [-3.0, 5.0], [9.0, 5.0], [1.4, 50.0]])
    assert reward(observations) == pytest.approx(np.array([0.5, 0.0, 0.75, 0.25]) + shift)
    assert reward(observations).dtype == np.float32


def test_distances_are_on_standardised_observations_so_no_unit_dominates() -> None:
    # x spans 1, y spans 100: by raw distance (0.9, 40) is nearest (0, 0); standardised, z = (0.8, -0.2) is nearer
    # the second case's (1, 1) than the first's (-1, -1)
    reward = NearestCaseReward([np.array([[0.0, 0.0], [1.0, 100.0]])])
    assert reward(np.array([[0.9, 40.0]])) == pytest.approx([0.5])


def test_trajectories_of_different_lengths_share_one_scale() -> None:
    reward = NearestCaseReward([np.array([[0.0], [1.0]]), np.array([[10.0], [11.0], [12.0], [13.0]])])
    assert reward(np.array([[1.0], [12.0]])) == pytest.approx([0.5, 0.5])

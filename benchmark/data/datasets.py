"""Expert datasets: full expert trajectories of one domain, their manifest, and the views algorithms get of them.

A dataset lives in `datasets/<domain>/`: `observations.npy` (trajectories x horizon+1 x obs_dim), `actions.npy`
(trajectories x horizon [x act_dim]), `rewards.npy` (trajectories x horizon), an optional `policy.npz` (a trained
expert's weights) and `manifest.json`, which records how they were made and the sha256 of every file. Loading checks
every sha256, so a damaged or edited file is refused instead of silently changing a benchmark.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np


class DatasetError(ValueError):
    """A missing, damaged or unusable dataset."""


def default_root() -> Path:
    """`$BENCH_DATASETS`, or the `datasets/` folder of this checkout."""
    return Path(os.environ.get("BENCH_DATASETS", Path(__file__).resolve().parents[2] / "datasets"))


def episode_end(observations: np.ndarray) -> int:
    """The number of real steps of a fixed-horizon trajectory (states x obs_dim): where the repeats of its last
    observation begin, which the fixed horizon appends after the episode ended (len - 1 if it never ended)."""
    end = len(observations) - 1
    while end > 0 and np.array_equal(observations[end - 1], observations[-1]):
        end -= 1
    return end


def kept_states(end: int, horizon: int, subsample: int, keep: str = "every-kth") -> list[int]:
    """Indices of the states a demonstration keeps of an episode.

    `every-kth` (ours): 0, k, 2k, ... and the final state s_end once. In the fixed-horizon env, state s_{jk} past
    the episode's end is a copy of s_end; the first such copy is kept (as s_end itself) and the rest dropped.
    `authors`: 0, 1, 1 + k, 1 + 2k, ... up to the end, as the authors' get_expert_trajectory stored them (the reset
    state, then the observations after steps 1, k + 1, ...; the final state only when it falls on one).

    Args:
        end: the step the episode ended at (`horizon` if it never did).
        horizon: the fixed horizon.
        subsample: k.
        keep: "every-kth" or "authors".

    Returns:
        The kept indices, ascending."""
    if keep == "authors":
        return [0, *range(1, end + 1, subsample)] if subsample > 1 else list(range(end + 1))
    kept: list[int] = []
    for index in range(0, horizon + 1, subsample):
        index = min(index, end)
        if not kept or kept[-1] != index:
            kept.append(index)
    return kept


@dataclass(frozen=True)
class Demonstrations:
    """What an algorithm sees of the expert: the kept states of each of its demonstrations (the same rule for every
    algorithm, applied here once): states 0, k, 2k, ... of the expert's episode and its final state once; the
    repeats the fixed horizon appends after the episode ended are never part of it.

    `observations` has one array per trajectory, kept states x obs_dim (lengths differ where episodes did).
    `actions` (one array per trajectory: the expert's action in each kept state but a final one, which has none) is
    None unless the algorithm declared that it needs expert actions. `indices` are the trajectories' positions in
    the dataset; `ended[i]` says whether trajectory i's episode ended before the horizon, i.e. whether its final
    state is absorbing (the fixed-horizon env repeats it to the end).
    """

    observations: tuple[np.ndarray, ...]
    actions: tuple[np.ndarray, ...] | None
    subsample: int
    indices: tuple[int, ...] = ()
    ended: tuple[bool, ...] = ()

    @property
    def trajectories(self) -> int:
        return len(self.observations)

    def segments(self) -> tuple[np.ndarray, np.ndarray]:
        """Consecutive kept states (s_t, s_t+k) of every trajectory, flattened: (pairs x obs_dim, pairs x obs_dim).
        The last segment of an episode that ended between two kept states is shorter than k steps."""
        return (
            np.concatenate([states[:-1] for states in self.observations]),
            np.concatenate([states[1:] for states in self.observations]),
        )

    def state_action_pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """The kept states that have an action and those actions, flattened over trajectories:
        (pairs x obs_dim, pairs [x act_dim])."""
        if self.actions is None:
            raise PermissionError("expert actions are only given to algorithms that declare Capability.EXPERT_ACTIONS")
        states = [obs[: len(acts)] for obs, acts in zip(self.observations, self.actions, strict=True)]
        return np.concatenate(states), np.concatenate(self.actions)


@dataclass(frozen=True)
class Dataset:
    """A verified expert dataset of one domain."""

    path: Path
    manifest: dict[str, Any]

    @property
    def domain(self) -> str:
        return self.manifest["domain"]

    @property
    def trajectories(self) -> int:
        return int(self.manifest["trajectories"]["count"])

    @property
    def random_return(self) -> float:
        return float(self.manifest["references"]["random"]["mean"])

    @property
    def expert_return(self) -> float:
        return float(self.manifest["references"]["expert"]["mean"])

    @property
    def digest(self) -> str:
        """sha256 over the sha256 of every data file: it changes whenever any data file does."""
        listing = json.dumps(self.manifest["files"], sort_keys=True)
        return hashlib.sha256(listing.encode()).hexdigest()

    def scaled(self, returns: np.ndarray) -> np.ndarray:
        """(return - random) / (expert - random): 0 is the random policy, 1 the expert (the paper's scaling)."""
        return (np.asarray(returns, dtype=np.float64) - self.random_return) / (self.expert_return - self.random_return)

    def array(self, name: str) -> np.ndarray:
        return self._arrays[name]

    @cached_property
    def _arrays(self) -> dict[str, np.ndarray]:
        return {name: np.load(self.path / f"{name}.npy", allow_pickle=False) for name in ("observations", "actions")}

    def policy_weights(self) -> dict[str, np.ndarray]:
        with np.load(self.path / "policy.npz", allow_pickle=False) as weights:
            return dict(weights)

    def view(
        self, indices: list[int], subsample: int, with_actions: bool = False, keep: str = "every-kth"
    ) -> Demonstrations:
        """The trajectories at `indices`, each cut to its kept states (see `kept_states`).

        Args:
            indices: which trajectories.
            subsample: k.
            with_actions: whether the expert's actions come too (for algorithms that declare them).
            keep: the rule of the kept states.

        Returns:
            The Demonstrations an algorithm receives.

        Raises:
            DatasetError: an index beyond the dataset's trajectories."""
        if max(indices, default=0) >= self.trajectories:
            raise DatasetError(f"{self.path}: trajectory {max(indices)} asked, the dataset holds {self.trajectories}")
        all_observations, all_actions = self.array("observations"), self.array("actions")
        horizon = self.manifest["horizon"]
        observations, actions, ended = [], [], []
        for i in indices:
            end = episode_end(all_observations[i])
            kept = kept_states(end, horizon, subsample, keep)
            observations.append(all_observations[i][kept])
            actions.append(all_actions[i][[k for k in kept if k < end]])
            ended.append(end < horizon)
        return Demonstrations(
            tuple(observations), tuple(actions) if with_actions else None, subsample, tuple(indices), tuple(ended)
        )


def trajectory_indices(selection: str, trajectories: int, seed: int, available: int) -> list[int]:
    """Which dataset trajectories a job imitates: `first` the first N; `by-seed` (the default) N consecutive ones
    starting at seed x N, so that seeds 0, 1, 2, ... imitate different demonstrations (the authors drew a new expert
    episode for every run) and every algorithm with the same seed imitates the same ones.

    Args:
        selection: "by-seed" or "first".
        trajectories: N.
        seed: the job's seed.
        available: trajectories in the dataset (the choice wraps around).

    Returns:
        N indices into the dataset."""
    start = 0 if selection == "first" else seed * trajectories
    return [(start + j) % available for j in range(trajectories)]


def manifest_sha256(manifest: dict[str, Any]) -> str:
    """sha256 of the manifest but its own seal: the references that scale every return are in it, so an edited
    reference is refused like an edited data file (the job ids cover the data files only)."""
    body = {key: value for key, value in manifest.items() if key != "manifest_sha256"}
    return hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()


def sealed(manifest: dict[str, Any]) -> dict[str, Any]:
    """The manifest with its seal, as the dataset builders write it."""
    return {**manifest, "manifest_sha256": manifest_sha256(manifest)}


def file_sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


EXPERTS = ("ours", "authors")
"""Whose expert made a shipped dataset: ours (`<root>/<domain>`) or the CB-IRL paper's authors'
(`<root>/authors/<domain>`, built from their trained policies)."""


def load(domain: str, root: Path | None = None, folder: Path | str | None = None, expert: str = "ours") -> Dataset:
    """Load and verify the dataset of `domain`; a missing or damaged file raises DatasetError naming it. Refused
    while an algorithm trains: it gets its demonstrations from the harness.

    Args:
        domain: the domain's name.
        root: the datasets folder (default: $BENCH_DATASETS or datasets/).
        folder: a dataset folder of its own (a task's `dataset`), or None for the shipped one.
        expert: whose expert made the shipped dataset: `ours` (`<root>/<domain>`) or `authors`
            (`<root>/authors/<domain>`).

    Returns:
        The verified dataset.

    Raises:
        DatasetError: a missing, unreadable or changed file, named."""
    base = root or default_root()
    path = Path(folder) if folder is not None else (base / "authors" / domain if expert == "authors" else base / domain)
    manifest_path = path / "manifest.json"
    if not manifest_path.is_file():
        how = "--policy-file FILE --into authors" if expert == "authors" else ""
        raise DatasetError(
            f"no dataset for domain {domain!r} in {path.parent}: build it with `bench datasets build {domain}"
            + (f" {how}`" if how else "`")
        )
    try:
        manifest = json.loads(manifest_path.read_text())
    except json.JSONDecodeError as error:
        raise DatasetError(f"{manifest_path}: not valid JSON ({error})") from None
    if manifest.get("manifest_sha256") != manifest_sha256(manifest):
        raise DatasetError(
            f"{manifest_path}: edited since it was built (its manifest_sha256 does not match; the references in it "
            f"scale every return); rebuild it with `{manifest.get('command', 'bench datasets build')}`"
        )
    for name, expected in manifest["files"].items():
        file = path / name
        if not file.is_file():
            raise DatasetError(f"{file}: missing (listed in {manifest_path})")
        if file_sha256(file) != expected:
            raise DatasetError(
                f"{file}: sha256 differs from {manifest_path} (damaged or edited); "
                f"rebuild it with `{manifest['command']}`"
            )
    return Dataset(path, manifest)


def available(root: Path | None = None, expert: str = "ours") -> list[str]:
    """Domains that have a dataset folder under `root` (of the authors' experts: under `root/authors`)."""
    base = (root or default_root()) / ("authors" if expert == "authors" else "")
    return sorted(p.name for p in base.iterdir() if (p / "manifest.json").is_file()) if base.is_dir() else []

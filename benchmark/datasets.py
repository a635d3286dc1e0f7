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
    return Path(os.environ.get("BENCH_DATASETS", Path(__file__).resolve().parent.parent / "datasets"))


@dataclass(frozen=True)
class Demonstrations:
    """What an algorithm sees of the expert: states 0, k, 2k, ... of the first N trajectories.

    `observations` is trajectories x states x obs_dim. `actions` (trajectories x states-with-an-action, the action
    taken in each kept state) is None unless the algorithm declared that it needs expert actions.
    """

    observations: np.ndarray
    actions: np.ndarray | None
    subsample: int

    @property
    def trajectories(self) -> int:
        return len(self.observations)

    def state_action_pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """The kept states that have an action and those actions, flattened over trajectories:
        (pairs x obs_dim, pairs [x act_dim]). The last kept state may have none (the episode's end)."""
        assert self.actions is not None, "only for algorithms that declare expert_actions"
        with_actions = self.actions.shape[1]
        observations = self.observations[:, :with_actions].reshape(-1, self.observations.shape[-1])
        return observations, self.actions.reshape(len(observations), *self.actions.shape[2:])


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

    def view(self, trajectories: int, subsample: int, with_actions: bool = False) -> Demonstrations:
        """The first `trajectories` expert trajectories, every `subsample`-th state from the first."""
        if trajectories > self.trajectories:
            raise DatasetError(f"{self.path}: {trajectories} trajectories asked, the dataset holds {self.trajectories}")
        observations = self.array("observations")[:trajectories, ::subsample]
        actions = self.array("actions")[:trajectories, ::subsample] if with_actions else None
        return Demonstrations(observations, actions, subsample)


def file_sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def load(domain: str, root: Path | None = None) -> Dataset:
    """Load and verify the dataset of `domain`; a missing or damaged file raises DatasetError naming it."""
    path = (root or default_root()) / domain
    manifest_path = path / "manifest.json"
    if not manifest_path.is_file():
        raise DatasetError(
            f"no dataset for domain {domain!r} in {path.parent}: build it with `bench datasets build {domain}`"
        )
    try:
        manifest = json.loads(manifest_path.read_text())
    except json.JSONDecodeError as error:
        raise DatasetError(f"{manifest_path}: not valid JSON ({error})") from None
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


def available(root: Path | None = None) -> list[str]:
    """Domains that have a dataset folder under `root`."""
    base = root or default_root()
    return sorted(p.name for p in base.iterdir() if (p / "manifest.json").is_file()) if base.is_dir() else []

"""Datasets in the field's format: a shipped dataset exported as a local Minari dataset, and a local Minari dataset
(anyone's) used as a task's demonstrations. Nothing is downloaded: Minari's remote hubs are never contacted.

    bench datasets export mountain-car --out minari/          -> minari/cbirl-bench/mountain-car-expert-v0/
    tasks: [{domain: CartPole-v1, horizon: 200, budget: 20000, dataset: path/to/a/minari/dataset}]

Export writes each trajectory as the expert's own episode (to its end, `terminated` there, or `truncated` at the
horizon), Minari's ref_min_score / ref_max_score as our random and expert references, and our manifest (how the
expert was made, the sha256 of our files) in the dataset's metadata.

Import converts a Minari dataset into our format once, in a cache folder named by the source files' sha256
(`$BENCH_CACHE`, default ~/.cache/cbirl-bench): fixed-horizon arrays (an episode that ended early holds its last
observation to the horizon, as our recordings do) and a manifest with the references (the dataset's scores, or
else measured once: a uniform random policy's mean return over 100 episodes, and the demonstrations' mean return as
the expert's, as the CB-IRL authors scaled) and every file's sha256, verified on each load like our own datasets.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from benchmark.data import datasets, experts
from benchmark.data.domains import Domain, get_domain

NAMESPACE = "cbirl-bench"


class MinariError(datasets.DatasetError):
    """A Minari dataset that cannot be used: missing, for another env, too few episodes."""


def dataset_id(domain: str) -> str:
    return f"{NAMESPACE}/{domain}-expert-v0"


def export(domain: str, out: Path, root: Path | None = None) -> Path:
    """Write the shipped dataset of `domain` as a local Minari dataset under `out`; returns its folder."""
    from minari import create_dataset_from_buffers
    from minari.data_collector import EpisodeBuffer

    dataset = datasets.load(domain, root)
    manifest = dataset.manifest
    observations, actions = dataset.array("observations"), dataset.array("actions")
    rewards = np.load(dataset.path / "rewards.npy", allow_pickle=False)
    horizon = manifest["horizon"]
    buffers = []
    for i, seed in enumerate(manifest["trajectories"]["reset_seeds"]):
        end = datasets.episode_end(observations[i])
        ended = end < horizon
        buffers.append(
            EpisodeBuffer(
                id=i,
                seed=int(seed),
                observations=observations[i, : end + 1],
                actions=actions[i, :end],
                rewards=rewards[i, :end].tolist(),
                terminations=[False] * (end - 1) + [ended],
                truncations=[False] * (end - 1) + [not ended],
            )
        )
    named = get_domain(domain)
    env = gym.spec(named.env_id) if named.wrap is None else None  # our own wrapper has no gymnasium id
    probe = named.make()
    previous = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(out)
    try:
        created = create_dataset_from_buffers(
            dataset_id=dataset_id(domain),
            buffer=buffers,
            env=env,
            eval_env=env,
            observation_space=probe.observation_space,
            action_space=probe.action_space,
            algorithm_name=f"cbirl-bench expert: {manifest['expert'].get('kind')}",
            author={"cbirl-bench"},
            author_email={"see the cbirl-bench repository"},
            code_permalink=f"cbirl-bench: datasets/{domain}/manifest.json",
            ref_min_score=dataset.random_return,
            ref_max_score=dataset.expert_return,
            description=f"cbirl-bench's {domain} expert demonstrations (horizon {horizon}); built by "
            f"`{manifest['command']}`",
            data_format="arrow",
        )
        created.storage.update_metadata({"cbirl_bench": json.dumps({"domain": domain, "manifest": manifest})})
    finally:
        if previous is None:
            os.environ.pop("MINARI_DATASETS_PATH", None)
        else:
            os.environ["MINARI_DATASETS_PATH"] = previous
    return Path(out) / dataset_id(domain)


def _open(name: str) -> Any:
    """A local Minari dataset: a folder (the dataset's, or its data/), or an id under $MINARI_DATASETS_PATH."""
    from minari import MinariDataset, load_dataset

    path = Path(name).expanduser()
    for folder in (path / "data", path):
        if (folder / "metadata.json").is_file():
            return MinariDataset(folder)
    try:
        return load_dataset(name, download=False)
    except Exception as error:  # Minari raises several types for an id it cannot find locally
        raise MinariError(
            f"no local Minari dataset {name!r} (a folder, or an id under MINARI_DATASETS_PATH="
            f"{os.environ.get('MINARI_DATASETS_PATH', '~/.minari/datasets')}): {error}"
        ) from None


def _files_digest(folder: Path) -> str:
    digest = hashlib.sha256()
    for file in sorted(p for p in folder.rglob("*") if p.is_file()):
        digest.update(str(file.relative_to(folder)).encode())
        digest.update(datasets.file_sha256(file).encode())
    return digest.hexdigest()


def cache_root() -> Path:
    return Path(os.environ.get("BENCH_CACHE", Path.home() / ".cache" / "cbirl-bench"))


def task_dataset(name: str, domain: Domain, trajectories: int) -> datasets.Dataset:
    """The Minari dataset `name` in our format for a task of `domain` (its horizon), converted once and cached;
    refused when it records another env, its spaces differ from the env's, or it has fewer than `trajectories`."""
    source = _open(name)
    spec = source.env_spec
    if spec is not None and spec.id != domain.env_id:
        raise MinariError(f"{name}: the dataset was recorded in {spec.id}, the task's domain is {domain.env_id}")
    probe = domain.make()
    if source.observation_space.shape != probe.observation_space.shape:
        raise MinariError(
            f"{name}: observations {source.observation_space} do not match {domain.name}'s {probe.observation_space}"
        )
    if source.total_episodes < trajectories:
        raise MinariError(f"{name}: {trajectories} trajectories asked, the dataset holds {source.total_episodes}")
    data_path = Path(source.storage.data_path)
    folder = cache_root() / "minari" / f"{domain.name}-{domain.horizon}-{_files_digest(data_path)[:16]}"
    if not _sealed(folder / "manifest.json"):  # not converted yet, or by code from before manifests were sealed
        _convert(source, name, domain, folder)
    return datasets.load(domain.name, folder=folder)


def _sealed(manifest: Path) -> bool:
    try:
        content = json.loads(manifest.read_text())
    except (OSError, ValueError):
        return False
    return content.get("manifest_sha256") == datasets.manifest_sha256(content)


def _convert(source: Any, name: str, domain: Domain, folder: Path) -> None:
    """Write `source` in our format (fixed-horizon arrays, manifest with references and sha256) into `folder`."""
    horizon = domain.horizon
    data_path = Path(source.storage.data_path)
    observations, actions, rewards, seeds = [], [], [], []
    for episode in source.iterate_episodes():
        obs = np.asarray(episode.observations, dtype=np.float32)[: horizon + 1]
        acts = np.asarray(episode.actions)[:horizon]
        rews = np.asarray(episode.rewards, dtype=np.float64)[:horizon]
        pad = horizon + 1 - len(obs)
        observations.append(np.concatenate([obs, np.repeat(obs[-1:], pad, axis=0)]))
        actions.append(np.concatenate([acts, np.repeat(acts[-1:], horizon - len(acts), axis=0)]))
        rewards.append(np.concatenate([rews, np.zeros(horizon - len(rews))]))
        seeds.append(None if episode.id is None else int(episode.id))
    metadata = source.storage.metadata
    random_score, expert_score = metadata.get("ref_min_score"), metadata.get("ref_max_score")
    measured = []
    if random_score is None:
        space = domain.make().action_space
        returns = experts.rollout(domain, experts.random_policy(space, 0), experts.REFERENCE_SEEDS)["rewards"]
        random_score, measured = float(returns.sum(axis=1).mean()), [*measured, "random"]
    if expert_score is None:
        expert_score, measured = float(np.sum(rewards, axis=1).mean()), [*measured, "expert"]
    folder.mkdir(parents=True, exist_ok=True)
    for array_name, values in (("observations", observations), ("actions", actions), ("rewards", rewards)):
        np.save(folder / f"{array_name}.npy", np.stack(values))
    how = {
        "random": "ref_min_score" if "random" not in measured else "uniform random, 100 episodes, measured once",
        "expert": "ref_max_score" if "expert" not in measured else "the demonstrations' mean return, measured once",
    }
    files = ("observations", "actions", "rewards")
    manifest = {
        "domain": domain.name,
        "env_id": domain.env_id,
        "horizon": horizon,
        "expert": {"kind": "minari", "description": f"the Minari dataset {name} ({metadata.get('dataset_id')})"},
        "trajectories": {"count": len(observations), "reset_seeds": seeds, "returns": np.sum(rewards, axis=1).tolist()},
        "references": {
            "random": {"mean": float(random_score), "policy": how["random"]},
            "expert": {"mean": float(expert_score), "policy": how["expert"]},
        },
        "files": {f"{n}.npy": datasets.file_sha256(folder / f"{n}.npy") for n in files},
        "source": {"minari": name, "dataset_id": metadata.get("dataset_id"), "sha256": _files_digest(data_path)},
        "command": f"converted from the Minari dataset {name} by cbirl-bench",
    }
    (folder / "manifest.json").write_text(json.dumps(datasets.sealed(manifest), indent=1))

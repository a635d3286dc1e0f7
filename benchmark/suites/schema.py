"""The suite's YAML as pydantic models: every key, its type and bounds, and a docstring per field (what
`bench validate` checks before the checks that need the registry and the datasets, in spec.py)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    NonNegativeFloat,
    NonNegativeInt,
    PositiveFloat,
    PositiveInt,
    field_validator,
)


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


Selection = Literal["by-seed", "first"]
Keep = Literal["every-kth", "authors"]
# A job's rows live in memory until it ends: 10^5 episodes of rows are some 20 MB, the paper suite's jobs hold 200.
MOST_EVALUATION_EPISODES = 100_000


Axis = Annotated[list[PositiveInt], Field(min_length=1)]  # a list of values: one task (or variant) per value


class DemonstrationSpec(Strict):
    trajectories: PositiveInt | Axis = 1
    """How many expert trajectories the algorithm sees (a list: one task per value)."""
    subsample: PositiveInt | Axis = 1
    """Keep expert states 0, k, 2k, ... (1 keeps all) and the final state once (datasets.kept_states); a list: one
    task per value."""
    selection: Selection = "by-seed"
    """Which trajectories: `by-seed` (seed s imitates trajectories s*N, ..., s*N+N-1) or `first` (0..N-1, any seed)."""
    keep: Keep = "every-kth"
    """Which states: `every-kth` (0, k, 2k, ... and the final state once) or `authors` (0, 1, 1 + k, 1 + 2k, ...
    without the final state unless it falls on one, as the authors' demonstrations were stored)."""


class DemonstrationOverride(Strict):
    trajectories: PositiveInt | Axis | None = None
    subsample: PositiveInt | Axis | None = None
    selection: Selection | None = None
    keep: Keep | None = None

    def over(self, base: dict[str, Any]) -> dict[str, Any]:
        """`base` with the keys this override sets replaced."""
        return {**base, **self.model_dump(exclude_none=True)}


class EvaluationSpec(Strict):
    every: PositiveInt = 10_000
    """Env steps between evaluations."""
    episodes: PositiveInt = 20
    """Episodes per evaluation, with the true reward, on separately seeded envs."""


class TaskSpec(Strict):
    domain: str
    budget: PositiveInt
    """Env steps of training."""
    demonstrations: DemonstrationSpec = DemonstrationSpec()
    horizon: PositiveInt | None = None
    """Only for a gymnasium id that is not a built-in domain."""
    dataset: str | None = None
    """A local Minari dataset (a folder, relative to the suite file's or else to the working directory, or an id
    under $MINARI_DATASETS_PATH) to take the demonstrations from, instead of the shipped dataset of the domain
    (benchmark.data.minari_io)."""
    episode_end: Literal["truncation", "termination"] = "truncation"
    """How a training episode's fixed horizon reads to the learner: `truncation` (SB3 bootstraps the value there) or
    `termination` (a true end, as the authors' wrappers' done=True was under SB3 1.4). Evaluation is unaffected."""
    expert: Literal["ours", "authors"] = "ours"
    """Whose expert made the shipped dataset: ours (`datasets/<domain>/`) or the CB-IRL paper's authors' trained
    policies (`datasets/authors/<domain>/`); the scale's expert reference is that expert's."""

    @property
    def name(self) -> str:
        """The task's name in reports: domain, demonstrations, and any setting that is not the default (a dataset
        of its own by its folder's or id's last part)."""
        d = self.demonstrations
        extra = [
            value for value, default in ((d.keep, "every-kth"), (self.episode_end, "truncation")) if value != default
        ]
        if self.dataset is not None:
            extra.append(Path(self.dataset).name)
        if self.expert != "ours":
            extra.append(f"{self.expert}-expert")
        return " ".join([f"{self.domain} n{d.trajectories} k{d.subsample}", *extra])


class AlgorithmSpec(Strict):
    algorithm: str | None = None
    """The registered algorithm, when the entry's name is a variant's label (e.g. `cbirl-bce: {algorithm: cbirl}`)."""
    params: dict[str, Any] = {}
    per_domain: dict[str, dict[str, Any]] = {}
    """Parameters merged over `params` on that domain's tasks; a `demonstrations` key overrides those too."""
    demonstrations: DemonstrationOverride = DemonstrationOverride()
    sweep: dict[str, Annotated[list[Any], Field(min_length=1)]] = {}
    """Parameters with a list of values each: one variant per combination, labelled name[key=value,...]."""
    seeds: PositiveInt | list[int] | None = None
    """This algorithm's seeds, instead of the suite's (e.g. fewer for an expensive baseline)."""
    tasks: list[NonNegativeInt] | None = None
    """The tasks this entry runs on, by their index in `tasks` (default: every task)."""
    tuned: str | None = None
    """A folder of `bench tune` studies (<folder>/<entry>-<domain>/best.json; relative to the suite file): each
    domain's best configuration over the entry's params, and each job's spec says it was tuned and on what budget."""
    learners: Literal["references", "own"] = "references"
    """In a suite that is `like` another: `references` gives an SB3-learner algorithm, on each domain where it sets
    no learner key (learner, hyperparameters, n_envs, shared_layers), the learner of that suite's `rl` entry, as its
    reference baselines have; `own` keeps SB3's defaults or what the entry sets."""

    @field_validator("seeds")
    @classmethod
    def _distinct(cls, seeds: int | list[int] | None) -> int | list[int] | None:
        return None if seeds is None else _distinct_non_negative(seeds)


def _distinct_non_negative(seeds: int | list[int]) -> int | list[int]:
    if isinstance(seeds, list) and (len(set(seeds)) != len(seeds) or min(seeds, default=0) < 0 or not seeds):
        raise ValueError("a list of seeds must be non-empty, distinct and non-negative")
    return seeds


def seed_list(seeds: int | list[int]) -> list[int]:
    """3 -> [0, 1, 2]; a list stays as it is."""
    return list(range(seeds)) if isinstance(seeds, int) else list(seeds)


class ExecutionSpec(Strict):
    """How jobs run; not part of a job's identity (changing it reruns nothing)."""

    timeout: PositiveFloat | None = None
    """Seconds a job may run before it is stopped and recorded as failed (none: no limit)."""
    retries: NonNegativeInt = 1
    """Reruns of a job whose worker process died (killed, out of memory) before it is recorded as failed."""
    cpus: PositiveFloat = 1.0
    """CPUs a job reserves on a Ray cluster."""
    gpus: NonNegativeFloat = 0.0
    """GPUs a job reserves on a Ray cluster."""


LIKE_KEYS = ("seeds", "evaluation", "execution", "tasks")


class SuiteSpec(Strict):
    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
    like: str | None = None
    """Another suite (a built-in's name or a path) whose seeds, evaluation, execution and tasks this one takes where
    it gives none: to run one's own algorithm on exactly the tasks of a shipped suite."""
    seeds: PositiveInt | list[int] = 3
    evaluation: EvaluationSpec = EvaluationSpec()
    execution: ExecutionSpec = ExecutionSpec()
    tasks: list[TaskSpec] = Field(min_length=1)
    algorithms: dict[str, AlgorithmSpec] = Field(min_length=1)

    @field_validator("seeds")
    @classmethod
    def _distinct(cls, seeds: int | list[int]) -> int | list[int]:
        return _distinct_non_negative(seeds)

    @property
    def seed_list(self) -> list[int]:
        return seed_list(self.seeds)

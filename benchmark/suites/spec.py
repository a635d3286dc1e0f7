"""Suites: the YAML a user writes, its pydantic models, and strict validation with file, line and key in every error.

    name: paper
    seeds: 3                                  # 3 seeds (0, 1, 2), or a list: [0, 7, 42]
    evaluation: {every: 10000, episodes: 20}
    tasks:
      - {domain: mountain-car, budget: 100000, demonstrations: {trajectories: 1, subsample: 10}}
    algorithms:
      cbirl:
        params: {tau: 0.01}
        per_domain: {acrobot: {tau: 0.5}}     # merged over params for that domain's tasks
        demonstrations: {subsample: 1}        # overrides the task's demonstrations for this algorithm

Validation refuses, before anything runs: an unknown key, a wrong type, an unknown domain or algorithm, a non-positive
budget, subsample or seed count, more trajectories than the dataset holds, an evaluation interval larger than the
budget, and algorithm parameters that the algorithm's own `Params` model refuses.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from functools import cache
from pathlib import Path
from typing import Any

import gymnasium as gym
import yaml
from pydantic import (
    BaseModel,
    ValidationError,
)

from benchmark.data import datasets
from benchmark.data.domains import PAPER_DOMAINS, Domain, DomainError, get_domain
from benchmark.plugin import registry
from benchmark.plugin.search import with_sampled
from benchmark.suites import grid, validation
from benchmark.suites.schema import (
    LIKE_KEYS,
    MOST_EVALUATION_EPISODES,
    AlgorithmSpec,
    DemonstrationOverride,
    SuiteSpec,
    TaskSpec,
    seed_list,
)

BUILTIN_SUITES = Path(__file__).resolve().parent  # the YAML files beside the language

Loc = tuple[str | int, ...]


@dataclass(frozen=True)
class Job:
    """One (task, algorithm, params, seed). `spec` is canonical JSON-able data; `id` hashes it. `task` names the
    suite's task (its own demonstrations, before an algorithm's override), for reports that aggregate over tasks;
    `sees_more` is true when the algorithm's override gives it more demonstration data than the task does;
    `dataset` names a task's own dataset as the suite gave it (the spec holds its converted folder)."""

    suite: str
    spec: dict[str, Any]
    task: str = field(default="", compare=False)
    sees_more: bool = field(default=False, compare=False)
    dataset: str = field(default="", compare=False)

    @property
    def id(self) -> str:
        """A hash of the spec; a converted dataset's folder is left out (it differs between machines), its sha256
        (`dataset_sha256`) is in."""
        identity = {key: value for key, value in self.spec.items() if key != "dataset"}
        return hashlib.sha256(json.dumps(identity, sort_keys=True).encode()).hexdigest()[:16]

    @property
    def params_hash(self) -> str:
        return hashlib.sha256(json.dumps(self.spec["params"], sort_keys=True).encode()).hexdigest()[:12]

    @property
    def label(self) -> str:
        s = self.spec
        demos = s["demonstrations"]
        settings = [f"{s['domain']} n{demos['trajectories']} k{demos['subsample']}"]
        settings += [v for v in (demos.get("keep"), s.get("episode_end")) if v not in (None, "every-kth", "truncation")]
        settings += [Path(self.dataset).name] if self.dataset else []
        settings += [f"{s['expert']}-expert"] if s.get("expert", "ours") != "ours" else []
        return " ".join([*settings, s["algorithm"], f"seed {s['seed']}"])


@dataclass(frozen=True)
class Suite:
    """A validated suite and where it came from."""

    spec: SuiteSpec
    source: Path
    jobs: tuple[Job, ...]
    warnings: tuple[Problem, ...] = ()
    """What is valid but suspicious (one seed, a domain in per_domain that no task uses, ...)."""

    @property
    def name(self) -> str:
        return self.spec.name

    def select(
        self, domains: list[str] | None = None, algorithms: list[str] | None = None, seeds: list[int] | None = None
    ) -> list[Job]:
        """The jobs of these domains, algorithms (entry labels) and seeds (None: all), with the identities they have
        in the whole suite; a name or seed the suite does not have is refused."""
        wanted = {"domain": domains, "algorithm": algorithms, "seed": seeds}
        for key, values in wanted.items():
            known = {job.spec[key] for job in self.jobs}
            unknown = [v for v in values or [] if v not in known]
            if unknown:
                listed = ", ".join(map(str, sorted(known)))
                message = f"{', '.join(map(str, unknown))} not in this suite (it has: {listed})"
                raise SuiteError([Problem(str(self.source), None, f"--{key}", message)])
        return [
            job for job in self.jobs if all(values is None or job.spec[key] in values for key, values in wanted.items())
        ]


@dataclass(frozen=True)
class Problem:
    file: str
    line: int | None
    key: str
    message: str

    def __str__(self) -> str:
        where = f"{self.file}:{self.line}" if self.line else self.file
        return f"{where}: {self.key or '(top level)'}: {self.message}"


class SuiteError(ValueError):
    """Everything wrong with a suite file, one problem per line."""

    def __init__(self, problems: Sequence[Problem]) -> None:
        self.problems = list(dict.fromkeys(problems))  # a problem of a shared key is found once per task
        super().__init__("\n".join(map(str, self.problems)))


def format_key(loc: Loc) -> str:
    text = ""
    for part in loc:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text


def _compose_with_lines(text: str, file: str) -> tuple[Any, dict[Loc, int]]:
    """Safe-load YAML and map every key path to its 1-based line. Duplicate keys are refused."""
    loader = None
    try:
        loader = yaml.SafeLoader(text)  # refuses control characters already here
        node = loader.get_single_node()
        if node is None:
            return None, {}
        lines: dict[Loc, int] = {}

        def walk(n: yaml.Node, loc: Loc) -> None:
            lines.setdefault(loc, n.start_mark.line + 1)
            if isinstance(n, yaml.MappingNode):
                seen: set[Any] = set()
                for key_node, value_node in n.value:
                    key = key_node.value
                    if key in seen:
                        raise SuiteError(
                            [Problem(file, key_node.start_mark.line + 1, format_key((*loc, key)), "duplicate key")]
                        )
                    seen.add(key)
                    lines[(*loc, key)] = key_node.start_mark.line + 1
                    walk(value_node, (*loc, key))
            elif isinstance(n, yaml.SequenceNode):
                for i, item in enumerate(n.value):
                    walk(item, (*loc, i))

        walk(node, ())
        return loader.construct_document(node), lines
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        line = mark.line + 1 if mark else None
        raise SuiteError([Problem(file, line, "", f"not valid YAML: {getattr(error, 'problem', error)}")]) from None
    finally:
        if loader is not None:
            loader.dispose()


def _take_from(data: dict[str, Any], lines: dict[Loc, int], folder: Path, file: str) -> dict[str, Any]:
    """`data` with the seeds, evaluation, execution and tasks of the suite it is `like`, where it gives none; the
    lines of what it took point at its `like` key."""
    name = data["like"]
    relative = folder / name
    try:
        other_path = relative if relative.is_file() else resolve(name)
        other, _ = _compose_with_lines(other_path.read_text(), str(other_path))
    except SuiteError as error:
        raise SuiteError([Problem(file, lines.get(("like",)), "like", p.message) for p in error.problems]) from None
    if not isinstance(other, dict):
        raise SuiteError([Problem(file, lines.get(("like",)), "like", f"{other_path} is not a suite")])
    taken = {key: other[key] for key in LIKE_KEYS if key in other and key not in data}
    for key in taken:
        lines[(key,)] = lines[("like",)]
    tasks = {**other, **data}.get("tasks")
    domains = {task.get("domain") for task in tasks if isinstance(task, dict)} if isinstance(tasks, list) else set()
    return {**data, **taken, "algorithms": _with_reference_learners(data.get("algorithms"), other, domains)}


LEARNER_KEYS = ("learner", "hyperparameters", "n_envs", "shared_layers")


def _with_reference_learners(algorithms: Any, other: dict[str, Any], domains: set[str]) -> Any:
    """The entries of a `like` suite, those of SB3-learner algorithms given the other suite's `rl` learner on each
    of the suite's `domains` where they set no learner key (AlgorithmSpec.learners), so that a user's method and the
    references it is compared with learn with the same learner unless the user asks otherwise."""
    reference = (other.get("algorithms") or {}).get("rl")
    if not isinstance(algorithms, dict) or not isinstance(reference, dict):
        return algorithms
    base = reference.get("params") or {}
    learners = {
        domain: {k: v for k, v in {**base, **(settings or {})}.items() if k in LEARNER_KEYS}
        for domain, settings in (reference.get("per_domain") or {}).items()
    }
    given = {}
    for name, entry in algorithms.items():
        entry = entry if isinstance(entry, dict) else {}
        given[name] = entry
        try:
            params_class = registry.get(str(entry.get("algorithm") or name)).Params
        except registry.RegistryError:
            continue  # reported where the entries are checked
        params, per_domain = entry.get("params") or {}, entry.get("per_domain") or {}
        trains_a_learner = set(LEARNER_KEYS) <= set(params_class.model_fields)  # algorithms.common.sb3.LearnerParams'
        if entry.get("learners", "references") != "references" or not trains_a_learner:
            continue
        if not (isinstance(params, dict) and isinstance(per_domain, dict)):
            continue  # the model says what is wrong
        filled = {**per_domain}
        for domain, learner in learners.items():
            if domain not in domains:
                continue  # no task of this suite's is there: nothing to give, nothing to warn about
            own = {**params, **(per_domain.get(domain) or {})}
            if learner and not any(key in own for key in LEARNER_KEYS):
                filled[domain] = {**learner, **(per_domain.get(domain) or {})}
        given[name] = {**entry, "per_domain": filled} if filled else entry
    return given


def _document_loc(data: Any, loc: Loc, missing: bool) -> Loc:
    """Drop the parts of a pydantic error location that are not in the document (union member tags such as
    'list[int]'); the last part of a 'missing' error is kept, since it names the absent key."""
    kept: list[str | int] = []
    node = data
    for i, part in enumerate(loc):
        inside = (isinstance(node, dict) and part in node) or (
            isinstance(node, list) and isinstance(part, int) and part < len(node)
        )
        if inside:
            kept.append(part)
            node = node[part]  # type: ignore[index]
        elif missing and i == len(loc) - 1:
            kept.append(part)
    return tuple(kept)


def _line(lines: dict[Loc, int], loc: Loc) -> int | None:
    """The line of `loc`, or of its nearest ancestor in the file (a missing key points at its parent)."""
    for end in range(len(loc), -1, -1):
        if loc[:end] in lines:
            return lines[loc[:end]]
    return None


def resolve(name_or_path: str | Path) -> Path:
    """A suite file: a path, or the name of a built-in suite (`smoke` -> benchmark/suites/smoke.yaml)."""
    path = Path(name_or_path)
    if path.is_file():
        return path
    builtin = BUILTIN_SUITES / f"{name_or_path}.yaml"
    if builtin.is_file():
        return builtin
    known = ", ".join(sorted(p.stem for p in BUILTIN_SUITES.glob("*.yaml")))
    raise SuiteError([Problem(str(name_or_path), None, "", f"no such file, and not a built-in suite ({known})")])


def load_suite(name_or_path: str | Path, dataset_root: Path | None = None) -> Suite:
    """Read, validate and expand a suite; raises SuiteError listing every problem with its file and line."""
    path = resolve(name_or_path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as error:
        raise SuiteError([Problem(str(path), None, "", f"cannot read: {error}")]) from None
    return parse_suite(text, path, dataset_root)


def _message(error: dict[str, Any]) -> str:
    """A schema error's message, with the closest top-level key where a top-level key is unknown."""
    if error["type"] == "extra_forbidden" and len(error["loc"]) == 1:
        return error["msg"] + validation.did_you_mean(str(error["loc"][0]), SuiteSpec.model_fields)
    return error["msg"]


def parse_suite(text: str, path: Path, dataset_root: Path | None = None) -> Suite:
    """Validate and expand a suite's YAML text; `path` names it in every problem."""
    file = str(path)
    data, lines = _compose_with_lines(text, file)
    if not isinstance(data, dict):
        raise SuiteError([Problem(file, 1, "", "a suite is a mapping with name, tasks and algorithms")])
    if isinstance(data.get("like"), str):
        data = _take_from(data, lines, Path(path).parent, file)
    try:
        spec = SuiteSpec.model_validate(data)
    except ValidationError as error:
        located = [(_document_loc(data, tuple(e["loc"]), e["type"] == "missing"), e) for e in error.errors()]
        # a union (a value or a list of values) fails once per member; where a list member failed inside the list,
        # the other member's complaint about the whole list ("not an integer") is noise
        located = [
            (loc, e) for loc, e in located if not any(len(o) > len(loc) and o[: len(loc)] == loc for o, _ in located)
        ]
        raise SuiteError(
            [Problem(file, _line(lines, loc), format_key(loc), _message(e)) for loc, e in located]
        ) from None
    problems: list[Problem] = []
    warnings: list[Problem] = []
    jobs = _expand(
        spec,
        Path(path).parent,
        dataset_root,
        lambda loc, msg: problems.append(Problem(file, _line(lines, loc), format_key(loc), msg)),
        lambda loc, msg: warnings.append(Problem(file, _line(lines, loc), format_key(loc), msg)),
    )
    if problems:
        raise SuiteError(problems)
    return Suite(spec, path, tuple(jobs), tuple(dict.fromkeys(warnings)))


def _resolve_demonstrations(
    task: TaskSpec, t: int, name: str, entry: AlgorithmSpec, problem: Callable[[Loc, str], None]
) -> tuple[dict[str, Any], dict[str, Loc]] | None:
    """An algorithm's demonstrations on a task: the task's, then the algorithm's override, then its per-domain one;
    and for each key the place that set it (to blame). None when the per-domain override is invalid."""
    demos = task.demonstrations.model_dump()
    where: dict[str, Loc] = {key: ("tasks", t, "demonstrations", key) for key in demos}
    layers: list[tuple[DemonstrationOverride, Loc]] = [(entry.demonstrations, ("algorithms", name, "demonstrations"))]
    per_domain = entry.per_domain.get(task.domain, {}).get("demonstrations")
    if per_domain is not None:
        loc: Loc = ("algorithms", name, "per_domain", task.domain, "demonstrations")
        try:
            layers.append((DemonstrationOverride.model_validate(per_domain), loc))
        except ValidationError as error:
            for e in error.errors():
                problem((*loc, *e["loc"]), e["msg"])
            return None
    for override, loc in layers:
        for key in override.model_dump(exclude_none=True):
            where[key] = (*loc, key)
        demos = override.over(demos)
    return demos, where


def _expand(
    spec: SuiteSpec,
    folder: Path,
    dataset_root: Path | None,
    problem: Callable[[Loc, str], None],
    warn: Callable[[Loc, str], None],
) -> list[Job]:
    """Check what pydantic cannot (domains, datasets, algorithms, their params) and expand the grid into jobs."""
    variants = [variant for name, entry in spec.algorithms.items() for variant in grid.algorithms(name, entry)]
    classes = {}
    for variant in variants:
        entry = variant.entry
        try:
            classes[variant.label] = registry.get(entry.algorithm or variant.name)
        except registry.RegistryError as error:
            problem(("algorithms", variant.name, *(("algorithm",) if entry.algorithm else ())), str(error))
    _check_entries(spec, problem, warn)
    tasks = [(t, task) for t, written in enumerate(spec.tasks) for task in grid.tasks(written)]
    names = [task.name for _, task in tasks]
    names = [f"{n} (task {t})" if names.count(n) > 1 else n for (t, _), n in zip(tasks, names, strict=True)]
    jobs: list[Job] = []
    for (t, task), task_name in zip(tasks, names, strict=True):
        try:
            domain = get_domain(task.domain, task.horizon)
        except DomainError as error:
            problem(("tasks", t, "domain"), str(error))
            continue
        if task.dataset is not None and task.expert != "ours":
            problem(("tasks", t, "expert"), "a task's own `dataset` has its own expert: give one of the two")
            continue
        try:
            if task.dataset is None:
                dataset = datasets.load(task.domain, dataset_root, expert=task.expert)
            else:
                from benchmark.data import minari_io

                most = max(grid.values(task.demonstrations.trajectories))
                beside = folder / task.dataset  # a path relative to the suite file, as `like` is; else as given
                dataset = minari_io.task_dataset(str(beside) if beside.exists() else task.dataset, domain, most)
        except datasets.DatasetError as error:
            key = "dataset" if task.dataset else "expert" if task.expert != "ours" else "domain"
            problem(("tasks", t, key), str(error))
            continue
        if dataset.manifest["horizon"] != domain.horizon:
            problem(("tasks", t, "horizon"), f"the dataset was recorded with horizon {dataset.manifest['horizon']}")
        every = spec.evaluation.every
        if every > task.budget:
            problem(
                ("evaluation", "every"), f"evaluation every {every} steps exceeds task {t}'s budget of {task.budget}"
            )
        elif task.budget // every * spec.evaluation.episodes > MOST_EVALUATION_EPISODES:
            problem(
                ("evaluation", "every"),
                f"task {t}'s budget of {task.budget} evaluated every {every} steps on {spec.evaluation.episodes} "
                f"episodes is {task.budget // every * spec.evaluation.episodes:,} evaluation episodes a job; at most "
                f"{MOST_EVALUATION_EPISODES:,} (raise `every`)",
            )
        elif task.budget % every:
            warn(
                ("evaluation", "every"),
                f"{every} does not divide task {t}'s budget of {task.budget}: its last evaluation is "
                f"{task.budget % every} steps after the one before",
            )
        for variant in variants:
            if variant.label in classes and (variant.entry.tasks is None or t in variant.entry.tasks):
                tuned = _tuned(variant, task.domain, folder, problem)
                if tuned is not None:
                    variant, study = tuned
                cls = classes[variant.label]
                made = _jobs(spec, t, task, task_name, domain, dataset, variant, cls, problem, warn)
                jobs += (
                    [Job(j.suite, {**j.spec, "tuned": study}, j.task, j.sees_more, j.dataset) for j in made]
                    if (tuned is not None)
                    else made
                )
    return list({job.id: job for job in jobs}.values())  # a task listed twice is one set of jobs


def _check_entries(spec: SuiteSpec, problem: Callable[[Loc, str], None], warn: Callable[[Loc, str], None]) -> None:
    """What is wrong, or suspicious, with the algorithm entries as a whole."""
    for name, entry in spec.algorithms.items():
        for i, index in enumerate(entry.tasks or []):
            if index >= len(spec.tasks):
                problem(("algorithms", name, "tasks", i), f"no task {index}: the suite has {len(spec.tasks)}")
    domains_in_tasks = {task.domain for task in spec.tasks}
    for name, entry in spec.algorithms.items():
        for domain in entry.per_domain:
            if domain in domains_in_tasks:
                continue
            if domain in PAPER_DOMAINS or domain in gym.registry:  # e.g. a copy of a suite with tasks removed
                warn(("algorithms", name, "per_domain", domain), f"no task uses domain {domain!r}: ignored")
            else:
                known = [*PAPER_DOMAINS, *sorted(domains_in_tasks - set(PAPER_DOMAINS))]
                message = f"{domain!r} is no domain{validation.did_you_mean(domain, known)}"
                problem(("algorithms", name, "per_domain", domain), message)
    seeds = [len(seed_list(e.seeds)) if e.seeds is not None else len(spec.seed_list) for e in spec.algorithms.values()]
    if min(seeds) == 1:
        warn(("seeds",), "one seed: no interval or spread can be told from it")


@cache
def _spaces(domain: Domain) -> tuple[gym.Space, gym.Space]:
    """A domain's observation and action spaces (one env made per domain and process)."""
    env = domain.make()
    return env.observation_space, env.action_space


def _space_problem(cls: type, domain: Domain, learner: str | None) -> str | None:
    """Why an algorithm (and its SB3 learner) cannot act in a domain's spaces, or None."""
    observation, action = _spaces(domain)
    if not isinstance(observation, cls.observation_spaces):  # type: ignore[attr-defined]
        return f"{domain.name} observes {observation}; {cls.__name__} takes {_names(cls.observation_spaces)}"  # type: ignore[attr-defined]
    if not isinstance(action, cls.action_spaces):  # type: ignore[attr-defined]
        return f"{domain.name} acts in {action}; {cls.__name__} takes {_names(cls.action_spaces)}"  # type: ignore[attr-defined]
    if learner is not None:
        supported = validation.LEARNER_ACTION_SPACES.get(learner, (gym.Space,))
        if not isinstance(action, supported):
            return f"{domain.name} acts in {action}; SB3's {learner} takes {_names(supported)}"
    return None


def _names(spaces: tuple[type, ...]) -> str:
    return " or ".join(space.__name__ for space in spaces)


def _tuned(
    variant: grid.Variant, domain: str, folder: Path, problem: Callable[[Loc, str], None]
) -> tuple[grid.Variant, dict[str, Any]] | None:
    """A variant whose entry asks for `tuned` configurations, with the best of its study on `domain` over its
    parameters there, and what the job's spec records of the study; None where it does not ask (or has no study,
    a problem)."""
    if variant.entry.tuned is None:
        return None
    path = folder / variant.entry.tuned / f"{variant.name}-{domain}" / "best.json"
    try:
        record = json.loads(path.read_text())
    except (OSError, ValueError) as error:
        problem(("algorithms", variant.name, "tuned"), f"no readable study for {domain}: {path} ({error})")
        return None
    entry = variant.entry.model_dump()
    entry = AlgorithmSpec.model_validate({**entry, **with_sampled(entry, domain, record["best_params"])})
    study = {key: record[key] for key in ("suite", "task", "trials", "finished", "pruned", "seeds", "steps_per_job")}
    return replace(variant, entry=entry), study


def _jobs(
    spec: SuiteSpec,
    t: int,
    task: TaskSpec,
    task_name: str,
    domain: Domain,
    dataset: datasets.Dataset,
    variant: grid.Variant,
    cls: type,
    problem: Callable[[Loc, str], None],
    warn: Callable[[Loc, str], None],
) -> list[Job]:
    """The jobs of one variant on one concrete task (one per seed), or none when something is wrong."""
    name, entry = variant.name, variant.entry
    resolved = _resolve_demonstrations(task, t, name, entry, problem)
    if resolved is None:
        return []
    demos, where = resolved
    if demos["trajectories"] > dataset.trajectories:
        message = f"{demos['trajectories']} trajectories asked, the dataset holds {dataset.trajectories}"
        problem(where["trajectories"], message)
        return []
    if demos["subsample"] > domain.horizon:
        problem(where["subsample"], f"subsample {demos['subsample']} exceeds the horizon {domain.horizon}")
        return []
    ends = [datasets.episode_end(states) for states in dataset.array("observations")]
    shortest = min(len(datasets.kept_states(e, domain.horizon, demos["subsample"], demos["keep"])) for e in ends)
    if shortest < 3:
        warn(where["subsample"], f"subsample {demos['subsample']} leaves {shortest} states of a demonstration")
    per_domain = {k: v for k, v in entry.per_domain.get(task.domain, {}).items() if k != "demonstrations"}
    params = _params(name, entry, per_domain, task.domain, variant.swept, cls, problem)
    if params is None:
        return []
    unsupported = _space_problem(cls, domain, params.get("learner"))
    if unsupported:
        problem(("algorithms", name, *(("algorithm",) if entry.algorithm else ())), unsupported)
        return []
    sees_more = demos["trajectories"] > task.demonstrations.trajectories or (
        demos["subsample"] < task.demonstrations.subsample
    )
    jobs = []
    for seed in seed_list(entry.seeds) if entry.seeds is not None else spec.seed_list:
        indices = datasets.trajectory_indices(demos["selection"], demos["trajectories"], seed, dataset.trajectories)
        job_spec = {
            "domain": task.domain,
            "horizon": domain.horizon,
            "budget": task.budget,
            "episode_end": task.episode_end,
            "demonstrations": {**demos, "indices": indices},
            "evaluation": spec.evaluation.model_dump(),
            "algorithm": variant.label,
            **({"plugin": entry.algorithm} if entry.algorithm else {}),  # a variant's registered name
            "params": params,
            "seed": seed,
            "dataset_sha256": dataset.digest,
            **({"expert": task.expert} if task.expert != "ours" else {}),  # left out at the default: the same ids
            **({"dataset": str(dataset.path)} if task.dataset is not None else {}),  # the converted folder
        }
        jobs.append(Job(spec.name, job_spec, task_name, sees_more, task.dataset or ""))
    return jobs


def spec_params(params: BaseModel) -> dict[str, Any]:
    """Validated parameters as a job's spec (and so its id) holds them: every one, but those declared with
    `Field(..., json_schema_extra={"omit_at_default": True})` while at their default. A parameter added to an
    algorithm whose results are stored is declared so: the stored jobs keep their ids, and a job that sets it is a
    new job."""
    fields = type(params).model_fields
    return {
        key: value
        for key, value in params.model_dump(mode="json").items()
        if not ((fields[key].json_schema_extra or {}).get("omit_at_default") and value == fields[key].default)
    }


def _params(
    name: str,
    entry: AlgorithmSpec,
    per_domain: dict[str, Any],
    domain: str,
    swept: tuple[str, ...],
    cls: type,
    problem: Callable[[Loc, str], None],
) -> dict[str, Any] | None:
    """An entry's parameters on a domain, validated by the algorithm's own model; a problem names the key that set
    the bad value (params, per_domain, or sweep), with the closest known name for an unknown one."""

    def origin_of(key: Any) -> Loc:
        if key in per_domain:
            return ("algorithms", name, "per_domain", domain)
        return ("algorithms", name, "sweep") if key in swept else ("algorithms", name, "params")

    try:
        params = spec_params(cls.Params.model_validate({**entry.params, **per_domain}))
    except ValidationError as error:
        for e in error.errors():
            hint = ""
            if e["type"] == "extra_forbidden" and len(e["loc"]) == 1:
                hint = validation.did_you_mean(str(e["loc"][0]), cls.Params.model_fields)
            problem((*origin_of(e["loc"][0] if e["loc"] else None), *e["loc"]), e["msg"] + hint)
        return None
    if "learner" in params and isinstance(params.get("hyperparameters"), dict):
        base = origin_of("hyperparameters")
        written = (per_domain if "hyperparameters" in per_domain else entry.params).get("hyperparameters", {})
        for key, message in validation.learner_keyword_problems(params["learner"], written):
            problem((*base, "hyperparameters", *key), message)
    return params

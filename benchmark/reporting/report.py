"""`bench report`: a suite's results as the page for a paper's appendix, in markdown and self-contained HTML.

    build(results)  ->  Report: tables (pandas) and figure data, statistics from benchmark.reporting.statistics
    render(report, out)  ->  out/report.md, out/report.html, out/figures/*.png and *.svg

Everything but the `generated` timestamp is a function of the results and the bootstrap seed: the same inputs give
byte-identical files (fixed SVG ids, no dates in figure metadata, sorted tables).
"""

from __future__ import annotations

import base64
import html
import json
import re
from collections import Counter
from datetime import UTC, datetime
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from benchmark.plugin import registry
from benchmark.provenance import git_state
from benchmark.reporting import claims, figures, paper, statistics, summary
from benchmark.reporting.contents import Report, ReportError
from benchmark.reporting.style import is_reference, style
from benchmark.reporting.summary import plural
from benchmark.results import shipped
from benchmark.results.store import Store
from benchmark.suites.spec import spec_params

PAPER_NUMBERS = ("paper q25", "paper median", "paper q75", "ours q25", "ours median", "ours q75")


def paper_numbers(row: dict[str, Any], final_returns: np.ndarray) -> list[float]:
    """For a final-score row that follows the paper's protocol: the authors' q25, median and q75 at the same step
    (their scale), and ours on their scale (NaN where their references are unknown); else six NaNs."""
    curve = paper.curve_of(row["algorithm"], row["domain"], row["trajectories"], row["subsample"])
    authors = paper.authors_at(curve, row["domain"], row["step"]) if curve else None
    if authors is None:
        return [np.nan] * 6
    rescaled = paper.to_authors_scale(final_returns, row["domain"])
    ours = [np.nan] * 3 if rescaled is None else list(np.quantile(rescaled, [0.25, 0.5, 0.75]))
    return [*authors, *ours]


def quantile_cell(q25: float, median: float, q75: float) -> str:
    return f"{median:.3f} [{q25:.3f}, {q75:.3f}]"


def paper_cells(row: dict[str, Any]) -> tuple[str, str]:
    """The paper's two columns of a final-score row: the authors' median [q25, q75], and ours on their scale ("?"
    where their references are unknown); two empty cells where the row does not follow the paper."""
    if row["paper median"] != row["paper median"]:  # NaN
        return "", ""
    ours = "?" if row["ours median"] != row["ours median"] else quantile_cell(*[row[k] for k in PAPER_NUMBERS[3:]])
    return quantile_cell(*[row[k] for k in PAPER_NUMBERS[:3]]), ours


def paper_columns(row: dict[str, Any], final_returns: np.ndarray) -> tuple[str, str]:
    """The paper's two cells of a final-score row from its returns (paper_numbers, then paper_cells)."""
    return paper_cells(dict(zip(PAPER_NUMBERS, paper_numbers(row, final_returns), strict=True)))


def settings(rows: pd.DataFrame, records: pd.DataFrame) -> dict[tuple[str, str], str]:
    """Per (task, algorithm): the parameters its jobs ran with that differ from its algorithm's defaults, as
    `key=value` (a mapping of more than three entries as its count), so that rows sharing a label say what ran."""
    specs = dict(zip(records["job_id"], records["spec"], strict=True)) if not records.empty else {}
    found = {}
    for (task, algorithm), job_id in rows.groupby(["task", "algorithm"])["job_id"].first().items():
        if job_id not in specs:
            continue
        spec = json.loads(specs[job_id])
        try:
            defaults = spec_params(registry.get(spec["algorithm"]).Params())
        except Exception:  # an algorithm not installed here, or Params with required fields: nothing to compare
            continue
        changed = [
            f"{key}: {len(value)} set" if isinstance(value, dict) and len(value) > 3 else f"{key}={json.dumps(value)}"
            for key, value in sorted(spec["params"].items())
            if defaults.get(key, None) != value
        ]
        found[(task, algorithm)] = ", ".join(changed)
    return found


def build(
    results: Path,
    reps: int = 2000,
    seed: int = 0,
    generated: str | None = None,
    references: list[Path] | tuple[Path, ...] = (),
    diagnostics: bool = False,
) -> Report:
    """Every table and figure of the report of the suite stored in `results`.

    Args:
        results: the results folder.
        reps: bootstrap repetitions.
        seed: bootstrap seed.
        generated: the "Generated" line (None: now).
        references: shipped results folders whose rows of the same tasks and protocol stand beside these
            (benchmark.results.shipped).
        diagnostics: whether to gather what the algorithms logged while training, for its figures.

    Returns:
        The report, ready to render.

    Raises:
        ReportError: no finished job in `results`."""
    store = Store(results)
    planned = store.planned()
    if store.rows().empty:
        raise ReportError(f"{results}: no finished jobs to report")
    joined = shipped.join(store, list(references))
    rows, records = joined.rows, joined.records
    if planned and not records.empty:  # the user's jobs no longer in the suite are not reported
        own = records["job_id"].isin(set(store.records()["job_id"]))
        records = records[~own | records["job_id"].isin(planned)]
    tasks = sorted(rows["task"].unique(), key=statistics.task_order)
    scores = statistics.run_scores(rows)

    final = statistics.final_scores(rows)
    final["domain"] = final["task"].map(rows.groupby("task")["domain"].first())
    keys = list(zip(final["task"], final["algorithm"], strict=True))
    per_task = {
        (t, a): scores.loc[(scores["task"] == t) & (scores["algorithm"] == a), "score"].to_numpy()[:, None]
        for t, a in keys
    }  # (seeds, 1) per task and algorithm
    estimates = statistics.interval_estimates(per_task, lambda x: np.array([statistics.iqm(x)]), reps, seed)
    final[["iqm", "iqm lo", "iqm hi"]] = [[float(v[0]) for v in estimates[key]] for key in keys]
    last = statistics.last_evaluation(rows)
    final_returns = {key: group["return"].to_numpy() for key, group in last.groupby(["task", "algorithm"])}
    final[list(PAPER_NUMBERS)] = [
        paper_numbers(r, final_returns[(r["task"], r["algorithm"])]) for r in final.to_dict("records")
    ]
    final[["paper", "ours on paper scale"]] = [paper_cells(r) for r in final.to_dict("records")]
    by_run = scores.sort_values("seed").groupby(["task", "algorithm"])["score"]
    final["per seed"] = [" ".join(f"{s:.2f}" for s in by_run.get_group(key)) for key in keys]
    final["at expert"] = [float(np.mean(by_run.get_group(key) >= statistics.THRESHOLD)) for key in keys]
    changed = settings(rows, records)
    final["settings"] = [changed.get(key, "") for key in keys]
    final["shown"] = [
        r["algorithm"] + ("*" if r["privileged"] else "") + ("†" if r["sees_more"] else "")
        for r in final.to_dict("records")
    ]

    # An algorithm that saw more of the demonstrations than a task gives is not ranked beside those that did not.
    sees_more = {(r["task"], r["algorithm"]) for r in final.to_dict("records") if r["sees_more"]}
    excluded_names = sorted({algorithm for _, algorithm in sees_more})
    excluded = [f"{name}: sees more demonstration states than its task gives" for name in excluded_names]
    matrices = statistics.score_matrices(scores[~scores["algorithm"].isin(excluded_names)], tasks)
    curves = statistics.learning_curves(rows)
    lowest, highest = float(scores["score"].min()), float(scores["score"].max())
    taus = np.round(np.linspace(min(0.0, np.floor(lowest * 4) / 4), max(1.0, np.ceil(highest * 4) / 4), 41), 6)
    efficiency = statistics.steps_to_threshold(curves).pivot(index="task", columns="algorithm", values="first step")
    efficiency = efficiency.reindex([task for task in tasks if task in efficiency.index])

    few_seeds = fewer_seeds(final, planned)
    sweeps = statistics.sweeps(task_settings(rows, records, planned))
    areas = sweep_areas(final, sweeps)
    done, code = store.done_ids(), store.code_status()
    stale = {job_id for job_id, status in code.items() if status == "stale"}
    equivalent = {job_id for job_id, status in code.items() if status == "equivalent"}
    failed = [] if records.empty else records[(records["status"] == "failed") & ~records["job_id"].isin(done)]
    settled = done | (set() if len(failed) == 0 else set(failed["job_id"]))
    built = Report(
        # The folder's own suite, from its plan: a job shared with another suite (same spec, same id) keeps the record
        # of the suite that ran it.
        suite=", ".join(sorted({e["suite"] for e in planned.values() if "suite" in e} or set(rows["suite"]))),
        results=str(results),
        rows=rows,
        generated=generated or datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
        tasks=tasks,
        domains=dict(zip(final["task"], final["domain"], strict=True)),
        references=scale_references(rows),
        final=final,
        curves=curves,
        seed_curves=seed_curves(rows),
        runs=scores,
        summary=[],
        matrices=sweep_matrices(final, sweeps),
        commit=rendered_at(),
        aggregates=statistics.aggregates(matrices, reps, seed) if matrices else pd.DataFrame(),
        aggregate_tasks=tasks,
        aggregate_runs=min((len(m) for m in matrices.values()), default=0),
        improvement=statistics.probability_of_improvement(matrices) if len(matrices) > 1 else pd.DataFrame(),
        profiles=statistics.performance_profiles(matrices, taus, reps, seed) if matrices else {},
        taus=taus,
        efficiency=efficiency,
        privileged=dict(zip(final["algorithm"], final["privileged"].astype(bool), strict=True)),
        sees_more=sees_more,
        excluded=excluded,
        failed=[] if len(failed) == 0 else failed[["label", "error"]].sort_values("label").to_dict("records"),
        missing=missing_jobs({job_id: job for job_id, job in planned.items() if job_id not in settled}, planned),
        few_seeds=few_seeds,
        seed_counts=seed_counts(final),
        stale=sorted(planned[job_id]["label"] for job_id in stale) + joined.stale,
        sweeps=sweeps,
        areas=areas,
        limits=sweep_limits(final, sweeps),
        diagnostics=labelled_diagnostics(store, planned) if diagnostics else pd.DataFrame(),
        references_added=joined.added,
        references_refused=joined.refused,
        references_unequal=joined.unequal,
        versus=versus_references(scores, store.rows(), reps, seed) if joined.added else pd.DataFrame(),
        tuning=tuning_lines(records),
        claims=claims.evaluate(rows, reps, seed),
        cost=job_cost(rows, records),
        provenance=provenance(
            records, sorted(Counter(planned[j]["algorithm"] for j in equivalent).items()), Counter(code.values())
        ),
        reps=reps,
        seed=seed,
    )
    built.summary = summary.lines(built)
    return built


def missing_jobs(missing: dict[str, Any], planned: dict[str, Any]) -> list[str]:
    """One line per task and set of missing seeds, naming the algorithms (or "every algorithm") that lack them, so
    that a suite half-run reads in a few lines rather than one per job. `missing` and `planned` are plan entries
    (label, task, algorithm, seed) by job id."""
    seeds: dict[tuple[str, str], list[int]] = {}
    for job in missing.values():
        seeds.setdefault((job["task"], job["algorithm"]), []).append(job["seed"])
    algorithms: dict[tuple[str, tuple[int, ...]], list[str]] = {}
    for (task, algorithm), missed in sorted(seeds.items()):
        algorithms.setdefault((task, tuple(sorted(missed))), []).append(algorithm)
    order = {task: i for i, task in enumerate(dict.fromkeys(job["task"] for job in planned.values()))}
    lines = []
    for (task, missed), names in sorted(algorithms.items(), key=lambda item: (order[item[0][0]], item[0][1])):
        every = {job["algorithm"] for job in planned.values() if job["task"] == task} == set(names)
        noun = "seed" if len(missed) == 1 else "seeds"
        lines.append(
            f"{task}: {noun} {seed_ranges(list(missed))} of {'every algorithm' if every else ', '.join(names)}"
        )
    return lines


def fewer_seeds(final: pd.DataFrame, planned: dict[str, Any]) -> list[str]:
    """One line per algorithm with fewer seeds on a task than the task's best-served algorithm has, unless it has
    all the seeds its suite planned for it (a suite may give its costly baselines fewer seeds by design: that is
    `seed_counts`' note, not an incomplete result).

    Args:
        final: one row per (task, algorithm), with columns task, algorithm and seeds (how many runs it has).
        planned: the suite's plan entries (label, task, algorithm, seed) by job id; empty when it has none.

    Returns:
        The lines, in `final`'s order."""
    wanted = Counter((job["task"], job["algorithm"]) for job in planned.values())
    most = final.groupby("task")["seeds"].transform("max")
    return [
        f"{r['algorithm']} on {r['task']}: {plural(r['seeds'], 'seed')}, others {m}"
        for r, m in zip(final.to_dict("records"), most, strict=True)
        if r["seeds"] < min(m, wanted.get((r["task"], r["algorithm"]), m))
    ]


def seed_counts(final: pd.DataFrame) -> str:
    """How many seeds the algorithms have, where that differs between them, from the most seeds to the fewest:
    "5 for cbirl, random; 3 for gail*" ("3-5" for an algorithm whose count differs between tasks); "" when all
    agree.

    final: one row per (task, algorithm), with columns algorithm, privileged and seeds.
    """
    names = final["algorithm"] + np.where(final["privileged"].astype(bool), "*", "")  # as the tables mark them
    per_algorithm = final.groupby(names)["seeds"].agg(["min", "max"])
    labels = {name: str(lo) if lo == hi else f"{lo}-{hi}" for name, (lo, hi) in per_algorithm.iterrows()}
    if len(set(labels.values())) == 1:
        return ""
    groups: dict[str, list[str]] = {}
    for name in sorted(labels, key=lambda name: (-per_algorithm.at[name, "max"], name)):
        groups.setdefault(labels[name], []).append(name)
    return "; ".join(f"{count} for {', '.join(names)}" for count, names in groups.items())


def seed_ranges(seeds: list[int]) -> str:
    """[0, 1, 2, 4] -> "0-2, 4"."""
    ordered, runs = sorted(seeds), []
    for seed in ordered:
        if runs and seed == runs[-1][1] + 1:
            runs[-1][1] = seed
        else:
            runs.append([seed, seed])
    return ", ".join(str(a) if a == b else f"{a}-{b}" for a, b in runs)


def labelled_diagnostics(store: Store, planned: dict[str, Any]) -> pd.DataFrame:
    """The stored diagnostics of the planned jobs with their task, algorithm and seed."""
    table = store.diagnostics()
    table = table[table["job_id"].isin(planned)]
    for key in ("task", "algorithm", "seed"):
        table[key] = table["job_id"].map({job_id: job[key] for job_id, job in planned.items()})
    return table


def write_tensorboard(results: Path, out: Path) -> int:
    """TensorBoard event files under `out`, one run per job (named by its label): what the algorithm logged while
    training, and its evaluations' median scaled return; returns how many runs were written."""
    from torch.utils.tensorboard import SummaryWriter

    store = Store(results)
    planned, rows, diagnostics = store.planned(), store.rows(), store.diagnostics()
    written = 0
    for job_id, job in planned.items():
        own, logged = rows[rows["job_id"] == job_id], diagnostics[diagnostics["job_id"] == job_id]
        if own.empty and logged.empty:
            continue
        with SummaryWriter(str(out / slug_path(job["label"]))) as writer:
            for entry in logged.itertuples():
                writer.add_scalar(entry.name, entry.value, entry.step)
            for step, values in own.groupby("step")["scaled_return"]:
                writer.add_scalar("evaluation/scaled_return (median)", float(values.median()), int(step))
        written += 1
    return written


def slug_path(label: str) -> str:
    return re.sub(r"[^A-Za-z0-9.=\[\],-]+", "_", label).strip("_")


def task_settings(rows: pd.DataFrame, records: pd.DataFrame, planned: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Per task: domain, the task's own trajectories and subsample, and its other settings together ("rest"), read
    from a job of the task that saw what the task gives (not an algorithm's override)."""
    settings: dict[str, dict[str, Any]] = {}
    own = rows[~rows["sees_more"]] if "sees_more" in rows else rows
    specs = dict(zip(records["job_id"], records["spec"], strict=True)) if not records.empty else {}
    for (task, job_id), group in own.groupby(["task", "job_id"]):
        if task in settings or job_id not in specs:
            continue
        spec = json.loads(specs[job_id])
        demos = spec["demonstrations"]
        rest = (spec["budget"], spec.get("episode_end"), demos.get("keep"), demos.get("selection"))
        first = group.iloc[0]
        settings[str(task)] = {
            "domain": first["domain"], "trajectories": demos["trajectories"], "subsample": demos["subsample"],
            "rest": rest,
        }  # fmt: skip
    return settings


def sweep_areas(final: pd.DataFrame, sweeps: list[dict[str, Any]]) -> pd.DataFrame:
    """Algorithm x sweep: the area under the algorithm's final IQM over the sweep (log scale for the subsample),
    i.e. its mean score over the sweep, where it ran at every one of the sweep's values."""
    records = []
    for sweep in sweeps:
        values = np.array([value for value, _ in sweep["tasks"]], dtype=np.float64)
        names = [task for _, task in sweep["tasks"]]
        table = final[final["task"].isin(names)].pivot(index="algorithm", columns="task", values="iqm")
        for algorithm, row in table.iterrows():
            if row[names].notna().all():
                area = statistics.area_under(values, row[names].to_numpy(), log=sweep["axis"] == "subsample")
                fixed = f"n{sweep['fixed']}" if sweep["axis"] == "subsample" else f"k{sweep['fixed']}"
                records.append(
                    {"sweep": f"{sweep['domain']}, {sweep['axis']} ({fixed})", "algorithm": algorithm, "area": area}
                )
    table = pd.DataFrame(records, columns=["sweep", "algorithm", "area"])
    return table.pivot(index="algorithm", columns="sweep", values="area") if records else pd.DataFrame()


def seed_curves(rows: pd.DataFrame) -> pd.DataFrame:
    """Per task, algorithm, seed and evaluation step: the mean scaled return of that evaluation's episodes."""
    grouped = rows.groupby(["task", "algorithm", "seed", "step"])["scaled_return"].mean()
    return grouped.rename("score").reset_index()


def sweep_matrices(final: pd.DataFrame, sweeps: list[dict[str, Any]]) -> list[tuple[str, pd.DataFrame]]:
    """Per subsample sweep: its name and the algorithm x rate table of final IQMs (the mean under MIN_RUNS_IQM
    runs, as the final table's; NaN where a method did not run), learning methods first, best first by their mean
    over the rates."""
    found = []
    for sweep in (s for s in sweeps if s["axis"] == "subsample"):
        names = {task: value for value, task in sweep["tasks"]}
        rows = final[final["task"].isin(names)]
        table = rows.assign(rate=rows["task"].map(names)).pivot(index="shown", columns="rate", values="iqm")
        references = [name for name in table.index if is_reference(name)]
        learners = table.drop(index=references).mean(axis=1).sort_values(ascending=False).index
        found.append((f"{sweep['domain']}, n{sweep['fixed']}", table.reindex([*learners, *sorted(references)])))
    return found


def rendered_at() -> str:
    """The commit of this checkout, marked where its tracked files other than reports/ (results and rendered
    reports are data, not the code that renders them) differ from it."""
    state = git_state()
    if state["commit"] is None:
        return "an unknown commit (not a git checkout)"
    return f"{str(state['commit'])[:12]}{' with uncommitted changes' if state['dirty'] else ''}"


def sweep_limits(final: pd.DataFrame, sweeps: list[dict[str, Any]]) -> pd.DataFrame:
    """Algorithm x subsample sweep: the sparsest subsampling rate up to which the algorithm still learns, i.e. its
    final IQM is at least claims.COLLAPSED (the claims' "can no longer learn" rule) at that rate and every denser one:
    "all" where it never falls below, "none" where it already does on every state; where it ran at every rate."""
    records = []
    for sweep in (sweep for sweep in sweeps if sweep["axis"] == "subsample"):
        names = [task for _, task in sweep["tasks"]]
        table = final[final["task"].isin(names)].pivot(index="algorithm", columns="task", values="iqm")
        for algorithm, row in table.iterrows():
            if row[names].notna().all():
                learns = row[names].to_numpy() >= claims.COLLAPSED
                fails = int(np.argmin(learns)) if not learns.all() else len(names)
                limit = "all" if fails == len(names) else "none" if fails == 0 else str(sweep["tasks"][fails - 1][0])
                name = f"{sweep['domain']}, n{sweep['fixed']}"
                records.append({"sweep": name, "algorithm": algorithm, "learns up to": limit})
    table = pd.DataFrame(records, columns=["sweep", "algorithm", "learns up to"])
    return table.pivot(index="algorithm", columns="sweep", values="learns up to") if records else pd.DataFrame()


def tuning_lines(records: pd.DataFrame) -> list[str]:
    """Per algorithm with done jobs: tuned by `bench tune` (the study's task, trials and steps a trial), or not; []
    when none was, which the report says in one line."""
    studies: dict[str, set[str]] = {}
    for record in records.to_dict("records") if not records.empty else []:
        if record["status"] == "done":
            study = json.loads(record["spec"]).get("tuned")
            studies.setdefault(record["algorithm"], set()).add(
                ""
                if study is None
                else f"tuned on {study['task']} of {study['suite']}: {study['trials']} trials ({study['pruned']} "
                f"pruned) of up to {len(study['seeds'])} seeds x {study['steps_per_job']:,} steps"
            )
    if not any(any(lines) for lines in studies.values()):
        return []
    return [
        f"{name}: {'; '.join(sorted(s for s in lines if s)) or 'not tuned'}" for name, lines in sorted(studies.items())
    ]


def versus_references(scores: pd.DataFrame, own_rows: pd.DataFrame, reps: int, seed: int) -> pd.DataFrame:
    """Per task, each method of the results folder's own against each reference placed beside it (`--with`).

    Args:
        scores: statistics.run_scores of every row, the references' included.
        own_rows: the results folder's own rows (which (task, algorithm) pairs are the user's).
        reps: bootstrap repetitions.
        seed: bootstrap seed.

    Returns:
        Columns task, yours, reference, runs (the fewer of the two), and statistics.against's p and diff with their
        intervals."""
    own = set(zip(own_rows["task"], own_rows["algorithm"], strict=True))
    records = []
    for task, group in scores.groupby("task"):
        runs = {name: g.sort_values("seed")["score"].to_numpy() for name, g in group.groupby("algorithm")}
        for yours in sorted(name for name in runs if (task, name) in own):
            for reference in sorted(name for name in runs if (task, name) not in own):
                pair = statistics.against(runs[yours], runs[reference], reps, seed)
                fewer = min(len(runs[yours]), len(runs[reference]))
                records.append({"task": task, "yours": yours, "reference": reference, "runs": fewer, **pair})
    return pd.DataFrame(records)


def pair_cell(point: float, lower: float, upper: float, runs: int) -> str:
    """A comparison's estimate with its CI, which fewer than MIN_RUNS_INTERVAL runs a side do not give.

    Args:
        point: the estimate.
        lower: its interval's lower end.
        upper: its upper end.
        runs: the fewer runs of the two sides.

    Returns:
        The table cell."""
    return interval(point, lower, upper) if runs >= statistics.MIN_RUNS_INTERVAL else f"{number(point)} (no CI)"


def scale_references(rows: pd.DataFrame) -> dict[str, tuple[float, float]]:
    """Per task, the (random, expert) returns its rows were scaled with (its dataset's, whoever's expert made it),
    read back from the rows themselves: scaled = (return - random) / (expert - random) through the task's lowest
    and highest return. A task whose rows all return the same is left out (nothing to read it from)."""
    found = {}
    for task, group in rows.groupby("task"):
        low, high = group.loc[group["return"].idxmin()], group.loc[group["return"].idxmax()]
        if high["scaled_return"] == low["scaled_return"]:
            continue
        margin = (high["return"] - low["return"]) / (high["scaled_return"] - low["scaled_return"])
        random = low["return"] - low["scaled_return"] * margin
        found[str(task)] = (float(random), float(random + margin))
    return found


def job_cost(rows: pd.DataFrame, records: pd.DataFrame) -> pd.DataFrame:
    """What the reported jobs took, as their job table recorded it: per task and algorithm, the jobs with rows, the
    median minutes per job and the CPU-hours in all (training and evaluation; each job runs on one worker with one
    torch thread, so its wall time is its CPU time). The job table times only a resumed job's last stretch; the
    seconds it spent before are the wall time its rows recorded at the checkpoint it resumed from."""
    columns = ["task", "algorithm", "jobs", "minutes per job", "CPU-hours"]
    if records.empty:
        return pd.DataFrame(columns=columns)
    jobs = records.assign(task=records["job_id"].map(rows.groupby("job_id")["task"].first()))  # NaN: no rows, failed
    resumed_from = rows["job_id"].map(jobs.set_index("job_id")["resumed_from"])
    before = rows[rows["step"] <= resumed_from].groupby("job_id")["wall_time"].max()
    seconds = jobs["train_seconds"] + jobs["eval_seconds"] + jobs["job_id"].map(before).fillna(0.0)
    seconds = seconds.groupby([jobs["task"], jobs["algorithm"]])
    table = pd.DataFrame(
        {"jobs": seconds.size(), "minutes per job": seconds.median() / 60, "CPU-hours": seconds.sum() / 3600}
    )
    table = table.reset_index()[columns]
    in_order = sorted(range(len(table)), key=lambda i: statistics.task_order(table.at[i, "task"]))  # stable
    return table.iloc[in_order].reset_index(drop=True)


def provenance(
    records: pd.DataFrame, equivalent: list[tuple[str, int]] | None = None, made_by: Counter[str] | None = None
) -> dict[str, Any]:
    """What produced the results: commits, package versions, machines (CPU models) and dataset digests (each with
    its job count), the spec hash (the job id) of every job, `equivalent` (algorithms whose jobs were made by code
    recorded as equivalent to this checkout's, with their job counts) and, where the rows come from several commits,
    why they stand together or not (`mixed`, from `made_by`: the done jobs' store.code_status counts)."""
    if records.empty:
        empty = ("commits", "versions", "machines", "datasets", "jobs", "code_differs", "equivalent")
        return {key: [] for key in empty} | {"mixed": ""}
    specs = records["spec"].map(json.loads)
    # rows of several commits stand together only where each algorithm's code fingerprint is the same
    code_differs = sorted(a for a, n in records.groupby("algorithm")["code"].nunique().items() if n > 1)
    commits = (records["commit"].fillna("unknown") + records["dirty"].map({True: " (dirty)", False: ""})).value_counts()
    datasets = pd.Series([f"{s['domain']}: {s['dataset_sha256']}" for s in specs]).value_counts()
    return {
        "commits": sorted(commits.items()),
        "versions": sorted(records["versions"].map(readable_versions).value_counts().items()),
        "machines": sorted(
            records.get("machine", pd.Series(index=records.index)).fillna("not recorded").value_counts().items()
        ),
        "datasets": sorted(datasets.items()),
        "jobs": sorted(zip(records["label"], records["job_id"], records["status"], strict=True)),
        "code_differs": code_differs,
        "equivalent": sorted(equivalent or []),
        "mixed": mixed_commits(len(commits), code_differs, made_by or Counter()),
    }


def mixed_commits(commits: int, code_differs: list[str], made_by: Counter[str]) -> str:
    """Why rows of several commits may stand in one report: every job was made by this checkout's code or by code
    recorded as equivalent to it (reruns of some of its jobs by this code matched bit for bit), so none is owed a
    rerun; or what stops them. An algorithm whose code differs between the commits stands with the rest when each
    of its fingerprints is this checkout's or recorded as equivalent to it (no job is stale)."""
    if commits < 2:
        return ""
    if code_differs and (made_by["stale"] or not made_by):
        return "code differs between those commits for: " + ", ".join(code_differs)
    made = [f"{plural(made_by['current'], 'job')} by this checkout's code"] if made_by["current"] else []
    if made_by["equivalent"]:
        made.append(
            f"{plural(made_by['equivalent'], 'job')} by code recorded as equivalent to it (reruns of some of them by"
            " this code matched bit for bit: benchmark/results/equivalent_code.json)"
        )
    if made_by["stale"]:
        stale = plural(made_by["stale"], "job")
        return f"rows of {commits} commits: {', '.join(made)}, and {stale} by other code (stale: rerun them)"
    return f"rows of {commits} commits stand together: {', '.join(made)}, so none needs a rerun"


def readable_versions(versions: str) -> str:
    return ", ".join(f"{name} {version}" for name, version in json.loads(versions).items())


# ----------------------------------------------------------------------------------------------------------- render


def number(value: Any, digits: int = 2) -> str:
    return "-" if value is None or (isinstance(value, float) and np.isnan(value)) else f"{value:.{digits}f}"


def interval(point: float, lower: float, upper: float) -> str:
    return f"{number(point)} [{number(lower)}, {number(upper)}]"


def iqm_cell(point: float, lower: float, upper: float, runs: int) -> str:
    """An IQM with its CI, or what the runs allow.

    Args:
        point: the IQM (the mean below MIN_RUNS_IQM runs: a 25% trimmed mean of so few trims nothing).
        lower: the interval's lower end.
        upper: its upper end (neither shown below MIN_RUNS_INTERVAL runs: a bootstrap over so few is about
            [min, max]).
        runs: the runs (seeds) it rests on.

    Returns:
        The table cell."""
    if runs < statistics.MIN_RUNS_IQM:
        return f"{number(point)} (mean of {runs})"
    if runs < statistics.MIN_RUNS_INTERVAL:
        return f"{number(point)} (no CI: {runs} runs)"
    return interval(point, lower, upper)


def steps(value: Any) -> str:
    return "never" if pd.isna(value) else f"{int(value):,}"


def markdown_cell(text: Any) -> str:
    """Text safe in a GitHub markdown table: no HTML, no column breaks."""
    return html.escape(str(text), quote=False).replace("|", "\\|")


def render(report: Report, out: Path) -> list[Path]:
    """Write report.md, report.html, figures/ and rows.parquet (the data, e.g. a baseline for `bench compare`)
    under `out`; returns the report files."""
    import jinja2

    out.mkdir(parents=True, exist_ok=True)
    report.rows.sort_values(["task", "algorithm", "seed", "step", "episode"]).to_parquet(
        out / "rows.parquet", index=False
    )
    report.figures = figures.draw(report, out / "figures")
    drawn = {figure.stem for figure in report.figures}
    for old in (out / "figures").glob("*.*"):  # an earlier render's figures that this one no longer draws
        if old.suffix in (".png", ".svg") and old.stem not in drawn:
            old.unlink()
    templates = resources.files("benchmark.reporting") / "templates"
    context = {
        "r": report,
        "paper_source": paper.results()["source"],
        # why a cell reads "?", said only where one does
        "references_unknown": paper.results()["references_unknown"]
        if (report.final["ours on paper scale"] == "?").any()
        else None,
        "threshold": statistics.THRESHOLD,
        "aggregate_names": statistics.AGGREGATES,
        "number": number,
        "interval": interval,
        "iqm_cell": iqm_cell,
        "pair_cell": pair_cell,
        "min_runs_interval": statistics.MIN_RUNS_INTERVAL,
        "steps": steps,
        "fewest_runs": claims.FEWEST_RUNS,
        "collapsed": claims.COLLAPSED,
        "min_runs_iqm": statistics.MIN_RUNS_IQM,
        "key_figures": key_figures(report),
        "shade": shade,
        "color": lambda algorithm: style(algorithm).color,
    }
    written = []
    for name, autoescape in (("report.md", False), ("report.html", True)):
        env = jinja2.Environment(
            autoescape=autoescape, undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True
        )
        env.filters |= {
            "cell": markdown_cell,
            "jobs": lambda count: plural(count, "job"),
            "png_data": lambda stem: png_data(out, stem),
            "intervals": unbroken_intervals,
        }
        text = env.from_string(templates.joinpath(f"{name}.j2").read_text()).render(context)
        (out / name).write_text(with_contents(text, html=autoescape))
        written.append(out / name)
    return written


def key_figures(report: Report) -> list[str]:
    """The figures a report opens with, the one that answers its question: the sweeps' small multiples where its
    tasks sweep the demonstrations, else ours against the paper where rows follow it, else every task's final
    scores."""
    stems = [figure.stem for figure in report.figures]
    for prefix in ("sweep-", "paper-vs-authors"):
        if chosen := [stem for stem in stems if stem.startswith(prefix)]:
            return chosen
    return [stem for stem in stems if stem == "final-scores"]


def shade(value: float) -> str:
    """A matrix cell's CSS background: white at 0 (or below), the palette's blue at 1 (or above)."""
    if value != value:  # NaN: no IQM
        return ""
    alpha = min(max(float(value), 0.0), 1.0) * 0.55
    return f"background: rgba(0, 114, 178, {alpha:.2f})"


def anchor(title: str) -> str:
    """GitHub's anchor of a markdown heading: lower case, punctuation dropped, spaces as hyphens."""
    return re.sub(r"[^\w\- ]", "", title.lower()).replace(" ", "-")


def with_contents(text: str, html: bool) -> str:
    """The report with a table of contents in place of its <!--contents--> mark: a link to every section (an id on
    each HTML heading) and, in HTML, to every figure."""
    if html:
        sections = re.findall(r"<h2>([^<]+)</h2>", text)
        text = re.sub(
            r"<h2>([^<]+)</h2>", lambda m: f'<h2 id="{anchor(html_text(m.group(1)))}">{m.group(1)}</h2>', text
        )
        figures_shown = re.findall(r'<figure id="(fig-[^"]+)">.*?<figcaption>([^<(]+)', text)
        items = [f'<li><a href="#{anchor(html_text(title))}">{title}</a></li>' for title in sections]
        items += [f'<li><a href="#{stem}">figure: {stem.removeprefix("fig-")}</a></li>' for stem, _ in figures_shown]
        block = '<nav class="toc"><strong>Contents</strong>\n<ul>\n' + "\n".join(items) + "\n</ul></nav>"
    else:
        sections = re.findall(r"^## (.+)$", text, flags=re.MULTILINE)
        block = "Contents: " + " · ".join(f"[{title}](#{anchor(title)})" for title in sections)
    return text.replace("<!--contents-->", block, 1)


def unbroken_intervals(text: str) -> str:
    """Spaces inside [lo, hi] made non-breaking, so that a wrapped line never splits an interval."""
    return re.sub(r"\[[^\]]*\]", lambda match: match.group(0).replace(" ", "\u00a0"), str(text))


def html_text(escaped: str) -> str:
    return html.unescape(escaped)


def png_data(out: Path, stem: str) -> str:
    """A data: URI of the figure's PNG, so that the HTML file needs nothing beside it."""
    return "data:image/png;base64," + base64.b64encode((out / "figures" / f"{stem}.png").read_bytes()).decode()

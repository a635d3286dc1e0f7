"""The `bench` command line."""

from __future__ import annotations

import argparse
import json
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import gymnasium as gym
import pandas as pd
from rich import box
from rich.console import Console
from rich.table import Table
from rich.text import Text

from benchmark.data import datasets
from benchmark.data.domains import PAPER_DOMAINS, DomainError, make_gym
from benchmark.execution import tuning
from benchmark.execution.executors import ExecutorError, executor_names, get_executor
from benchmark.execution.tuning import TuningError
from benchmark.plugin import registry
from benchmark.reporting.contents import ReportError
from benchmark.reporting.statistics import final_scores
from benchmark.reporting.summary import plural
from benchmark.results.store import ResultsUnusable
from benchmark.suites import cost, spec

DATASETS_HELP = "datasets folder (default: $BENCH_DATASETS, else the datasets/ of this checkout)"
console = Console(soft_wrap=True)  # long paths and keys stay on one line, so they can be copied and grepped
USER_ERRORS = (
    spec.SuiteError,
    datasets.DatasetError,
    DomainError,
    registry.RegistryError,
    FileNotFoundError,
    ReportError,
    ExecutorError,
    TuningError,
)
# Exit statuses, one meaning each (docs/cli.md lists them).
EXIT_FAILED = 1  # a job failed (bench run); jobs failed, missing or stale (bench status); a regression (compare)
EXIT_REFUSED = 2  # the input was refused: a suite, a flag, an unknown algorithm, a missing file
EXIT_RESULTS_UNUSABLE = 3  # the results folder cannot be written, or another run holds it


def _parser() -> argparse.ArgumentParser:
    raw = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(
        prog="bench",
        description="cbirl-bench: learning from observed expert states, benchmarked.",
        epilog="examples:\n  bench run smoke\n  bench validate my-suite.yaml\n  bench list algorithms\n"
        "  bench status results/smoke\n  bench report results/smoke\n"
        "  bench compare reports/smoke/rows.parquet results/smoke\n  bench datasets verify",
        formatter_class=raw,
    )
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser(
        "run",
        help="run every job of a suite that is not done yet",
        formatter_class=raw,
        epilog="examples:\n  bench run smoke\n  bench run my-suite.yaml --results out/ --workers 2\n"
        "  bench run smoke --executor serial    # in-process, for debugging\n"
        "  bench run paper --executor ray --address auto    # on a running Ray cluster",
    )
    run.add_argument("suite", help="a suite file, or the name of a built-in suite (bench list suites)")
    run.add_argument("--results", type=Path, help="results folder (default: results/<suite name>/)")
    run.add_argument(
        "--executor", default="process", help=f"{', '.join(executor_names())}, or a plugin's (default process)"
    )
    run.add_argument("--address", help="Ray cluster address for --executor ray (default: start a local Ray)")
    run.add_argument(
        "--workers", type=at_least(1), default=2, help="worker processes of the process executor (default 2)"
    )
    run.add_argument("--report", type=Path, help="report folder (default: <results>/_report/)")
    run.add_argument("--no-report", action="store_true", help="do not render a report at the end")
    run.add_argument("--keep-checkpoints", action="store_true", help="keep finished jobs' checkpoints")
    run.add_argument("--yes", action="store_true", help=f"run more than {CONFIRM_ABOVE} jobs without asking")
    run.add_argument("--domain", type=_names, help="run only these domains' jobs (comma-separated)")
    run.add_argument("--algorithm", type=_names, help="run only these algorithms' jobs (entry labels, comma-separated)")
    run.add_argument("--seeds", type=_seeds, help="run only these seeds (comma-separated, e.g. 0,1)")
    run.add_argument(
        "--reuse-stale",
        action="store_true",
        help="keep results made by other code than this checkout's instead of rerunning them (the report marks them)",
    )

    report = sub.add_parser(
        "report",
        help="render the markdown and HTML report of a results folder",
        formatter_class=raw,
        epilog="examples:\n  bench report results/smoke\n  bench report results/smoke --out reports/smoke --reps 10000",
    )
    report.add_argument("results", type=Path)
    report.add_argument("--out", type=Path, help="report folder (default: <results>/_report/)")
    report.add_argument(
        "--with",
        dest="references",
        type=Path,
        action="append",
        default=[],
        help="shipped results (e.g. reports/paper) to place beside these, task by task, where the protocol is the same",
    )
    report.add_argument("--diagnostics", action="store_true", help="draw what each algorithm logged while training")
    report.add_argument("--tensorboard", type=Path, help="also write TensorBoard event files here, a run per job")
    _bootstrap_arguments(report)

    compare = sub.add_parser(
        "compare",
        help="regression gate: exit 1 when the candidate is worse than the baseline",
        formatter_class=raw,
        epilog="examples:\n  bench compare reports/smoke/rows.parquet results/smoke\n"
        "  bench compare results/smoke-main results/smoke --threshold 0.2\n"
        "  bench compare reports/cbirl-paper-fast reports/tuned --tuned",
    )
    compare.add_argument("baseline", type=Path, help="a results folder or a report's rows.parquet")
    compare.add_argument("candidate", type=Path, help="a results folder or a report's rows.parquet")
    compare.add_argument(
        "--threshold",
        type=non_negative_float,
        default=0.1,
        help="fail when an IQM falls by more than this (scaled return) with its whole 95%% CI below 0 (default 0.1)",
    )
    compare.add_argument(
        "--tuned",
        action="store_true",
        help="the candidate runs tuned configurations of the baseline's methods: pair runs whatever their "
        "parameters, over the tasks and methods the candidate ran",
    )
    _bootstrap_arguments(compare)

    validate = sub.add_parser(
        "validate",
        help="check a suite without running it",
        formatter_class=raw,
        epilog="example:\n  bench validate benchmark/suites/smoke.yaml",
    )
    validate.add_argument("suite")
    validate.add_argument("--show", action="store_true", help="print every job's resolved parameters, as a table")

    check = sub.add_parser(
        "check",
        help="check that an algorithm keeps the protocol (run it through the harness)",
        formatter_class=raw,
        epilog="examples:\n  bench check cbirl\n  bench check mine --domain acrobot --params '{learner: PPO}'\n"
        "properties: reward hidden, demonstrations, budget, determinism (two runs), checkpoint round trip",
    )
    check.add_argument("algorithm", help="a registered algorithm (bench list algorithms)")
    check.add_argument("--domain", default="mountain-car", help="a domain with a dataset (default mountain-car)")
    check.add_argument("--budget", type=at_least(1), default=2000, help="env steps of each run (default 2000)")
    check.add_argument("--params", default="{}", help="the algorithm's parameters, as a YAML mapping")
    check.add_argument("--horizon", type=at_least(1), help="for a gymnasium id that is not a built-in domain")
    check.add_argument("--datasets", type=Path, help=DATASETS_HELP)

    listing = sub.add_parser(
        "list",
        help="show domains, algorithms and built-in suites",
        formatter_class=raw,
        epilog="examples:\n  bench list\n  bench list algorithms",
    )
    listing.add_argument("what", nargs="?", choices=("domains", "algorithms", "suites"))

    tune = sub.add_parser(
        "tune",
        help="tune an algorithm entry's hyperparameters on one domain (Optuna; resumable)",
        formatter_class=raw,
        epilog="example:\n  bench tune cbirl-paper-fast --algorithm gaifo --domain acrobot --trials 10 --seeds 2\n"
        "the study and its best.json go to <results>/_tune/<algorithm>-<domain>/; rerun the same command to resume",
    )
    tune.add_argument("suite", help="a suite file, or the name of a built-in suite")
    tune.add_argument("--algorithm", required=True, help="the suite's algorithm entry to tune")
    tune.add_argument("--domain", required=True, help="tuned on the suite's first task of this domain")
    tune.add_argument("--trials", type=int, default=tuning.TRIALS, help=f"trials (default {tuning.TRIALS})")
    tune.add_argument("--seeds", type=int, default=tuning.SEEDS, help=f"tuning seeds a trial (default {tuning.SEEDS})")
    tune.add_argument("--results", type=Path, help="results folder (default: results/<suite name>/)")

    status = sub.add_parser(
        "status",
        help="done / failed / missing jobs of a results folder",
        formatter_class=raw,
        epilog="examples:\n  bench status results/smoke\n  bench status results/smoke --traceback",
    )
    status.add_argument("results", type=Path)
    status.add_argument("--traceback", action="store_true", help="print each failed job's traceback too")

    reproduce = sub.add_parser(
        "reproduce",
        help="rerun stored jobs with this checkout's code and compare their results bit for bit",
        formatter_class=raw,
        epilog="examples:\n  bench reproduce reports/paper/results --into results/reproduce\n"
        "  bench reproduce reports/paper/results --into results/reproduce --job e387896863ee4256 --accept\n"
        "  bench reproduce reports/paper/results --into results/reproduce --baseline ../old/results/reproduce --accept",
    )
    reproduce.add_argument("results", type=Path, help="the stored results")
    reproduce.add_argument("--into", type=Path, required=True, help="results folder for the reruns (resumed there)")
    reproduce.add_argument(
        "--job", action="append", default=[], help="a stored job's id (repeat it; default: each algorithm's fastest)"
    )
    reproduce.add_argument(
        "--baseline",
        type=Path,
        help="reruns of the same jobs on this machine by the stored code or code recorded as equivalent to it (`bench "
        "reproduce --into` in a checkout of its commit): compare with those, not with the stored rows, which another "
        "CPU model rounds differently",
    )
    reproduce.add_argument(
        "--accept",
        action="store_true",
        help="record each algorithm whose reruns all matched: the code they were compared with (the stored job's or "
        "the baseline's) counts as this checkout's (benchmark/results/equivalent_code.json)",
    )

    data = sub.add_parser(
        "datasets",
        help="build, list and verify expert datasets",
        formatter_class=raw,
        epilog="examples:\n  bench datasets list\n  bench datasets verify\n"
        "  bench datasets build acrobot\n  bench datasets build CartPole-v1 --horizon 200\n"
        "  bench datasets build acrobot --policy-file acrobot.zip --into authors\n"
        "  bench datasets export mountain-car --out minari/",
    )
    data.add_argument("--root", type=Path, help=DATASETS_HELP)
    data_sub = data.add_subparsers(dest="action", required=True)
    build = data_sub.add_parser("build", help="make the expert, record trajectories and references")
    build.add_argument("domain")
    build.add_argument("--horizon", type=at_least(1), help="for a gymnasium id that is not a built-in domain")
    build.add_argument("--steps", type=at_least(1), help="training steps of a trained (PPO) expert")
    build.add_argument("--verbose", action="store_true", help="print the expert's training progress")
    build.add_argument(
        "--policy-file",
        type=Path,
        help="an SB3 model file (.zip) whose policy is the expert, read from its policy.pth with weights_only; "
        "nothing is trained",
    )
    build.add_argument("--into", help="a subfolder of the datasets folder (authors: the CB-IRL paper's experts)")
    build.add_argument("--min-return", type=float, help="draw a trajectory again on the next seed below this return")
    data_sub.add_parser("list", help="datasets with their reference returns")
    export = data_sub.add_parser("export", help="write a dataset as a local Minari dataset")
    export.add_argument("domain")
    export.add_argument("--out", type=Path, default=Path("minari"), help="Minari datasets folder (default minari/)")
    verify = data_sub.add_parser("verify", help="check every file against its manifest's sha256")
    verify.add_argument("domains", nargs="*")
    return parser


def at_least(lowest: int) -> Callable[[str], int]:
    """An argparse type: a whole number no smaller than `lowest` (pebble's pool of 0 workers would wait forever)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if value < lowest:
            raise argparse.ArgumentTypeError(f"{value} is below the smallest allowed, {lowest}")
        return value

    return parse


def non_negative_float(text: str) -> float:
    """An argparse type: a number of 0 or more."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not value >= 0:  # NaN too
        raise argparse.ArgumentTypeError(f"{text} is below 0")
    return value


def _names(text: str) -> list[str]:
    return [name.strip() for name in text.split(",") if name.strip()]


def _seeds(text: str) -> list[int]:
    try:
        return [int(seed) for seed in _names(text)]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: seeds are whole numbers, e.g. 0,1,2") from None


def _bootstrap_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--reps", type=at_least(1), default=2000, help="bootstrap repetitions (default 2000)")
    parser.add_argument("--seed", type=at_least(0), default=0, help="bootstrap seed (default 0)")


class Terminated(KeyboardInterrupt):
    """SIGTERM, as `kill PID` or a cluster scheduler sends it, raised in the main thread so that a run stops as on
    Ctrl-C: workers stopped, finished jobs kept. (A run started with `&` from a script ignores SIGINT, and Python's
    default for SIGTERM would end the driver at once, leaving its workers to notice on their own.)"""


def _raise_terminated(signum: int, frame: object) -> None:
    raise Terminated


@contextmanager
def sigterm_stops_like_ctrl_c() -> Iterator[None]:
    if threading.current_thread() is not threading.main_thread():  # only the main thread may set handlers
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        with sigterm_stops_like_ctrl_c():
            return COMMANDS[args.command](args)
    except ResultsUnusable as error:
        Console(stderr=True, soft_wrap=True).print("[red]error:[/]", Text(str(error)))
        return EXIT_RESULTS_UNUSABLE
    except USER_ERRORS as error:
        Console(stderr=True, soft_wrap=True).print("[red]error:[/]", Text(str(error)))
        return EXIT_REFUSED
    except KeyboardInterrupt as stop:
        how = "terminated" if isinstance(stop, Terminated) else "interrupted"
        Console(stderr=True, soft_wrap=True).print(f"[yellow]{how}[/]: finished jobs are stored; rerun to do the rest")
        return 128 + signal.SIGTERM if how == "terminated" else 130


def cmd_run(args: argparse.Namespace) -> int:
    from benchmark.execution.scheduler import run_suite
    from benchmark.results.store import Store

    get_executor(args.executor)  # an unknown executor is refused before anything is written
    suite = spec.load_suite(args.suite)
    print_warnings(suite)
    results = args.results or Path("results") / suite.name
    selection = args.domain or args.algorithm or args.seeds
    only = suite.select(args.domain, args.algorithm, args.seeds) if selection else None
    if not confirmed(only if only is not None else list(suite.jobs), results, args.yes, args.reuse_stale):
        return 1
    summary = run_suite(
        suite,
        results,
        args.executor,
        args.workers,
        console=console,
        address=args.address,
        keep_checkpoints=args.keep_checkpoints,
        reuse_stale=args.reuse_stale,
        only=only,
    )
    rows = Store(results).rows()
    console.print(score_table(rows, f"{suite.name}: final scaled return (0 = random, 1 = expert)"))
    console.print(
        f"{summary.done} done, {summary.skipped} already done, {summary.failed} failed; "
        f"rows: pandas.read_parquet({str(results)!r})"
    )
    if summary.failed:
        console.print(f"[red]{summary.failed} jobs failed[/]: `bench status {results}` shows why; rerun to retry them")
    if not args.no_report and not rows.empty:
        _render_report(results, args.report, reps=2000, seed=0)
    return EXIT_FAILED if summary.failed else 0


CONFIRM_ABOVE = 200  # jobs to run, above which bench run asks first


def confirmed(jobs: list[spec.Job], results: Path, yes: bool, reuse_stale: bool = False) -> bool:
    """True when fewer than CONFIRM_ABOVE jobs are left to run (stale ones count, unless reused), --yes was given,
    or the user says so at a prompt; without a terminal to ask at, a large grid is refused with a message.

    Args:
        jobs: the jobs the run would do, done or not.
        results: the results folder.
        yes: --yes.
        reuse_stale: --reuse-stale: stale jobs are kept, not rerun.

    Returns:
        Whether to run."""
    from benchmark.results.store import Store

    store = Store(results)
    done = store.done_ids() if results.is_dir() else set()
    stale = set() if reuse_stale or not done else store.stale_ids()
    todo = [job for job in jobs if job.id not in done - stale]
    if len(todo) <= CONFIRM_ABOVE or yes:
        return True
    reruns = sum(job.id in stale for job in todo)
    what = f"{len(todo)} jobs to run" + (f" ({reruns} stale ones rerun; --reuse-stale keeps them)" if reruns else "")
    what += f"; {cost.summary(todo)}"
    if not sys.stdin.isatty():
        Console(stderr=True, soft_wrap=True).print(f"[yellow]{what}[/]: rerun with --yes to run them")
        return False
    return console.input(f"{what}. Run them? [y/N] ").strip().lower() in ("y", "yes")


def _render_report(
    results: Path,
    out: Path | None,
    reps: int,
    seed: int,
    references: list[Path] | None = None,
    diagnostics: bool = False,
) -> None:
    from benchmark.reporting import report

    out = out or results / "_report"
    built = report.build(results, reps, seed, references=references or [], diagnostics=diagnostics)
    for line in built.references_refused:
        Console(stderr=True, soft_wrap=True).print("[yellow]refused:[/]", Text(line))
    for line in built.references_unequal:
        Console(stderr=True, soft_wrap=True).print("[yellow]unequal:[/]", Text(line))
    files = report.render(built, out)
    console.print("report: " + ", ".join(str(f) for f in files))


def warn_damaged(results: Path) -> list[Path]:
    """One line per store file that cannot be read (readers skip it, `bench run` sets it aside and redoes what it
    held); returns them."""
    from benchmark.results.store import Store

    damaged = Store(results).damaged() if results.is_dir() else []
    for path in damaged:
        console.print(f"[yellow]unreadable, skipped[/] {path}: `bench run` sets it aside and redoes what it held")
    return damaged


def cmd_report(args: argparse.Namespace) -> int:
    for path in args.references:
        if not path.exists():
            raise FileNotFoundError(f"{path}: no such results or report folder")
    warn_damaged(args.results)
    _render_report(args.results, args.out, args.reps, args.seed, args.references, args.diagnostics)
    if args.tensorboard:
        from benchmark.reporting import report

        runs = report.write_tensorboard(args.results, args.tensorboard)
        console.print(f"tensorboard: {runs} runs in {args.tensorboard} (tensorboard --logdir {args.tensorboard})")
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    from benchmark.reporting.compare import compare, load_rows

    for path in (args.baseline, args.candidate):
        if not path.exists():
            raise FileNotFoundError(f"{path}: no such results folder or rows file")
        warn_damaged(path)
    table = compare(
        load_rows(args.baseline), load_rows(args.candidate), args.threshold, args.reps, args.seed, args.tuned
    )
    columns = ("task", "algorithm", "IQM", "change [95% CI]", "P(up)", "verdict")
    title = f"{args.candidate} against {args.baseline}, runs paired by seed"
    shown = compact_table(title, columns, right=columns[2:5])
    for r in table.to_dict("records"):
        measured = r["verdict"] not in ("missing", "not comparable", "cannot tell")
        ran = measured or r["verdict"] == "cannot tell"
        cells = (
            r["task"],
            r["algorithm"],
            f"{r['baseline']:.2f} -> {r['candidate']:.2f}" if ran else f"{r['baseline']:.2f} -> -",
            f"{r['change']:+.2f} [{r['change lo']:+.2f}, {r['change hi']:+.2f}]" if measured else "-",
            f"{r['P(candidate > baseline)']:.2f}" if measured else "-",
        )
        verdict = r["verdict"] + (f" ({r['reason']})" if isinstance(r["reason"], str) else "")
        shown.add_row(*map(Text, cells), Text(verdict, style="green" if r["verdict"] == "ok" else "red"))
    console.print(shown)
    bad = int((table["verdict"] != "ok").sum())
    verdict = (
        f"[red]{bad} of {len(table)} worse than the baseline, missing, not comparable or too few seeds to tell[/]"
        if bad
        else "[green]no regression[/]"
    )
    console.print(f"{verdict} (threshold {args.threshold} scaled return, 95% CI below 0)")
    return 1 if bad else 0


def print_warnings(suite: spec.Suite) -> None:
    for warning in suite.warnings:
        Console(stderr=True, soft_wrap=True).print("[yellow]warning:[/]", Text(str(warning)))


def cmd_validate(args: argparse.Namespace) -> int:
    suite = spec.load_suite(args.suite)
    print_warnings(suite)
    if args.show:
        show_jobs(suite)
    tasks, written = len({job.task for job in suite.jobs}), len(suite.spec.tasks)
    variants, entries = len({job.spec["algorithm"] for job in suite.jobs}), len(suite.spec.algorithms)
    tasks_text = plural(tasks, "task") + (f" ({written} written)" if written != tasks else "")
    entries_text = plural(entries, "entry", "entries") if entries != variants else "entries"
    console.print(
        f"{suite.source}: valid; {tasks_text}, {plural(variants, 'algorithm')} ({entries_text}: "
        f"{', '.join(suite.spec.algorithms)}), {plural(len(suite.jobs), 'job')}"
    )
    console.print(cost.summary(suite.jobs))
    return 0


def cmd_check(args: argparse.Namespace) -> int:
    import yaml

    from benchmark.execution import conformance

    params = yaml.safe_load(args.params)
    if not isinstance(params, dict):
        raise spec.SuiteError([spec.Problem("--params", None, "", "a YAML mapping, e.g. '{learner: PPO}'")])
    console.print(f"checking [bold]{args.algorithm}[/] on {args.domain}, {args.budget} env steps per run")
    results = conformance.check(args.algorithm, args.domain, args.budget, params, args.datasets, args.horizon)
    for result in results:
        style = {True: "green", False: "red", None: "yellow"}[result.passed]
        console.print(Text(str(result), style=style))
    return 1 if any(result.passed is False for result in results) else 0


def show_jobs(suite: spec.Suite) -> None:
    """One row per task and algorithm (its seeds together): the demonstrations and the resolved parameters."""
    columns = ("task", "algorithm", "seeds", "demos", "params")
    table = compact_table(f"{suite.name}: jobs and their resolved parameters", columns)
    rows: dict[tuple[str, str], list[spec.Job]] = {}
    for job in suite.jobs:
        rows.setdefault((job.task, job.spec["algorithm"]), []).append(job)
    for (task, algorithm), jobs in rows.items():
        demos = jobs[0].spec["demonstrations"]
        shown = f"n{demos['trajectories']} k{demos['subsample']} {demos['keep']} {demos['selection']}"
        seeds = ",".join(str(job.spec["seed"]) for job in jobs)
        params = json.dumps(jobs[0].spec["params"], sort_keys=True)
        table.add_row(*map(Text, (task, algorithm, seeds, shown, params)))
    wide_console().print(table)


def wide_console() -> Console:
    """The console for tables: a terminal's width, or no limit when stdout is a file or a pipe (nothing is cut)."""
    return console if console.is_terminal else Console(soft_wrap=True, width=100_000)


def cmd_list(args: argparse.Namespace) -> int:
    if args.what in (None, "domains"):
        columns = ("name", "env", "horizon", "observation", "action", "dataset")
        table = compact_table("domains (any other gymnasium id works with a horizon)", columns)
        have = set(datasets.available())
        for domain in PAPER_DOMAINS.values():
            env = domain.make()
            table.add_row(
                domain.name,
                domain.env_id,
                str(domain.horizon),
                _space(env.observation_space),
                _space(env.action_space),
                "yes" if domain.name in have else "no",
            )
        wide_console().print(table)
    if args.what in (None, "algorithms"):
        table = compact_table("algorithms", ("name", "from", "class", "privileged: uses", "summary"))
        for info in registry.describe():
            table.add_row(info.name, info.origin, info.target, ", ".join(info.capabilities) or "-", info.summary)
        wide_console().print(table)
    if args.what in (None, "suites"):
        table = compact_table(f"built-in suites ({spec.BUILTIN_SUITES})", ("name", "jobs"))
        for path in sorted(spec.BUILTIN_SUITES.glob("*.yaml")):
            try:
                jobs = str(len(spec.load_suite(path).jobs))
            except spec.SuiteError as error:
                jobs = f"invalid: {error.problems[0]}"
            table.add_row(path.stem, jobs)
        wide_console().print(table)
    return 0


def _space(space: object) -> str:
    shape = getattr(space, "shape", None)
    return f"Box{shape}" if type(space).__name__ == "Box" else str(space)


def cmd_tune(args: argparse.Namespace) -> int:
    suite = spec.load_suite(args.suite)
    if args.trials < 1 or args.seeds < 1:
        raise TuningError("--trials and --seeds must be at least 1")
    results = args.results or Path("results") / suite.name
    record = tuning.tune(suite, args.algorithm, args.domain, results, args.trials, args.seeds, progress=console.print)
    console.print(
        f"{record.suite} {record.algorithm} on {record.task}: {record.finished} trials finished, {record.pruned} "
        f"pruned, each up to {len(record.seeds)} seeds x {record.steps_per_job:,} steps (tuning seeds "
        f"{record.seeds}); best mean final scaled return {record.best_value:.3f} with {record.best_params}"
    )
    console.print(f"record: {results / '_tune' / f'{args.algorithm}-{args.domain}' / 'best.json'}")
    return 0


def cmd_status(args: argparse.Namespace) -> int:
    from benchmark.results.store import Store

    store = Store(args.results)
    damaged = warn_damaged(args.results)
    records = store.records()
    planned = store.planned()
    if records.empty and not planned:
        console.print(f"{args.results}: no results")
        return 0
    done, stale = store.done_ids(), store.stale_ids()
    failed = [r for r in records.to_dict("records") if r["status"] == "failed" and r["job_id"] not in done]
    settled = done | {record["job_id"] for record in failed}
    missing = [job["label"] for job_id, job in planned.items() if job_id not in settled]
    console.print(
        f"{args.results}: {len(planned) or len(records)} jobs: {len(done)} done ({len(stale)} of them stale), "
        f"{len(failed)} failed, {len(missing)} missing"
    )
    for record in failed:
        console.print("[red]failed[/]", Text(f"{record['label']} ({record['job_id']}): {record['error']}"))
        if args.traceback:
            console.print(Text(str(record.get("traceback") or "(no traceback stored)").rstrip()), soft_wrap=True)
    for job_id in sorted(stale, key=lambda job_id: planned[job_id]["label"]):
        console.print(f"[yellow]stale[/]   {planned[job_id]['label']}: made by other code than this checkout's")
    for label in missing:
        console.print(f"[yellow]missing[/] {label}")
    return EXIT_FAILED if len(failed) or missing or stale or damaged else 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    from benchmark.execution import reproduce
    from benchmark.results import equivalence
    from benchmark.results.store import Store

    if not (args.results / "_jobs").is_dir():
        raise FileNotFoundError(f"{args.results}: no stored jobs (no _jobs folder)")
    reference, scratch = Store(args.results), Store(args.into)
    job_ids = args.job or reproduce.cheapest_per_algorithm(reference)
    try:
        with scratch.lock():
            baseline = Store(args.baseline) if args.baseline else None
            results = reproduce.reproduce(reference, scratch, job_ids, baseline)
    except reproduce.ReproduceError as error:
        Console(stderr=True, soft_wrap=True).print("[red]error:[/]", Text(str(error)))
        return 2
    columns = ("job", "compared code", "this code", "rows", "diagnostics", "minutes")
    compared = f"the baseline's ({args.baseline})" if args.baseline else "the stored job's"
    caption = f"rows, diagnostics: the rerun's against {compared}; minutes: that job's and the rerun's"
    table = compact_table(f"{args.results}: reruns in {args.into}", columns, columns[1:3] + columns[-1:], caption)
    for r in results:
        same = ["[green]identical[/]" if ok else "[red]differ[/]" for ok in (r.rows, r.diagnostics)]
        table.add_row(Text(r.label), r.stored or "unknown", r.current, *same, f"{r.minutes[0]}, {r.minutes[1]}")
    console.print(table)
    if args.accept:
        records = reproduce.equivalences(reference, results)
        equivalence.add(records)
        for record in records:
            console.print(f"accepted: {record['algorithm']} {record['stored']} = {record['current']}")
        console.print(f"{len(records)} equivalences recorded in {equivalence.RECORD}")
    return 0 if all(r.identical for r in results) else 1


def cmd_datasets(args: argparse.Namespace) -> int:
    if args.action == "build":
        from benchmark.data.experts import build_dataset

        if args.domain not in PAPER_DOMAINS and args.domain in gym.registry:
            space = make_gym(args.domain).observation_space
            if not isinstance(space, gym.spaces.Box):  # before FixedHorizon's float32 wrapper would assert
                raise DomainError(f"{args.domain} observes {space}: cbirl-bench's domains need a Box observation space")

        root = args.root or datasets.default_root()
        if args.policy_file is not None and not args.policy_file.is_file():
            raise datasets.DatasetError(f"{args.policy_file}: no such file (--policy-file)")
        manifest = build_dataset(
            args.domain, root, args.steps, args.horizon, int(args.verbose), args.policy_file, args.into, args.min_return
        )
        refs = manifest["references"]
        out = root / (args.into or "") / args.domain
        console.print(f"{out}: expert {refs['expert']['mean']:.1f}, random {refs['random']['mean']:.1f}")
        return 0
    if args.action == "export":
        from benchmark.data import minari_io

        folder = minari_io.export(args.domain, args.out, args.root)
        console.print(
            f"{folder}: the Minari dataset {minari_io.dataset_id(args.domain)}; read it with "
            f"MINARI_DATASETS_PATH={args.out} and minari.load_dataset({minari_io.dataset_id(args.domain)!r})"
        )
        return 0
    domains = getattr(args, "domains", None) or [
        *datasets.available(args.root),
        *[f"authors/{name}" for name in datasets.available(args.root, "authors")],
    ]
    if args.action == "list":
        columns = ("domain", "trajectories", "horizon", "expert", "expert return", "random return")
        table = compact_table("expert datasets", columns, right=columns[1:3] + columns[4:])
        for name in domains:
            m = json.loads(((args.root or datasets.default_root()) / name / "manifest.json").read_text())
            expert = m["expert"]
            if expert["kind"] == "heuristic":
                how = expert["description"]
            elif "source" in expert:
                how = f"{expert['algorithm']} from {expert['source']['file']}"
            else:
                how = f"{expert['algorithm']} {expert['train_steps']} steps"
            table.add_row(
                name,
                str(m["trajectories"]["count"]),
                str(m["horizon"]),
                how,
                f"{m['references']['expert']['mean']:.1f}",
                f"{m['references']['random']['mean']:.1f}",
            )
        console.print(table)
        return 0
    bad = 0
    for name in domains:
        try:
            dataset = datasets.load(name, args.root)
            console.print(f"[green]ok[/]  {dataset.path}: {len(dataset.manifest['files'])} files match their sha256")
        except datasets.DatasetError as error:
            bad += 1
            console.print("[red]bad[/]", Text(str(error)))
    return 1 if bad else 0


COMMANDS = {
    "run": cmd_run,
    "validate": cmd_validate,
    "check": cmd_check,
    "list": cmd_list,
    "status": cmd_status,
    "report": cmd_report,
    "compare": cmd_compare,
    "datasets": cmd_datasets,
    "reproduce": cmd_reproduce,
    "tune": cmd_tune,
}


def compact_table(title: str, columns: tuple[str, ...], right: tuple[str, ...] = (), caption: str = "") -> Table:
    """A table that fits an 80-column terminal: light rules, one space between columns.

    Args:
        title: the table's title.
        columns: column names.
        right: the numeric columns: right-aligned, never wrapped (names wrap when they must).
        caption: a line under the table.

    Returns:
        The empty table."""
    table = Table(title=title, caption=caption, box=box.SIMPLE_HEAD, padding=(0, 1, 0, 0), pad_edge=False)
    for column in columns:
        numeric = column in right
        table.add_column(Text(column), justify="right" if numeric else "left", no_wrap=numeric)
    return table


def score_table(rows: pd.DataFrame, title: str) -> Table:
    """The final-score table printed after a run; privileged references are marked with *."""
    columns = ("task", "algorithm", "demos", "median [q25, q75]", "seeds", "return")
    caption = "* privileged: uses more than observed expert states; † sees more demonstration states than its task"
    table = compact_table(title, columns, right=columns[3:], caption=caption)
    for r in final_scores(rows).to_dict("records") if len(rows) else []:
        cells = (
            r["task"],
            r["algorithm"] + ("*" if r["privileged"] else "") + ("†" if r["sees_more"] else ""),
            f"n{r['trajectories']} k{r['subsample']}",
            f"{r['median']:.2f} [{r['q25']:.2f}, {r['q75']:.2f}]",
            str(r["seeds"]),
            f"{r['return']:.1f}",
        )
        table.add_row(*map(Text, cells))  # Text: brackets and algorithm names are not rich markup
    return table


if __name__ == "__main__":
    sys.exit(main())

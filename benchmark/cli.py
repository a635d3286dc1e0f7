"""The `bench` command line."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from rich.console import Console
from rich.text import Text

from benchmark import datasets, registry, spec
from benchmark.domains import PAPER_DOMAINS, DomainError
from benchmark.scheduler import compact_table

console = Console(soft_wrap=True)  # long paths and keys stay on one line, so they can be copied and grepped
USER_ERRORS = (spec.SuiteError, datasets.DatasetError, DomainError, registry.RegistryError)


def _parser() -> argparse.ArgumentParser:
    raw = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(
        prog="bench",
        description="cbirl-bench: learning from observed expert states, benchmarked.",
        epilog="examples:\n  bench run smoke\n  bench validate my-suite.yaml\n  bench list algorithms\n"
        "  bench status results/smoke\n  bench datasets verify",
        formatter_class=raw,
    )
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser(
        "run",
        help="run every job of a suite that is not done yet",
        formatter_class=raw,
        epilog="examples:\n  bench run smoke\n  bench run my-suite.yaml --results out/ --workers 2\n"
        "  bench run smoke --executor serial    # in-process, for debugging",
    )
    run.add_argument("suite", help="a suite file, or the name of a built-in suite (bench list suites)")
    run.add_argument("--results", type=Path, help="results folder (default: results/<suite name>/)")
    run.add_argument("--executor", choices=("serial", "process"), default="process")
    run.add_argument("--workers", type=int, default=2, help="worker processes of the process executor (default 2)")

    validate = sub.add_parser(
        "validate",
        help="check a suite without running it",
        formatter_class=raw,
        epilog="example:\n  bench validate benchmark/suites/smoke.yaml",
    )
    validate.add_argument("suite")

    listing = sub.add_parser(
        "list",
        help="show domains, algorithms and built-in suites",
        formatter_class=raw,
        epilog="examples:\n  bench list\n  bench list algorithms",
    )
    listing.add_argument("what", nargs="?", choices=("domains", "algorithms", "suites"))

    status = sub.add_parser(
        "status",
        help="done / failed / missing jobs of a results folder",
        formatter_class=raw,
        epilog="example:\n  bench status results/smoke",
    )
    status.add_argument("results", type=Path)

    data = sub.add_parser(
        "datasets",
        help="build, list and verify expert datasets",
        formatter_class=raw,
        epilog="examples:\n  bench datasets list\n  bench datasets verify\n"
        "  bench datasets build acrobot\n  bench datasets build CartPole-v1 --horizon 200",
    )
    data.add_argument("--root", type=Path, help="datasets folder (default: $BENCH_DATASETS or datasets/)")
    data_sub = data.add_subparsers(dest="action", required=True)
    build = data_sub.add_parser("build", help="make the expert, record trajectories and references")
    build.add_argument("domain")
    build.add_argument("--horizon", type=int, help="for a gymnasium id that is not a built-in domain")
    build.add_argument("--steps", type=int, help="training steps of a trained (PPO) expert")
    build.add_argument("--verbose", action="store_true", help="print the expert's training progress")
    data_sub.add_parser("list", help="datasets with their reference returns")
    verify = data_sub.add_parser("verify", help="check every file against its manifest's sha256")
    verify.add_argument("domains", nargs="*")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return COMMANDS[args.command](args)
    except USER_ERRORS as error:
        Console(stderr=True, soft_wrap=True).print("[red]error:[/]", Text(str(error)))
        return 2
    except KeyboardInterrupt:
        Console(stderr=True, soft_wrap=True).print(
            "[yellow]interrupted[/]: finished jobs are stored; rerun to do the rest"
        )
        return 130


def cmd_run(args: argparse.Namespace) -> int:
    from benchmark.scheduler import run_suite, score_table
    from benchmark.store import Store

    suite = spec.load_suite(args.suite)
    results = args.results or Path("results") / suite.name
    summary = run_suite(suite, results, args.executor, args.workers, console=console)
    rows = Store(results).rows()
    console.print(score_table(rows, f"{suite.name}: final scaled return (0 = random, 1 = expert)"))
    console.print(
        f"{summary.done} done, {summary.skipped} already done, {summary.failed} failed; "
        f"rows: pandas.read_parquet({str(results)!r})"
    )
    if summary.failed:
        console.print(f"[red]{summary.failed} jobs failed[/]: `bench status {results}` shows why; rerun to retry them")
    return min(summary.failed, 125)


def cmd_validate(args: argparse.Namespace) -> int:
    suite = spec.load_suite(args.suite)
    algorithms = ", ".join(suite.spec.algorithms)
    console.print(
        f"{suite.source}: valid; {len(suite.spec.tasks)} tasks x {algorithms} x "
        f"{len(suite.spec.seed_list)} seeds = {len(suite.jobs)} jobs"
    )
    return 0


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
        console.print(table)
    if args.what in (None, "algorithms"):
        table = compact_table("algorithms", ("name", "from", "class", "privileged: uses", "summary"))
        for info in registry.describe():
            table.add_row(info.name, info.origin, info.target, ", ".join(info.capabilities) or "-", info.summary)
        console.print(table)
    if args.what in (None, "suites"):
        table = compact_table(f"built-in suites ({spec.BUILTIN_SUITES})", ("name", "jobs"))
        for path in sorted(spec.BUILTIN_SUITES.glob("*.yaml")):
            try:
                jobs = str(len(spec.load_suite(path).jobs))
            except spec.SuiteError as error:
                jobs = f"invalid: {error.problems[0]}"
            table.add_row(path.stem, jobs)
        console.print(table)
    return 0


def _space(space: object) -> str:
    shape = getattr(space, "shape", None)
    return f"Box{shape}" if type(space).__name__ == "Box" else str(space)


def cmd_status(args: argparse.Namespace) -> int:
    from benchmark.store import Store

    store = Store(args.results)
    records = store.records()
    planned = store.planned()
    if records.empty and not planned:
        console.print(f"{args.results}: no results")
        return 0
    done = store.done_ids()
    failed = records[(records["status"] == "failed") & ~records["job_id"].isin(done)] if not records.empty else records
    missing = [label for job_id, label in planned.items() if job_id not in done and job_id not in set(failed["job_id"])]
    console.print(
        f"{args.results}: {len(planned) or len(records)} jobs: {len(done)} done, {len(failed)} failed, "
        f"{len(missing)} missing"
    )
    for record in failed.to_dict("records"):
        console.print("[red]failed[/]", Text(f"{record['label']}: {record['error']}"))
    for label in missing:
        console.print(f"[yellow]missing[/] {label}")
    return 1 if len(failed) or missing else 0


def cmd_datasets(args: argparse.Namespace) -> int:
    if args.action == "build":
        from benchmark.experts import build_dataset

        root = args.root or datasets.default_root()
        manifest = build_dataset(args.domain, root, args.steps, args.horizon, verbose=int(args.verbose))
        refs = manifest["references"]
        console.print(f"{root / args.domain}: expert {refs['expert']['mean']:.1f}, random {refs['random']['mean']:.1f}")
        return 0
    domains = getattr(args, "domains", None) or datasets.available(args.root)
    if args.action == "list":
        columns = ("domain", "trajectories", "horizon", "expert", "expert return", "random return")
        table = compact_table("expert datasets", columns, right=columns[1:3] + columns[4:])
        for name in domains:
            m = json.loads(((args.root or datasets.default_root()) / name / "manifest.json").read_text())
            expert = m["expert"]
            how = (
                expert["description"]
                if expert["kind"] == "heuristic"
                else f"{expert['algorithm']} {expert['train_steps']} steps"
            )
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
    "list": cmd_list,
    "status": cmd_status,
    "datasets": cmd_datasets,
}

if __name__ == "__main__":
    sys.exit(main())

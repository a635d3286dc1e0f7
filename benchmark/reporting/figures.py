"""The report's figures, drawn with matplotlib into PNG and SVG files that are identical for identical data.

final scores      the key figure of every report: per task, each method's per-seed final scores as dots and its
                  IQM with its 95% interval; references as vertical lines
paper             ours against the authors' final median per domain, for CB-IRL and GAIfO (where rows follow the
                  paper's protocol)
sweeps            small multiples, one panel per learning method: final score against the subsampling rate (or
                  the number of trajectories), per-seed dots and the IQM with its interval, references as lines
learning curves   per task, one panel per learning method: a thin line per seed and the median over every episode
                  of every seed; references as horizontal lines, the authors' curve where the task follows the paper
performance profile  the fraction of runs above each score, one line per ranked method, with 95% CIs

Every method keeps its colour and line style in every figure and report (benchmark.reporting.style). Figures are
at most MAX_WIDTH inches wide and their smallest text FONT points, so that shown at their natural size (the HTML
report does) no label is under 12 px.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from benchmark.reporting import paper, statistics
from benchmark.reporting.contents import Figure, Report
from benchmark.reporting.style import AUTHORS, is_reference, style

DPI = 110
FONT = 8.5  # points: the smallest text of any figure (ticks, legends), 13 px at DPI
MAX_WIDTH = 9.0  # inches: 990 px, the HTML report's content width
PANEL_COLUMNS = 3
MAX_DIAGNOSTICS = 12  # panels of one algorithm's diagnostics figure


def slug(name: str) -> str:
    """A file name for any task or algorithm name."""
    return re.sub(r"[^A-Za-z0-9]+", "-", name).strip("-").lower() or "figure"


def draw(report: Report, folder: Path) -> list[Figure]:
    """Every figure of the report, as PNG and SVG under `folder`, the key figure first."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update(
        {
            "svg.hashsalt": "cbirl-bench",  # fixed element ids: identical SVG for identical data
            "font.size": FONT + 0.5,
            "axes.titlesize": FONT + 1,
            "axes.labelsize": FONT + 0.5,
            "xtick.labelsize": FONT,
            "ytick.labelsize": FONT,
            "legend.fontsize": FONT,
            "figure.titlesize": FONT + 2,
        }
    )
    folder.mkdir(parents=True, exist_ok=True)
    figures = []

    def save(fig: Any, stem: str, caption: str) -> None:
        smallest = min(
            (
                text.get_fontsize()
                for text in fig.findobj(matplotlib.text.Text)
                if text.get_text() and text.get_visible()
            ),
            default=FONT,
        )
        fig.savefig(folder / f"{stem}.png", dpi=DPI, metadata={"Software": None})
        fig.savefig(folder / f"{stem}.svg", metadata={"Date": None, "Creator": None})
        width = round(fig.get_size_inches()[0] * DPI)
        plt.close(fig)
        figures.append(Figure(stem, caption, width, round(smallest * DPI / 72, 1)))

    final_scores_figure(plt, report, save)
    if paper_rows(report):
        paper_figure(plt, report, save)
    for sweep in report.sweeps:
        sweep_figure(plt, report, sweep, save)
    for task in report.tasks:
        learning_curves(plt, report, task, save)
    if len(report.profiles) >= 2 and report.aggregate_runs >= statistics.MIN_RUNS_INTERVAL:
        profile_figure(plt, report, save)
    if not report.diagnostics.empty:
        for task, algorithm in sorted(
            set(zip(report.diagnostics["task"], report.diagnostics["algorithm"], strict=True))
        ):
            diagnostics_figure(plt, report, task, algorithm, save)
    return figures


def shown(report: Report, algorithm: str) -> str:
    """The method's label with its marks (* privileged, † sees more), as the tables write it."""
    rows = report.final[report.final["algorithm"] == algorithm]
    return str(rows["shown"].iloc[0]) if len(rows) else algorithm


def grid(plt: Any, panels: int, width: float, height: float, **kwargs: Any) -> tuple[Any, np.ndarray, int]:
    """A figure of `panels` panels in up to PANEL_COLUMNS columns, at most MAX_WIDTH wide.

    Args:
        plt: matplotlib's pyplot.
        panels: how many panels.
        width: inches per panel.
        height: inches per row of panels.
        kwargs: passed to plt.subplots (sharex, sharey).

    Returns:
        The figure, its axes (rows x columns, the unused ones hidden) and the number of columns."""
    columns = max(1, min(PANEL_COLUMNS, panels))
    rows = math.ceil(panels / columns)
    size = (min(MAX_WIDTH, width * columns + 0.6), height * rows + 1.0)
    fig, axes = plt.subplots(rows, columns, figsize=size, squeeze=False, layout="constrained", **kwargs)
    for ax in list(axes.flat)[panels:]:
        ax.set_visible(False)
    return fig, axes, columns


def reference_lines(ax: Any, report: Report, tasks: list[str], vertical: bool = False) -> None:
    """The references of `tasks` as lines, at their IQM (their median where it is missing) averaged over the tasks.

    Args:
        ax: the panel.
        report: the report.
        tasks: the tasks whose references are drawn.
        vertical: vertical lines (scores on the x-axis) instead of horizontal ones."""
    final = report.final[report.final["task"].isin(tasks)]
    for algorithm, rows in final[final["algorithm"].map(is_reference)].groupby("algorithm"):
        level = float(np.nanmean(rows["iqm"].fillna(rows["median"])))
        look = style(str(algorithm))
        draw_line = ax.axvline if vertical else ax.axhline
        draw_line(level, color=look.color, ls=look.linestyle, lw=1.0, label=shown(report, str(algorithm)))


def reference_handles(plt: Any, report: Report, algorithms: Any) -> list[Any]:
    """Legend entries for the references among `algorithms`, drawn as reference_lines draws them."""
    names = sorted(n for n in set(algorithms) if is_reference(n))
    return [plt.Line2D([], [], color=style(n).color, ls=style(n).linestyle, label=shown(report, n)) for n in names]


def final_scores_figure(plt: Any, report: Report, save: Any) -> None:
    """Per task: each learning method's per-seed final scores (dots) and IQM with its 95% interval (bar), from
    best to worst; references as vertical lines."""
    tasks = report.tasks
    fig, axes, columns = grid(plt, len(tasks), 4.2, 0.28 * max(1, report.final["algorithm"].nunique()) + 0.6)
    for ax, task in zip(axes.flat, tasks, strict=False):
        final = report.final[(report.final["task"] == task) & ~report.final["algorithm"].map(is_reference)]
        final = final.sort_values(["iqm", "median"], ascending=True)
        runs = report.runs[report.runs["task"] == task]
        for y, row in enumerate(final.to_dict("records")):
            look = style(row["algorithm"])
            seeds = runs.loc[runs["algorithm"] == row["algorithm"], "score"].to_numpy()
            jitter = np.linspace(-0.18, 0.18, len(seeds)) if len(seeds) > 1 else np.zeros(1)
            ax.scatter(seeds, y + jitter, s=14, color=look.color, alpha=0.6, lw=0, zorder=2)
            if row["seeds"] >= statistics.MIN_RUNS_INTERVAL:
                ax.plot([row["iqm lo"], row["iqm hi"]], [y, y], color=look.color, lw=2.2, zorder=3)
            ax.scatter([row["iqm"]], [y], marker="|", s=140, color="black", lw=1.6, zorder=4)
        ax.set_yticks(range(len(final)), list(final["shown"]))
        ax.set_ylim(-0.6, len(final) - 0.4)
        reference_lines(ax, report, [task], vertical=True)
        ax.set_title(task)
        ax.set_xlabel("final score (0 random, 1 expert)")
        ax.grid(axis="x", color="0.9", lw=0.6)
    handles = [
        plt.Line2D([], [], color="0.4", marker="o", ls="", alpha=0.6, label="one seed"),
        plt.Line2D([], [], color="0.4", lw=2.2, label=f"IQM's 95% CI ({statistics.MIN_RUNS_INTERVAL}+ seeds)"),
        plt.Line2D(
            [], [], color="black", marker="|", ls="", ms=10, label=f"IQM (the mean under {statistics.MIN_RUNS_IQM})"
        ),
    ]
    handles += reference_handles(plt, report, report.final["algorithm"])
    # four entries a row are wider than one panel
    fig.legend(handles=handles, loc="outside lower center", ncols=min(len(handles), 2 * columns), frameon=False)
    caption = (
        "Final scores: per task, each method's seeds (dots) and its interquartile mean with its 95% bootstrap CI; "
        "references (random, expert, rl) as vertical lines"
    )
    save(fig, "final-scores", caption)


def paper_rows(report: Report) -> list[dict[str, Any]]:
    """Final rows of CB-IRL and GAIfO that follow the paper's protocol, with the authors' final median known."""
    final = report.final
    keep = final["paper median"].notna() & final["algorithm"].isin(["cbirl", "gaifo-paper"])
    return final[keep].to_dict("records")


def paper_figure(plt: Any, report: Report, save: Any) -> None:
    """Ours against the authors' final median [q25, q75] on their scale, one row per domain, CB-IRL and GAIfO."""
    rows = paper_rows(report)
    tasks = sorted({r["task"] for r in rows}, key=statistics.task_order)
    fig, ax = plt.subplots(figsize=(7.5, 0.9 * len(tasks) + 1.5), layout="constrained")
    offsets = {"cbirl": 0.15, "gaifo-paper": -0.15}  # cbirl above, gaifo below; theirs under ours

    def quartiles(y: float, q: tuple[float, float, float], look: Any) -> None:  # q: q25, median, q75
        ax.errorbar(q[1], y, xerr=[[q[1] - q[0]], [q[2] - q[1]]], color=look.color, marker=look.marker, ms=6, capsize=3)

    for r in rows:
        y = tasks.index(r["task"]) + offsets[r["algorithm"]]
        quartiles(y - 0.06, (r["paper q25"], r["paper median"], r["paper q75"]), AUTHORS)
        if r["ours median"] == r["ours median"]:  # not NaN: the authors' references are known
            quartiles(y + 0.06, (r["ours q25"], r["ours median"], r["ours q75"]), style(r["algorithm"]))
    domains = [report.domains[task] for task in tasks]
    ax.set_yticks(range(len(tasks)), domains if len(set(domains)) == len(domains) else tasks)
    ax.axvline(0, color="0.75", lw=0.6)
    ax.axvline(1, color="0.75", lw=0.6)
    ax.set_xlabel("final score on the authors' scale (their random 0, their expert 1): median [q25, q75]")
    handles = [
        plt.Line2D([], [], color=style("cbirl").color, marker=style("cbirl").marker, label="cbirl, ours"),
        plt.Line2D(
            [], [], color=style("gaifo-paper").color, marker=style("gaifo-paper").marker, label="gaifo-paper, ours"
        ),
        plt.Line2D([], [], color=AUTHORS.color, marker=AUTHORS.marker, label="the authors' (under each of ours)"),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncols=3, frameon=False)
    fig.suptitle("Ours against the paper: final median [q25, q75] over all evaluation episodes of all seeds")
    caption = (
        "Ours against the authors' final median per domain, CB-IRL and GAIfO, on the authors' scale; a domain "
        "whose references the authors did not publish shows their numbers alone"
    )
    save(fig, "paper-vs-authors", caption)


def sweep_figure(plt: Any, report: Report, sweep: dict[str, Any], save: Any) -> None:
    """One panel per learning method: its per-seed final scores (dots) and IQM with its 95% interval against the
    sweep's value; references as horizontal lines.

    Args:
        plt: matplotlib's pyplot.
        report: the report.
        sweep: one of statistics.sweeps.
        save: saves a figure under a stem, with a caption."""
    values = [value for value, _ in sweep["tasks"]]
    names = [task for _, task in sweep["tasks"]]
    final = report.final[report.final["task"].isin(names)]
    methods = sorted({a for a in final["algorithm"] if not is_reference(a)}, key=lambda a: (a != "cbirl", a))
    if not methods:  # references alone: the sweep's tables say it
        return
    fig, axes, columns = grid(plt, len(methods), 2.9, 2.1, sharex=True, sharey=True)
    subsample = sweep["axis"] == "subsample"
    positions = values if subsample else list(range(len(values)))  # trajectories: categories, not a scale
    for i, (ax, algorithm) in enumerate(zip(axes.flat, methods, strict=False)):
        look = style(algorithm)
        rows = final[final["algorithm"] == algorithm].set_index("task").reindex(names)
        runs = report.runs[(report.runs["algorithm"] == algorithm) & report.runs["task"].isin(names)]
        for x, task in zip(positions, names, strict=True):
            seeds = runs.loc[runs["task"] == task, "score"].to_numpy()
            spread = (
                (x * np.exp(np.linspace(-0.08, 0.08, len(seeds))))
                if subsample
                else x + np.linspace(-0.15, 0.15, len(seeds))
            )
            ax.scatter(spread if len(seeds) > 1 else [x] * len(seeds), seeds, s=9, color=look.color, alpha=0.45, lw=0)
        enough = rows["seeds"] >= statistics.MIN_RUNS_INTERVAL
        ax.plot(positions, rows["iqm"], color=look.color, ls=look.linestyle if subsample else "", marker=look.marker,
                ms=4, lw=1.6)  # fmt: skip
        lower, upper = (rows["iqm"] - rows["iqm lo"]).where(enough), (rows["iqm hi"] - rows["iqm"]).where(enough)
        ax.errorbar(positions, rows["iqm"], yerr=[lower, upper], color=look.color, ls="", capsize=2, lw=1.0)
        reference_lines(ax, report, names)
        ax.set_title(shown(report, algorithm))
        if subsample:
            ax.set_xscale("log")
        else:
            ax.set_xlim(-0.5, len(values) - 0.5)
        ax.set_xticks(positions, [str(v) for v in values])
        ax.minorticks_off()
        if i + columns >= len(methods):  # nothing drawn below it: its x-axis is the column's
            ax.tick_params(labelbottom=True)
            ax.set_xlabel("every k-th state" if subsample else "trajectories")
    fig.supylabel("final score (0 random, 1 expert)")
    handles = [
        plt.Line2D([], [], color="0.4", marker="o", ls="", alpha=0.5, label="one seed"),
        plt.Line2D(
            [], [], color="0.4", marker="o", lw=1.6, label=f"IQM, 95% CI ({statistics.MIN_RUNS_INTERVAL}+ seeds)"
        ),
    ]
    handles += reference_handles(plt, report, final["algorithm"])
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), frameon=False)
    trajectories = sweep["fixed"]
    fixed = (
        f"{trajectories} {'trajectory' if trajectories == 1 else 'trajectories'}" if subsample else f"k{trajectories}"
    )
    fig.suptitle(f"{sweep['domain']} ({fixed}): final score against the {sweep['axis']}, one panel per method")
    caption = (
        f"{sweep['domain']}: each method's final score against the {sweep['axis']}: its seeds (dots) and its IQM "
        f"with its 95% CI where it has {statistics.MIN_RUNS_INTERVAL} seeds or more; references as lines"
    )
    save(fig, f"sweep-{slug(sweep['domain'])}-{sweep['axis']}-{sweep['fixed']}", caption)


def learning_curves(plt: Any, report: Report, task: str, save: Any) -> None:
    """One panel per learning method of `task`, sharing both axes: a thin line per seed (its mean over its
    evaluation episodes) and the median over every episode of every seed; references as lines.

    Args:
        plt: matplotlib's pyplot.
        report: the report.
        task: the task.
        save: saves a figure under a stem, with a caption."""
    curves = report.curves[report.curves["task"] == task]
    methods = sorted({a for a in curves["algorithm"] if not is_reference(a)}, key=lambda a: (a != "cbirl", a))
    if not methods:
        return
    domain = report.domains[task]
    fig, axes, columns = grid(plt, len(methods), 2.9, 2.0, sharex=True, sharey=True)
    seeds = report.seed_curves[report.seed_curves["task"] == task]
    authors_shown = False
    for i, (ax, algorithm) in enumerate(zip(axes.flat, methods, strict=False)):
        look = style(algorithm)
        for _, seed in seeds[seeds["algorithm"] == algorithm].groupby("seed"):
            ax.plot(seed["step"], seed["score"], color=look.color, lw=0.7, alpha=0.4)
        curve = curves[curves["algorithm"] == algorithm]
        ax.plot(curve["step"], curve["median"], color=look.color, ls=look.linestyle, lw=2.0)
        meta = report.final[(report.final["task"] == task) & (report.final["algorithm"] == algorithm)].iloc[0]
        authors = _authors_curve(report, algorithm, task, meta, int(curve["step"].max()))
        if authors is not None:
            authors_shown = True
            ax.fill_between(authors["steps"], authors["q25"], authors["q75"], facecolor="none", edgecolor="0.45",
                            hatch="////", lw=0)  # fmt: skip
            ax.plot(authors["steps"], authors["median"], color=AUTHORS.color, ls=AUTHORS.linestyle,
                    marker=AUTHORS.marker, ms=4, lw=0.9)  # fmt: skip
        reference_lines(ax, report, [task])
        ax.set_title(shown(report, algorithm))
        if i + columns >= len(methods):  # nothing drawn below it: its x-axis is the column's
            ax.tick_params(labelbottom=True)
            ax.set_xlabel("env steps")
    fig.supylabel("scaled return (0 random, 1 expert)")
    handles = [
        plt.Line2D([], [], color="0.4", lw=0.7, alpha=0.5, label="one seed (mean of its episodes)"),
        plt.Line2D([], [], color="0.4", lw=2.0, label="median over all episodes of all seeds"),
    ]
    handles += reference_handles(plt, report, curves["algorithm"])
    note = ""
    if authors_shown:
        handles.append(plt.Line2D([], [], color=AUTHORS.color, marker=AUTHORS.marker, lw=0.9, label="the authors'"))
        if paper.references(domain) is None:
            note = "; the authors' curve on their own scale (their references are unknown)"
    fig.legend(handles=handles, loc="outside lower center", ncols=min(len(handles), 3), frameon=False)
    fig.suptitle(task)
    caption = (
        f"{task}: one panel per method, a thin line per seed and the median over all evaluation episodes of all "
        f"seeds; references as lines{note}"
    )
    save(fig, f"curves-{slug(task)}", caption)


def profile_figure(plt: Any, report: Report, save: Any) -> None:
    """The fraction of runs (seeds x tasks) above each score, one line per ranked method, with 95% CIs."""
    fig, ax = plt.subplots(figsize=(7.5, 4.2), layout="constrained")
    for algorithm, (profile, interval) in sorted(report.profiles.items()):
        look = style(algorithm)
        ax.plot(report.taus, profile, color=look.color, ls=look.linestyle, lw=1.6, label=shown(report, algorithm))
        if not is_reference(algorithm):
            ax.fill_between(report.taus, interval[0], interval[1], color=look.color, alpha=0.12, lw=0)
    ax.set(xlabel="scaled return tau", ylabel="fraction of runs with score > tau", title="performance profile")
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)
    save(fig, "performance-profile", "Fraction of runs (seeds x tasks) above each score, with 95% bootstrap CIs")


def diagnostics_figure(plt: Any, report: Report, task: str, algorithm: str, save: Any) -> None:
    """What one algorithm logged while training on one task: a panel per quantity, a line per seed.

    Args:
        plt: matplotlib's pyplot.
        report: the report.
        task: the task.
        algorithm: the algorithm.
        save: saves a figure under a stem, with a caption."""
    table = report.diagnostics
    rows = table[(table["task"] == task) & (table["algorithm"] == algorithm)]
    names = sorted(rows["name"].unique())[:MAX_DIAGNOSTICS]
    fig, axes, _ = grid(plt, len(names), 2.9, 2.1)
    for ax, name in zip(axes.flat, names, strict=False):
        for _, seed_rows in rows[rows["name"] == name].groupby("seed"):
            ax.plot(seed_rows["step"], seed_rows["value"], lw=0.8, alpha=0.8)
        ax.set_title(name)
    fig.suptitle(f"{task}: {algorithm}, training diagnostics (a line per seed)")
    caption = f"{task}, {algorithm}: what it logged while training, against env steps, a line per seed"
    save(fig, f"diagnostics-{slug(task)}-{slug(algorithm)}", caption)


def _authors_curve(report: Report, algorithm: str, task: str, meta: Any, last: int) -> dict[str, Any] | None:
    """The authors' curve for this panel up to our last evaluation, on our scale where their references are known."""
    domain = report.domains[task]
    curve = paper.curve_of(algorithm, domain, int(meta["trajectories"]), int(meta["subsample"]))
    ours = report.references.get(task)
    if curve is None or ours is None:
        return None
    authors = paper.authors_curve_on_our_scale(curve, domain, *ours)
    if authors is None:
        return None
    shown = authors["steps"] <= last
    return {key: values[shown] for key, values in authors.items()}

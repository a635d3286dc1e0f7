"""The report's figures, drawn with matplotlib into PNG and SVG files that are identical for identical data.

learning curves   one figure per task, one panel per algorithm (small multiples): its median and 25-75% band,
                  CB-IRL's median as a reference line, and the authors' curve where the task follows the paper
performance profile  the fraction of runs above each score, one line per ranked algorithm, with 95% CIs
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

from benchmark.reporting import paper, statistics
from benchmark.reporting.contents import Figure, Report

REFERENCE = "cbirl"  # the method every panel is compared with
PANEL_COLUMNS = 4
MAX_DIAGNOSTICS = 12  # panels of one algorithm's diagnostics figure


def slug(name: str) -> str:
    """A file name for any task or algorithm name."""
    return re.sub(r"[^A-Za-z0-9]+", "-", name).strip("-").lower() or "figure"


def colors(algorithms: list[str]) -> dict[str, Any]:
    import matplotlib

    palette = matplotlib.colormaps["tab10"].colors + matplotlib.colormaps["Dark2"].colors
    return {name: palette[i % len(palette)] for i, name in enumerate(sorted(algorithms))}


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
    columns = min(PANEL_COLUMNS, len(names))
    lines = math.ceil(len(names) / columns)
    size = (2.8 * columns + 0.4, 2.2 * lines + 0.6)
    fig, axes = plt.subplots(lines, columns, figsize=size, squeeze=False, layout="constrained")
    for ax, name in zip(axes.flat, names, strict=False):
        for _, seed_rows in rows[rows["name"] == name].groupby("seed"):
            ax.plot(seed_rows["step"], seed_rows["value"], lw=0.8, alpha=0.8)
        ax.set_title(name, fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(names) :]:
        ax.set_visible(False)
    fig.suptitle(f"{task}: {algorithm}, training diagnostics (a line per seed)", fontsize=9)
    caption = f"{task}, {algorithm}: what it logged while training, against env steps, a line per seed"
    save(fig, f"diagnostics-{slug(task)}-{slug(algorithm)}", caption)


def draw(report: Report, folder: Path) -> list[Figure]:
    """Every figure of the report, as PNG and SVG under `folder`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams["svg.hashsalt"] = "cbirl-bench"  # fixed element ids: identical SVG for identical data
    folder.mkdir(parents=True, exist_ok=True)
    palette = colors(list(report.privileged))
    figures = []

    def save(fig: Any, stem: str, caption: str) -> None:
        fig.savefig(folder / f"{stem}.png", dpi=110, metadata={"Software": None})
        fig.savefig(folder / f"{stem}.svg", metadata={"Date": None, "Creator": None})
        plt.close(fig)
        figures.append(Figure(stem, caption))

    for task in report.tasks:
        learning_curves(plt, report, task, palette, save)
    for sweep in report.sweeps:
        sweep_figure(plt, report, sweep, palette, save)
    if not report.diagnostics.empty:
        for task, algorithm in sorted(
            set(zip(report.diagnostics["task"], report.diagnostics["algorithm"], strict=True))
        ):
            diagnostics_figure(plt, report, task, algorithm, save)
    if report.profiles:
        fig, ax = plt.subplots(figsize=(7.5, 4.0), layout="constrained")
        for algorithm, (profile, interval) in sorted(report.profiles.items()):
            dashed = report.privileged[algorithm]
            ax.plot(report.taus, profile, color=palette[algorithm], ls="--" if dashed else "-", label=algorithm)
            ax.fill_between(report.taus, interval[0], interval[1], color=palette[algorithm], alpha=0.15, lw=0)
        ax.set(xlabel="scaled return tau", ylabel="fraction of runs with score > tau", title="performance profile")
        ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)
        save(fig, "performance-profile", "Fraction of runs (seeds x tasks) above each score, with 95% bootstrap CIs")
    return figures


def learning_curves(plt: Any, report: Report, task: str, palette: dict[str, Any], save: Any) -> None:
    """One panel per algorithm of `task`, sharing both axes.

    Args:
        plt: matplotlib's pyplot.
        report: the report.
        task: the task.
        palette: a colour per algorithm.
        save: saves a figure under a stem, with a caption."""
    curves = report.curves[report.curves["task"] == task]
    algorithms = sorted(curves["algorithm"].unique(), key=lambda name: (name != REFERENCE, name))
    domain = report.domains[task]
    columns = min(PANEL_COLUMNS, len(algorithms))
    rows = math.ceil(len(algorithms) / columns)
    fig, axes = plt.subplots(
        rows, columns, figsize=(2.6 * columns + 0.4, 2.1 * rows + 0.9), sharex=True, sharey=True, squeeze=False,
        layout="constrained",
    )  # fmt: skip
    reference = curves[curves["algorithm"] == REFERENCE]
    authors_shown = False
    for ax, algorithm in zip(axes.flat, algorithms, strict=False):
        curve = curves[curves["algorithm"] == algorithm]
        meta = report.final[(report.final["task"] == task) & (report.final["algorithm"] == algorithm)].iloc[0]
        ax.fill_between(curve["step"], curve["q25"], curve["q75"], color=palette[algorithm], alpha=0.25, lw=0)
        ax.plot(curve["step"], curve["median"], color=palette[algorithm], lw=1.6)
        if algorithm != REFERENCE and len(reference):
            ax.plot(reference["step"], reference["median"], color="black", lw=0.8, ls=":")
        authors = _authors_curve(report, str(algorithm), task, meta, int(curve["step"].max()))
        if authors is not None:
            authors_shown = True
            ax.fill_between(authors["steps"], authors["q25"], authors["q75"], color="0.5", alpha=0.15, lw=0)
            ax.plot(authors["steps"], authors["median"], color="0.35", lw=1.0, ls="--")
        ax.axhline(0, color="0.7", lw=0.5)
        ax.axhline(1, color="0.7", lw=0.5)
        ax.set_title(meta["shown"], fontsize=8.5)
        ax.tick_params(labelsize=7)
    for i, ax in enumerate(axes.flat):
        if i >= len(algorithms):
            ax.set_visible(False)
        elif i + columns >= len(algorithms):  # nothing drawn below it: its x-axis is the column's
            ax.tick_params(labelbottom=True)
            ax.set_xlabel("env steps", fontsize=8)
    fig.supylabel("scaled return (0 random, 1 expert)", fontsize=8)
    handles = [
        plt.Line2D([], [], color="0.2", lw=1.6, label="median, 25-75% band (all episodes, all seeds)"),
        plt.Line2D([], [], color="black", lw=0.8, ls=":", label=f"{REFERENCE} median"),
    ]
    note = ""
    if authors_shown:
        handles.append(plt.Line2D([], [], color="0.35", lw=1.0, ls="--", label="the authors' curve"))
        if paper.references(domain) is None:
            note = "; the authors' curve on their own scale (their references are unknown)"
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize=7, frameon=False)
    fig.suptitle(task, fontsize=10)
    caption = f"{task}: one panel per algorithm, median and 25-75% band over all evaluation episodes of all seeds{note}"
    save(fig, f"curves-{slug(task)}", caption)


def sweep_figure(plt: Any, report: Report, sweep: dict[str, Any], palette: dict[str, Any], save: Any) -> None:
    """Final score (IQM over seeds, with its 95% interval where there are enough seeds) against the sweep's value,
    one line per algorithm.

    Args:
        plt: matplotlib's pyplot.
        report: the report.
        sweep: one of statistics.sweeps.
        palette: a colour per algorithm.
        save: saves a figure under a stem, with a caption."""
    values = [value for value, _ in sweep["tasks"]]
    names = [task for _, task in sweep["tasks"]]
    final = report.final[report.final["task"].isin(names)]
    fig, ax = plt.subplots(figsize=(7.5, 4.2), layout="constrained")
    for algorithm, rows in final.groupby("algorithm"):
        rows = rows.set_index("task").reindex(names)
        dashed = report.privileged[str(algorithm)]
        ax.plot(values, rows["iqm"], marker="o", ms=3.5, color=palette[algorithm], ls="--" if dashed else "-",
                label=rows["shown"].dropna().iloc[0])  # fmt: skip
        if (rows["seeds"] >= statistics.MIN_RUNS_INTERVAL).all():
            ax.fill_between(values, rows["iqm lo"], rows["iqm hi"], color=palette[algorithm], alpha=0.12, lw=0)
    if sweep["axis"] == "subsample":
        ax.set_xscale("log")
        ax.set_xlabel(f"subsample k: every k-th expert state ({sweep['fixed']} trajectories)")
    else:
        ax.set_xlabel(f"expert trajectories (every {sweep['fixed']}th state)")
    ax.set_xticks(values, [str(v) for v in values])
    ax.axhline(0, color="0.7", lw=0.5)
    ax.axhline(1, color="0.7", lw=0.5)
    ax.set(ylabel="final score: IQM over seeds", title=f"{sweep['domain']}: final score against the {sweep['axis']}")
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)
    caption = (
        f"{sweep['domain']}: final score (IQM over seeds; band: 95% CI where every point has "
        f"{statistics.MIN_RUNS_INTERVAL} seeds or more) against the {sweep['axis']}"
    )
    save(fig, f"sweep-{slug(sweep['domain'])}-{sweep['axis']}-{sweep['fixed']}", caption)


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

"""`bench report` and `bench compare` on results written by the store's own code: content, honesty, determinism,
escaping, a real headless browser, and the regression gate."""

from __future__ import annotations

import json
import os
import shutil
from collections import Counter
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from benchmark import cli
from benchmark.execution.scheduler import run_suite
from benchmark.plugin.protocol import Algorithm
from benchmark.plugin.registry import register
from benchmark.reporting import paper, report
from benchmark.reporting.report import mixed_commits
from benchmark.results.store import Store
from benchmark.suites.spec import load_suite

HOSTILE = "<script>window.__xss=1</script>"


@register("test-html-crash")
class HtmlCrash(Algorithm):
    """Fails with HTML in its error message."""

    def learn(self) -> None:
        raise RuntimeError('<img src=x onerror="window.__xss=2">')

    def predict(self, observations):  # type: ignore[no-untyped-def]
        raise AssertionError("never evaluated")


SUITE = f"""\
name: report-test
seeds: 2
evaluation: {{every: 200, episodes: 2}}
tasks:
  - {{domain: mountain-car, budget: 400, demonstrations: {{trajectories: 1, subsample: 10}}}}
algorithms:
  random: {{}}
  expert: {{}}
  test-greedy: {{}}
  "{HOSTILE}": {{algorithm: random}}
  test-html-crash: {{}}
  random-every: {{algorithm: random, demonstrations: {{subsample: 1}}}}
"""


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("report")
    (folder / "suite.yaml").write_text(SUITE)
    run_suite(load_suite(folder / "suite.yaml"), folder / "results", executor="serial")
    return folder / "results"


@pytest.fixture(scope="module")
def rendered(results: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("rendered")
    report.render(report.build(results, reps=200, generated="fixed"), out)
    return out


def test_the_report_has_every_table_and_figure_and_names_what_failed(rendered: Path) -> None:
    text = (rendered / "report.md").read_text()
    for heading in (
        "## Final scores",
        "## Learning curves",
        "## Across tasks",
        "## Sample efficiency",
        "## Provenance",
    ):
        assert heading in text
    assert "| mountain-car n1 k10 | expert\\* | n1 k10 | 400 |" in text  # privileged, marked
    assert "**failed** mountain-car n1 k10 test-html-crash seed 0: RuntimeError: &lt;img" in text
    assert "test-html-crash" not in text.split("## Final scores")[1].split("## Learning curves")[0]
    figures = sorted(p.name for p in (rendered / "figures").iterdir())
    assert figures == [
        "curves-mountain-car-n1-k10.png",
        "curves-mountain-car-n1-k10.svg",
        "final-scores.png",
        "final-scores.svg",
    ]  # no performance profile from 2 seeds a task
    assert "[![" in text and "(figures/curves-mountain-car-n1-k10.png)](figures/curves-mountain-car-n1-k10.svg)" in text
    opening = text.split("Contents: ")[0]  # the summary and the key figure come first
    assert (
        "- 1 task on mountain-car; 3 learning methods and 2 references; 2 seeds per method and task (2 failed"
        in opening
    )
    assert "(figures/final-scores.png)" in opening
    assert "[Final scores](#final-scores)" in text and "[Provenance](#provenance)" in text
    assert len(pd.read_parquet(rendered / "rows.parquet")) == 5 * 2 * 2 * 2  # algorithms x seeds x evals x episodes


def test_an_algorithm_that_sees_more_is_marked_and_not_ranked(rendered: Path) -> None:
    text = (rendered / "report.md").read_text()
    assert "| mountain-car n1 k10 | random-every† | n1 k1 |" in text
    aggregates = text.split("## Across tasks")[1].split("## Sample efficiency")[0]
    assert "Not ranked here: random-every: sees more demonstration states than its task gives." in aggregates
    assert "| random-every" not in aggregates and "| random |" in aggregates


def test_what_it_cost_sums_the_finished_jobs_as_their_job_table_recorded(results: Path, rendered: Path) -> None:
    done = Store(results).records().query("status == 'done'")
    cost = report.build(results, reps=20).cost
    assert cost["jobs"].sum() == len(done)  # the crashed job is not a cost of the results
    assert cost["CPU-hours"].sum() == pytest.approx((done["train_seconds"] + done["eval_seconds"]).sum() / 3600)
    assert set(cost["algorithm"]) == set(done["algorithm"])
    assert "## What it cost" in (rendered / "report.md").read_text()
    assert ">What it cost</h2>" in (rendered / "report.html").read_text()


def test_with_two_seeds_no_iqm_or_interval_is_claimed(rendered: Path) -> None:
    final = (rendered / "report.md").read_text().split("## Final scores")[1].split("## Learning curves")[0]
    assert "(mean of 2) | 2 |" in final and "[95% CI]" in final  # the column's name, but no interval in it
    assert "IQM [95% CI]" not in (rendered / "report.md").read_text().split("## Across tasks")[1]


def test_why_a_cell_reads_a_question_mark_is_said_only_where_one_does(results: Path, tmp_path: Path) -> None:
    built = report.build(results, reps=20, generated="fixed")
    report.render(built, tmp_path / "known")  # mountain-car: the authors' references are known
    built.final.loc[built.final.index[0], "ours on paper scale"] = "?"
    report.render(built, tmp_path / "unknown")
    for name in ("report.md", "report.html"):
        assert "where those" not in (tmp_path / "known" / name).read_text()
        assert "where those" in (tmp_path / "unknown" / name).read_text()


def test_same_results_and_seed_give_identical_files(results: Path, rendered: Path, tmp_path: Path) -> None:
    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "curves-a-task-no-longer-run.png").write_bytes(b"")  # an earlier render's: removed
    report.render(report.build(results, reps=200, generated="fixed"), tmp_path)
    files = sorted(p.relative_to(rendered) for p in rendered.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*") if p.is_file())
    for name in files:
        assert (rendered / name).read_bytes() == (tmp_path / name).read_bytes(), name


def test_names_and_errors_are_escaped(rendered: Path) -> None:
    page = (rendered / "report.html").read_text()
    assert HOSTILE not in page and "<img src=x" not in page
    assert "&lt;script&gt;window.__xss=1&lt;/script&gt;" in page
    assert HOSTILE not in (rendered / "report.md").read_text()


def chromium() -> str | None:
    path = shutil.which("chromium")
    if path is None and os.environ.get("BENCH_REQUIRE_BROWSER"):
        pytest.fail("BENCH_REQUIRE_BROWSER is set but chromium is not installed")
    return path


SECOND_SUITE = """\
name: report-colours
seeds: 1
evaluation: {every: 200, episodes: 1}
tasks:
  - {domain: mountain-car, budget: 200, demonstrations: {trajectories: 1, subsample: 10}}
algorithms:
  test-greedy: {}
  random: {}
"""

FIGURES_SHOWN = """Array.from(document.images, i => [i.complete, i.naturalWidth, i.getBoundingClientRect().width,
    parseFloat(i.dataset.smallestText), i.closest('a') ? i.closest('a').getAttribute('href') : null])"""
SWATCHES = """Object.fromEntries(Array.from(document.querySelectorAll('.swatch'),
    s => [s.dataset.method, getComputedStyle(s).backgroundColor]))"""


def test_the_html_report_renders_in_a_headless_browser(rendered: Path, tmp_path: Path) -> None:
    executable = chromium()
    if executable is None:
        pytest.skip("Debian's chromium is not installed (apt-get install chromium); CI installs it")
    from playwright.sync_api import sync_playwright

    # A second report with fewer methods, in which a palette chosen by order would recolour test-greedy.
    (tmp_path / "suite.yaml").write_text(SECOND_SUITE)
    run_suite(load_suite(tmp_path / "suite.yaml"), tmp_path / "results", executor="serial")
    report.render(report.build(tmp_path / "results", reps=50, generated="fixed"), tmp_path / "second")

    flags = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
             "--disable-sync", "--no-first-run", "--disable-quic"]  # fmt: skip
    console, requests, dialogs, shown, swatches = [], [], [], {}, []
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=executable, args=flags)
        page = browser.new_page()
        page.on("console", lambda message: console.append((message.type, message.text)))
        page.on("pageerror", lambda error: console.append(("pageerror", str(error))))
        page.on("request", lambda request: requests.append(request.url))
        page.on("dialog", lambda dialog: (dialogs.append(dialog.message), dialog.dismiss()))
        page.goto((rendered / "report.html").as_uri())
        for width in (1400, 1280, 1024):  # a researcher's windows
            page.set_viewport_size({"width": width, "height": 900})
            shown[width] = page.evaluate(FIGURES_SHOWN)
        swatches.append(page.evaluate(SWATCHES))
        anchors = page.evaluate("Array.from(document.querySelectorAll('nav.toc a'), a => a.getAttribute('href'))")
        targets = page.evaluate("Array.from(document.querySelectorAll('[id]'), e => '#' + e.id)")
        injected = page.evaluate("window.__xss")
        page.screenshot(path=tmp_path / "report.png", full_page=True)
        page.goto((tmp_path / "second" / "report.html").as_uri())
        swatches.append(page.evaluate(SWATCHES))
        browser.close()
    assert [kind for kind, _ in console if kind in ("error", "pageerror")] == []
    for width, images in shown.items():
        assert len(images) == 2 and all(complete and natural > 0 for complete, natural, *_ in images)
        for _, natural, displayed, smallest, link in images:
            assert displayed >= 0.9 * natural, width  # shown at (nearly) its natural size ...
            assert smallest * displayed / natural >= 10, width  # ... so that its smallest text is 10 px or more
            assert link.endswith(".svg") and (rendered / link).is_file()  # and a click opens the full-size SVG
    assert len(anchors) >= 8 and set(anchors) <= set(targets)  # every entry of the contents leads somewhere
    assert swatches[0]["test-greedy"] == swatches[1]["test-greedy"]  # one colour per method, in every report
    assert swatches[0]["random"] == swatches[1]["random"] and swatches[0]["random"] != swatches[0]["test-greedy"]
    assert injected is None and dialogs == []
    assert all(url.startswith(("file:", "data:")) for url in requests)  # self-contained: no network fetch
    assert (tmp_path / "report.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_gate_passes_equal_results_and_fails_a_planted_regression(rendered: Path, tmp_path: Path) -> None:
    baseline = rendered / "rows.parquet"
    assert cli.main(["compare", str(baseline), str(baseline), "--reps", "200"]) == 0
    rows = pd.read_parquet(baseline)
    worse = rows.copy()
    worse.loc[worse["algorithm"] == "expert", "scaled_return"] -= 0.5
    worse.to_parquet(tmp_path / "worse.parquet")
    assert cli.main(["compare", str(baseline), str(tmp_path / "worse.parquet"), "--reps", "200"]) == 1
    # a drop within the threshold passes
    slightly = rows.copy()
    slightly.loc[slightly["algorithm"] == "expert", "scaled_return"] -= 0.05
    slightly.to_parquet(tmp_path / "slightly.parquet")
    assert cli.main(["compare", str(baseline), str(tmp_path / "slightly.parquet"), "--reps", "200"]) == 0
    # a result that disappeared fails
    rows[rows["algorithm"] != "test-greedy"].to_parquet(tmp_path / "missing.parquet")
    assert cli.main(["compare", str(baseline), str(tmp_path / "missing.parquet"), "--reps", "200"]) == 1


def test_compare_names_which_pair_regressed(rendered: Path) -> None:
    from benchmark.reporting.compare import compare

    rows = pd.read_parquet(rendered / "rows.parquet")
    worse = rows.copy()
    worse.loc[worse["algorithm"] == "expert", "scaled_return"] -= 0.5
    table = compare(rows, worse, reps=200).set_index("algorithm")
    assert table.loc["expert", "verdict"] == "regression"
    assert table.loc["expert", "change"] == pytest.approx(-0.5)
    assert (table.drop(index="expert")["verdict"] == "ok").all()


def test_compare_pairs_only_runs_of_the_same_protocol_and_seeds(rendered: Path) -> None:
    from benchmark.reporting.compare import compare

    rows = pd.read_parquet(rendered / "rows.parquet")
    other = rows.copy()
    other.loc[other["algorithm"] == "expert", "params_hash"] = "another"
    other.loc[other["algorithm"] == "random", "step"] //= 2  # evaluated at another budget
    table = compare(rows, other, reps=200).set_index("algorithm")
    assert table.loc["expert", "verdict"] == table.loc["random", "verdict"] == "not comparable"
    assert table.loc["expert", "reason"] == "params_hash differ" and table.loc["random", "reason"] == "step differ"
    # the baseline's IQM is over the seeds both sides ran, not over all of its own
    rows.loc[(rows["algorithm"] == "expert") & (rows["seed"] == 1), "scaled_return"] = 5.0
    table = compare(rows, rows[rows["seed"] == 0], reps=200).set_index("algorithm")
    assert table.loc["expert", "baseline"] == table.loc["expert", "candidate"]
    assert table.loc["expert", "seeds"] == 1


def test_compare_tuned_pairs_other_configurations_of_the_methods_the_candidate_ran(rendered: Path) -> None:
    from benchmark.reporting.compare import compare

    two = pd.read_parquet(rendered / "rows.parquet")  # seeds 0 and 1
    one = pd.concat([two.assign(seed=two["seed"] + 2 * k) for k in range(3)], ignore_index=True)  # seeds 0-5
    rows = pd.concat([one, one.assign(task="another task")], ignore_index=True)  # the baseline has two tasks
    tuned = one[one["algorithm"] == "expert"].assign(params_hash="tuned")  # the candidate: one method on one
    tuned["scaled_return"] += 0.25
    table = compare(rows, tuned, reps=200, tuned=True).set_index("algorithm")
    assert list(table.index) == ["expert"] and table.loc["expert", "verdict"] == "ok"  # the others left out
    assert list(table["task"]) == list(one["task"].unique())  # and on the task it ran alone
    assert table.loc["expert", "change"] == pytest.approx(0.25)
    assert compare(one, tuned, reps=200).set_index("algorithm").loc["expert", "verdict"] == "not comparable"
    # a finding needs the report's 5 runs a side for an interval; the regression gate pairs whatever both sides ran
    few = compare(rows, tuned[tuned["seed"] < 4], reps=200, tuned=True).set_index("algorithm").loc["expert"]
    assert few["verdict"] == "cannot tell" and few["reason"] == "4 paired seeds; an interval needs 5"
    assert np.isnan(few["change lo"]) and few["candidate"] == pytest.approx(few["baseline"] + 0.25)


def test_the_papers_number_stands_beside_ours_only_under_the_papers_protocol_at_the_same_step() -> None:
    row = {"algorithm": "cbirl", "domain": "mountain-car", "step": 100_000, "trajectories": 1, "subsample": 10}
    returns = np.array([-103.0, -200.0, -151.5, -103.0])  # the authors' expert, random, halfway, expert
    assert report.paper_columns(row, returns) == ("0.948 [0.381, 1.080]", "0.750 [0.375, 1.000]")
    assert report.paper_columns(row | {"step": 50_000}, returns)[0] == "0.454 [0.423, 0.474]"  # their curve at 50k
    assert report.paper_columns(row | {"step": 55_000}, returns) == ("", "")  # they never evaluated there
    assert report.paper_columns(row | {"algorithm": "cbirl-bce"}, returns) == ("", "")  # a variant is not theirs
    assert report.paper_columns(row | {"algorithm": "gaifo-paper"}, returns) == ("", "")  # theirs saw every state
    assert report.paper_columns(row | {"algorithm": "gaifo-paper", "subsample": 1}, returns)[0] == (
        "0.392 [0.289, 0.515]"
    )
    lunar = {**row, "domain": "lunar-lander", "step": 200_000}
    measured = np.array([-176.6667, 261.0582])  # our random policy, the authors' expert (measured, not read off)
    assert report.paper_columns(lunar, measured) == ("-0.399 [-0.795, -0.052]", "0.500 [0.250, 0.750]")


def test_without_the_authors_references_ours_stays_on_our_scale(monkeypatch: pytest.MonkeyPatch) -> None:
    row = {"algorithm": "cbirl", "domain": "lunar-lander", "step": 200_000, "trajectories": 1, "subsample": 10}
    monkeypatch.setitem(paper.results()["references"], "lunar-lander", None)
    assert report.paper_columns(row, np.array([0.0, 100.0])) == ("-0.399 [-0.795, -0.052]", "?")


def test_report_of_an_empty_folder_is_a_clean_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["report", str(tmp_path)]) == 2
    assert "no finished jobs to report" in capsys.readouterr().err


def test_provenance_names_the_algorithms_whose_code_differs_between_commits() -> None:
    from benchmark.reporting.report import provenance

    spec = json.dumps({"domain": "acrobot", "dataset_sha256": "x"})
    records = pd.DataFrame(
        {
            "job_id": ["a", "b", "c", "d"],
            "label": ["a", "b", "c", "d"],
            "status": ["done"] * 4,
            "algorithm": ["cbirl", "cbirl", "rl", "rl"],
            "commit": ["c1", "c2", "c1", "c2"],
            "dirty": [False] * 4,
            "versions": [json.dumps({"torch": "2"})] * 4,
            "spec": [spec] * 4,
            "code": ["same", "same", "old", "new"],
        }
    )
    assert provenance(records)["code_differs"] == ["rl"]
    assert provenance(records[records["algorithm"] == "cbirl"])["code_differs"] == []


def test_missing_jobs_read_as_one_line_per_task_and_missing_seeds() -> None:
    def job(task: str, algorithm: str, seed: int) -> dict[str, object]:
        return {"label": f"{task} {algorithm} seed {seed}", "task": task, "algorithm": algorithm, "seed": seed}

    planned = {f"{t}-{a}-{s}": job(t, a, s) for t in ("k5", "k1", "k2") for a in ("cbirl", "bco") for s in range(5)}
    missing = {
        job_id: entry
        for job_id, entry in planned.items()
        if (entry["task"] == "k2" and entry["seed"] == 4)
        or (entry["task"] != "k2" and entry["seed"] != 2 and job_id != "k1-cbirl-0")
    }
    assert report.missing_jobs(missing, planned) == [
        "k5: seeds 0-1, 3-4 of every algorithm",  # in the plan's order of tasks, not sorted by name
        "k1: seeds 0-1, 3-4 of bco",
        "k1: seeds 1, 3-4 of cbirl",
        "k2: seed 4 of every algorithm",
    ]


def test_fewer_seeds_names_each_short_algorithm_with_its_count() -> None:
    final = pd.DataFrame(
        {
            "task": ["hc", "hc", "hc", "mc", "mc"],
            "algorithm": ["cbirl", "gail", "bco", "cbirl", "gail"],
            "seeds": [5, 1, 3, 2, 2],
        }
    )
    assert report.fewer_seeds(final, {}) == ["gail on hc: 1 seed, others 5", "bco on hc: 3 seeds, others 5"]


def test_fewer_seeds_than_others_by_the_suites_plan_are_not_an_incomplete_result() -> None:
    # The suite planned 5 seeds of cbirl and 3 of bco and gail on hc; gail has run only 1 of its 3.
    final = pd.DataFrame(
        {"task": ["hc"] * 3, "algorithm": ["cbirl", "gail", "bco"], "seeds": [5, 1, 3], "privileged": [0, 1, 0]}
    )
    plan = {"cbirl": range(5), "gail": range(3), "bco": range(3)}
    planned = {f"{a}{s}": {"task": "hc", "algorithm": a, "seed": s} for a, seeds in plan.items() for s in seeds}
    assert report.fewer_seeds(final, planned) == ["gail on hc: 1 seed, others 5"]
    assert report.seed_counts(final) == "5 for cbirl; 3 for bco; 1 for gail*"
    two_tasks = pd.concat([final, final.assign(task="mc", seeds=[5, 3, 3])])
    assert report.seed_counts(two_tasks) == "5 for cbirl; 3 for bco; 1-3 for gail*"
    assert report.seed_counts(final.assign(seeds=3)) == ""


def test_a_resumed_jobs_cost_counts_the_seconds_before_its_checkpoint() -> None:
    # Job "a" ran 100 s to its checkpoint at step 20, was killed, and resumed for 50 s of training and 10 of
    # evaluation; job "b" ran once for 70 s. Each has one row per evaluation step, its wall time so far.
    rows = pd.DataFrame(
        {
            "job_id": ["a", "a", "a", "b", "b"],
            "task": ["mc"] * 5,
            "step": [10, 20, 30, 10, 20],
            "wall_time": [40.0, 100.0, 160.0, 30.0, 70.0],
        }
    )
    records = pd.DataFrame(
        {
            "job_id": ["a", "b"],
            "algorithm": ["cbirl", "cbirl"],
            "train_seconds": [50.0, 60.0],
            "eval_seconds": [10.0, 10.0],
            "resumed_from": [20, 0],
        }
    )
    cost = report.job_cost(rows, records).iloc[0]
    assert cost["jobs"] == 2
    assert cost["CPU-hours"] == pytest.approx((160 + 70) / 3600)
    assert cost["minutes per job"] == pytest.approx((160 + 70) / 2 / 60)


def test_provenance_counts_one_job_in_the_singular(results: Path, tmp_path: Path) -> None:
    one = tmp_path / "results"
    shutil.copytree(results, one)
    kept, *others = sorted(one.glob("*.parquet"))  # one finished job; the others, failed ones too, removed
    for path in others + [p for p in (one / "_jobs").glob("*.parquet") if p.name != kept.name]:
        path.unlink()
    out = tmp_path / "report"
    report.render(report.build(one, reps=50, generated="fixed"), out)
    text = (out / "report.md").read_text()
    assert "(1 job)" in text and ": 1 job\n" in text and "1 jobs" not in text
    assert "(1 job)" in (out / "report.html").read_text()


def test_a_folder_holding_another_suites_jobs_is_reported_under_its_own_suite(results: Path, tmp_path: Path) -> None:
    from benchmark.results.store import Store
    from benchmark.suites.spec import Job

    shared = tmp_path / "results"
    shutil.copytree(results, shared)
    jobs = load_suite(results.parent / "suite.yaml").jobs  # the same specs, so the same jobs, of another suite
    Store(shared).write_plan([Job("the-other-suite", job.spec, job.task) for job in jobs])
    assert report.build(shared, reps=50, generated="fixed").suite == "the-other-suite"
    assert report.build(results, reps=50, generated="fixed").suite == "report-test"


def test_rows_of_several_commits_say_why_they_stand_together_or_which_are_stale() -> None:
    assert mixed_commits(1, [], Counter(current=3)) == ""
    assert mixed_commits(3, [], Counter(current=2, equivalent=4)) == (
        "rows of 3 commits stand together: 2 jobs by this checkout's code, 4 jobs by code recorded as equivalent to "
        "it (reruns of some of them by this code matched bit for bit: benchmark/results/equivalent_code.json), so none "
        "needs a rerun"
    )
    stale = mixed_commits(2, [], Counter(current=1, stale=1))
    assert "stand together" not in stale and "1 job by other code (stale" in stale
    assert mixed_commits(2, ["rl"], Counter(current=1, stale=1)) == "code differs between those commits for: rl"
    # two fingerprints, both recorded as equivalent to this checkout's code: nothing is owed a rerun
    assert mixed_commits(2, ["rl"], Counter(equivalent=3)) == (
        "rows of 2 commits stand together: 3 jobs by code recorded as equivalent to it (reruns of some of them by this "
        "code matched bit for bit: benchmark/results/equivalent_code.json), so none needs a rerun"
    )


def test_each_tasks_scale_is_read_back_from_its_own_rows() -> None:
    """The authors' curve is drawn on the scale each task's rows were scaled with (our expert's or the authors'),
    not on one per domain: two tasks of one domain with different references give their own back."""
    returns = np.array([-200.0, -150.0, -110.0])
    rows = pd.DataFrame(
        {
            "task": ["ours"] * 3 + ["authors"] * 3 + ["flat"] * 2,
            "return": [*returns, *returns, -200.0, -200.0],
            "scaled_return": [*((returns + 200) / 80.5), *((returns + 200) / 97.0), 0.0, 0.0],
        }
    )
    found = report.scale_references(rows)
    assert set(found) == {"ours", "authors"}  # a task whose rows all return the same tells nothing
    np.testing.assert_allclose(found["ours"], (-200.0, -119.5))
    np.testing.assert_allclose(found["authors"], (-200.0, -103.0))


# Deuteranopia in linear RGB (Machado, Oliveira and Fernandes 2009, severity 1), the commonest colour-vision deficiency.
DEUTERANOPIA = np.array(
    [[0.367322, 0.860646, -0.227968], [0.280085, 0.672501, 0.047413], [-0.01182, 0.04294, 0.968881]]
)


def as_deuteranope_sees(color: str) -> np.ndarray:
    srgb = np.array([int(color[i : i + 2], 16) for i in (1, 3, 5)]) / 255
    linear = np.where(srgb <= 0.04045, srgb / 12.92, ((srgb + 0.055) / 1.055) ** 2.4)
    seen = np.clip(DEUTERANOPIA @ linear, 0, 1)
    return np.where(seen <= 0.0031308, 12.92 * seen, 1.055 * seen ** (1 / 2.4) - 0.055)


def test_every_method_keeps_one_look_that_a_deuteranope_tells_from_the_others_of_its_line_style() -> None:
    from benchmark.reporting.style import BUILTIN, style

    looks = {name: style(name) for name in BUILTIN}
    assert len({(look.color, look.linestyle) for look in looks.values()}) == len(looks)
    for a in BUILTIN:
        for b in BUILTIN:
            if a < b and looks[a].linestyle == looks[b].linestyle:
                seen = np.linalg.norm(as_deuteranope_sees(looks[a].color) - as_deuteranope_sees(looks[b].color))
                assert seen > 0.25, (a, b)
    seen = as_deuteranope_sees(looks["cbirl"].color) - as_deuteranope_sees(looks["gaifo-paper"].color)
    assert np.linalg.norm(seen) > 0.5  # the paper's pair, far apart
    assert style("cbirl*") == looks["cbirl"] and style("gaifo-paper†") == looks["gaifo-paper"]  # marks kept apart
    assert style("cbirl[tau=0.5]").color == looks["cbirl"].color and style("cbirl[tau=0.5]") != looks["cbirl"]
    assert style("my-plugin") == style("my-plugin") and style("my-plugin") not in looks.values()


def scored(task: str, algorithm: str, iqm: float, seeds: int = 5) -> dict[str, object]:
    """A row of a report's final-scores frame, its interval 0.1 either side of its IQM."""
    return {"task": task, "algorithm": algorithm, "iqm": iqm, "iqm lo": iqm - 0.1, "iqm hi": iqm + 0.1,
            "seeds": seeds, "privileged": False, "sees_more": False}  # fmt: skip


def test_the_summary_judges_cbirl_against_the_best_other_method_by_intervals() -> None:
    from types import SimpleNamespace

    from benchmark.reporting.summary import against_best_other

    final = pd.DataFrame(
        [
            scored("a", "cbirl", 0.9), scored("a", "gaifo", 0.5), scored("a", "bco", 0.2),  # ahead of a's best other
            scored("a", "waifo", 1.0, seeds=2),  # still running: not a's best other, as `best` does not rank it
            scored("b", "cbirl", 0.3), scored("b", "bco", 0.8), scored("b", "bc", 1.0) | {"privileged": True},  # behind
            scored("c", "cbirl", 0.6), scored("c", "gaifo", 0.7),  # their intervals overlap
            scored("d", "cbirl", 0.9, seeds=3), scored("d", "gaifo", 0.1),  # too few runs to judge
            scored("e", "gaifo", 0.4), scored("e", "expert", 1.0),  # no cbirl
        ]
    )  # fmt: skip
    assert against_best_other(SimpleNamespace(final=final, versus=pd.DataFrame())) == (
        "cbirl against the best other observation-only method of each task: ahead on 1, behind on 1, their 95% CIs "
        "overlapping on 1 of 3 tasks; not judged on 1 (under 5 seeds a side)."
    )
    # Beside references (`--with`), the summary judges the user's own methods instead: here cbirl is the best other.
    mine = pd.concat([final, pd.DataFrame([scored("a", "mine", 0.2), scored("c", "mine", 0.75)])])
    assert against_best_other(SimpleNamespace(final=mine, versus=pd.DataFrame({"yours": ["mine", "random"]}))) == (
        "mine against the best other observation-only method of each task: ahead on 0, behind on 1, their 95% CIs "
        "overlapping on 1 of 2 tasks."
    )


def test_the_summary_does_not_crown_a_method_best_on_fewer_seeds_than_an_interval_needs() -> None:
    from types import SimpleNamespace

    from benchmark.reporting.summary import best

    final = pd.DataFrame(
        [
            scored("a", "gaifo", 0.5), scored("a", "waifo", 0.9, seeds=1), scored("a", "bco", 0.7, seeds=2),  # running
            scored("b", "gaifo", 0.4, seeds=3), scored("b", "bco", 0.6, seeds=3),  # none has 5: ranked among them
        ]
    )  # fmt: skip
    assert best(SimpleNamespace(final=final, tasks=["a", "b"])) == (
        "Best observation-only method by final IQM: a: gaifo 0.50 [0.40, 0.60]; b: bco 0.60 (3 seeds: no CI) "
        "(higher, but not ranked under 5 seeds: waifo on a (1 seed), bco on a (2 seeds))."
    )


def test_a_rows_settings_are_what_its_jobs_ran_with_beyond_the_algorithms_defaults() -> None:
    from algorithms.common.sb3 import LearnerParams
    from benchmark.suites.spec import spec_params

    defaults = spec_params(LearnerParams())
    tuned = defaults | {"learner": "DQN", "hyperparameters": {f"k{i}": i for i in range(5)}}
    rows = pd.DataFrame({"task": ["t", "t", "t"], "algorithm": ["rl", "rl-dqn", "rl-dqn"], "job_id": ["a", "b", "c"]})
    records = pd.DataFrame(
        {
            "job_id": ["a", "b", "c"],
            "spec": [json.dumps({"algorithm": "rl", "params": p}) for p in (defaults, tuned, tuned)],
        }
    )
    assert report.settings(rows, records) == {("t", "rl"): "", ("t", "rl-dqn"): 'hyperparameters: 5 set, learner="DQN"'}


def test_every_text_of_every_figure_lies_inside_its_figure(
    results: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The one-task report's figures keep their labels and legends whole: a legend of four columns under a single
    panel was once wider than the figure and cut off at both sides."""
    from matplotlib.figure import Figure

    from benchmark.reporting import figures

    cut: list[tuple[str, str]] = []
    savefig = Figure.savefig

    def checked(fig: Figure, path: Path, **kwargs: object) -> None:
        fig.canvas.draw()  # lays the figure out, as savefig will
        drawn = fig.get_tightbbox(fig.canvas.get_renderer())  # inches: what is drawn, legends and labels included
        width, height = fig.get_size_inches()
        if drawn.x0 < -0.01 or drawn.y0 < -0.01 or drawn.x1 > width + 0.01 or drawn.y1 > height + 0.01:
            cut.append((Path(path).name, f"{drawn} outside {width} x {height} inches"))
        savefig(fig, path, **kwargs)

    monkeypatch.setattr(Figure, "savefig", checked)
    built = report.build(results, reps=200, generated="fixed")
    assert len(built.tasks) == 1
    assert figures.draw(built, tmp_path)
    assert not cut, cut

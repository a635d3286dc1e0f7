"""Suite validation: every class of error is refused with the file, the line and the key."""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import Field

from benchmark.plugin.protocol import Params
from benchmark.suites.spec import SuiteError, load_suite, spec_params

VALID = """\
name: check
seeds: 2
evaluation: {every: 100, episodes: 2}
tasks:
  - domain: mountain-car
    budget: 200
    demonstrations: {trajectories: 1, subsample: 10}
algorithms:
  random: {}
  rl:
    params: {learner: DQN}
    per_domain: {mountain-car: {n_envs: 2}}
    demonstrations: {subsample: 1}
"""


def problems(tmp_path: Path, text: str) -> list[str]:
    path = tmp_path / "suite.yaml"
    path.write_text(text)
    with pytest.raises(SuiteError) as caught:
        load_suite(path)
    return [str(p) for p in caught.value.problems]


def test_valid_suite_expands_into_jobs(tmp_path: Path) -> None:
    path = tmp_path / "suite.yaml"
    path.write_text(VALID)
    suite = load_suite(path)
    assert len(suite.jobs) == 4  # 1 task x 2 algorithms x 2 seeds
    rl = next(j for j in suite.jobs if j.spec["algorithm"] == "rl" and j.spec["seed"] == 1)
    assert rl.spec["params"]["learner"] == "DQN" and rl.spec["params"]["n_envs"] == 2  # per_domain merged
    # the per-algorithm override, and the demonstration seed 1 imitates, recorded in the spec
    expected = {"trajectories": 1, "subsample": 1, "selection": "by-seed", "keep": "every-kth", "indices": [1]}
    assert rl.spec["demonstrations"] == expected
    assert len({j.id for j in suite.jobs}) == 4


def test_an_override_that_gives_more_than_the_task_is_marked_and_selection_can_be_fixed(tmp_path: Path) -> None:
    path = tmp_path / "suite.yaml"
    path.write_text(
        VALID.replace("    demonstrations: {subsample: 1}", "    demonstrations: {subsample: 1, selection: first}")
    )
    jobs = load_suite(path).jobs
    assert {(j.spec["algorithm"], j.sees_more) for j in jobs} == {("rl", True), ("random", False)}
    assert {j.spec["seed"]: j.spec["demonstrations"]["indices"] for j in jobs if j.spec["algorithm"] == "rl"} == {
        0: [0],
        1: [0],
    }
    coarser = VALID.replace("    demonstrations: {subsample: 1}", "    demonstrations: {subsample: 20}")
    path.write_text(coarser)
    assert not any(j.sees_more for j in load_suite(path).jobs)  # less than the task gives is not more


def test_per_domain_demonstrations_override_the_algorithms_and_are_blamed_by_their_key(tmp_path: Path) -> None:
    path = tmp_path / "suite.yaml"
    per_domain = "    per_domain: {mountain-car: {n_envs: 2, demonstrations: {subsample: 5, keep: authors}}}"
    path.write_text(VALID.replace("    per_domain: {mountain-car: {n_envs: 2}}", per_domain))
    rl = next(j for j in load_suite(path).jobs if j.spec["algorithm"] == "rl")
    assert (rl.spec["demonstrations"]["subsample"], rl.spec["demonstrations"]["keep"]) == (5, "authors")
    assert rl.spec["params"]["n_envs"] == 2 and "demonstrations" not in rl.spec["params"]
    path.write_text(VALID.replace("    per_domain: {mountain-car: {n_envs: 2}}", per_domain.replace("5", "0")))
    key = r"suite.yaml:12: algorithms.rl.per_domain.mountain-car.demonstrations.subsample"
    with pytest.raises(SuiteError, match=key):
        load_suite(path)


def test_task_settings_name_the_task_and_enter_the_job(tmp_path: Path) -> None:
    path = tmp_path / "suite.yaml"
    settings = "    demonstrations: {trajectories: 1, subsample: 10, keep: authors}\n    episode_end: termination"
    path.write_text(VALID.replace("    demonstrations: {trajectories: 1, subsample: 10}", settings))
    job = next(j for j in load_suite(path).jobs if j.spec["algorithm"] == "random")
    assert job.task == "mountain-car n1 k10 authors termination"
    assert job.spec["episode_end"] == "termination" and job.label.startswith("mountain-car n1 k10 authors termination")


def test_the_authors_expert_is_a_named_task_setting_with_its_own_dataset(tmp_path: Path) -> None:
    from benchmark.data import datasets
    from benchmark.execution.harness import run_job

    path = tmp_path / "suite.yaml"
    path.write_text(VALID.replace("  - domain: mountain-car\n", "  - domain: mountain-car\n    expert: authors\n"))
    authors = next(j for j in load_suite(path).jobs if j.spec["algorithm"] == "random")
    path.write_text(VALID)
    ours = next(j for j in load_suite(path).jobs if j.spec["algorithm"] == "random")
    assert authors.task == "mountain-car n1 k10 authors-expert"
    assert authors.label == "mountain-car n1 k10 authors-expert random seed 0"
    assert authors.spec["expert"] == "authors" and "expert" not in ours.spec  # the default leaves stored ids alone
    assert authors.spec["dataset_sha256"] == datasets.load("mountain-car", expert="authors").digest
    assert authors.spec["dataset_sha256"] != ours.spec["dataset_sha256"]
    assert run_job(authors).status == "done"  # the harness loads the dataset the job names (its digest is checked)
    assert problems(
        tmp_path, VALID.replace("  - domain: mountain-car\n", "  - domain: mountain-car\n    expert: theirs\n")
    ) == [f"{path}:6: tasks[0].expert: Input should be 'ours' or 'authors'"]
    both = "  - domain: mountain-car\n    expert: authors\n    dataset: minari/x\n"
    assert problems(tmp_path, VALID.replace("  - domain: mountain-car\n", both)) == [
        f"{path}:6: tasks[0].expert: a task's own `dataset` has its own expert: give one of the two"
    ]


def test_an_algorithm_variant_runs_a_registered_algorithm_under_its_own_label(tmp_path: Path) -> None:
    path = tmp_path / "suite.yaml"
    path.write_text(VALID.replace("  random: {}", "  rl-a2c: {algorithm: rl, params: {learner: A2C}}"))
    variant = next(j for j in load_suite(path).jobs if j.spec["algorithm"] == "rl-a2c")
    assert variant.spec["plugin"] == "rl" and variant.spec["params"]["learner"] == "A2C"
    path.write_text(VALID.replace("  random: {}", "  mine: {algorithm: nothing-by-this-name}"))
    assert any(":9: algorithms.mine.algorithm: unknown algorithm" in p for p in problems(tmp_path, path.read_text()))


@pytest.mark.parametrize(
    ("old", "new", "line", "key", "words"),
    [
        ("    budget: 200", "    bugdet: 200", 6, "tasks[0].bugdet", "Extra inputs"),  # unknown key
        ("    budget: 200", "    budget: lots", 6, "tasks[0].budget", "integer"),  # wrong type
        ("    budget: 200", "    budget: 0", 6, "tasks[0].budget", "greater than 0"),  # non-positive budget
        ("subsample: 10}", "subsample: 0}", 7, "tasks[0].demonstrations.subsample", "greater than 0"),
        ("seeds: 2", "seeds: 0", 2, "seeds", "greater than 0"),
        ("  - domain: mountain-car", "  - domain: mountain-bike", 5, "tasks[0].domain", "unknown domain"),
        ("  random: {}", "  randmo: {}", 9, "algorithms.randmo", "unknown algorithm"),
        ("{trajectories: 1,", "{trajectories: 99,", 7, "tasks[0].demonstrations.trajectories", "holds 20"),
        ("{every: 100,", "{every: 1000,", 3, "evaluation.every", "exceeds"),
        ("{learner: DQN}", "{learner: DQN, gamma: 0.9}", 11, "algorithms.rl.params.gamma", "Extra inputs"),
        ("{n_envs: 2}", "{n_envs: two}", 12, "algorithms.rl.per_domain.mountain-car.n_envs", "integer"),
        ("name: check", "name: check\nname: again", 2, "name", "duplicate key"),
        ("{subsample: 1}", "{subsample: 900}", 13, "algorithms.rl.demonstrations.subsample", "exceeds the horizon"),
    ],
)
def test_each_error_names_file_line_and_key(
    tmp_path: Path, old: str, new: str, line: int, key: str, words: str
) -> None:
    assert old in VALID
    found = problems(tmp_path, VALID.replace(old, new, 1))
    expected = f"{tmp_path / 'suite.yaml'}:{line}: {key}: "
    assert any(p.startswith(expected) and words in p for p in found), found


def test_missing_key_points_at_its_parent(tmp_path: Path) -> None:
    found = problems(tmp_path, VALID.replace("    budget: 200\n", ""))
    assert any(":5: tasks[0].budget: Field required" in p for p in found), found


def test_broken_yaml_is_a_clean_error(tmp_path: Path) -> None:
    found = problems(tmp_path, "name: x\ntasks: [\n")
    assert found and "not valid YAML" in found[0] and ":3" in found[0]


def test_yaml_tags_are_not_executed(tmp_path: Path) -> None:
    found = problems(tmp_path, "name: !!python/object/apply:os.system ['true']\n")
    assert "not valid YAML" in found[0]


def test_job_id_changes_with_the_spec(tmp_path: Path) -> None:
    path = tmp_path / "suite.yaml"
    path.write_text(VALID)
    before = {j.id for j in load_suite(path).jobs}
    path.write_text(VALID.replace("budget: 200", "budget: 300"))
    after = {j.id for j in load_suite(path).jobs}
    assert before.isdisjoint(after)


def test_a_typo_in_sb3_keywords_or_parameters_is_refused_with_the_closest_name(tmp_path: Path) -> None:
    found = problems(
        tmp_path,
        VALID.replace(
            "    params: {learner: DQN}",
            "    params: {learner: DQN, hyperparameters: {learning_strats: 5, policy_kwargs: {net_arc: [8]}}}",
        ).replace("  random: {}", "  cbirl: {params: {tua: 0.5}}"),
    )
    assert found == [
        "%s:9: algorithms.cbirl.params.tua: Extra inputs are not permitted (did you mean 'tau'?)"
        % (tmp_path / "suite.yaml"),
        "%s:11: algorithms.rl.params.hyperparameters.learning_strats: DQN takes no keyword 'learning_strats' "
        "(did you mean 'learning_starts'?)" % (tmp_path / "suite.yaml"),
        "%s:11: algorithms.rl.params.hyperparameters.policy_kwargs.net_arc: DQN's DQNPolicy takes no keyword "
        "'net_arc' (did you mean 'net_arch'?)" % (tmp_path / "suite.yaml"),
    ]
    assert problems(tmp_path, VALID.replace("{learner: DQN}", "{learner: DQN, hyperparameters: {seed: 3}}")) == [
        f"{tmp_path / 'suite.yaml'}:11: algorithms.rl.params.hyperparameters.seed: set by the harness, not a "
        "hyperparameter"
    ]
    assert problems(tmp_path, "evaluaton: {every: 100}\n" + VALID)[-1] == (
        f"{tmp_path / 'suite.yaml'}:1: evaluaton: Extra inputs are not permitted (did you mean 'evaluation'?)"
    )


def test_valid_but_suspicious_suites_get_warnings_and_a_non_domain_in_per_domain_stays_an_error(tmp_path: Path) -> None:
    path = tmp_path / "suite.yaml"
    suspicious = (
        VALID.replace("seeds: 2", "seeds: 1")
        .replace("every: 100", "every: 150")
        .replace("subsample: 10}", "subsample: 150}")
        .replace("{mountain-car: {n_envs: 2}}", "{mountain-car: {n_envs: 2}, acrobot: {n_envs: 4}}")
    )
    path.write_text(suspicious)
    warnings = [str(w).split(": ", 1)[1] for w in load_suite(path).warnings]
    assert warnings == [
        "algorithms.rl.per_domain.acrobot: no task uses domain 'acrobot': ignored",
        "seeds: one seed: no interval or spread can be told from it",
        "evaluation.every: 150 does not divide task 0's budget of 200: its last evaluation is 50 steps after the one "
        "before",
        "tasks[0].demonstrations.subsample: subsample 150 leaves 2 states of a demonstration",
    ]
    assert problems(tmp_path, suspicious.replace("acrobot: {n_envs: 4}", "acrobat: {n_envs: 4}")) == [
        f"{path}:12: algorithms.rl.per_domain.acrobat: 'acrobat' is no domain (did you mean 'acrobot'?)"
    ]


def test_like_takes_a_suites_tasks_evaluation_and_seeds_where_none_are_given(tmp_path: Path) -> None:
    path = tmp_path / "mine.yaml"
    path.write_text("name: mine\nlike: cbirl-paper-fast\nalgorithms:\n  random: {}\n")
    mine, shipped = load_suite(path), load_suite("cbirl-paper-fast")
    assert mine.spec.tasks == shipped.spec.tasks and mine.spec.evaluation == shipped.spec.evaluation
    shipped_random = {j.id for j in shipped.jobs if j.spec["algorithm"] == "random"}
    assert {j.id for j in mine.jobs} == shipped_random  # the very jobs of the shipped suite: comparable row by row
    path.write_text("name: mine\nlike: cbirl-paper-fast\nseeds: [7]\nalgorithms:\n  random: {}\n")
    assert {j.spec["seed"] for j in load_suite(path).jobs} == {7}  # what it gives itself stands
    path.write_text("name: mine\nlike: no-such-suite\nalgorithms:\n  random: {}\n")
    with pytest.raises(SuiteError, match=r"mine.yaml:2: like: no such file"):
        load_suite(path)


def test_like_gives_a_learner_based_method_the_references_learners_unless_it_sets_its_own(tmp_path: Path) -> None:
    path = tmp_path / "mine.yaml"
    path.write_text(
        "name: mine\nlike: cbirl-paper-fast\nalgorithms:\n  gaifo: {}\n  bc: {}\n"
        "  waifo: {learners: own}\n  pwil: {per_domain: {acrobot: {n_envs: 2}}}\n"
    )
    mine, shipped = load_suite(path), load_suite("cbirl-paper-fast")
    gaifo = [{j.id for j in suite.jobs if j.spec["algorithm"] == "gaifo"} for suite in (mine, shipped)]
    assert gaifo[0] == gaifo[1]  # the very jobs of the shipped gaifo, which has the references' learners
    learners = {(j.spec["algorithm"], j.spec["domain"]): j.spec["params"].get("learner") for j in mine.jobs}
    assert learners["gaifo", "mountain-car"] == "DQN" and learners["gaifo", "acrobot"] == "PPO"  # as shipped `rl`
    assert learners["waifo", "mountain-car"] == "PPO"  # its own: the default learner
    assert learners["pwil", "mountain-car"] == "DQN" and learners["pwil", "acrobot"] == "PPO"
    pwil_acrobot = next(j for j in mine.jobs if j.spec["algorithm"] == "pwil" and j.spec["domain"] == "acrobot")
    assert pwil_acrobot.spec["params"]["n_envs"] == 2 and pwil_acrobot.spec["params"]["hyperparameters"] == {}
    assert learners["bc", "acrobot"] is None  # no learner to give
    # a suite of one of the shipped suite's domains is given that domain's learner alone, and warns of nothing
    acrobot = "  - {domain: acrobot, budget: 60000}\n"
    path.write_text(f"name: mine\nlike: cbirl-paper-fast\ntasks:\n{acrobot}algorithms:\n  gaifo: {{}}\n")
    one = load_suite(path)
    assert {j.spec["params"]["learner"] for j in one.jobs} == {"PPO"} and not one.warnings


def test_a_parameter_added_as_omit_at_default_enters_the_spec_only_when_set() -> None:
    """So that adding a parameter to an algorithm leaves its stored jobs' ids as they were."""

    class Before(Params):
        lr: float = 1e-3

    class After(Before):
        precision: str = Field("float32", json_schema_extra={"omit_at_default": True})

    assert spec_params(After()) == spec_params(Before()) == {"lr": 1e-3}
    assert spec_params(After(precision="float64")) == {"lr": 1e-3, "precision": "float64"}

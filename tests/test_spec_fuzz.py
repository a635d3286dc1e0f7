"""Property-based: whatever YAML a user writes, the loader gives a valid suite or a clean SuiteError, never a
traceback; the CLI prints `error:` with the file and exits 2."""

from __future__ import annotations

import tempfile
from pathlib import Path

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from benchmark import cli
from benchmark.suites.spec import SuiteError, load_suite

KEYS = ["name", "seeds", "evaluation", "every", "episodes", "tasks", "domain", "budget", "horizon", "demonstrations",
        "trajectories", "subsample", "algorithms", "params", "per_domain", "algorithm", "random", "rl", "cbirl",
        "mountain-car", "acrobot", "learner", "n_envs", "hyperparameters"]  # fmt: skip
scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-3, 10**6), st.floats(allow_nan=True), st.text(max_size=8),
    st.sampled_from(KEYS),
)  # fmt: skip
values = st.recursive(
    scalars,
    lambda children: (
        st.lists(children, max_size=3) | st.dictionaries(st.sampled_from(KEYS) | scalars, children, max_size=4)
    ),
    max_leaves=12,
)


def mostly(valid: st.SearchStrategy) -> st.SearchStrategy:
    """Usually a valid value, sometimes anything: generation then reaches every stage of validation."""
    return st.tuples(st.integers(0, 9), valid, values).map(lambda drawn: drawn[2] if drawn[0] == 9 else drawn[1])


tasks = st.fixed_dictionaries(
    {
        "domain": mostly(st.sampled_from(["mountain-car", "acrobot"])),
        "budget": mostly(st.integers(100, 20000)),
        "demonstrations": mostly(
            st.fixed_dictionaries({"trajectories": mostly(st.integers(1, 3)), "subsample": mostly(st.integers(1, 20))})
        ),
    },
    optional={"horizon": mostly(st.sampled_from([200, 500]))},
)
params = st.fixed_dictionaries({}, optional={"learner": mostly(st.sampled_from(["PPO", "DQN"]))})
entries = st.fixed_dictionaries(
    {},
    optional={
        "params": mostly(params),
        "per_domain": mostly(st.dictionaries(st.sampled_from(["mountain-car", "acrobot"]), mostly(params), max_size=2)),
        "algorithm": mostly(st.sampled_from(["random", "rl"])),
        "demonstrations": mostly(st.fixed_dictionaries({}, optional={"subsample": mostly(st.integers(1, 20))})),
    },
)
suites = st.fixed_dictionaries(
    {
        "name": mostly(st.sampled_from(["fuzz", "x-1"])),
        "tasks": mostly(st.lists(tasks, min_size=1, max_size=2)),
        "algorithms": mostly(
            st.dictionaries(st.sampled_from(["random", "rl", "cbirl", "bco", "nope"]), entries, min_size=1, max_size=3)
        ),
    },
    optional={
        "seeds": mostly(st.integers(1, 2) | st.lists(st.integers(0, 3), min_size=1, max_size=3, unique=True)),
        "evaluation": mostly(
            st.fixed_dictionaries({"every": mostly(st.integers(50, 100)), "episodes": mostly(st.integers(1, 2))})
        ),
    },
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(document=suites | values)
def test_any_yaml_is_a_valid_suite_or_a_clean_error(document: object) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "suite.yaml"
        path.write_text(yaml.safe_dump(document, sort_keys=False))
        try:
            suite = load_suite(path)
        except SuiteError as error:
            assert str(path) in str(error) and error.problems
        else:
            assert suite.jobs  # a valid suite has something to run


@settings(max_examples=40, deadline=None)
@given(text=st.text(max_size=60))
def test_any_text_through_the_cli_exits_0_or_2_without_traceback(text: str) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "suite.yaml"
        path.write_text(text)
        assert cli.main(["validate", str(path)]) in (0, 2)

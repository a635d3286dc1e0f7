"""The algorithm registry: decorators, entry-point plugins from another distribution, duplicates."""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

import pytest

from benchmark.execution.harness import run_job
from benchmark.plugin import registry
from benchmark.plugin.protocol import Algorithm
from benchmark.suites.spec import load_suite

PLUGIN = '''
import numpy as np
from benchmark.plugin.protocol import Algorithm

class AlwaysRight(Algorithm):
    """Pushes right forever (a throwaway plugin)."""

    def learn(self):
        pass

    def predict(self, observations):
        return np.full(len(observations), 2)
'''


def install_throwaway_distribution(root: Path, name: str, entry: str) -> None:
    """A minimal installed distribution on sys.path: a module and a .dist-info with an entry point."""
    (root / "throwaway_plugin.py").write_text(PLUGIN)
    info = root / "throwaway_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: throwaway-plugin\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[bench.algorithms]\n{name} = {entry}\n")


@pytest.fixture
def plugin_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.syspath_prepend(str(tmp_path))
    importlib.invalidate_caches()
    yield tmp_path
    sys.modules.pop("throwaway_plugin", None)
    registry._registered.pop("always-right", None)


def test_an_entry_point_plugin_is_found_described_and_run(plugin_path: Path) -> None:
    install_throwaway_distribution(plugin_path, "always-right", "throwaway_plugin:AlwaysRight")
    assert "always-right" in registry.names()
    assert "throwaway_plugin" not in sys.modules  # listed without importing it
    info = {i.name: i for i in registry.describe()}["always-right"]
    assert info.origin == "plugin (throwaway-plugin)" and info.target == "throwaway_plugin:AlwaysRight"
    suite = plugin_path / "suite.yaml"
    suite.write_text(
        "name: p\nseeds: 1\nevaluation: {every: 100, episodes: 2}\n"
        "tasks: [{domain: mountain-car, budget: 100}]\nalgorithms: {always-right: {}}\n"
    )
    outcome = run_job(load_suite(suite).jobs[0])
    assert outcome.status == "done" and all(r["return"] == -200.0 for r in outcome.rows)


def test_a_plugin_shadowing_a_builtin_is_refused(plugin_path: Path) -> None:
    install_throwaway_distribution(plugin_path, "random", "throwaway_plugin:AlwaysRight")
    with pytest.raises(registry.RegistryError, match="both built in"):
        registry.get("random")


def test_registering_a_name_twice_is_refused() -> None:
    class Other(Algorithm):
        def learn(self) -> None: ...

        def predict(self, observations):  # type: ignore[no-untyped-def]
            return observations

    registry.get("random")
    with pytest.raises(registry.RegistryError, match="registered twice"):
        registry.register("random")(Other)


def test_an_unknown_name_lists_the_known_ones() -> None:
    with pytest.raises(registry.RegistryError, match=r"known: .*random"):
        registry.get("no-such-algorithm")


def test_a_plugin_that_fails_to_import_is_one_line_and_does_not_break_the_listing(
    plugin_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    install_throwaway_distribution(plugin_path, "always-right", "throwaway_plugin:AlwaysRight")
    (plugin_path / "throwaway_plugin.py").write_text("import no_such_module_anywhere\n")
    with pytest.raises(registry.RegistryError) as caught:
        registry.get("always-right")
    message = str(caught.value)
    assert message == (
        "plugin 'always-right' (entry point 'throwaway_plugin:AlwaysRight' of throwaway-plugin) failed to import: "
        "ModuleNotFoundError: No module named 'no_such_module_anywhere'"
    )
    from benchmark.cli import main

    assert main(["list", "algorithms"]) == 0  # the built-ins are listed, the broken plugin with its error
    out = capsys.readouterr().out
    assert "cbirl" in out and "BROKEN: plugin 'always-right'" in out and "Traceback" not in out
    assert main(["check", "always-right"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "failed to import: ModuleNotFoundError" in err

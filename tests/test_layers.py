"""The layout's rule (benchmark/__init__.py): each stage imports only the stages below it, algorithms/ only the
plugin API and what it stands on, and no module imports itself around a circle. Read statically, every import
counted: at the top, inside functions and under TYPE_CHECKING alike."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# A stage may import itself and the stages of a lower rank, never another of its own rank.
RANKS = {
    "benchmark.provenance": 0,
    "benchmark.data": 1,
    "benchmark.plugin": 2,
    "algorithms": 3,
    "benchmark.suites": 3,
    "benchmark.results": 4,
    "benchmark.execution": 5,
    "benchmark.reporting": 5,
    "benchmark.cli": 6,
}


def stage(module: str) -> str | None:
    """The stage a module belongs to: the longest entry of RANKS it lies in (None: the package roots)."""
    found = [name for name in RANKS if module == name or module.startswith(name + ".")]
    return max(found, key=len, default=None)


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path) -> set[str]:
    """The project's modules (or packages) that a file imports, by absolute name."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            found.add(node.module)
            found |= {f"{node.module}.{alias.name}" for alias in node.names}  # `from pkg import module`
    return {name for name in found if name.split(".")[0] in ("benchmark", "algorithms")}


def project_graph() -> dict[str, set[str]]:
    """Module -> the project's modules it imports (names that are attributes, not modules, dropped)."""
    files = sorted((ROOT / "benchmark").rglob("*.py")) + sorted((ROOT / "algorithms").rglob("*.py"))
    modules = {module_name(path): path for path in files}
    return {name: {i for i in imports(path) if i in modules and i != name} for name, path in modules.items()}


def layer_violations(graph: dict[str, set[str]]) -> list[str]:
    """Every import of a module by one of a stage that may not import it."""
    found = []
    for module, targets in sorted(graph.items()):
        here = stage(module)
        for target in sorted(targets):
            there = stage(target)
            if here is None or there is None or here == there:
                continue
            if RANKS[there] >= RANKS[here]:
                found.append(f"{module} imports {target}")
    return found


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The import circles, one per strongly connected component of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        for target in graph.get(node, ()):
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def test_every_module_has_a_stage() -> None:
    roots = {"benchmark", "algorithms"}
    assert [m for m in project_graph() if stage(m) is None and m not in roots] == []


def test_no_stage_imports_a_later_one() -> None:
    assert layer_violations(project_graph()) == []


def test_no_import_circles() -> None:
    assert circles(project_graph()) == []


def test_the_checks_catch_an_upward_import_and_a_circle() -> None:
    graph = project_graph()
    graph["benchmark.reporting.report"] = graph["benchmark.reporting.report"] | {"benchmark.execution.harness"}
    graph["benchmark.data.domains"] = graph["benchmark.data.domains"] | {"algorithms.gaifo"}
    assert layer_violations(graph) == [
        "benchmark.data.domains imports algorithms.gaifo",
        "benchmark.reporting.report imports benchmark.execution.harness",
    ]
    graph["benchmark.suites.grid"] = graph["benchmark.suites.grid"] | {"benchmark.suites.spec"}
    assert ["benchmark.suites.grid", "benchmark.suites.spec"] in circles(graph)

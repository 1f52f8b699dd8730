"""The package's import graph has no cycles (module-level and function-local imports alike)."""

from __future__ import annotations

import ast
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
ROOTS = {"coroboree": REPO / "coroboree", "coroboree.cli": REPO / "cli"}


def modules() -> dict[str, Path]:
    """Every module of the installed layout (cli/ is coroboree.cli), by dotted name."""
    out = {}
    for prefix, root in ROOTS.items():
        for path in sorted(root.rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join([prefix, *parts])] = path
    return out


def _type_checking_block(node: ast.AST) -> bool:
    return isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)


def imports(path: Path, known: set[str]) -> set[str]:
    """The project modules ``path`` imports anywhere (except under ``if TYPE_CHECKING``)."""
    tree = ast.parse(path.read_text())
    skip = {id(n) for b in ast.walk(tree) if _type_checking_block(b) for n in ast.walk(b)}
    found = set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [f"{node.module}.{a.name}" for a in node.names] + [node.module]
        else:
            continue
        for name in names:
            if name in known:
                found.add(name)
    return found


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` as a list of modules, or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt) :] + [nxt]
            if nxt not in state:
                cycle = visit(nxt)
                if cycle:
                    return cycle
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            cycle = visit(node)
            if cycle:
                return cycle
    return None


def import_graph() -> dict[str, set[str]]:
    mods = modules()
    packages = {name for name, path in mods.items() if path.name == "__init__.py"}
    graph = {}
    for name, path in mods.items():
        # importing a.b.c also runs a/__init__ and a/b/__init__: those edges are not cycles
        graph[name] = {m for m in imports(path, set(mods)) if m not in packages and m != name}
    return graph


def test_the_cycle_finder_finds_a_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_no_import_cycles():
    graph = import_graph()
    mods = modules()
    assert len(graph) > 40
    assert "coroboree.api" in imports(mods["coroboree.cli.main"], set(mods))
    assert find_cycle(graph) is None, " -> ".join(find_cycle(graph) or [])


def test_the_science_does_not_import_the_pipeline_or_the_cli():
    graph = import_graph()
    method = [
        "coroboree.robot.genome",
        "coroboree.method.metrics",
        "coroboree.method.social",
        "coroboree.method.entrainment",
        "coroboree.method.objectives",
        "coroboree.method.analysis",
        "coroboree.robot.control.controller",
        "coroboree.robot.sim.episode",
        "coroboree.robot.sim.compiled",
    ]
    for name in method:
        bad = {
            m
            for m in graph[name]
            if m.startswith(("coroboree.pipeline", "coroboree.cli", "coroboree.api"))
        }
        assert not bad, (name, bad)

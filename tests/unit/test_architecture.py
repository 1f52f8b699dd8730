"""The package's architecture, checked: no import cycles, and no import against the layers.

The layers, bottom to top (a module may import its own layer and those listed for it):

- **foundation** (``errors``, ``seeds``): imports nothing of the project; everything may use
  the error types and the two seed derivations.
- **robot** (``robot/``: genomes, bodies, controllers, the episode loop): the robots
  themselves, built on the foundation only; they know no store, no config, no job.
- **method** and **study** (``method/``, ``study/``): the science as pure functions on arrays
  and tables, and the authors' published data; they use the robots, and from the store only
  ``store.schemas`` (table declarations, no I/O), so that a measure and the table it fills are
  declared once. They never see a store on disk, a config file or a job.
- **store** (``store/``: jobs on disk, schemas, sql, gc): beside the science, on the
  foundation only; it stores tables of any kind without knowing what computes them, and its
  folder layout is known nowhere else.
- **config** (``config/``): TOML files into frozen dataclasses; above the science, since a
  section validates against it (the calibration's loss terms, the bodies' parameters) and
  the algorithms' own settings (``method.evolution.settings``) are loaded into it.
- **report** (``report/``): reads the store and draws, with the science's statistics and
  the config's labels; it runs no job, so never imports the pipeline or the api.
- **pipeline** (``pipeline/``): jobs and their orchestration; everything below it and the
  store (a job's inputs come from the store, its science from method and robot).
- **api** (``api/``): what the CLI calls, typed, one module per family: the pipeline, the
  report, and everything below.
- **cli** (``coroboree.cli``): parses, calls the api, prints; the top, it may import any layer.

An upward import fails ``test_no_import_goes_up_a_layer`` naming ``module -> import``, for
module-level and function-local imports alike (``if TYPE_CHECKING`` blocks excepted).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
ROOTS = {"coroboree": REPO / "coroboree", "coroboree.cli": REPO / "cli"}

FOUNDATION, ROBOT, METHOD, STUDY, STORE, CONFIG = (
    "foundation",
    "robot",
    "method",
    "study",
    "store",
    "config",
)
REPORT, PIPELINE, API, CLI = "report", "pipeline", "api", "cli"
SCHEMAS = "store.schemas"  # a part of the store layer the science may import

#: What each layer may import besides itself.
ALLOWED: dict[str, frozenset[str]] = {
    FOUNDATION: frozenset(),
    ROBOT: frozenset({FOUNDATION}),
    METHOD: frozenset({FOUNDATION, ROBOT, STUDY, SCHEMAS}),
    STUDY: frozenset({FOUNDATION, ROBOT, METHOD, SCHEMAS}),
    STORE: frozenset({FOUNDATION}),
    CONFIG: frozenset({FOUNDATION, ROBOT, METHOD, STUDY}),
    REPORT: frozenset({FOUNDATION, ROBOT, METHOD, STUDY, STORE, CONFIG}),
    PIPELINE: frozenset({FOUNDATION, ROBOT, METHOD, STUDY, STORE, CONFIG}),
    API: frozenset({FOUNDATION, ROBOT, METHOD, STUDY, STORE, CONFIG, REPORT, PIPELINE}),
    CLI: frozenset({FOUNDATION, ROBOT, METHOD, STUDY, STORE, CONFIG, REPORT, PIPELINE, API}),
}
#: Layers by package (the first part after ``coroboree.``) or by top-level module name.
BY_PACKAGE = {
    "errors": FOUNDATION,
    "seeds": FOUNDATION,
    "robot": ROBOT,
    "method": METHOD,
    "study": STUDY,
    "store": STORE,
    "config": CONFIG,
    "report": REPORT,
    "pipeline": PIPELINE,
    "api": API,
    "cli": CLI,
}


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


def _import_nodes(path: Path) -> list[ast.Import | ast.ImportFrom]:
    """The absolute import statements of ``path`` anywhere, except under ``if TYPE_CHECKING``."""
    tree = ast.parse(path.read_text())
    skip = {id(n) for b in ast.walk(tree) if _type_checking_block(b) for n in ast.walk(b)}
    return [
        node
        for node in ast.walk(tree)
        if id(node) not in skip
        and (
            isinstance(node, ast.Import)
            or (isinstance(node, ast.ImportFrom) and node.module and node.level == 0)
        )
    ]


def imports(path: Path, known: set[str]) -> set[str]:
    """The project modules ``path`` imports anywhere (except under ``if TYPE_CHECKING``),
    with the modules of ``from`` statements (their packages' __init__ run too)."""
    found = set()
    for node in _import_nodes(path):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            names = [f"{node.module}.{a.name}" for a in node.names] + [node.module]
        found |= {name for name in names if name in known}
    return found


def imported_modules(path: Path, known: set[str]) -> set[str]:
    """The project modules ``path`` names in its imports: ``from a.b import c`` names
    ``a.b.c`` when that is a module, else ``a.b`` (the package root ``coroboree`` is no
    module of any layer)."""
    found = set()
    for node in _import_nodes(path):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name in known}
            continue
        for a in node.names:
            sub = f"{node.module}.{a.name}"
            if sub in known:
                found.add(sub)
            elif node.module in known:
                found.add(node.module)
    return found - {"coroboree"}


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


def layer_graph() -> dict[str, set[str]]:
    """Module → the project modules it imports, as the layer rule reads them."""
    mods = modules()
    return {name: imported_modules(path, set(mods)) - {name} for name, path in mods.items()}


def layer(module: str) -> str | None:
    """The layer of a module of the tree (None: the package root, or a module no layer owns)."""
    parts = module.split(".")
    if len(parts) < 2:
        return None
    if parts[1] == "store" and len(parts) > 2 and parts[2] == "schemas":
        return SCHEMAS
    return BY_PACKAGE.get(parts[1])


def _home(name: str) -> str:
    """The layer a part of a layer belongs to (store.schemas is the store's)."""
    return STORE if name == SCHEMAS else name


def allowed(source: str, target: str) -> bool:
    """Whether a module of layer ``source`` may import one of layer ``target``."""
    if _home(source) == _home(target):
        return True
    return target in ALLOWED[_home(source)] or _home(target) in ALLOWED[_home(source)]


def violations(graph: dict[str, set[str]]) -> list[str]:
    """Every import of ``graph`` against the layers, as ``module -> import (layer -> layer)``;
    a module no layer owns is one too."""
    out = []
    for module in sorted(graph):
        src = layer(module)
        if src is None:
            if module != "coroboree":
                out.append(f"{module}: in no layer")
            continue
        for target in sorted(graph[module]):
            dst = layer(target)
            if dst is not None and not allowed(src, dst):
                out.append(f"{module} -> {target} ({_home(src)} imports {_home(dst)})")
    return out


# --- the checkers themselves ----------------------------------------------------------------------


def test_the_cycle_finder_finds_a_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_the_layer_checker_names_an_upward_import_and_passes_an_allowed_one():
    fake = {
        "coroboree.method.gaits": {"coroboree.robot.robot", "coroboree.store.schemas.pairs"},
        "coroboree.robot.robot": {"coroboree.store.store", "coroboree.seeds"},
        "coroboree.report.build": {"coroboree.pipeline.plan", "coroboree.config"},
        "coroboree.pipeline.plan": {"coroboree.store.store", "coroboree.config.loading"},
        "coroboree.stray": set(),
    }
    assert violations(fake) == [
        "coroboree.report.build -> coroboree.pipeline.plan (report imports pipeline)",
        "coroboree.robot.robot -> coroboree.store.store (robot imports store)",
        "coroboree.stray: in no layer",
    ]
    assert violations({"coroboree.method.gaits": {"coroboree.robot.robot"}}) == []


def test_from_imports_name_the_module_not_its_package():
    mods = modules()
    uses = imported_modules(mods["coroboree.pipeline.social.pairs"], set(mods))
    assert "coroboree.store.schemas" in uses and "coroboree.store" not in uses


# --- the tree -------------------------------------------------------------------------------------


def test_no_import_cycles():
    graph = import_graph()
    mods = modules()
    assert len(graph) > 40
    assert "coroboree.api" in imports(mods["coroboree.cli.commands.pipeline"], set(mods))
    assert find_cycle(graph) is None, " -> ".join(find_cycle(graph) or [])


def test_no_import_goes_up_a_layer():
    bad = violations(layer_graph())
    assert not bad, "imports against the layers:\n" + "\n".join(bad)


SCIENCE = sorted(m for m in modules() if layer(m) in (METHOD, ROBOT))


def test_every_science_module_is_checked():
    for name in ("calibration", "culture", "sound", "gaits", "equivalence", "social", "metrics"):
        assert f"coroboree.method.{name}" in SCIENCE
    assert "coroboree.method.evolution.settings" in SCIENCE
    assert "coroboree.robot.robot" in SCIENCE and "coroboree.robot.sim.episode" in SCIENCE


@pytest.mark.parametrize("name", SCIENCE)
def test_the_science_imports_no_layer_above_it(name):
    graph = layer_graph()
    bad = violations({name: graph[name]})
    assert not bad, bad


# --- the layout: a folder per family, small modules, a thin api ---------------------------------

MAX_MODULES = 15  # per folder
MAX_LINES = 400  # per module


def package_folders() -> list[Path]:
    return sorted({p.parent for root in ROOTS.values() for p in root.rglob("*.py")})


@pytest.mark.parametrize("folder", package_folders(), ids=lambda p: str(p.relative_to(REPO)))
def test_no_folder_holds_more_than_fifteen_modules(folder):
    modules_here = [p for p in folder.glob("*.py") if p.name != "__init__.py"]
    assert len(modules_here) <= MAX_MODULES, (
        f"{folder.relative_to(REPO)} holds {len(modules_here)} modules: split it by family"
    )


def test_no_module_is_over_four_hundred_lines():
    long = {
        str(p.relative_to(REPO)): n
        for p in (REPO / "coroboree").rglob("*.py")
        if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES
    }
    assert not long, f"modules over {MAX_LINES} lines: {long}"


#: What an api module must not call: it hands a config and a store to the pipeline.
RUNNERS = {"run_jobs", "execute", "execute_batch", "run_graph"}


def test_the_api_runs_no_job_itself():
    bad = []
    for path in sorted((REPO / "coroboree" / "api").glob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Call):
                f = node.func
                name = (
                    f.id
                    if isinstance(f, ast.Name)
                    else f.attr
                    if isinstance(f, ast.Attribute)
                    else ""
                )
                if name in RUNNERS or name.startswith("compute_"):
                    bad.append(f"{path.name}:{node.lineno} calls {name}")
    assert not bad, "the api calls the job runner or a compute function:\n" + "\n".join(bad)

"""The tree reads as the pipeline: imports go down the floors (docs/architecture.md),
never up and never in a circle; files and functions stay a readable size.

The import graph is read from the source with an AST walk, imports inside
functions included. Imports under ``if TYPE_CHECKING:`` are annotations only (they
never run) and are left out, as are names imported from the standard library and
third-party packages."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "dwnb"

# Lowest first. A module may import from its own floor and the floors below it.
FLOORS = (
    ("dwnb._core", "dwnb._version", "dwnb.errors", "dwnb.units", "dwnb.image"),
    ("dwnb.pattern",),
    ("dwnb.mesh",),
    ("dwnb.core",),
    ("dwnb.body",),
    ("dwnb.stages",),
    ("dwnb.canonicalise",),
    ("dwnb.segment",),
    ("dwnb.drape",),
    ("dwnb.dataset",),
    ("dwnb.predict",),
    ("dwnb.pipeline",),
    ("dwnb.widgets",),
    ("dwnb.cli",),
    ("dwnb", "dwnb.__main__"),
)
EXTENSIONS = ("dwnb._core",)  # compiled: no source to walk, imports nothing of dwnb
MAX_FILE_LINES = 600
MAX_FUNCTION_LINES = 120


def _modules() -> dict[str, Path]:
    out = {}
    for f in PACKAGE.rglob("*.py"):
        parts = list(f.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = f
    return out


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or \
        (isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _runtime_imports(tree: ast.AST):
    """Every Import / ImportFrom node outside `if TYPE_CHECKING:` blocks."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            stack.extend(node.orelse)
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        stack.extend(ast.iter_child_nodes(node))


def import_graph() -> dict[str, set[str]]:
    """{module: the dwnb modules it imports at run time}; `from pkg import name` of a
    submodule counts as importing the submodule, of anything else as importing pkg."""
    mods = _modules()
    graph: dict[str, set[str]] = {e: set() for e in EXTENSIONS}
    known = set(mods) | set(EXTENSIONS)
    for name, path in mods.items():
        is_package = path.name == "__init__.py"
        here = name.split(".") if is_package else name.split(".")[:-1]
        deps: set[str] = set()
        for node in _runtime_imports(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ImportFrom):
                base = here[: len(here) - node.level + 1] if node.level else []
                target = ".".join(base + ([node.module] if node.module else []))
                targets = [f"{target}.{a.name}" if f"{target}.{a.name}" in known else target for a in node.names]
            else:
                targets = [a.name for a in node.names]
            for t in targets:
                if t.split(".")[0] != "dwnb":
                    continue
                while t not in known and "." in t:
                    t = t.rsplit(".", 1)[0]
                if t != name:
                    deps.add(t)
        graph[name] = deps
    return graph


def floor_of(module: str) -> int:
    best, index = -1, None
    for i, names in enumerate(FLOORS):
        for n in names:
            if (module == n or module.startswith(n + ".")) and len(n) > best:
                best, index = len(n), i
    if index is None:
        raise AssertionError(f"{module} is on no floor: add its package to FLOORS and docs/architecture.md")
    return index


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    path: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        path.append(m)
        for d in sorted(graph.get(m, ())):
            if state.get(d) == 1:
                return path[path.index(d):] + [d]
            if d not in state:
                found = visit(d)
                if found:
                    return found
        path.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state:
            found = visit(m)
            if found:
                return found
    return None


def test_every_module_is_on_a_floor():
    for m in _modules():
        floor_of(m)


def test_imports_go_down_the_floors():
    graph = import_graph()
    upward = sorted(f"{m} (floor {floor_of(m)}) imports {d} (floor {floor_of(d)})"
                    for m, deps in graph.items() for d in deps if floor_of(d) > floor_of(m))
    assert not upward, "imports that climb a floor:\n" + "\n".join(upward)


def test_no_import_cycles():
    cycle = find_cycle(import_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_the_checks_find_what_they_look_for():
    graph = {"dwnb.a": {"dwnb.b"}, "dwnb.b": {"dwnb.c"}, "dwnb.c": {"dwnb.a"}}
    assert find_cycle(graph) == ["dwnb.a", "dwnb.b", "dwnb.c", "dwnb.a"]
    assert find_cycle({"dwnb.a": {"dwnb.b"}, "dwnb.b": set()}) is None
    assert floor_of("dwnb.pattern.formats") < floor_of("dwnb.mesh.garment") < floor_of("dwnb.core.cloth")
    assert floor_of("dwnb.widgets.show") > floor_of("dwnb.pipeline")
    tree = ast.parse("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import dwnb.x\n"
                     "def f():\n    import dwnb.y\n")
    assert [a.name for n in _runtime_imports(tree) for a in n.names if a.name.startswith("dwnb")] == ["dwnb.y"]


def test_files_and_functions_stay_readable():
    long_files, long_functions = [], []
    for name, path in _modules().items():
        text = path.read_text()
        if text.count("\n") > MAX_FILE_LINES:
            long_files.append(f"{path.relative_to(PACKAGE.parent)}: {text.count(chr(10))} lines")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_FUNCTION_LINES:
                    long_functions.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno} {node.name}: {n} lines")
    assert not long_files, f"files over {MAX_FILE_LINES} lines: {long_files}"
    assert not long_functions, f"functions over {MAX_FUNCTION_LINES} lines: {long_functions}"


@pytest.mark.parametrize("module", ["dwnb.stages", "dwnb.pipeline"])
def test_floors_named_in_the_docs(module):
    doc = (PACKAGE.parent / "docs" / "architecture.md").read_text()
    assert module.split(".")[1] in doc

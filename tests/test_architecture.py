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
    ("dwnb._core", "dwnb._version", "dwnb.errors", "dwnb.units", "dwnb.image", "dwnb.backbone"),
    ("dwnb.pattern",),
    ("dwnb.mesh",),
    ("dwnb.core",),
    ("dwnb.body",),
    ("dwnb.stages",),
    ("dwnb.canonicalise",),
    ("dwnb.drape",),
    ("dwnb.texture",),
    ("dwnb.dataset",),
    ("dwnb.segment",),
    ("dwnb.predict",),
    ("dwnb.pipeline", "dwnb.batch"),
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


def unannotated_parameters(tree: ast.AST) -> list[str]:
    """"line name(params)" for every public function or method (in a public scope: no
    enclosing class is private, and functions inside functions are not walked) with a
    parameter that has no annotation. Dunders are public; self and cls (a method's first
    parameter) are exempt; *args and **kwargs count."""
    found: list[str] = []

    def visit(node: ast.AST, public_scope: bool, in_class: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.ClassDef):
                visit(child, public_scope and not child.name.startswith("_"), True)
            elif isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                name = child.name
                dunder = name.startswith("__") and name.endswith("__")
                if not (public_scope and (dunder or not name.startswith("_"))):
                    continue
                a = child.args
                params = a.posonlyargs + a.args + a.kwonlyargs
                if in_class and params and params[0].arg in ("self", "cls"):
                    params = params[1:]
                bad = [p.arg for p in params if p.annotation is None]
                if a.vararg is not None and a.vararg.annotation is None:
                    bad.append("*" + a.vararg.arg)
                if a.kwarg is not None and a.kwarg.annotation is None:
                    bad.append("**" + a.kwarg.arg)
                if bad:
                    found.append(f"{child.lineno} {name}({', '.join(bad)})")

    visit(tree, True, False)
    return found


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



def test_public_functions_annotate_every_parameter():
    missing = [f"{path.relative_to(PACKAGE.parent)}:{hit}"
               for path in sorted(_modules().values())
               for hit in unannotated_parameters(ast.parse(path.read_text(), str(path)))]
    assert not missing, "public functions with unannotated parameters:\n" + "\n".join(missing)


def test_the_annotation_check_finds_what_it_looks_for():
    source = (
        "def f(a, b: int, *args, c, **kw): pass\n"           # a, *args, c, **kw
        "def g(a: int, /, b: int = 1, *, c: int) -> None: pass\n"
        "def h(x, /): pass\n"                                 # positional-only
        "async def i(y): pass\n"
        "def _private(a): pass\n"
        "def outer(a: int) -> None:\n"
        "    def inner(b): pass\n"                            # not walked: local to a function
        "class C:\n"
        "    def __init__(self, a): pass\n"                   # dunders are public
        "    def m(self, b: int) -> None: pass\n"
        "    @classmethod\n"
        "    def k(cls, c): pass\n"
        "    @staticmethod\n"
        "    def s(x, self): pass\n"                          # only a first self or cls is exempt
        "    def _p(self, d): pass\n"
        "    class Inner:\n"
        "        def n(self, e): pass\n"
        "class _Hidden:\n"
        "    def m(self, f): pass\n"
    )
    assert unannotated_parameters(ast.parse(source)) == [
        "1 f(a, c, *args, **kw)", "3 h(x)", "4 i(y)", "9 __init__(a)", "12 k(c)", "14 s(x, self)", "17 n(e)"]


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

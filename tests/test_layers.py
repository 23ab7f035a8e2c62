"""The package's layers: imports point only down (methods -> harness -> data -> core; analysis -> core),
with no circle, and the bottom layer loads without torch. The top layer (the command line and the run
dispatcher, ``algos.run``) loads a method's module by the registry's name; below it no module imports
by a computed name, and no layer below the methods names them at all."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "algos"
# what each layer may import from besides itself
ALLOWED = {"core": set(), "data": {"core"}, "harness": {"core", "data"}, "methods": {"core", "data", "harness"},
           "analysis": {"core"}, "cli": {"core", "data", "harness", "methods", "analysis"}}
BELOW_METHODS = sorted(layer for layer, allowed in ALLOWED.items() if layer != "methods" and "methods" not in allowed)
DYNAMIC = {"import_module", "__import__"}  # the calls that import a module named by a string


def _module(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _layer(module: str) -> str:
    """A module's layer: the sub-package it lies in; the top (``algos``, its ``cli``, ``run`` and
    ``__main__``) is "cli"."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in ALLOWED else "cli"


def trees() -> dict[str, ast.Module]:
    """Each algos module -> its parsed source."""
    return {_module(path): ast.parse(path.read_text()) for path in PACKAGE.rglob("*.py")}


def dynamic_imports(tree: ast.Module) -> list[str | None]:
    """The modules ``tree`` imports by ``importlib.import_module`` or ``__import__`` (also renamed by
    ``from importlib import import_module as ...``): the literal name, or None for a computed one."""
    calls = DYNAMIC | {a.asname for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
                       and node.module == "importlib" for a in node.names if a.name in DYNAMIC and a.asname}
    found = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        name = node.func.attr if isinstance(node.func, ast.Attribute) else getattr(node.func, "id", None)
        if name in calls:
            first = node.args[0] if node.args else None
            literal = isinstance(first, ast.Constant) and isinstance(first.value, str)
            found.append(first.value if literal else None)
    return found


def methods_named(tree: ast.Module) -> list[str]:
    """The string literals of ``tree`` (docstrings too) that name the methods' package, ``algos.methods``."""
    return [node.value for node in ast.walk(tree)
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and "algos.methods" in node.value]


def imports() -> dict[str, set[str]]:
    """Each algos module -> the algos modules it imports (at the top or inside a function, by an import
    statement or by a literal name to ``importlib.import_module``)."""
    found = {}
    for module, tree in trees().items():
        names = {n for n in dynamic_imports(tree) if n and n.startswith("algos")}
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("algos"):
                names.add(node.module)
                names |= {f"{node.module}.{a.name}" for a in node.names}  # from algos.core import study_plan
            elif isinstance(node, ast.Import):
                names |= {a.name for a in node.names if a.name.startswith("algos")}
        found[module] = names
    return {m: {n for n in names if n in found and n != m} for m, names in found.items()}


def test_the_layers_are_what_the_tree_shows():
    assert {_layer(m) for m in imports()} == set(ALLOWED)
    assert _layer("algos.methods.dpig.batch") == "methods" and _layer("algos.cli") == "cli"
    assert _layer("algos.__main__") == "cli" and _layer("algos.core") == "core" and _layer("algos.run") == "cli"
    assert BELOW_METHODS == ["analysis", "core", "data", "harness"]


def test_imports_point_only_down():
    wrong = sorted(f"{m} imports {n}" for m, names in imports().items() for n in names
                   if _layer(n) != _layer(m) and _layer(n) not in ALLOWED[_layer(m)])
    assert not wrong, wrong


def test_only_the_top_layer_imports_a_module_by_a_computed_name():
    """A computed name (the registry's ``module``) can reach any layer: only the dispatcher may use one."""
    wrong = sorted(m for m, tree in trees().items() if _layer(m) != "cli" and None in dynamic_imports(tree))
    assert not wrong, wrong


def test_no_layer_below_the_methods_names_them():
    wrong = sorted(f"{m}: {text!r}" for m, tree in trees().items() if _layer(m) in BELOW_METHODS
                   for text in methods_named(tree))
    assert not wrong, wrong


def test_the_checks_see_every_way_to_reach_a_module():
    """What the two tests above and the import graph catch, on sources that reach the methods."""
    source = ("import importlib\nfrom importlib import import_module as load\n"
              "def f(m):\n    importlib.import_module(m.module)\n    __import__('algos.methods.bc')\n"
              "    load('algos.methods.gail')\n    return sys.modules['algos.methods.dac']\n")
    tree = ast.parse(source)
    assert dynamic_imports(tree) == [None, "algos.methods.bc", "algos.methods.gail"]
    assert methods_named(tree) == ["algos.methods.bc", "algos.methods.gail", "algos.methods.dac"]
    assert dynamic_imports(ast.parse("import importlib\nimportlib.metadata.version('torch')")) == []


def test_no_import_circle():
    graph = imports()
    state: dict[str, str] = {}

    def visit(m: str, path: list[str]) -> None:
        state[m] = "open"
        for n in sorted(graph[m]):
            if n.startswith(m + "."):  # a package's __init__ re-exporting its own modules
                continue
            assert state.get(n) != "open", " -> ".join([*path, m, n])
            if n not in state:
                visit(n, [*path, m])
        state[m] = "done"

    for m in sorted(graph):
        if m not in state:
            visit(m, [])


def test_the_core_layer_loads_without_torch():
    core = sorted(m for m in imports() if _layer(m) == "core")
    code = f"import sys, importlib; [importlib.import_module(m) for m in {core!r}]; print('torch' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                          cwd=PACKAGE.parent).stdout.strip() == "False"

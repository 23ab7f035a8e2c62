"""The package's layers: imports point only down (methods -> harness -> data -> core; analysis -> core),
with no circle, and the bottom layer loads without torch."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "algos"
# what each layer may import from besides itself
ALLOWED = {"core": set(), "data": {"core"}, "harness": {"core", "data"}, "methods": {"core", "data", "harness"},
           "analysis": {"core"}, "cli": {"core", "data", "harness", "methods", "analysis"}}


def _module(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _layer(module: str) -> str:
    """A module's layer: the sub-package it lies in; the top (``algos``, its ``cli`` and ``__main__``) is "cli"."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in ALLOWED else "cli"


def imports() -> dict[str, set[str]]:
    """Each algos module -> the algos modules it imports (at the top or inside a function)."""
    found = {}
    for path in PACKAGE.rglob("*.py"):
        names = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("algos"):
                names.add(node.module)
                names |= {f"{node.module}.{a.name}" for a in node.names}  # from algos.core import study_plan
            elif isinstance(node, ast.Import):
                names |= {a.name for a in node.names if a.name.startswith("algos")}
        found[_module(path)] = names
    return {m: {n for n in names if n in found and n != m} for m, names in found.items()}


def test_the_layers_are_what_the_tree_shows():
    assert {_layer(m) for m in imports()} == set(ALLOWED)
    assert _layer("algos.methods.dpig.batch") == "methods" and _layer("algos.cli") == "cli"
    assert _layer("algos.__main__") == "cli" and _layer("algos.core") == "core"


def test_imports_point_only_down():
    wrong = sorted(f"{m} imports {n}" for m, names in imports().items() for n in names
                   if _layer(n) != _layer(m) and _layer(n) not in ALLOWED[_layer(m)])
    assert not wrong, wrong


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

"""The package's modules import one way: no import cycle among them, counting the imports
inside functions too (a function-level import must not hide a cycle), and the sweep stack
runs ``_validate -> regions -> sweep -> cli``."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "python" / "monoslip"


def _imports() -> dict[str, set[str]]:
    """Module -> the sibling modules it imports anywhere in its source (``from . import x``,
    ``from .x import y``); ``__init__`` and the ``verification`` subpackage are left out."""
    names = {p.stem for p in PACKAGE.glob("*.py")} | {"_core"}
    graph = {}
    for p in PACKAGE.glob("*.py"):
        if p.stem == "__init__":
            continue
        deps = set()
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                mods = [node.module.split(".")[0]] if node.module else [a.name for a in node.names]
                deps.update(m for m in mods if m in names and m != "__init__")
        graph[p.stem] = deps
    return graph


def _reaches(graph, start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        for d in graph.get(todo.pop(), ()):
            if d not in seen:
                seen.add(d)
                todo.append(d)
    return seen


def test_no_import_cycle_among_the_modules():
    graph = _imports()
    cycles = sorted(m for m in graph if m in _reaches(graph, m))
    assert not cycles, f"modules on an import cycle: {cycles}"


def test_the_sweep_stack_imports_one_way():
    graph = _imports()
    assert _reaches(graph, "_validate") == set()
    assert {"sweep", "sweep_result", "cli"}.isdisjoint(_reaches(graph, "regions"))
    assert "regions" in graph["sweep"] and "cli" not in _reaches(graph, "sweep")
    assert not any("cli" in deps for deps in graph.values())
    # the checker sees a function-level import: the old regions -> sweep one is a cycle
    graph["regions"] = graph["regions"] | {"sweep"}
    assert "regions" in _reaches(graph, "regions")


def test_importing_the_command_line_leaves_the_heavy_libraries_for_later():
    """``import monoslip.cli`` (and so every ``monoslip`` command before it does its work)
    does not import scipy.signal (which pulls in scipy.stats), scipy.interpolate or
    matplotlib: the modules that need them import them where they use them."""
    import subprocess
    import sys

    heavy = ("scipy.signal", "scipy.stats", "scipy.interpolate", "matplotlib")
    code = f"import sys, monoslip.cli; print([m for m in {heavy!r} if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout

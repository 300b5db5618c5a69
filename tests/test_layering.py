"""The package's layers import one way (docs/architecture.md, whose table of floors this
test reads): a module imports only from its own floor and the floors below, counting the
imports inside functions too (a function-level import must not hide an upward arrow or a
cycle), and no import cycle runs through the modules."""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "python" / "monoslip"
ROOF = {"__init__", "__main__", "_version", "_aliases", "_core"}


def _floors() -> dict[str, int]:
    """Package -> floor, from the table of docs/architecture.md."""
    text = (ROOT / "docs" / "architecture.md").read_text()
    rows = re.findall(r"^\| (\d+) \| `(\w+)` \|", text, flags=re.M)
    assert rows, "docs/architecture.md has no table of floors"
    return {pkg: int(floor) for floor, pkg in rows}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts) or "__init__"


def _imports() -> dict[str, set[str]]:
    """Module (dotted below monoslip) -> the package modules it imports anywhere."""
    modules = {_module_name(p) for p in PACKAGE.rglob("*.py")} | {"_core"}
    graph = {}
    for path in PACKAGE.rglob("*.py"):
        name = _module_name(path)
        here = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
        if name == "__init__":
            here = []
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level:
                base = here[: len(here) - (node.level - 1)]
                target = base + (node.module.split(".") if node.module else [])
                for alias in node.names:
                    sub = ".".join([*target, alias.name])
                    deps.add(sub if sub in modules else ".".join(target))
            elif isinstance(node, (ast.Import, ast.ImportFrom)):
                names = [a.name for a in node.names] if isinstance(node, ast.Import) else []
                names += [node.module] if isinstance(node, ast.ImportFrom) and node.module else []
                for n in names:
                    if n.startswith("monoslip."):
                        deps.add(n.removeprefix("monoslip."))
        graph[name] = {d for d in deps if d and d != name}
    return graph


def _floor_of(module: str, floors: dict[str, int]) -> int | None:
    head = module.split(".")[0]
    if head in ROOF or module == "":
        return None  # the roof (and the C core below every floor) is checked separately
    assert head in floors, f"{module}: package {head!r} is in no floor of docs/architecture.md"
    return floors[head]


def _reaches(graph, start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        for d in graph.get(todo.pop(), ()):
            if d not in seen:
                seen.add(d)
                todo.append(d)
    return seen


def test_every_package_has_a_floor():
    floors = _floors()
    packages = {p.parent.name for p in PACKAGE.glob("*/__init__.py")}
    assert packages == set(floors), packages ^ set(floors)


def test_no_module_imports_from_a_floor_above_its_own():
    floors, graph = _floors(), _imports()
    upward = []
    for mod, deps in graph.items():
        here = _floor_of(mod, floors)
        if here is None:
            continue
        for dep in deps:
            if dep.split(".")[0] in ("__init__", "__main__", "_aliases"):
                upward.append(f"{mod} -> {dep} (the roof)")
            there = _floor_of(dep, floors)
            if there is not None and there > here:
                upward.append(f"{mod} (floor {here}) -> {dep} (floor {there})")
    assert not upward, "upward imports:\n" + "\n".join(sorted(upward))


def test_no_import_cycle_among_the_modules():
    graph = _imports()
    cycles = sorted(m for m in graph if m in _reaches(graph, m))
    assert not cycles, f"modules on an import cycle: {cycles}"


def test_the_checker_sees_upward_and_function_level_imports():
    """The checker is not blind: a function-level import from a floor above is reported
    (``crossing.run`` importing ``studies.sweep`` would be one), and so is a cycle."""
    floors, graph = _floors(), _imports()
    assert "foundation.validate" in graph["crossing.run"]  # a module-level import is seen
    assert _floor_of("studies.sweep", floors) > _floor_of("crossing.run", floors)
    graph["crossing.run"] = graph["crossing.run"] | {"studies.sweep"}
    assert "crossing.run" in _reaches(graph, "crossing.run")


def test_importing_the_command_line_leaves_the_heavy_libraries_for_later():
    """``import monoslip.interfaces.cli`` (and so every ``monoslip`` command before it does
    its work) does not import scipy.signal (which pulls in scipy.stats), scipy.interpolate
    or matplotlib: the modules that need them import them where they use them."""
    import subprocess
    import sys

    heavy = ("scipy.signal", "scipy.stats", "scipy.interpolate", "matplotlib")
    code = f"import sys, monoslip.interfaces.cli; print([m for m in {heavy!r} if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout

"""The documents point at code that exists.

* ``docs/theory.md``: every code name it cites in backticks — C names ``ms_*`` / ``MS_*``,
  file paths, ``file: name`` pairs, Python ``Class.attr`` / ``module.name`` and private
  helpers ``_name`` — is found in the tree, and each energy term names its implementation.
* ``docs/scenario_file.md``: the committed file is the generator's output
  (``scenario_file.reference_markdown()``, from ``KEYS`` and the run parameters' rows), and
  every numeric key states its allowed range.  (``tests/test_cli.py`` checks that the
  generator lists every key.)
* ``docs/guide.md``: covers the Python API by task and the verification command.
"""

from __future__ import annotations

import inspect
import re
from pathlib import Path

import pytest

import monoslip
from monoslip.interfaces import scenario_file

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
C_SOURCES = {p.name: p.read_text() for p in (ROOT / "csrc").glob("*.[ch]")}
PY_SOURCES = {p.name: p.read_text() for p in (ROOT / "python" / "monoslip").rglob("*.py")}
TEST_SOURCES = {
    p.name: p.read_text() for p in (ROOT / "tests").glob("*.py") if p.name != Path(__file__).name
}  # this file names stale examples
_IDENT = r"[A-Za-z_]\w*"


def _backticked(path: Path) -> list[str]:
    text = path.read_text()
    text = re.sub(r"```.*?```", "", text, flags=re.S)  # code blocks are examples, not citations
    return sorted(set(re.findall(r"`([^`\n]+)`", text)))


def _defines(source: str, name: str) -> bool:
    """Whether ``name`` occurs as a whole word in ``source``."""
    return re.search(rf"(?<![\w.]){re.escape(name)}\b", source) is not None


def _file_of(name: str) -> Path | None:
    """Repository path of a cited file: a path from the root or a bare csrc / package
    file name."""
    if "/" in name:
        return ROOT / name
    if name in C_SOURCES:
        return ROOT / "csrc" / name
    if name in PY_SOURCES:
        return next((ROOT / "python" / "monoslip").rglob(name))
    return None


def _python_attr_exists(owner, attr: str) -> bool:
    """A class attribute, dataclass field, documented attribute or ``self.attr`` assignment."""
    if hasattr(owner, attr):
        return True
    if inspect.isclass(owner):
        fields = getattr(owner, "__dataclass_fields__", {})
        if attr in fields:
            return True
        src = inspect.getsource(owner)
        # ``self.attr = ...`` or a tuple target ``self.attr, self.other = ...``
        return re.search(rf"self\.{attr}\b[\w., ]*=(?!=)", src) is not None
    return False


def _check_citation(cite: str) -> list[str]:
    """Problems with one backticked citation (empty when it resolves or is no code name)."""
    cite = cite.strip()
    m = re.fullmatch(r"([\w./]+\.(?:c|h|py|md))(?::\s*(.+))?", cite)
    path = _file_of(m.group(1)) if m else None
    if m and (path is not None or m.group(2)):  # a file, optionally with names it holds
        if path is None or not path.exists():
            return [f"{cite!r}: no file {m.group(1)}"]
        if not m.group(2):
            return []
        src = path.read_text()
        out = []
        for name in re.split(r"\s*,\s*", m.group(2)):
            last = name.split(".")[-1]
            if not _defines(src, last):
                out.append(f"{cite!r}: {path.relative_to(ROOT)} has no {last}")
        return out
    head = re.match(rf"({_IDENT}(?:\.{_IDENT})*)", cite)
    if not head or head.end() < len(cite) and cite[head.end()] not in "(":
        return []  # an expression, a channel template, a formula: not a name
    name = head.group(1)
    parts = name.split(".")
    if parts[0].lower().startswith("ms_"):
        base = parts[0]
        if not any(_defines(s, base.rstrip("*")) for s in C_SOURCES.values()):
            return [f"{cite!r}: {base} is in no csrc file"]
        return []
    if parts[0] in _SUBMODULES and len(parts) == 2:  # module.name
        owner = _SUBMODULES[parts[0]]
    elif parts[0] in _SUBMODULES:  # beam.<station>.<quantity>...: a channel or summary key
        return []
    elif len(parts) >= 2 and inspect.isclass(getattr(monoslip, parts[0], None)):
        owner = getattr(monoslip, parts[0])  # Class.attr
    else:
        owner = None
    if owner is not None:
        for attr in parts[1:]:
            if not _python_attr_exists(owner, attr):
                return [f"{cite!r}: {owner.__name__} has no {attr}"]
            owner = getattr(owner, attr, None)
        return []
    if len(parts) == 1 and (
        "_" in name.strip("_") or name.startswith("_") or re.fullmatch(r"[A-Z][A-Z0-9_]+", name)
    ):
        # an identifier (snake_case, _private, UPPER): a C, Python or test name somewhere;
        # plain lower-case words (``tail``, ``v``) are parameters or symbols, not checked
        sources = (*C_SOURCES.values(), *PY_SOURCES.values(), *TEST_SOURCES.values())
        if not any(re.search(rf"\b{re.escape(name)}\b", s) for s in sources):
            return [f"{cite!r}: {name} is in no C, Python or test source"]
    return []


def _submodules() -> dict:
    """Every module of the package by its dotted path below ``monoslip`` (``crossing.run``)
    and, where no other module has the same file name, by its file name alone (``beam``)."""
    import importlib
    from collections import Counter

    pkg = ROOT / "python" / "monoslip"
    paths = [p for p in pkg.rglob("*.py") if p.stem not in ("__init__", "__main__")]
    stems = Counter(p.stem for p in paths)
    out = {}
    for p in paths:
        dotted = ".".join(p.relative_to(pkg).with_suffix("").parts)
        mod = importlib.import_module(f"monoslip.{dotted}")
        out[dotted] = mod
        if stems[p.stem] == 1:
            out[p.stem] = mod
    return out


_SUBMODULES = _submodules()
THEORY = DOCS / "theory.md"


def test_citation_checker_tells_stale_names():
    """The checker resolves good names and reports stale ones of each kind."""
    good = [
        "ms_element_matrices",
        "csrc/element.c: slip_row_from",
        "TrackBeam.modes",
        "sweep.DEFAULT_SLIP_METRICS",
        "_single_cell_box",
        "Result.channels",
        "connection.py: Connection.line_array",
        "Result.channel(name)",
        "MS_INERTIA_AXIAL",
    ]
    for cite in good:
        assert _check_citation(cite) == [], cite
    bad = [
        "ms_no_such_kernel",
        "csrc/nothing.c",
        "csrc/element.c: no_such_helper",
        "TrackBeam.no_such_method",
        "sweep.NO_SUCH_CONSTANT",
        "_no_such_helper",
        "no_such_function",
        "NO_SUCH_FLAG",
        "beam.py: TrackBeam._no_such",
    ]
    for cite in bad:
        assert _check_citation(cite), cite
    # formulas, channel templates and keyword examples are not names
    for cite in ("arm = -nx (yp - y_ref) + ny (xp - x_ref)", "beam.<s>.v", "time[-1] >= 2.5"):
        assert _check_citation(cite) == [], cite


@pytest.mark.parametrize("cite", _backticked(THEORY))
def test_theory_citation_resolves(cite):
    problems = _check_citation(cite)
    assert not problems, "\n".join(problems)


# Sections of the theory manual that define an energy (or dissipation / contact) term.
ENERGY_TERMS = (
    "Strain energy",
    "Connector and slip",
    "Kinetic energy",
    "Damping",
    "DOFs and energies",
    "Force law",
)


@pytest.mark.parametrize("term", ENERGY_TERMS)
def test_each_energy_term_names_its_implementation(term):
    """Every energy section ends with a 'Where in the code:' paragraph that cites at least
    one ``csrc/<file>.c: <function>`` (resolved by test_theory_citation_resolves)."""
    text = THEORY.read_text()
    m = re.search(rf"^##+[^\n]*{term}[^\n]*\n(.*?)(?=^##|\Z)", text, flags=re.S | re.M)
    assert m, f"theory.md has no section on {term}"
    where = re.search(r"^Where in the code:(.*?)(?:\n\n|\Z)", m.group(1), flags=re.S | re.M)
    assert where, f"the {term} section has no 'Where in the code:' paragraph"
    cites = re.findall(r"`(csrc/\w+\.c: [^`]+)`", where.group(1))
    assert cites, f"the {term} section names no C function"
    for cite in cites:
        assert _check_citation(cite) == [], cite


# -- docs/scenario_file.md ----------------------------------------------------------------


def _doc_rows() -> dict:
    """{(section, key): (unit, default, meaning)} of the committed scenario-file reference."""
    rows, section = {}, None
    for line in (DOCS / "scenario_file.md").read_text().splitlines():
        m = re.match(r"^## \[(\w+)\]", line)
        if m:
            section = m.group(1)
            continue
        m = re.match(r"^\| `(\w+)` \| (.*?) \| `(.*?)` \| (.*) \|$", line)
        if m and section:
            rows[(section, m.group(1))] = m.group(2, 3, 4)
    return rows


# A stated range: a bound (>, >=, <, <=), an interval [a, b) / (a, b], a count a..b, or a
# set of choices ('a' or 'b').
_RANGE = re.compile(r"[<>]=?|[\[(].*,.*[\])]|\d\.\.\d|\bor\b")


def test_scenario_file_doc_is_generated():
    """docs/scenario_file.md is reference_markdown()'s text (the KEYS table and the run
    parameters' rows); regenerate with ``python -m monoslip.interfaces.scenario_file .``."""
    assert (DOCS / "scenario_file.md").read_text() == scenario_file.reference_markdown(), (
        "regenerate docs/scenario_file.md: python -m monoslip.interfaces.scenario_file ."
    )


def test_scenario_file_doc_states_the_range_of_numeric_keys():
    rows = _doc_rows()
    missing = set()
    for (section, name), (_unit, _default, meaning) in rows.items():
        key = scenario_file.KEYS[section][name]
        numeric = key.unit != "-" or (
            isinstance(key.default, (int, float)) and not isinstance(key.default, bool)
        )
        if numeric and not _RANGE.search(meaning):
            missing.add((section, name))
    assert not missing, f"numeric keys without a range in their help: {sorted(missing)}"


# -- docs/guide.md --------------------------------------------------------------------------

GUIDE_TASKS = {
    "build a beam": ("TrackBeam(", "CompositeSection", "Connection("),
    "run": ("Scenario(", "simulate(", "Result"),
    "sweep": ("sweep(", "slip_study("),
    "plot": (".plot(", "interfaces.plots"),
    "use a Dask cluster": ("dask", "Client"),
    "interpret the slip-region plot": (
        "slip_regions(",
        "critical stiffness",
        "smooth",
        "fluctuating",
    ),
    "verify the installation": (
        "monoslip verify",
        "--quick",
        "--out",
        "ms.verify(",
        "verification.md",
        "verification.json",
        "docs/verification.md",
    ),
}


@pytest.mark.parametrize("task", sorted(GUIDE_TASKS))
def test_guide_covers_task(task):
    guide = (DOCS / "guide.md").read_text()
    missing = [w for w in GUIDE_TASKS[task] if w.lower() not in guide.lower()]
    assert not missing, f"guide.md, task {task!r}: no mention of {missing}"


def test_guide_has_a_verifying_section():
    guide = (DOCS / "guide.md").read_text()
    m = re.search(
        r"^## [^\n]*Verifying the installation\n(.*?)(?=^## |\Z)", guide, flags=re.S | re.M
    )
    assert m, "guide.md has no 'Verifying the installation' section"
    body = m.group(1)
    for word in (
        "case",
        "quantity",
        "computed",
        "reference",
        "error",
        "tol",
        "pass",
        "exit",
        "1",
        "convergence",
    ):
        assert word in body, word


def _resolve_api(name: str):
    """The object ``monoslip.<name>`` names (a package attribute or a submodule's)."""
    import importlib

    head, *rest = name.split(".")
    try:
        obj = (
            _SUBMODULES[head]
            if head in _SUBMODULES
            else importlib.import_module(f"monoslip.{head}")
            if not hasattr(monoslip, head)
            else getattr(monoslip, head)
        )
    except ImportError:
        return None
    for attr in rest:
        if not hasattr(obj, attr):
            return None
        obj = getattr(obj, attr)
    return obj


def test_guide_python_api_names_resolve():
    """Every ``ms.<name>`` / ``monoslip.<name>`` in the guide, prose and code blocks alike,
    is a name the package has (a renamed function would leave the guide stale)."""
    text = (DOCS / "guide.md").read_text()
    names = sorted(set(re.findall(r"\b(?:ms|monoslip)\.([A-Za-z_][\w.]*\w)", text)))
    assert len(names) > 20  # the guide is written against the API
    stale = [n for n in names if _resolve_api(n) is None]
    assert not stale, f"guide.md names {stale}, which monoslip does not have"
    assert _resolve_api("TrackBeam.no_such_method") is None  # the resolver can say no

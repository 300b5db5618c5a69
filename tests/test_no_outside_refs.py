"""The product stands on its own: no file cites a document or a path outside the repository.

A user has only the repository: a comment, docstring, doc page or provenance string that
cites a development-time design note, a sibling folder outside the checkout or an absolute path
of a development machine points at nothing.  ``docs/theory.md`` and ``docs/guide.md`` are
the specification of record; cite their sections instead.

The patterns are assembled from pieces so that this file does not match itself.
"""

from __future__ import annotations

import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PRODUCT = ("python", "csrc", "docs", "tests", "notebooks", "benchmarks", "scripts", "README.md")
SKIP_DIRS = {"__pycache__", ".pytest_cache", "build", ".ipynb_checkpoints"}
SKIP_SUFFIXES = {".so", ".pyd", ".pyc", ".o", ".png", ".pdf", ".npz", ".npy", ".svg"}

FORBIDDEN = {
    "the design note": r"\bDES" r"IGN\b",
    "a sibling folder": r"\.\./sha" r"red\b",
    "the shared folder's files": r"\bsha" r"red/(seed|hooks|DES" r"IGN)",
    "a development machine path": r"/wo" r"rk/|/ro" r"ot/|/ho" r"me/[a-z]|/Us" r"ers/[A-Za-z]",
    "a Windows user path": r"[A-Za-z]:\\Us" r"ers\\",
}
PATTERN = re.compile("|".join(f"(?:{p})" for p in FORBIDDEN.values()))


def _files(top: str):
    path = ROOT / top
    if path.is_file():
        yield path
        return
    for p in sorted(path.rglob("*")):
        if (
            p.is_file()
            and p.suffix not in SKIP_SUFFIXES
            and not SKIP_DIRS.intersection(p.relative_to(ROOT).parts)
            and not any(part.endswith(".egg-info") for part in p.parts)
        ):
            yield p


def _hits(top: str) -> list[str]:
    hits = []
    for p in _files(top):
        try:
            text = p.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue  # a binary file is not prose
        for n, line in enumerate(text.splitlines(), 1):
            if PATTERN.search(line):
                hits.append(f"{p.relative_to(ROOT)}:{n}: {line.strip()[:120]}")
    return hits


@pytest.mark.parametrize("top", PRODUCT)
def test_no_reference_outside_the_repository(top):
    if not (ROOT / top).exists():
        pytest.skip(f"{top} is not part of this checkout (installed package only)")
    hits = _hits(top)
    assert not hits, f"{len(hits)} reference(s) outside the repository:\n" + "\n".join(hits)


def test_the_patterns_catch_what_they_name(tmp_path):
    """Every pattern fires on an example of what it names, and not on ordinary prose."""
    examples = [
        "see DES" + "IGN §1.3",
        "cd ../sha" + "red",
        "sha" + "red/seed/page.pdf",
        "/wo" + "rk/main/x.py",
        "/ro" + "ot/.pyenv",
        "/ho" + "me/alice/x",
        "C:\\Users\\bob",
    ]
    for e in examples:
        assert PATTERN.search(e), e
    for fine in [
        "design of the element",
        "shared by two spans",
        "work/energy balance",
        "the DES" + "IGNED value",
        "docs/theory.md §6",
    ]:
        assert not PATTERN.search(fine), fine


def test_scripts_import_the_installed_package():
    """Benchmarks, doc generators and scripts never put the source tree (python/) on
    sys.path: they must run against ``pip install .``, where python/ has no built _core."""
    source_tree = re.compile(r"sys\.path.*python\b|[\"']python[\"'].*sys\.path")
    # nor tell the reader to (PYTHONPATH pointing at python/, in a docstring or a README)
    told = re.compile(r"PYTHONPATH=\.?/?python\b")
    hits = []
    for top in ("benchmarks", "docs", "scripts"):
        for p in _files(top):
            if p.suffix not in (".py", ".md"):
                continue
            for n, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1):
                if ("sys.path" in line and source_tree.search(line)) or told.search(line):
                    hits.append(f"{p.relative_to(ROOT)}:{n}: {line.strip()}")
    assert not hits, "scripts that import the source tree:\n" + "\n".join(hits)

"""monoslip verify: the quick run passes and covers every oracle family; the report can fail."""
from __future__ import annotations

import json
import math

import pytest

import monoslip as ms
from monoslip import cli
from monoslip import indices as ix
from monoslip.beam import BeamResponse
from monoslip.verification import FAMILIES, Check, Convergence, _framework, verify


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("verify")
    return verify(quick=True, out=out), out


def test_quick_run_passes_and_covers_every_family(quick_report):
    report, out = quick_report
    failed = "\n".join(f"{c.family} | {c.case} | {c.quantity}: {c.computed} vs {c.reference}"
                       for c in report.failures)
    assert report.passed, failed
    assert report.families() == list(FAMILIES)
    # every family that measures a rate records it as a figure and checks the order
    assert {v.family for v in report.convergences} >= {"mesh", "time_step", "irregularity"}
    md = (out / "verification.md").read_text()
    assert "**PASS**" in md
    for v in report.convergences:
        assert (out / "figures" / f"verification_{v.name}.png").stat().st_size > 1000
        assert f"figures/verification_{v.name}.png" in md
    js = json.loads((out / "verification.json").read_text())
    assert js["passed"] is True and len(js["checks"]) == len(report.checks)


def test_public_entry_point():
    assert ms.verify is verify


def test_check_verdicts():
    ok = Check("static", "c", "q [m]", 1.0 + 0.9e-6, 1.0, 1e-6)
    assert ok.passed and ok.error == pytest.approx(0.9e-6, rel=1e-9)
    assert not Check("static", "c", "q [m]", 1.0 + 1.1e-6, 1.0, 1e-6).passed
    assert not Check("static", "c", "q [m]", math.nan, 1.0, 1.0).passed
    assert not Check("static", "c", "q [m]", math.inf, math.inf, 1.0).passed
    # absolute mode, and a scale for values that pass through zero
    assert Check("static", "c", "q [m]", 0.05, 0.0, 0.1, mode="abs").passed
    assert not Check("static", "c", "q [m]", 0.2, 0.0, 0.1, mode="abs").passed
    assert Check("static", "c", "q [m]", 0.01, 0.0, 0.05, scale=1.0).passed
    assert not Check("static", "c", "q [m]", 1e-9, 0.0, 1e-3).passed  # no scale: 1e-9 / 0
    with pytest.raises(ValueError, match="family"):
        Check("nonsense", "c", "q", 1.0, 1.0, 1e-6)
    with pytest.raises(ValueError, match="tol"):
        Check("static", "c", "q", 1.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="mode"):
        Check("static", "c", "q", 1.0, 1.0, 1.0, mode="ratio")
    with pytest.raises(ValueError, match="length"):
        Convergence("mesh", "x", "t", [1.0], [1.0], "h [m]", 2.0)
    assert _framework.observed_order([1.0, 0.5, 0.25], [1.0, 0.25, 0.0625]) == \
        pytest.approx(2.0, rel=1e-12)


def test_perturbed_comfort_result_fails_the_report_and_the_command(monkeypatch, tmp_path,
                                                                   capsys):
    true_sperling = ix.sperling
    # 1e-6 relative: far below anything a user would notice, far above the 1e-10 tolerance
    monkeypatch.setattr(ix, "sperling", lambda *a, **k: true_sperling(*a, **k) * (1 + 1e-6))
    report = verify(quick=True, families=["comfort"])
    bad = report.failures
    assert bad and all(c.family == "comfort" and c.quantity == "W [-]" for c in bad)
    assert not report.passed
    rc = cli.main(["verify", "--quick", "--family", "comfort", "--out", str(tmp_path)])
    assert rc == 1
    out, err = capsys.readouterr()
    assert "FAIL" in out and "FAILED" in err
    md = (tmp_path / "verification.md").read_text()
    assert "**FAIL**" in md and "result: **FAIL**" in md


def test_perturbed_beam_deflection_fails_the_static_family(monkeypatch):
    true_deflection = BeamResponse.deflection
    # 0.1 %: the size of a real modelling slip (e.g. a lost connector term), 100x the tolerance
    monkeypatch.setattr(BeamResponse, "deflection",
                        lambda self, z: true_deflection(self, z) * 1.001)
    report = verify(quick=True, families=["static"])
    assert not report.passed
    assert any("deflection" in c.quantity for c in report.failures)


def test_a_case_that_raises_is_a_failed_row_not_a_lost_report(monkeypatch):
    def broken(quick):
        raise RuntimeError("oracle exploded")

    cases = [_framework.CaseDef("comfort", "broken case", broken)]
    monkeypatch.setattr(_framework, "registered_cases", lambda: cases)
    report = verify(quick=True)
    assert not report.passed and len(report.checks) == 1
    assert "RuntimeError: oracle exploded" in report.checks[0].quantity
    assert cli.main(["verify", "--quick", "--quiet"]) == 1


def test_bad_family_is_refused(capsys):
    with pytest.raises(ValueError, match="families"):
        verify(quick=True, families=["statics"])
    assert cli.main(["verify", "--quick", "--family", "statics"]) == 2
    assert "families" in capsys.readouterr().err


def test_committed_report_is_current(quick_report):
    """docs/verification.md is regenerated when numbers change: every quick row that the
    committed full report also holds (same family, case and quantity) agrees with it to 5 % of
    its tolerance — far above rounding differences between machines, far below a change a
    user could see. Regenerate with ``monoslip verify --out docs``."""
    import pathlib

    committed_path = pathlib.Path(__file__).parents[1] / "docs" / "verification.json"
    committed = json.loads(committed_path.read_text())
    assert committed["passed"] is True and committed["quick"] is False
    rows = {(c["family"], c["case"], c["quantity"]): c for c in committed["checks"]}
    report, _ = quick_report
    shared = [c for c in report.checks if (c.family, c.case, c.quantity) in rows]
    # the quick cases are subsets of the full sweeps; a few rows (seed counts, run lengths)
    # are quick-only by construction
    assert len(shared) >= 0.85 * len(report.checks)
    stale = []
    for c in shared:
        old = rows[(c.family, c.case, c.quantity)]["computed"]
        scale = 1.0 if c.mode == "abs" else abs(c.scale if c.scale is not None else c.reference)
        if not abs(c.computed - float(old)) <= 0.05 * c.tol * scale:
            stale.append(f"{c.family} | {c.case} | {c.quantity}: now {c.computed!r}, "
                         f"committed {old!r}")
    assert not stale, "docs/verification.md is stale (monoslip verify --out docs):\n" + \
        "\n".join(stale)
    md = committed_path.with_suffix(".md").read_text()
    assert f"{len(committed['checks'])} checks" in md and "**PASS**" in md

"""The command line: `monoslip beam`, `monoslip run`, `monoslip sweep` on small scenario files,
their outputs, and the errors for bad scenario files."""

from __future__ import annotations

import json

import numpy as np
import pytest

import monoslip as ms
from monoslip.interfaces import cli, scenario_file

SMALL = """
[beam]
spans = [12.0]
elements_per_span = 12
connection_stiffness = 1e9
[train]
cars = 1
load = "AW0"
[run]
speed_kmh = 40
tail = 0.3
dt = 2e-3
[irregularity]
kind = "none"
[sweep]
stiffness_min = 1e7
stiffness_max = 1e11
stiffness_count = 4
metrics = ["beam.midspan.v.peak", "beam.left_support.slip.peak"]
"""


def test_beam_command_writes_summary_and_plot(tmp_path, capsys):
    assert cli.main(["beam", "--out", str(tmp_path), "--modes", "4"]) == 0
    summary = json.loads((tmp_path / "beam_summary.json").read_text())
    # alpha L of the default beam from its definition, independently of the beam object
    sec = scenario_file.ScenarioSpec().build().beam.section
    assert summary["alpha_L"] == pytest.approx(sec.alpha(1.3e9) * 30.0, rel=1e-12)
    assert len(summary["modes"]) == 4
    assert (tmp_path / "beam.png").stat().st_size > 10_000
    assert "alpha L" in capsys.readouterr().out


def test_run_command_on_a_scenario_file(tmp_path):
    f = tmp_path / "small.toml"
    f.write_text(SMALL)
    out = tmp_path / "out"
    assert cli.main(["run", str(f), "--out", str(out)]) == 0
    data = json.loads((out / "run.json").read_text())
    assert data["meta"]["connection_stiffness_N_per_m2"] == 1e9
    assert data["meta"]["speed_m_per_s"] == pytest.approx(40 / 3.6)
    with np.load(out / "run.npz") as z:
        v = z["ch:beam.midspan.v"]
    # the summary's peak is the peak of the saved channel
    assert data["summary"]["beam.midspan.v.peak"] == pytest.approx(np.max(np.abs(v)), rel=1e-15)
    for name in ("run_beam.png", "run_vehicle.png"):
        assert (out / name).stat().st_size > 10_000


def test_run_command_on_a_speed_profile_file(tmp_path, capsys):
    """[run] speed_profile runs from the command line; the saved channel train.speed is the
    table's line (the ramp 8 -> 12 m/s over 1 s: 10 m/s at t = 0.5 s, exact in binary)."""
    f = tmp_path / "ramp.toml"
    f.write_text(SMALL.replace("speed_kmh = 40", "speed_profile = [[0.0, 8.0], [1.0, 12.0]]"))
    out = tmp_path / "out"
    assert cli.main(["run", str(f), "--out", str(out)]) == 0
    assert "a speed profile of 2 points (28.8 to 43.2 km/h)" in capsys.readouterr().out
    with np.load(out / "run.npz") as z:
        t, v = z["time"], z["ch:train.speed"]
    k = int(np.argmin(np.abs(t - 0.5)))
    assert v[k] == pytest.approx(8.0 + 4.0 * t[k], rel=1e-12)


def test_sweep_command_on_a_scenario_file(tmp_path):
    f = tmp_path / "small.toml"
    f.write_text(SMALL)
    out = tmp_path / "out"
    assert cli.main(["sweep", str(f), "--out", str(out), "--quiet", "--workers", "2"]) == 0
    reg = json.loads((out / "slip_regions.json").read_text())
    assert (out / "slip_regions.png").stat().st_size > 10_000
    assert (out / "sweep.csv").read_text().count("\n") == 5  # header + 4 cases
    assert "beam.midspan.v.peak" in json.dumps(reg)
    # the sweep table carries every summary key of the runs, not only the chosen metrics
    header = (out / "sweep.csv").read_text().splitlines()[0].split(",")
    assert {"tyres.contact_losses", "beam.midspan.N_steel.peak", "car0.aw_v"} <= set(header)
    for name in ("slip_regions.pdf", "slip_regions.svg"):
        assert (out / name).stat().st_size > 1_000


def test_sweep_searches_by_default_and_full_grid_runs_every_point(tmp_path, capsys):
    # 13 grid points: the adaptive search runs fewer, --full-grid (or [sweep] full_grid) all
    # 13; both report the same critical stiffness per metric
    f = tmp_path / "small.toml"
    f.write_text(SMALL.replace("stiffness_count = 4", "stiffness_count = 13"))
    results = {}
    for name, extra in (("search", []), ("full", ["--full-grid"])):
        out = tmp_path / name
        assert (
            cli.main(["sweep", str(f), "--out", str(out), "--quiet", "--workers", "2", *extra]) == 0
        )
        results[name] = json.loads((out / "slip_regions.json").read_text())
        rows = (out / "sweep.csv").read_text().count("\n") - 1
        assert (rows < 13) if name == "search" else (rows == 13)
    assert "adaptive search" in capsys.readouterr().out
    crit = {
        n: {r["metric"]: r["critical_stiffness"] for r in res["regions"]}
        for n, res in results.items()
    }
    assert crit["search"] == crit["full"]
    f.write_text(SMALL.replace("stiffness_count = 4", "stiffness_count = 13\nfull_grid = true"))
    assert scenario_file.load(f).full_grid is True


@pytest.mark.parametrize(
    "text,words",
    [
        ("[beam]\nspanz = [3.0]\n", ["spanz", "[beam]"]),
        ("[bridge]\nx = 1\n", ["[bridge]"]),
        ("[run]\ndt = -1.0\n", ["[run] dt", "s"]),
        ("[run]\nspeed = 10.0\nspeed_kmh = 36.0\n", ["speed", "speed_kmh"]),
        ('[beam]\nconnection_stiffness = "stiff"\n', ["connection_stiffness", "number"]),
        ('[train]\nload = "AW9"\n', ["load"]),
        ("[sweep]\nstiffness_count = 1\n", ["stiffness_count"]),
        ("[sweep]\ntol = 2.0\n", ["tol"]),
        ("[run\n", ["TOML"]),
    ],
)
def test_bad_scenario_files_name_the_key(tmp_path, capsys, text, words):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    assert cli.main(["run", str(f), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    for w in words:
        assert w in err, (w, err)


def test_missing_scenario_file(tmp_path, capsys):
    assert cli.main(["run", str(tmp_path / "nope.toml")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_scenario_reference_lists_every_key():
    md = scenario_file.reference_markdown()
    for section, keys in scenario_file.KEYS.items():
        assert f"[{section}]" in md
        for k in keys:
            assert f"`{k}`" in md


def test_shipped_default_scenario_file_is_the_embedded_default(tmp_path, capsys):
    """monoslip/data/default_scenario.toml (the package data) is generated from KEYS, parses
    to the same ScenarioSpec and sweep settings as no file, and --print-scenario prints it
    as a file that runs back in."""
    text = scenario_file.default_file_text()
    assert text == scenario_file.default_toml(), (
        "regenerate python/monoslip/data/default_scenario.toml from default_toml()"
    )
    path = tmp_path / "default.toml"
    for command in ("run", "sweep"):
        assert cli.main([command, "--print-scenario"]) == 0
        assert capsys.readouterr().out == text
    path.write_text(text)
    shipped, embedded = scenario_file.load(path), scenario_file.load(None)
    assert shipped.spec == embedded.spec
    np.testing.assert_array_equal(shipped.stiffness, embedded.stiffness)
    assert (shipped.metrics, shipped.tol) == (embedded.metrics, embedded.tol)
    for section, keys in scenario_file.KEYS.items():
        assert f"[{section}]" in text
        assert all(f"{k} = " in text for k in keys)


def test_solution_options_travel_from_file_to_scenario_and_back():
    data = {
        "run": {
            "method": "partitioned",
            "tol": 1e-7,
            "integrator": "generalized-alpha",
            "rho_inf": 0.6,
        }
    }
    spec = scenario_file.parse(data).spec
    sc = spec.build()
    assert (sc.method, sc.tol, sc.integrator, sc.rho_inf) == (
        "partitioned",
        1e-7,
        "generalized-alpha",
        0.6,
    )
    back = scenario_file.ScenarioSpec.from_scenario(sc)
    assert (back.method, back.tol, back.integrator, back.rho_inf) == (
        "partitioned",
        1e-7,
        "generalized-alpha",
        0.6,
    )
    assert back.key() != scenario_file.ScenarioSpec().key()


def test_beam_load_is_up_positive_like_the_api(tmp_path):
    """--load -100e3 (with a space: a negative value, not an option) is 100 kN down, the
    same deflection as the API's beam.static(point_loads=[(15, -100e3)]) plus self weight."""
    assert cli.main(["beam", "--out", str(tmp_path), "--modes", "2", "--load", "-100e3"]) == 0
    down = json.loads((tmp_path / "beam_summary.json").read_text())
    beam = ms.TrackBeam(spans=[30.0])
    g = 9.81 * beam.section.mass_per_length
    st = beam.static(point_loads=[(15.0, -100e3)], distributed_load=-g)
    assert down["midspan_deflection_m"] == pytest.approx(float(st.deflection(15.0)), rel=1e-12)
    assert cli.main(["beam", "--out", str(tmp_path), "--modes", "2", "--load=100e3"]) == 0
    up = json.loads((tmp_path / "beam_summary.json").read_text())
    assert up["midspan_deflection_m"] > down["midspan_deflection_m"]

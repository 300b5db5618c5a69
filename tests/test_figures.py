"""Every figure the package draws (the CLI's and the plotting functions'): drawn without a
warning, each axis label saying what it shows with a unit in brackets, the package's words
(slab, steel), the colour-blind-safe cycle, legends clear of the data, and PDF and SVG
copies beside each PNG."""

import os
import re
import threading
import warnings

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import monoslip as ms  # noqa: E402
from monoslip.foundation.figstyle import PALETTE, save, si_scale  # noqa: E402
from monoslip.interfaces import plots as plotting  # noqa: E402
from monoslip.studies import figures as plotting_sweep  # noqa: E402

UNIT = re.compile(r"\[[^\]]+\]")


@pytest.fixture(scope="module")
def run():
    beam = ms.TrackBeam(spans=[20.0], elements_per_span=8)
    sc = ms.Scenario(
        beam=beam,
        train=ms.Train.hitachi_large(2, couplers=ms.Coupler()),
        speed=20.0,
        tail=0.3,
        dt=2e-3,
        irregularity=ms.Irregularity.iso8608(seed=1),
    )
    return ms.simulate(sc)


@pytest.fixture(scope="module")
def sweep():
    spec = ms.ScenarioSpec(
        spans=(10.0,), elements_per_span=4, cars=1, dt=4e-3, tail=2.0, n_harmonics=64
    )
    return ms.sweep(
        spec,
        speed=[10.0, 20.0],
        load=["AW0", "AW3"],
        seed=[1, 2],
        executor="serial",
        progress=False,
    )


def figures(run, sweep):
    beam = ms.TrackBeam(spans=[20.0], elements_per_span=8)
    modes = beam.modes(6)
    st = beam.static(point_loads=[(10.0, -100e3)])
    z = np.linspace(0.0, 20.0, 101)
    k = np.logspace(6, 11, 6)
    stiff = ms.sweep(
        ms.ScenarioSpec(
            spans=(10.0,), elements_per_span=4, cars=1, dt=4e-3, tail=0.3, n_harmonics=64
        ),
        connection_stiffness=k,
        executor="serial",
        progress=False,
    )
    return {
        "beam_state": lambda: plotting.plot_beam_state(beam, st, modes, z),
        "mode_shapes": lambda: plotting.plot_mode_shapes(modes, 3),
        "result_plot": lambda: run.plot(),
        "time_histories": lambda: plotting.plot_time_histories(
            run,
            [
                "beam.midspan.v",
                "beam.left_support.slip",
                "tyres.force",
                "coupler0.force",
                "car0.body.pitch.a",
                "beam.midspan.N_steel",
            ],
        ),
        "slip_regions": lambda: plotting_sweep.plot_slip_regions(
            stiff.slip_regions(metrics=["beam.midspan.v.peak", "beam.left_support.slip.peak"])
        ),
        "speed_envelopes": lambda: plotting_sweep.plot_speed_envelopes(
            sweep, metrics=["beam.midspan.v.peak", "car0.floor.mid.ay.peak"]
        ),
    }


def texts(fig):
    out = []
    for t in fig.findobj(matplotlib.text.Text):
        if t.get_text():
            out.append(t.get_text())
    return out


@pytest.mark.parametrize(
    "name",
    [
        "beam_state",
        "mode_shapes",
        "result_plot",
        "time_histories",
        "slip_regions",
        "speed_envelopes",
    ],
)
def test_figure_draws_cleanly_with_units_and_legends_clear(name, run, sweep, tmp_path):
    make = figures(run, sweep)[name]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fig = make()
        fig.canvas.draw()
        paths = save(fig, tmp_path / name)
    for p in paths:  # PNG, PDF, SVG side by side
        assert p.is_file() and p.stat().st_size > 1000
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        for label in (ax.get_xlabel(), ax.get_ylabel()):
            if label:
                assert UNIT.search(label), f"{name}: axis label {label!r} has no [unit]"
        # a legend never sits on the data: outside the axes or, inside, on no line's points
        leg = ax.get_legend()
        if leg is not None and leg.get_visible():
            box = leg.get_window_extent(renderer)
            inner = ax.get_window_extent(renderer)
            assert not box.overlaps(inner) or name == "beam_state", name
    for leg in fig.legends:
        box = leg.get_window_extent(renderer)
        for ax in fig.axes:
            assert not box.overlaps(ax.get_window_extent(renderer)), name
    words = " ".join(texts(fig)).lower()
    # the package's words; alpha L in mathtext, never spelt out; no unit-less "[SI]"
    assert "girder" not in words and not re.search(r"(?<!\\)alpha l", words)
    assert "[si]" not in words
    plt.close(fig)


def test_tyre_forces_draw_envelopes_not_one_line_per_tyre(run):
    fig = plotting.plot_time_histories(run, ["tyres.force"])
    ax = fig.axes[0]
    assert len(ax.lines) == 0 and len(ax.collections) == 2  # running, side envelopes
    assert ax.get_ylabel().endswith("[kN]")
    plt.close(fig)


def test_colours_are_the_safe_cycle_and_stable_between_calls():
    beam = ms.TrackBeam(spans=[20.0], elements_per_span=8)
    modes = beam.modes(6)
    st = beam.static(point_loads=[(10.0, -100e3)])
    z = np.linspace(0.0, 20.0, 51)
    colours = []
    for m in (modes, beam.modes(4)):
        fig = plotting.plot_beam_state(beam, st, m, z)
        ax = fig.axes[3]
        colours.append({ln.get_label(): ln.get_color() for ln in ax.lines})
        plt.close(fig)
    common = set(colours[0]) & set(colours[1])
    assert common and all(colours[0][k] == colours[1][k] for k in common)
    assert all(c in PALETTE for c in colours[0].values())


def test_si_prefixes_follow_the_data():
    assert si_scale([0.039], "m") == (1e3, "mm")
    assert si_scale([2e-4], "m") == (1e6, "µm")
    assert si_scale([3.8e5], "N") == (1e-3, "kN")
    assert si_scale([1.2e6], "N") == (1e-6, "MN")
    assert si_scale([0.45], "m/s^2") == (1e3, "mm/s$^{2}$")
    assert si_scale([1.3], "m/s^2") == (1.0, "m/s$^{2}$")


def test_save_writes_the_png_savefig_writes_and_keeps_the_layout_engine(sweep, tmp_path):
    """save() lays the figure out once and freezes that layout for the three files: the PNG
    is still the one fig.savefig writes, pixel for pixel, and the figure keeps its layout
    engine afterwards (a later savefig lays it out again)."""
    from PIL import Image

    fig = plotting_sweep.plot_speed_envelopes(
        sweep, metrics=["beam.midspan.v.peak", "car0.floor.mid.ay.peak"]
    )
    engine = fig.get_layout_engine()
    paths = save(fig, tmp_path / "saved")  # on a figure never drawn before
    assert [p.suffix for p in paths] == [".png", ".pdf", ".svg"]
    assert fig.get_layout_engine() is engine
    fig.savefig(tmp_path / "plain.png", dpi=200)  # lays out and draws as savefig always did
    a = np.asarray(Image.open(tmp_path / "plain.png"))
    b = np.asarray(Image.open(paths[0]))
    assert a.shape == b.shape and np.array_equal(a, b)
    for p in paths[1:]:
        assert p.stat().st_size > 1000
    plt.close(fig)


def test_save_in_parallel_writes_the_same_files(sweep, tmp_path, monkeypatch):
    """save(parallel=True) writes the PDF in a forked child: the three files are byte for
    byte those of save(parallel=False) (dates pinned by SOURCE_DATE_EPOCH, SVG ids by
    svg.hashsalt), and a child that cannot write leaves the PDF to the parent."""
    from monoslip.foundation import figstyle as _figstyle

    monkeypatch.setenv("SOURCE_DATE_EPOCH", "0")
    fork, pids = _figstyle._fork_savefig, []
    monkeypatch.setattr(
        _figstyle, "_fork_savefig", lambda f, p: pids.append(fork(f, p)) or pids[-1]
    )
    out = {}
    with matplotlib.rc_context({"svg.hashsalt": "monoslip"}):
        for parallel in (False, True):
            fig = plotting_sweep.plot_speed_envelopes(
                sweep, metrics=["beam.midspan.v.peak", "car0.floor.mid.ay.peak"]
            )
            (tmp_path / f"p{parallel}").mkdir()
            paths = save(fig, tmp_path / f"p{parallel}" / "fig", parallel=parallel)
            out[parallel] = [p.read_bytes() for p in paths]
            plt.close(fig)
        assert out[True] == out[False]
        threads = [t for t in threading.enumerate() if type(t).__name__ != "TMonitor"]
        assert len(pids) == 1 and (pids[0] is not None or len(threads) > 1)  # it forked

        def failing_child(fig, path):  # a child that exits at once, writing nothing
            pid = os.fork()
            if pid == 0:
                os._exit(1)
            return pid

        monkeypatch.setattr(_figstyle, "_fork_savefig", failing_child)
        fig = plotting_sweep.plot_speed_envelopes(
            sweep, metrics=["beam.midspan.v.peak", "car0.floor.mid.ay.peak"]
        )
        (tmp_path / "fallback").mkdir()
        paths = save(fig, tmp_path / "fallback" / "fig", parallel=True)
        plt.close(fig)
    assert [p.read_bytes() for p in paths] == out[False]

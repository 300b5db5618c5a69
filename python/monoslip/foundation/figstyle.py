"""One look for every figure: a colour-blind-safe cycle (Okabe & Ito), journal font sizes,
mathtext labels, SI prefixes chosen from the data, a caption line naming the scenario, and
vector copies (PDF, SVG) beside each PNG."""

from __future__ import annotations

import contextlib
import io
import math
import re
from pathlib import Path

import numpy as np

#: Okabe & Ito (2008) colour-blind-safe palette (blue, vermillion, green, purple, orange,
#: sky blue, yellow, black)
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")

#: base units that take an SI prefix, with the prefixes allowed
_PREFIXES = {
    "m": ("", "m", "µ"),
    "N": ("M", "k", ""),
    "N/m": ("M", "k", ""),
    "m/s^2": ("", "m"),
    "Pa": ("M", "k", ""),
    "rad": ("", "m", "µ"),
    "rad/s^2": ("", "m"),
    "m/s": ("", "m"),
    "rad/s": ("", "m"),
}
_FACTOR = {"M": 1e-6, "k": 1e-3, "": 1.0, "m": 1e3, "µ": 1e6}


@contextlib.contextmanager
def style():
    """rc settings of every monoslip figure (held while the figure is built)."""
    import matplotlib.pyplot as plt
    from cycler import cycler

    with plt.rc_context(
        {
            "axes.prop_cycle": cycler(color=PALETTE),
            "font.size": 8,
            "axes.titlesize": 8,
            "axes.labelsize": 8,
            "xtick.labelsize": 7,
            "ytick.labelsize": 7,
            "legend.fontsize": 7,
            "legend.frameon": False,
            "grid.alpha": 0.3,
            "grid.linewidth": 0.4,
            "lines.linewidth": 1.0,
            "mathtext.default": "regular",
            "figure.dpi": 100,
            "savefig.dpi": 200,
        }
    ):
        yield


def math_unit(unit: str) -> str:
    """The unit in mathtext: powers raised (m/s^2 -> m/s$^{2}$)."""
    return re.sub(r"\^(\d+(?:\.\d+)?)", r"$^{\1}$", unit)


def si_scale(values, unit: str) -> tuple[float, str]:
    """(factor, prefixed unit in mathtext) so that ``factor * values`` reads between 1 and
    1000 in the prefixed unit (m -> mm or µm, N -> kN or MN, m/s^2 -> mm/s^2, rad -> mrad);
    other units unchanged."""
    if unit not in _PREFIXES:
        return 1.0, math_unit(unit)
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    peak = float(np.max(np.abs(x))) if x.size else 0.0
    choice = _PREFIXES[unit][-1] if peak == 0.0 else None
    for p in _PREFIXES[unit]:  # largest unit first: the first in which the peak is >= 1
        if choice is None and peak * _FACTOR[p] >= 1.0:
            choice = p
    if choice is None:
        choice = _PREFIXES[unit][-1]
    return _FACTOR[choice], math_unit(choice + unit)


def sci(x: float, digits: int = 2) -> str:
    """A number in mathtext scientific notation: 1.3e9 -> $1.3\\times10^{9}$."""
    if not math.isfinite(x) or x == 0.0:
        return f"{x:g}"
    e = int(math.floor(math.log10(abs(x))))
    m = round(x / 10.0**e, digits - 1)
    if abs(m) >= 10.0:
        m, e = m / 10.0, e + 1
    if -2 <= e <= 3:
        return f"{x:.{digits}g}"
    return f"${m:g}\\times10^{{{e}}}$"


def legend_above(ax, **kw) -> None:
    """The axes' legend above its top right corner, clear of the data."""
    ax.legend(
        loc="lower right",
        bbox_to_anchor=(1.0, 1.0),
        borderaxespad=0.2,
        ncol=kw.pop("ncol", 3),
        **kw,
    )


def caption(meta: dict) -> str:
    """One line naming the scenario of a result's meta data."""
    spans = meta.get("spans_m", [])
    parts = [" + ".join(f"{s:g}" for s in spans) + " m span" + ("s" if len(spans) > 1 else "")]
    k = meta.get("connection_stiffness_N_per_m2")
    if k is not None:
        parts.append(f"k = {sci(k)} N/m$^2$ ($\\alpha L$ = {meta.get('alpha_L', math.nan):.1f})")
    cars = meta.get("load_case")
    if cars:
        names = sorted(set(cars))
        parts.append(
            f"{len(cars)} car{'s' if len(cars) > 1 else ''} "
            f"{', '.join(n.replace('_', ' ') for n in names)}"
        )
    elif meta.get("mode") == "moving_forces":
        parts.append("moving forces")
    v = meta.get("speed_m_per_s")
    if v is not None and not meta.get("park"):
        parts.append(f"{v * 3.6:.0f} km/h")
    irr = meta.get("irregularity", {})
    kind = irr.get("kind")
    if kind == "iso8608":
        parts.append(f"ISO 8608 G$_0$ = {sci(irr['g0_m3'])} m$^3$, seed {irr['seed']}")
    elif kind == "none":
        parts.append("smooth track")
    elif kind:
        parts.append(f"irregularity: {kind}")
    dt = meta.get("dt_s")
    if dt is not None:
        parts.append(f"$\\Delta t$ = {dt * 1e3:g} ms")
    version = meta.get("monoslip_version")
    if version:
        parts.append(f"monoslip {version}")
    return "; ".join(parts)


def scenario_caption(sc, with_stiffness: bool = True) -> str:
    """The caption line of a Scenario (``with_stiffness`` False for a stiffness sweep)."""
    from .. import __version__

    irr = sc.irregularity
    meta = {
        "spans_m": [float(x) for x in sc.beam.spans],
        "load_case": [c.name for c in sc.train.cars],
        "speed_m_per_s": sc.top_speed,
        "park": bool(sc.park),
        "dt_s": float(sc.dt),
        "monoslip_version": __version__,
        "irregularity": {"kind": "none"} if irr is None else dict(irr.recipe),
    }
    if with_stiffness:
        meta["connection_stiffness_N_per_m2"] = float(sc.beam.connection.stiffness)
        meta["alpha_L"] = float(sc.beam.alpha_L)
    return caption(meta)


def _visible_length(text: str) -> int:
    text = re.sub(r"\\[a-zA-Z]+", "x", text)
    return len(re.sub(r"[${}^_]", "", text))


def add_caption(fig, text: str) -> None:
    """The caption under the panels (the layout engine keeps it clear of them), broken
    between its '; '-separated parts to fit the figure's width."""
    if not text:
        return
    width = int(22 * fig.get_figwidth())  # characters of 6 pt text per line
    lines, line = [], ""
    for part in text.split("; "):
        joined = f"{line}; {part}" if line else part
        if line and _visible_length(joined) > width:
            lines.append(line + ";")
            line = part
        else:
            line = joined
    lines.append(line)
    fig.supxlabel("\n".join(lines), fontsize=6, color="0.25")


def save(fig, path, dpi: int = 200, *, parallel: bool = False) -> list[Path]:
    """Write ``path`` as PNG (``dpi``) and the same figure as PDF and SVG beside it;
    returns the three paths.

    The figure's layout engine (constrained layout) runs once, at the PNG's resolution;
    the three files are then drawn once each with that layout frozen, so the PDF and SVG
    carry the PNG's layout (``savefig`` alone would lay out and draw every file twice:
    once to measure, once to write).  The PNG is the one ``fig.savefig(path, dpi=dpi)``
    writes, pixel for pixel.  The layout engine is back in place when this returns.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : path
        The PNG's path (its suffix is replaced by .png, .pdf and .svg).
    dpi : int
        Resolution of the PNG [dots per inch].
    parallel : bool
        Write the PDF in a forked child process while this one writes the PNG and the SVG
        (the command line does: its figures are its last work).  Only on POSIX with no
        other Python thread running (fork is unsafe beside threads); elsewhere, or if the
        child fails, the PDF is written here.  The files are the same either way (bar the
        creation date PDF and SVG carry).
    """
    import matplotlib

    path = Path(path).with_suffix(".png")
    out = [path, path.with_suffix(".pdf"), path.with_suffix(".svg")]
    engine = fig.get_layout_engine()
    if engine is not None:
        _lay_out(fig, engine, dpi)
        with matplotlib.rc_context(
            {"figure.autolayout": False, "figure.constrained_layout.use": False}
        ):
            fig.set_layout_engine(None)  # frozen: savefig draws once, without a layout pass
    try:
        child = _fork_savefig(fig, out[1]) if parallel else None
        try:
            fig.savefig(out[0], dpi=dpi)
            fig.savefig(out[2])
        finally:
            written = child is not None and _child_succeeded(child)
        if not written:
            fig.savefig(out[1])
    finally:
        if engine is not None:
            fig.set_layout_engine(engine)
    return out


def _fork_savefig(fig, path) -> int | None:
    """The pid of a forked child that writes ``fig`` to ``path`` and exits (status 0 when
    written), or None where forking is not safe: not POSIX, or another Python thread
    running (tqdm's monitor excepted: once the bars are closed it only sleeps and the child
    never touches tqdm)."""
    import os
    import threading

    others = [
        t
        for t in threading.enumerate()
        if t is not threading.current_thread() and type(t).__name__ != "TMonitor"
    ]
    if not hasattr(os, "fork") or others:
        return None
    pid = os.fork()
    if pid:
        return pid
    status = 1  # the child: never returns into the caller's code
    try:
        fig.savefig(path)
        status = 0
    except BaseException:  # noqa: BLE001 - the parent writes the file itself then
        pass
    finally:
        os._exit(status)


def _child_succeeded(pid: int) -> bool:
    import os

    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status) == 0


def _lay_out(fig, engine, dpi: float) -> None:
    """Run the layout engine as ``savefig`` does before a PNG at ``dpi``: with the figure
    at that resolution, so text is measured by the renderer the PNG is drawn with."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if not isinstance(fig.canvas, FigureCanvasAgg):  # measure as savefig would: a pre-draw
        with io.BytesIO() as sink:
            fig.savefig(sink, format="png", dpi=dpi)
        return
    canvas, manager, old = fig.canvas, fig.canvas.manager, fig.dpi
    canvas.manager = None  # as savefig: no window resizes while the resolution changes
    try:
        fig.dpi = dpi
        try:
            engine.execute(fig)
        except ValueError:  # as Figure.draw: a layout that cannot be made is skipped
            pass
    finally:
        fig.dpi = old
        canvas.manager = manager

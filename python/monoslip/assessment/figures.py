"""The fatigue figure: damage and stress ranges along the beam, matplotlib figures for a
journal reviewer (docs/guide.md section 5 on figures: SI units with a prefix chosen from the
data, mathtext symbols, slab/steel, the colour-blind-safe cycle of
:mod:`monoslip.foundation.figstyle`).  Write them with ``monoslip.foundation.figstyle.save``
(PNG plus PDF and SVG) or ``fig.savefig``."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..foundation.figstyle import PALETTE, si_scale, style

_DETAIL_LABELS = {
    "studs": "studs",
    "bottom_flange": "bottom flange",
    "top_flange": "top flange (stud welds)",
}
_SHORT = {"studs": "studs", "bottom_flange": "bottom flange", "top_flange": "top flange"}
#: the detail's colour and the linestyle of its limit line: fixed per detail, so that a
#: detail looks the same in every figure and no two limit lines look alike
_DETAIL_STYLE = {
    "studs": (PALETTE[0], "--"),
    "bottom_flange": (PALETTE[1], "--"),
    "top_flange": (PALETTE[2], "-."),
}
#: which stress each detail's ranges are: stud shear and flange normal stress never share
#: an axis
_STRESS = {"studs": "shear", "bottom_flange": "normal", "top_flange": "normal"}
_RANGE_SYMBOL = {"shear": r"\Delta\tau", "normal": r"\Delta\sigma"}


def _style(name: str, i: int) -> tuple[str, str]:
    return _DETAIL_STYLE.get(name, (PALETTE[(i + 3) % len(PALETTE)], ":"))


def plot_fatigue_along(fr):
    """Design-life damage and stress ranges of studs and flanges along the beam (a
    :class:`~monoslip.assessment.fatigue.FatigueResult`).

    Three panels over the station z [m]: the design-life Miner damage (log axis; stars at
    the governing stations), the stud shear-stress ranges and the flange normal-stress
    ranges, each in its own panel.  The range panels draw the damage-equivalent range at
    2e6 cycles (solid), the largest range of any passage (dotted) and each detail's limit
    delta_c / (gamma_Ff gamma_Mf) (its own colour and line style, named in the legend; one
    line named for both when two details share it).  A station whose cycles all fall below
    the cut-off (damage 0) is a hollow marker, at the foot of the damage panel and at 0 in
    its range panel, never joined to the line.  Stresses share one SI prefix.

    Returns
    -------
    matplotlib.figure.Figure
    """
    details = list(fr.details.items())
    kinds = [k for k in ("shear", "normal") if any(_STRESS.get(n) == k for n, _ in details)]
    ranges = [np.ravel(d.max_range) for _, d in details] + [
        np.ravel(d.equivalent_range) for _, d in details
    ]
    scale, unit = si_scale(np.concatenate(ranges), "Pa")
    with style():
        fig, axes = plt.subplots(
            1 + len(kinds),
            1,
            figsize=(7.0, 2.0 + 1.9 * len(kinds)),
            sharex=True,
            constrained_layout=True,
        )
        ax_d, ax_r = axes[0], dict(zip(kinds, axes[1:]))
        _damage_panel(ax_d, fr, details)
        for kind, ax in ax_r.items():
            _range_panel(
                ax, fr, [(n, d) for n, d in details if _STRESS.get(n) == kind], kind, scale, unit
            )
        axes[-1].set_xlabel("station $z$ [m]")
        for a in axes:
            a.grid(True, which="both")
            a.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=6.5)
    return fig


def _damage_panel(ax, fr, details) -> None:
    """Design-life damage per detail: the line through the damaged stations only, hollow
    markers on rows below every damage drawn where every cycle is below the cut-off."""
    positive = np.concatenate([d.damage[d.damage > 0] for _, d in details] + [[1.0]])
    low = float(positive.min())
    floors = [n for n, d in details if np.any(d.damage <= 0)]
    for i, (name, d) in enumerate(details):
        color, _ = _style(name, i)
        damaged = d.damage > 0
        ax.semilogy(
            fr.z,
            np.where(damaged, d.damage, np.nan),
            "o-",
            ms=2.5,
            lw=1.0,
            color=color,
            label=_DETAIL_LABELS.get(name, name),
        )
        if np.any(damaged):
            g = d.governing
            ax.semilogy([fr.z[g]], [d.damage[g]], "*", ms=9, color=color)
        if name in floors:  # D = 0 has no place on a log axis: a row of its own below
            j = floors.index(name)
            ax.semilogy(
                fr.z[~damaged],
                np.full(int(np.sum(~damaged)), low / 10.0 ** (1.0 + 0.5 * j)),
                "o",
                ms=3.5,
                mfc="none",
                color=color,
                label="D = 0: all cycles below the cut-off" if j == 0 else None,
            )
    ax.axhline(1.0, color="k", lw=0.8, ls=":", label="D = 1")
    if floors:
        _zero_strip(ax, low, len(floors))
    ax.set_ylabel("design-life damage $D$ [-]")
    ax.set_title(
        f"Miner damage: {fr.passages:.3g} passages in {fr.years:g} years "
        "(stars: governing stations)",
        fontsize=8,
        loc="left",
    )


def _zero_strip(ax, low: float, rows: int) -> None:
    """The strip under the damage curves where the D = 0 rows sit: shaded, its one tick
    labelled 0, and no log tick inside it (a row there is no damage value)."""
    from matplotlib.ticker import FixedLocator, NullLocator

    strip_top = low / 10.0**0.5
    bottom = low / 10.0 ** (1.5 + 0.5 * rows)
    top = ax.get_ylim()[1]
    ax.set_ylim(bottom, top)
    ax.axhspan(bottom, strip_top, color="0.92", lw=0, zorder=0)
    first, last = int(np.ceil(np.log10(strip_top))), int(np.floor(np.log10(top)))
    step = max(1, int(np.ceil((last - first + 1) / 6)))
    decades = [10.0**e for e in range(last, first - 1, -step)][::-1]
    zero = float(np.sqrt(bottom * strip_top))
    ax.yaxis.set_major_locator(FixedLocator([zero, *decades]))
    ax.yaxis.set_minor_locator(NullLocator())
    ax.set_yticklabels(["0"] + [f"$10^{{{round(np.log10(t))}}}$" for t in decades])


def _range_panel(ax, fr, details, kind: str, scale: float, unit: str) -> None:
    """The damage-equivalent and largest ranges of the details of one stress kind, and
    their limits."""
    sym = _RANGE_SYMBOL[kind]
    limits: dict = {}
    top = 0.0
    for name, d in details:
        color, ls = _style(name, list(fr.details).index(name))
        label = _DETAIL_LABELS.get(name, name)
        damaged = d.damage > 0
        eq = d.equivalent_range * scale
        ax.plot(
            fr.z,
            np.where(damaged, eq, np.nan),
            "o-",
            ms=2.5,
            lw=1.0,
            color=color,
            label=f"{label}: ${sym}_{{E,2}}$ at 2e6 cycles",
        )
        if np.any(~damaged):
            ax.plot(fr.z[~damaged], eq[~damaged], "o", ms=3.5, mfc="none", color=color)
        ax.plot(
            fr.z,
            d.max_range * scale,
            ":",
            lw=1.0,
            color=color,
            label=f"{label}: largest ${sym}$",
        )
        limit = d.curve.delta_c / (d.curve.gamma_Ff * d.curve.gamma_Mf) * scale
        limits.setdefault(round(float(limit), 9), []).append((_SHORT.get(name, name), color, ls))
        top = max(top, float(np.nanmax(d.max_range)) * scale, float(np.nanmax(eq)), limit)
    for limit, owners in limits.items():
        if len(owners) == 1:
            label, color, ls = owners[0]
        else:  # one line for details that share a limit: two on top of each other are one
            label, color, ls = " & ".join(o[0] for o in owners), "0.3", (0, (5, 2, 1, 2))
        ax.axhline(
            limit,
            color=color,
            ls=ls,
            lw=0.9,
            label=f"limit of {label}: {limit:.3g} {unit}",
        )
    what = "stud shear stress" if kind == "shear" else "flange normal stress"
    ax.set_ylabel(f"{what}\nrange ${sym}$ [{unit}]")
    ax.set_ylim(0.0, 1.12 * top)  # the limit lines clear of the frame
    if kind == "shear":
        ax.set_title(
            r"Stress ranges (hollow: D = 0); limits $\Delta_c / (\gamma_{Ff}\,\gamma_{Mf})$",
            fontsize=8,
            loc="left",
        )

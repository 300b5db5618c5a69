"""The fatigue figure: damage and equivalent ranges along the beam: matplotlib figures for a journal reviewer (docs/guide.md section 5 on figures:
SI units with a prefix chosen from the data, mathtext symbols, slab/steel, the
colour-blind-safe cycle of :mod:`monoslip.foundation.figstyle`).  Write them with
``monoslip.foundation.figstyle.save`` (PNG plus PDF and SVG) or ``fig.savefig``."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

_DETAIL_LABELS = {
    "studs": "studs (shear, EN 1994-2)",
    "bottom_flange": "bottom flange",
    "top_flange": "top flange (stud welds)",
}


def plot_fatigue_along(fr):
    """Design-life damage and damage-equivalent ranges of studs and flanges along the beam
    (a :class:`~monoslip.assessment.fatigue.FatigueResult`)."""
    fig, (ax0, ax1) = plt.subplots(2, 1, figsize=(7.0, 5.2), sharex=True, constrained_layout=True)
    for i, (name, d) in enumerate(fr.details.items()):
        label = _DETAIL_LABELS.get(name, name)
        color = f"C{i}"
        dmg = np.where(d.damage > 0, d.damage, np.nan)
        ax0.semilogy(fr.z, dmg, "o-", ms=2.5, lw=1.0, color=color, label=label)
        g = d.governing
        ax0.semilogy([fr.z[g]], [d.damage[g]], "*", ms=10, color=color)
        ax1.plot(fr.z, d.equivalent_range / 1e6, "o-", ms=2.5, lw=1.0, color=color, label=label)
        limit = d.curve.delta_c / (d.curve.gamma_Ff * d.curve.gamma_Mf) / 1e6
        ax1.axhline(limit, color=color, ls="--", lw=0.8)
    ax0.axhline(1.0, color="k", lw=0.8, ls=":")
    ax0.set(
        ylabel="damage D over the design life [-]",
        title=f"Miner damage along the beam: {fr.passages:.3g} passages in "
        f"{fr.years:g} years (stars: governing stations)",
    )
    lo, hi = ax0.get_ylim()
    ax0.set_ylim(lo, hi * 30.0)  # room for the legend above the curves
    ax0.legend(fontsize=7, loc="upper center", ncol=3)
    ax1.set(
        xlabel="station z [m]",
        ylabel="equivalent range at 2e6 [MPa]",
        title="Damage-equivalent ranges (dashed: reference strength / partial factors; "
        "0: below the cut-off)",
    )
    ax1.legend(fontsize=7, loc="upper right")
    for a in (ax0, ax1):
        a.grid(alpha=0.3, which="both")
        a.title.set_fontsize(9)
    return fig

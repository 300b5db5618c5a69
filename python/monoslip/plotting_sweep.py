"""Figures of sweeps (matplotlib), sized for a journal column
(3.5 in wide): the slip-regions figure and envelopes / comfort against speed."""
from __future__ import annotations

import math
from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np

COLUMN_WIDTH = 3.5  # [in]

#: axis label (quantity, unit, factor from SI to the plotted unit) of summary keys
_LABELS = (
    (".v.impact_factor", ("impact factor of v", "-", 1.0)),
    (".slip.impact_factor", ("impact factor of slip", "-", 1.0)),
    (".v.peak", ("peak deflection", "mm", 1e3)),
    (".v.dynamic", ("dynamic deflection", "mm", 1e3)),
    (".w.peak", ("peak lateral displ.", "mm", 1e3)),
    (".slip.peak", ("peak slip", "mm", 1e3)),
    (".slip.dynamic", ("dynamic slip", "mm", 1e3)),
    (".v_acc.peak", ("peak beam vert. acc.", "m/s$^2$", 1.0)),
    (".ay.peak", ("peak floor vert. acc.", "m/s$^2$", 1.0)),
    (".ax.peak", ("peak floor lat. acc.", "m/s$^2$", 1.0)),
    (".sperling_v", ("Sperling W$_z$ vertical", "-", 1.0)),
    (".sperling_l", ("Sperling W$_z$ lateral", "-", 1.0)),
    (".aw_v", ("a$_w$ vertical (Wk)", "m/s$^2$", 1.0)),
    (".aw_l", ("a$_w$ lateral (Wd)", "m/s$^2$", 1.0)),
    (".av", ("a$_v$", "m/s$^2$", 1.0)),
    (".connector_force.peak", ("peak connector force", "kN/m", 1e-3)),
    (".N_concrete.peak", ("peak slab axial force", "kN", 1e-3)),
    (".N_steel.peak", ("peak girder axial force", "kN", 1e-3)),
)


def metric_label(name: str) -> tuple[str, str, float]:
    """(quantity, unit, factor SI -> plotted unit) for a summary key."""
    for suffix, lab in _LABELS:
        if name.endswith(suffix):
            return lab
    return (name, "SI", 1.0)


def _where(name: str) -> str:
    parts = name.split(".")
    if parts[0] == "beam" and len(parts) > 2:
        return parts[1].replace("_", " ")
    if parts[0].startswith("car"):
        return parts[0] + (f" {parts[2]}" if len(parts) > 3 and parts[1] == "floor" else "")
    return ""


def plot_slip_regions(regions, metrics: Sequence[str] | None = None, width: float = COLUMN_WIDTH,
                      fatigue: dict | None = None, caption: str | None = None):
    """Responses against connection stiffness (log axis), one panel per metric, and, with
    ``fatigue`` ({'k', 'studs', 'bottom_flange', 'k_damage_1', 'k_governs'}: stiffnesses
    [N/m^2], design-life damages [-] and the stiffnesses where the stud damage reaches 1
    and passes the bottom flange's), a last panel of stud fatigue over the stiffness.

    The fluctuating region (below the overall critical stiffness) is shaded, the smooth
    region left clear; each metric's own critical value is a solid vertical line, the
    overall one dashed; the tolerance band about the limit is the grey strip; where several
    cases share a stiffness (seeds) their range is drawn around the median.  The top axis
    shows alpha L = alpha(k) L.  The markers are the stiffnesses run (an adaptive search
    runs only some grid points; ``caption`` can say so under the title).
    """
    ms = list(regions.metrics if metrics is None else metrics)
    n = len(ms) + (fatigue is not None)
    fig, axes = plt.subplots(n, 1, figsize=(width, 0.6 + 1.35 * n), sharex=True,
                             squeeze=False, constrained_layout=True)
    k = regions.stiffness
    kpos = k > 0
    kc_all = regions.critical_stiffness["overall"]
    c = regions.alpha_per_sqrt_k
    for i, (ax, m) in enumerate(zip(axes[:, 0], ms)):
        label, unit, f = metric_label(m)
        y = regions.curves[m] * f
        lo, hi = (s * f for s in regions.spread[m])
        if np.any(hi > lo):
            ax.fill_between(k[kpos], lo[kpos], hi[kpos], color="C0", alpha=0.25, lw=0,
                            label="range over cases")
        ax.plot(k[kpos], y[kpos], "o-", color="C0", ms=2.2, lw=0.9, label="median")
        lim, band = regions.limit[m] * f, regions.band[m] * f
        ax.axhspan(lim - band, lim + band, color="0.6", alpha=0.35, lw=0,
                   label=f"limit $\\pm$ {regions.tol:g}" + (" max" if regions.absolute[m]
                                                            else ""))
        if math.isfinite(kc_all):
            ax.axvspan(k[kpos].min(), kc_all, color="C3", alpha=0.08, lw=0,
                       label="fluctuating region")
            ax.axvline(kc_all, color="k", ls="--", lw=0.8)
        kc = regions.critical_stiffness[m]
        where = _where(m)
        note = f"{where}: " if where else ""
        if math.isfinite(kc):
            ax.axvline(kc, color="C3", lw=1.0, label="critical (this metric)")
            note += f"critical {kc:.2g} N/m$^2$, $\\alpha L$ = {regions.alpha_L[m]:.1f}"
        else:
            note += "not settled inside the sweep"
        ax.text(0.02, 0.04, note, transform=ax.transAxes, fontsize=6, ha="left", va="bottom",
                bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=1.0))
        ax.set_xscale("log")
        ax.set_ylabel(f"{label}\n[{unit}]", fontsize=7)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3, lw=0.4)
        if i == 0:
            if math.isfinite(kc_all):
                ax.plot([], [], color="k", ls="--", lw=0.8, label="critical (overall)")
            ax.legend(fontsize=5.5, loc="upper right", frameon=False)
        if i == 0 and math.isfinite(c) and c > 0:
            sec = ax.secondary_xaxis("top", functions=(lambda x: np.sqrt(np.maximum(x, 0)) * c,
                                                       lambda a: (np.asarray(a) / c) ** 2))
            sec.set_xscale("log")
            sec.set_xlabel(r"$\alpha L$ [-]", fontsize=7)
            sec.tick_params(labelsize=7)
    if fatigue is not None:
        _fatigue_panel(axes[-1, 0], fatigue, kc_all)
    axes[-1, 0].set_xlabel("connection stiffness k [N/m$^2$]", fontsize=7)
    title = "Slip regions"
    if math.isfinite(kc_all):
        title += (f": critical k = {kc_all:.2g} N/m$^2$, "
                  f"$\\alpha L$ = {regions.alpha_L['overall']:.1f}")
    if caption:
        title += f"\n{caption}"
    fig.suptitle(title, fontsize=8)
    return fig


def _fatigue_panel(ax, fat: dict, kc_all: float) -> None:
    """Design-life damage of the studs and of the bottom flange over the stiffness."""
    k = fat["k"]
    ax.loglog(k, fat["studs"], "o-", color="C2", ms=2.2, lw=0.9, label="studs")
    ax.loglog(k, fat["bottom_flange"], "s-", color="C1", ms=2.0, lw=0.9,
              label="bottom flange")
    ax.axhline(1.0, color="k", lw=0.7, ls=":")
    if math.isfinite(kc_all):
        ax.axvline(kc_all, color="k", ls="--", lw=0.8)
    b = fat.get("buildable")
    label = "rows not 5d-0.8 m apart"
    for lo, hi in ((k.min(), b[0]), (b[1], k.max())) if b else ((k.min(), k.max()),):
        if hi > lo:
            ax.axvspan(lo, hi, facecolor="0.85", edgecolor="0.6", hatch="///", lw=0,
                       alpha=0.5, label=label)
            label = None
    notes = []
    if math.isfinite(fat["k_governs"]):
        ax.axvline(fat["k_governs"], color="C2", lw=1.0)
        notes.append(f"studs govern below {fat['k_governs']:.2g} N/m$^2$")
    if math.isfinite(fat["k_damage_1"]):
        notes.append(f"stud D = 1 at {fat['k_damage_1']:.2g} N/m$^2$")
    ax.set_title("; ".join(notes) or "studs never govern in the sweep", fontsize=6, pad=2)
    top = max(np.nanmax(fat["studs"]), np.nanmax(fat["bottom_flange"]), 1.0)
    ax.set_ylim(1e-6, top * 30.0)
    ax.set_ylabel("fatigue damage\nover design life [-]", fontsize=7)
    ax.tick_params(labelsize=7)
    ax.grid(alpha=0.3, lw=0.4)
    ax.legend(fontsize=5.5, loc="upper right", framealpha=0.9, edgecolor="none")


def plot_speed_envelopes(sweep, metrics: Sequence[str] = ("beam.midspan.v.peak",
                                                        "beam.midspan.v.impact_factor",
                                                        "car0.floor.mid.ay.peak",
                                                        "car0.sperling_v"),
                         group: str | None = None, width: float = COLUMN_WIDTH,
                         sperling_limits: bool = True):
    """Envelopes and comfort against speed.

    One panel per metric over the sweep's ``speed`` axis (plotted in km/h): the median over
    the other cases at each speed and, when there are several, their min-max envelope.
    ``group`` names an axis (e.g. ``load``) drawn as separate lines.  Sperling panels carry
    the GB 5599 grade limits (2.5 excellent, 2.75 good, 3.0 acceptable).
    """
    if "speed" not in sweep.params:
        raise ValueError(f"plot_speed_envelopes needs a 'speed' axis [m/s]; this sweep has "
                         f"{list(sweep.params)}")
    if group is not None and group not in sweep.params:
        raise ValueError(f"group {group!r} is not an axis of the sweep ({list(sweep.params)})")
    v = np.asarray(sweep.params["speed"], dtype=float)
    groups = [None] if group is None else list(dict.fromkeys(sweep.params[group].tolist()))
    ms = [m for m in metrics if m in sweep.summary]
    if not ms:
        raise ValueError(f"none of {list(metrics)} is in the sweep summaries")
    fig, axes = plt.subplots(len(ms), 1, figsize=(width, 0.5 + 1.35 * len(ms)), sharex=True,
                             squeeze=False, constrained_layout=True)
    speeds = np.unique(v)
    for i, (ax, m) in enumerate(zip(axes[:, 0], ms)):
        label, unit, f = metric_label(m)
        y = sweep.summary[m] * f
        for gi, g in enumerate(groups):
            sel_g = np.ones(v.size, bool) if g is None else (sweep.params[group] == g)
            med, lo, hi = [], [], []
            for s in speeds:
                yy = y[sel_g & (v == s)]
                yy = yy[np.isfinite(yy)]
                med.append(np.median(yy) if yy.size else np.nan)
                lo.append(yy.min() if yy.size else np.nan)
                hi.append(yy.max() if yy.size else np.nan)
            med, lo, hi = map(np.asarray, (med, lo, hi))
            col = f"C{gi}"
            lab = "median" if g is None else f"{group} {g}"
            ax.plot(speeds * 3.6, med, "o-", ms=2.5, lw=0.9, color=col, label=lab)
            if np.any(hi > lo):
                ax.fill_between(speeds * 3.6, lo, hi, color=col, alpha=0.2, lw=0,
                                label="envelope" if g is None else None)
        if sperling_limits and ".sperling" in m:
            for val, txt in ((2.5, "excellent"), (2.75, "good"), (3.0, "acceptable")):
                ax.axhline(val, color="0.4", ls=":", lw=0.7)
                ax.text(speeds[0] * 3.6, val, f" {txt} < {val}", fontsize=5.5, va="bottom",
                        color="0.3")
        where = _where(m)
        ax.set_ylabel(f"{label}\n[{unit}]", fontsize=7)
        if where:
            ax.set_title(where, fontsize=7, loc="right", pad=2)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3, lw=0.4)
        if i == 0 and group is not None:
            ax.fill_between([], [], [], color="0.6", alpha=0.4, lw=0,
                            label="min-max over the other cases")
        ax.legend(fontsize=5.5, frameon=False, loc="best")
    axes[-1, 0].set_xlabel("speed [km/h]", fontsize=7)
    fig.suptitle("Envelopes and comfort against speed", fontsize=8)
    return fig

"""Figures (matplotlib, non-interactive backend): labelled axes with SI units."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np


def plot_beam_state(beam, state, modes, z):
    """Deflection, slip and axial forces along the beam, and the natural frequencies."""
    fig, ax = plt.subplots(2, 2, figsize=(7.0, 5.0), constrained_layout=True)
    ax[0, 0].plot(z, state.deflection(z) * 1e3, color="k")
    ax[0, 0].set(xlabel="z [m]", ylabel="vertical deflection v [mm]", title="Deflection")
    ax[0, 1].plot(z, state.slip(z) * 1e3, color="C0")
    ax[0, 1].set(xlabel="z [m]", ylabel="slip s [mm]",
                 title=f"Interface slip (alpha L = {beam.alpha_L:.1f})")
    ax[1, 0].plot(z, state.axial_force(z, "concrete") / 1e3, label="slab")
    ax[1, 0].plot(z, state.axial_force(z, "steel") / 1e3, label="girder")
    ax[1, 0].set(xlabel="z [m]", ylabel="axial force N [kN]", title="Layer axial forces")
    ax[1, 0].legend()
    kinds = sorted(set(modes.kind))
    for i, k in enumerate(kinds):
        sel = [j for j, kk in enumerate(modes.kind) if kk == k]
        ax[1, 1].plot(np.array(sel) + 1, modes.frequencies[sel], "o", label=k, color=f"C{i}")
    ax[1, 1].set(xlabel="mode number [-]", ylabel="frequency [Hz]", title="Natural modes")
    ax[1, 1].legend(fontsize=7)
    for a in ax.flat:
        a.grid(alpha=0.3)
    return fig


_UNITS = {"v": ("deflection", "m"), "w": ("lateral displacement", "m"), "twist": ("twist", "rad"),
          "v_acc": ("vertical acceleration", "m/s$^2$"), "w_acc": ("lateral acceleration", "m/s$^2$"),
          "slip": ("slip", "m"), "connector_force": ("connector force", "N/m"),
          "N_concrete": ("slab axial force", "N"), "N_steel": ("girder axial force", "N"),
          "ay": ("vertical acceleration", "m/s$^2$"), "ax": ("lateral acceleration", "m/s$^2$")}


def plot_time_histories(result, channels):
    """One panel per channel against time, with the quasi-static reference where run."""
    n = max(len(channels), 1)
    fig, axes = plt.subplots(n, 1, figsize=(7.0, 1.9 * n), sharex=True, constrained_layout=True,
                             squeeze=False)
    for ax, name in zip(axes[:, 0], channels):
        label, unit = _UNITS.get(name.rsplit(".", 1)[-1], (name, "SI"))
        ax.plot(result.time, result.channel(name), lw=0.8, color="k", label="dynamic")
        if name in result.reference:
            ax.plot(result.time, result.reference[name], lw=0.8, color="C1", ls="--",
                    label="quasi-static")
            ax.legend(fontsize=7, loc="upper right")
        ax.set_ylabel(f"{label} [{unit}]", fontsize=8)
        ax.set_title(name, fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time t [s]")
    return fig


def plot_mode_shapes(modes, n: int | None = None, points: int = 301):
    """Mode shapes along the beam: vertical v, lateral w and twist of the first ``n`` modes
    (default all), each normalised to its largest component, labelled with its frequency."""
    beam = modes.beam
    n = len(modes.frequencies) if n is None else min(n, len(modes.frequencies))
    z = np.linspace(0.0, beam.length, points)
    fig, axes = plt.subplots(n, 1, figsize=(7.0, 1.3 * n + 0.6), sharex=True,
                             constrained_layout=True, squeeze=False)
    for i, ax in enumerate(axes[:, 0]):
        v, w, t = (modes.field(i, z, q) for q in ("v", "w", "twist"))
        # twist scaled by half the section width so it reads as a displacement [m]
        t = t * 0.5 * beam.section.width
        scale = max(np.max(np.abs(v)), np.max(np.abs(w)), np.max(np.abs(t)), 1e-300)
        ax.plot(z, v / scale, label="vertical v")
        ax.plot(z, w / scale, label="lateral w")
        ax.plot(z, t / scale, label="twist x b/2")
        ax.set_ylabel("shape [-]", fontsize=8)
        ax.set_title(f"mode {i + 1}: {modes.frequencies[i]:.2f} Hz, {modes.kind[i]}", fontsize=8)
        ax.grid(alpha=0.3)
        for s0 in beam.span_starts[1:]:
            ax.axvline(s0, color="0.6", lw=0.6)
    axes[0, 0].legend(fontsize=7, ncol=3, loc="upper right")
    axes[-1, 0].set_xlabel("z [m]")
    return fig


_DETAIL_LABELS = {"studs": "studs (shear, EN 1994-2)", "bottom_flange": "bottom flange",
                  "top_flange": "top flange (stud welds)"}


def plot_fatigue_along(fr):
    """Design-life damage and damage-equivalent ranges of studs and flanges along the beam
    (a :class:`~monoslip.fatigue.FatigueResult`)."""
    fig, (ax0, ax1) = plt.subplots(2, 1, figsize=(7.0, 5.2), sharex=True,
                                   constrained_layout=True)
    for i, (name, d) in enumerate(fr.details.items()):
        label = _DETAIL_LABELS.get(name, name)
        color = f"C{i}"
        dmg = np.where(d.damage > 0, d.damage, np.nan)
        ax0.semilogy(fr.z, dmg, "o-", ms=2.5, lw=1.0, color=color, label=label)
        g = d.governing
        ax0.semilogy([fr.z[g]], [d.damage[g]], "*", ms=10, color=color)
        ax1.plot(fr.z, d.equivalent_range / 1e6, "o-", ms=2.5, lw=1.0, color=color,
                 label=label)
        limit = d.curve.delta_c / (d.curve.gamma_Ff * d.curve.gamma_Mf) / 1e6
        ax1.axhline(limit, color=color, ls="--", lw=0.8)
    ax0.axhline(1.0, color="k", lw=0.8, ls=":")
    ax0.set(ylabel="damage D over the design life [-]",
            title=f"Miner damage along the beam: {fr.passages:.3g} passages in "
                  f"{fr.years:g} years (stars: governing stations)")
    lo, hi = ax0.get_ylim()
    ax0.set_ylim(lo, hi * 30.0)  # room for the legend above the curves
    ax0.legend(fontsize=7, loc="upper center", ncol=3)
    ax1.set(xlabel="station z [m]", ylabel="equivalent range at 2e6 [MPa]",
            title="Damage-equivalent ranges (dashed: reference strength / partial factors; "
                  "0: below the cut-off)")
    ax1.legend(fontsize=7, loc="upper right")
    for a in (ax0, ax1):
        a.grid(alpha=0.3, which="both")
        a.title.set_fontsize(9)
    return fig

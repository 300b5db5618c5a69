"""Figures (matplotlib, non-interactive backend) for a journal reviewer: each axis says what
is drawn with its SI unit (prefix chosen from the data: mm, mm/s², kN), mathtext symbols,
the words of the rest of the package (slab, steel), a colour-blind-safe cycle that does not
change between calls, and a caption line with the scenario.  Write them with
``monoslip._figstyle.save`` (PNG plus PDF and SVG) or ``fig.savefig``."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ._figstyle import PALETTE, add_caption, caption, legend_above, sci, si_scale, style

#: colour of each mode kind: the same kind has the same colour in every figure
MODE_COLOURS = {
    "vertical bending": PALETTE[0],
    "lateral bending": PALETTE[1],
    "torsion": PALETTE[2],
    "axial": PALETTE[3],
    "slip": PALETTE[4],
}


def _mode_colour(kind: str, i: int) -> str:
    for key, colour in MODE_COLOURS.items():
        if key in kind:
            return colour
    return PALETTE[5 + i % 3]


def plot_beam_state(beam, state, modes, z, title: str | None = None):
    """Deflection, slip and layer axial forces along the beam, and the natural frequencies.

    Parameters
    ----------
    beam : TrackBeam
        The beam.
    state : BeamResponse
        A static state of the beam (``beam.static(...)``).
    modes : Modes
        Its modes (``beam.modes(n)``).
    z : array_like
        Stations [m] to draw at.
    title : str or None
        Caption line (the load case); None: the span, stiffness and alpha L.

    Returns
    -------
    matplotlib.figure.Figure
    """
    z = np.asarray(z, dtype=float)
    with style():
        fig, ax = plt.subplots(2, 2, figsize=(7.0, 5.0), constrained_layout=True)
        v = state.deflection(z)
        f, u = si_scale(v, "m")
        ax[0, 0].plot(z, v * f, color=PALETTE[0])
        ax[0, 0].set(xlabel="$z$ [m]", ylabel=f"vertical deflection $v$ [{u}]", title="Deflection")
        s = state.slip(z)
        f, u = si_scale(s, "m")
        ax[0, 1].plot(z, s * f, color=PALETTE[0])
        ax[0, 1].set(
            xlabel="$z$ [m]",
            ylabel=f"interface slip $s$ [{u}]",
            title=f"Interface slip ($\\alpha L$ = {beam.alpha_L:.1f})",
        )
        nc, ns = state.axial_force(z, "concrete"), state.axial_force(z, "steel")
        f, u = si_scale(np.concatenate([nc, ns]), "N")
        ax[1, 0].plot(z, nc * f, label="slab (concrete)", color=PALETTE[0])
        ax[1, 0].plot(z, ns * f, label="steel", color=PALETTE[1], ls="--")
        ax[1, 0].set(
            xlabel="$z$ [m]", ylabel=f"layer axial force $N$ [{u}]", title="Layer axial forces"
        )
        ax[1, 0].legend()
        kinds = list(dict.fromkeys(modes.kind))
        for i, k in enumerate(kinds):
            sel = [j for j, kk in enumerate(modes.kind) if kk == k]
            ax[1, 1].plot(
                np.array(sel) + 1, modes.frequencies[sel], "o", label=k, color=_mode_colour(k, i)
            )
        ax[1, 1].set(
            xlabel="mode number [-]", ylabel="natural frequency $f$ [Hz]", title="Natural modes"
        )
        ax[1, 1].legend(fontsize=6)
        for a in ax.flat:
            a.grid(True)
        if title is None:
            spans = " + ".join(f"{x:g}" for x in beam.spans)
            title = (
                f"{spans} m, k = {sci(beam.connection.stiffness)} N/m$^2$, "
                f"$\\alpha L$ = {beam.alpha_L:.1f}"
            )
        add_caption(fig, title)
    return fig


#: what a channel's last name part is: (quantity, symbol, SI unit)
_QUANTITY = {
    "v": ("vertical deflection", "v", "m"),
    "w": ("lateral displacement", "w", "m"),
    "twist": ("twist", r"\theta", "rad"),
    "v_acc": ("vertical acceleration", r"\ddot v", "m/s^2"),
    "w_acc": ("lateral acceleration", r"\ddot w", "m/s^2"),
    "slip": ("interface slip", "s", "m"),
    "connector_force": ("connector force", "q", "N/m"),
    "N_concrete": ("slab axial force", "N_c", "N"),
    "N_steel": ("steel axial force", "N_s", "N"),
    "ay": ("floor vertical acceleration", "a_y", "m/s^2"),
    "ax": ("floor lateral acceleration", "a_x", "m/s^2"),
    "force": ("force", "F", "N"),
    # a Viaduct's pier caps and bearings (docs/theory.md section 11.1)
    "ux": ("pier-top lateral displacement", "u_x", "m"),
    "uy": ("pier-top vertical displacement", "u_y", "m"),
    "uz": ("pier-top longitudinal displacement", "u_z", "m"),
    "rz": ("pier-top rotation", r"\varphi_z", "rad"),
    "ux_acc": ("pier-top lateral acceleration", r"\ddot u_x", "m/s^2"),
    "uy_acc": ("pier-top vertical acceleration", r"\ddot u_y", "m/s^2"),
    "uz_acc": ("pier-top longitudinal acceleration", r"\ddot u_z", "m/s^2"),
    "vertical": ("vertical bearing force", "F_y", "N"),
    "lateral": ("lateral bearing force", "F_x", "N"),
    "longitudinal": ("longitudinal bearing force", "F_z", "N"),
    "torsion": ("bearing torsional moment", "M_z", "N m"),
    "rotation_x": ("bearing moment about x", "M_x", "N m"),
    "rotation_y": ("bearing moment about y", "M_y", "N m"),
    "vertical_dashpot": ("vertical bearing dashpot force", "F_{d,y}", "N"),
    "lateral_dashpot": ("lateral bearing dashpot force", "F_{d,x}", "N"),
    "longitudinal_dashpot": ("longitudinal bearing dashpot force", "F_{d,z}", "N"),
    "torsion_dashpot": ("bearing dashpot torsional moment", "M_{d,z}", "N m"),
    "rotation_x_dashpot": ("bearing dashpot moment about x", "M_{d,x}", "N m"),
    "rotation_y_dashpot": ("bearing dashpot moment about y", "M_{d,y}", "N m"),
}
_DOF_UNIT = {"surge": "m", "sway": "m", "bounce": "m", "roll": "rad", "pitch": "rad", "yaw": "rad"}


def channel_label(name: str) -> tuple[str, str, str]:
    """(where, quantity with its symbol, SI unit) of a channel name, e.g.
    ('beam, midspan', 'vertical deflection $v$', 'm') for 'beam.midspan.v'."""
    parts = name.split(".")
    if parts[0] == "beam" and len(parts) == 3 and parts[2] in _QUANTITY:
        q, sym, unit = _QUANTITY[parts[2]]
        return f"beam, {parts[1].replace('_', ' ')}", f"{q} ${sym}$", unit
    if parts[0].startswith("car") and len(parts) == 4 and parts[1] == "floor":
        q, sym, unit = _QUANTITY[parts[3]]
        return f"car {parts[0][3:]}, floor {parts[2]}", f"{q} ${sym}$", unit
    if parts[0].startswith("car") and len(parts) == 4 and parts[2] in _DOF_UNIT:
        base = _DOF_UNIT[parts[2]]
        q, unit = {
            "q": (parts[2], base),
            "v": (f"{parts[2]} velocity", base + "/s"),
            "a": (f"{parts[2]} acceleration", base + "/s^2"),
        }[parts[3]]
        return f"car {parts[0][3:]}, {parts[1].replace('_', ' ')}", q, unit
    if parts[0].startswith("coupler") and parts[-1] == "force":
        return f"coupler {parts[0][7:]}", "longitudinal force (tension +)", "N"
    if name == "train.position":
        return "train", "position of the front $z$", "m"
    if name == "train.speed":
        return "train", "speed of the train $V$", "m/s"
    if name == "tyres.force":
        return "tyres", "tyre force (compression +)", "N"
    return name, name, "-"


def plot_time_histories(result, channels, caption_line: bool = True):
    """One panel per channel against time: the response and, where it was run, the
    quasi-static reference.

    Parameters
    ----------
    result : Result
        The run.
    channels : sequence of str
        Channel names; ``tyres.force`` draws the envelope (min, max) of the running tyres
        and of the side tyres instead of every tyre.
    caption_line : bool
        Write the scenario caption under the panels (default True).

    Returns
    -------
    matplotlib.figure.Figure
    """
    n = max(len(channels), 1)
    with style():
        fig, axes = plt.subplots(
            n, 1, figsize=(7.0, 0.5 + 1.7 * n), sharex=True, constrained_layout=True, squeeze=False
        )
        for ax, name in zip(axes[:, 0], channels):
            where, quantity, unit = channel_label(name)
            x = result.channel(name)
            f, u = si_scale(x, unit)
            if x.ndim == 2:  # tyre forces: envelopes per kind, not one line per tyre
                kind = result.events.get("tyre_kind", np.zeros(x.shape[1], int))
                for j, (sel, lab) in enumerate(
                    ((kind == 0, "running tyres"), (kind != 0, "guide and stabilising tyres"))
                ):
                    if np.any(sel):
                        ax.fill_between(
                            result.time,
                            x[:, sel].min(axis=1) * f,
                            x[:, sel].max(axis=1) * f,
                            color=PALETTE[j],
                            alpha=0.5,
                            lw=0,
                            label=f"{lab}: min-max",
                        )
                legend_above(ax, ncol=2)
            else:
                ax.plot(result.time, x * f, lw=0.8, color=PALETTE[0], label="response")
                if name in result.reference:
                    ax.plot(
                        result.time,
                        result.reference[name] * f,
                        lw=0.8,
                        color=PALETTE[1],
                        ls="--",
                        label="quasi-static reference",
                    )
                    legend_above(ax, ncol=2)
            ax.set_ylabel(f"{quantity}\n[{u}]")
            ax.set_title(where, loc="left")
            ax.grid(True)
        axes[-1, 0].set_xlabel("time $t$ [s]")
        if caption_line:
            add_caption(fig, caption(result.meta))
    return fig


def plot_mode_shapes(modes, n: int | None = None, points: int = 301):
    """Mode shapes along the beam: vertical v, lateral w and twist of the first ``n`` modes
    (default all), each normalised to its largest component, labelled with its frequency.

    Parameters
    ----------
    modes : Modes
        The beam's modes (``beam.modes(n)``).
    n : int or None
        Number of modes drawn (default all).
    points : int
        Stations along the beam.

    Returns
    -------
    matplotlib.figure.Figure
    """
    beam = modes.beam
    n = len(modes.frequencies) if n is None else min(n, len(modes.frequencies))
    z = np.linspace(0.0, beam.length, points)
    with style():
        fig, axes = plt.subplots(
            n, 1, figsize=(7.0, 1.3 * n + 0.9), sharex=True, constrained_layout=True, squeeze=False
        )
        for i, ax in enumerate(axes[:, 0]):
            v, w, t = (modes.field(i, z, q) for q in ("v", "w", "twist"))
            # twist scaled by half the section width so it reads as a displacement [m]
            t = t * 0.5 * beam.section.width
            scale = max(np.max(np.abs(v)), np.max(np.abs(w)), np.max(np.abs(t)), 1e-300)
            ax.plot(z, v / scale, label="vertical $v$", color=PALETTE[0])
            ax.plot(z, w / scale, label="lateral $w$", color=PALETTE[1], ls="--")
            ax.plot(z, t / scale, label=r"twist $\theta\,b/2$", color=PALETTE[2], ls=":")
            ax.set_ylabel("shape [-]")
            ax.set_title(
                f"mode {i + 1}: {modes.frequencies[i]:.2f} Hz, {modes.kind[i]}", loc="left"
            )
            ax.grid(True)
            for s0 in beam.span_starts[1:]:
                ax.axvline(s0, color="0.6", lw=0.6)
        fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside upper center", ncol=3)
        axes[-1, 0].set_xlabel("$z$ [m]")
    return fig


_DETAIL_LABELS = {
    "studs": "studs (shear, EN 1994-2)",
    "bottom_flange": "bottom flange",
    "top_flange": "top flange (stud welds)",
}


def plot_fatigue_along(fr):
    """Design-life damage and damage-equivalent ranges of studs and flanges along the beam
    (a :class:`~monoslip.fatigue.FatigueResult`)."""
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

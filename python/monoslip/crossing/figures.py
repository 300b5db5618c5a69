"""Figures (matplotlib, non-interactive backend) for a journal reviewer: each axis says what
is drawn with its SI unit (prefix chosen from the data: mm, mm/s², kN), mathtext symbols,
the words of the rest of the package (slab, steel), a colour-blind-safe cycle that does not
change between calls, and a caption line with the scenario.  Write them with
``monoslip.foundation.figstyle.save`` (PNG plus PDF and SVG) or ``fig.savefig``."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..foundation.figstyle import PALETTE, add_caption, caption, legend_above, si_scale, style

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

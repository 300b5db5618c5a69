"""Mesh convergence of the composite beam element: writes docs/figures/beam_convergence.png
and prints the table quoted in docs/beam_convergence.md.

Run from the repository root, with the package installed (pip install .):
    python3 docs/make_beam_convergence.py

Errors are measured against Newmark's closed forms (monoslip.verification.oracles): the midspan
deflection under a uniform load and the first vertical bending frequency (no axial or rotary
inertia), for three connection stiffnesses, on 1..16 elements over a 30 m span.
"""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
import monoslip as ms  # noqa: E402
from monoslip.verification.oracles import (  # noqa: E402
    newmark_frequencies,
    newmark_uniform,
    vertical_mode_indices,
)

L, Q = 30.0, 50e3
SEC = ms.CompositeSection.reference()
NS = np.array([1, 2, 4, 6, 8, 12, 16])
STIFFNESSES = (1e7, 1e8, 1e9)


def errors(k):
    v_ref = newmark_uniform(SEC, k, L, Q, 0.0)[0]
    f_ref = newmark_frequencies(SEC, k, L, 1, SEC.mass_per_length)[0]
    ev, ef = [], []
    for n in NS:
        b = ms.TrackBeam(
            spans=[L],
            section=SEC,
            connection=ms.Connection(stiffness=k, lines=1),
            elements_per_span=int(n),
            axial_inertia=False,
        )
        ev.append(abs(-b.static(distributed_load=-Q).deflection(0.5 * L) - v_ref) / v_ref)
        m = b.modes(6)
        ef.append(abs(m.frequencies[vertical_mode_indices(m, L, 1)[0]] - f_ref) / f_ref)
    return np.array(ev), np.array(ef)


def order(ns, e, lo=4, hi=8):
    sel = (ns >= lo) & (ns <= hi)
    return -np.polyfit(np.log(ns[sel]), np.log(e[sel]), 1)[0]


def main():
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
    print("k [N/m^2]  alpha L  n: " + " ".join(f"{n:8d}" for n in NS) + "   order(4..8)")
    for k in STIFFNESSES:
        ev, ef = errors(k)
        aL = SEC.alpha(k) * L
        for ax, e, what in ((axes[0], ev, "v_mid"), (axes[1], ef, "f1")):
            ax.loglog(
                NS, e, "o-", label=f"k = {k:.0e} N/m², αL = {aL:.1f} (p = {order(NS, e):.2f})"
            )
            print(
                f"{k:9.0e}  {aL:7.2f}  {what:5s}"
                + " ".join(f"{x:8.1e}" for x in e)
                + f"   {order(NS, e):.2f}"
            )
    for ax, title in zip(axes, ("midspan deflection, uniform load", "first vertical frequency")):
        ref = 3e-4 * (NS / NS[0]) ** -6.0
        ax.loglog(NS, ref, "k--", lw=1, label="slope −6")
        ax.axhspan(1e-13, 2e-10 if ax is axes[0] else 2e-9, color="0.9", zorder=0)
        ax.set_xlabel("elements on the 30 m span")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_ylabel("relative error vs Newmark closed form")
    axes[0].set_ylim(1e-12, 1e-2)
    fig.suptitle(
        "monoslip composite element: O(h⁶) convergence (grey: rounding / eigen-solver floor)",
        fontsize=10,
    )
    fig.tight_layout()
    out = os.path.join(HERE, "figures", "beam_convergence.png")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    fig.savefig(out, dpi=120)
    print("wrote", out)


if __name__ == "__main__":
    main()

"""Stud fatigue over the connection stiffness of a slip study: the sweep's fatigue columns
reduced to the damage curves of the studs and the bottom flange and the stiffnesses where
they cross (docs/guide.md, "Stud fatigue in the slip study").  The damage of one crossing
is :mod:`monoslip.assessment.fatigue`'s."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

#: the fatigue columns of the slip study's table
FATIGUE_METRICS = (
    "fatigue.studs.spacing",
    "fatigue.studs.diameter",
    "fatigue.studs.damage",
    "fatigue.studs.max_range",
    "fatigue.studs.equivalent_range",
    "fatigue.studs.station",
    "fatigue.studs.max_range_station",
    "fatigue.bottom_flange.damage",
    "fatigue.top_flange.damage",
)

#: closest rows EN 1994-1-1 6.6.5.7(4) allows, in stud diameters [-]
MIN_ROW_SPACING_DIAMETERS = 5.0
#: widest rows EN 1994-1-1 6.6.5.5(3) allows [m]
MAX_ROW_SPACING = 0.8


def layout_stiffness_range(studs) -> tuple[float, float]:
    """The connection stiffnesses a stud type can be built to: rows from
    ``MAX_ROW_SPACING`` = 0.8 m down to ``MIN_ROW_SPACING_DIAMETERS`` = 5 d apart, by the
    layout formula of ``Studs.stiffness`` (lines * per_row * k_sc / spacing).

    Parameters
    ----------
    studs : Studs
        The stud type (its ``spacing`` is not used).

    Returns
    -------
    (float, float)
        (k_min, k_max) [N/m^2]: the stiffness at rows 0.8 m apart and at rows 5 d apart.
    """
    widest = dataclasses.replace(studs, spacing=MAX_ROW_SPACING)
    closest = dataclasses.replace(studs, spacing=MIN_ROW_SPACING_DIAMETERS * studs.diameter)
    return float(widest.stiffness), float(closest.stiffness)


def _crossing(k, y, level) -> float:
    """Largest k where log y crosses log level, going down in k (log-linear between cases);
    NaN if it does not cross."""
    with np.errstate(divide="ignore"):
        d = np.log(np.maximum(y, 1e-300)) - np.log(np.maximum(level, 1e-300))
    idx = np.nonzero((d[:-1] > 0) != (d[1:] > 0))[0]
    if idx.size == 0:
        return math.nan
    i = idx[-1]
    t = d[i] / (d[i] - d[i + 1])
    return float(np.exp(np.log(k[i]) + t * (np.log(k[i + 1]) - np.log(k[i]))))


def stiffness_trade_off(sw) -> dict | None:
    """Stud fatigue over the connection stiffness of a slip study (the fatigue panel of
    ``monoslip.interfaces.plots.plot_slip_regions``).

    Parameters
    ----------
    sw : SweepResult
        A sweep over ``connection_stiffness`` [N/m^2] whose recipe has a stud type.

    Returns
    -------
    dict or None
        {'k': stiffnesses [N/m^2], 'studs', 'bottom_flange': median design-life damage [-],
        'k_damage_1': stiffness where the stud damage reaches 1 [N/m^2],
        'k_governs': below it the studs' damage exceeds the bottom flange's [N/m^2],
        'buildable': (k_min, k_max) [N/m^2] of rows 5 d to 0.8 m apart
        (:func:`layout_stiffness_range` of the recipe's stud type, whatever stiffnesses
        ran) or None when the sweep varies the stud type,
        'layout': per k, True where a layout of the stud type gives it (k in 'buildable';
        all True when the stud type varies),
        'diameter': stud diameter [m]}; None when the runs have no fatigue keys.
        'k_damage_1' and 'k_governs' are read off the whole sweep, also where no layout
        exists.
    """
    if "fatigue.studs.damage" not in sw.summary:
        return None
    k_all = np.asarray(sw.params["connection_stiffness"], dtype=float)
    k = np.unique(k_all[k_all > 0])
    med = {}
    for name in ("studs", "bottom_flange"):
        y = np.asarray(sw.summary[f"fatigue.{name}.damage"], dtype=float)
        med[name] = np.array([np.nanmedian(y[k_all == kk]) for kk in k])
    d = float(np.nanmedian(sw.summary["fatigue.studs.diameter"]))
    studs = getattr(sw.spec, "studs", None)
    buildable = None if studs is None or "studs" in sw.params else layout_stiffness_range(studs)
    # the stiffnesses are spacing_for's inverse of the layout formula: the bounds hold
    # to its rounding, which the relative margin admits
    margin = 1e-12
    layout = (
        np.ones(k.shape, dtype=bool)
        if buildable is None
        else (k >= buildable[0] * (1 - margin)) & (k <= buildable[1] * (1 + margin))
    )
    return {
        "k": k,
        "studs": med["studs"],
        "bottom_flange": med["bottom_flange"],
        "buildable": buildable,
        "layout": layout,
        "diameter": d,
        "k_damage_1": _crossing(k, med["studs"], np.ones_like(k)),
        "k_governs": _crossing(k, med["studs"], med["bottom_flange"]),
    }

"""Serviceability limits of the design checks in ``Result.summary()``, with their sources.

The summary reports each check as a utilisation, value / limit (1 is the limit): the deck
acceleration over the EN 1990 A2.4.4.2.1 band and the vertical deflection.  The deck-twist
limit is declared here with its source but not yet checked: the run records the twist at
the stations only, and the twist over 3 m needs a twist-rate probe (issue 25 B9, left).
EN 1990 Annex A2 is a code for railway bridges; a straddle monorail's tyres run on the
track beam itself, so the limits are applied by analogy, and every field can be set
(``Scenario(design_limits=DesignLimits(...))``).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..foundation import validate as check

__all__ = ["TWIST_BASE", "DesignLimits"]

#: the length over which EN 1990 A2.4.4.2.2 measures the deck twist [m]
TWIST_BASE = 3.0


@dataclass(frozen=True)
class DesignLimits:
    """Limits of the summary's design checks (all > 0).

    Parameters
    ----------
    deck_acceleration : float
        Peak vertical deck acceleration over the EN 1990 A2.4.4.2.1 band [m/s^2], default
        5.0: EN 1990 A2.4.4.2.1(4)P, 5 m/s^2 for direct fastened track (3.5 m/s^2 for
        ballasted track).  A monorail beam carries the tyres directly, with no ballast to
        destabilise (the reason for the 3.5 m/s^2 limit), so the direct-fastened value is
        the default; set 3.5 for a ballast-like criterion.
    span_over_deflection : float
        L / delta: the peak vertical deflection at a station may reach span / this [-],
        default 600: EN 1990 A2.4.4.2.3(1), total deflection L/600 (stated there for LM71
        and its alpha factor; applied here to the simulated train, dynamic response
        included).  No monorail code's value is built in: set it from the code of the
        project.
    twist : float
        Deck twist t over :data:`TWIST_BASE` = 3 m [m], default 4.5e-3: EN 1990
        A2.4.4.2.2(2)P for V <= 120 km/h (3.0e-3 for 120 < V <= 200 km/h, 1.5e-3 above).
    twist_gauge : float
        The lateral lever s [m] that turns the rotation difference over 3 m into the twist
        t = s * delta theta, default 1.435 (the standard gauge EN 1990 A2.4.4.2.2 states the
        limits for); a monorail has no gauge: set the lever of the tyres that resist roll
        (e.g. the stabilizing-tyre spacing) for a project value.
    """

    deck_acceleration: float = 5.0
    span_over_deflection: float = 600.0
    twist: float = 4.5e-3
    twist_gauge: float = 1.435

    def __post_init__(self):
        check.positive("DesignLimits.deck_acceleration", self.deck_acceleration, "m/s^2")
        check.positive("DesignLimits.span_over_deflection", self.span_over_deflection, "-")
        check.positive("DesignLimits.twist", self.twist, "m")
        check.positive("DesignLimits.twist_gauge", self.twist_gauge, "m")

    @property
    def twist_rotation(self) -> float:
        """The limit of the rotation difference over 3 m, t / s [rad]."""
        return self.twist / self.twist_gauge

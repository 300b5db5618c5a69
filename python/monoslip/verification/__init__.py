"""Verification: the package's oracle cases, run by ``monoslip verify`` and :func:`verify`.

Each case runs the model on a problem with an independent answer — a closed form, a
published value, a second method or a convergence rate — and reports computed value,
reference, error and tolerance. ``docs/verification.md`` is generated from a full run.
"""

from ._framework import (
    FAMILIES,
    Check,
    Convergence,
    VerificationReport,
    case,
    observed_order,
)
from .runner import registered_cases, verify

__all__ = [
    "FAMILIES",
    "Check",
    "Convergence",
    "VerificationReport",
    "case",
    "observed_order",
    "registered_cases",
    "verify",
]

"""The verification cases; importing this package registers them (one module per area)."""

from . import beam, dynamics, fatigue, signals  # noqa: F401

"""Verification cases (filled in by the case authors)."""

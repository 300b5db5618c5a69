"""Verification cases: comfort weightings and irregularity statistics."""

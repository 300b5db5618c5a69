"""Comfort indices of several floor points at once against the one-record public functions
(sperling, weighted_rms, vdv, mtvv, point_vibration_total: each filters its record itself)."""

from __future__ import annotations

import numpy as np
import pytest

from monoslip.assessment import indices as ix

DT = 1e-3


def test_rows_equal_the_single_record_functions():
    rng = np.random.default_rng(7)
    t = np.arange(0, 6.0, DT)
    av = np.array(
        [
            0.3 * np.sin(2 * np.pi * f * t) + 0.05 * rng.standard_normal(t.size)
            for f in (1.1, 4.0, 9.5)
        ]
    )
    al = 0.5 * av[::-1] + 0.02 * rng.standard_normal(av.shape)
    rows = ix._comfort_rows(av, al, DT, skip=0.5)
    assert list(rows) == list(ix.comfort_summary(av[0], al[0], DT))
    for i in range(3):
        # bound 1e-12 relative: the same operations, summed over rows instead of one record
        expect = {
            "sperling_v": ix.sperling(av[i], DT, "vertical"),
            "sperling_l": ix.sperling(al[i], DT, "lateral"),
            "aw_v": ix.weighted_rms(av[i], DT, "Wk", skip=0.5),
            "aw_l": ix.weighted_rms(al[i], DT, "Wd", skip=0.5),
            "vdv_v": ix.vdv(av[i], DT, "Wk", skip=0.5),
            "vdv_l": ix.vdv(al[i], DT, "Wd", skip=0.5),
            "mtvv_v": ix.mtvv(av[i], DT, "Wk"),
            "mtvv_l": ix.mtvv(al[i], DT, "Wd"),
        }
        expect["av"] = ix.point_vibration_total(0.0, expect["aw_l"], expect["aw_v"], (1, 1, 1))
        for key, value in expect.items():
            assert rows[key][i] == pytest.approx(value, rel=1e-12), key


def test_rows_refuse_mismatched_shapes():
    with pytest.raises(ValueError, match="same shape"):
        ix._comfort_rows(np.zeros((2, 3000)), np.zeros((3, 3000)), DT)

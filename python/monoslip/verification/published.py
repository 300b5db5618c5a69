"""Published values the verification cases and the tests compare with (typed from the sources).

Only data and the sources' own formulas live here — nothing computed by the package.
"""

from __future__ import annotations

# ISO 2631-1:1997 Table 3 (principal frequency weightings), factor × 1000,
# typed from the standard: nominal one-third-octave centre frequency [Hz],
# Wk, Wd.
ISO2631_TABLE3 = """
0.1    31.2  62.4
0.125  48.6  97.3
0.16   79.0  158
0.2    121   243
0.25   182   365
0.315  263   530
0.4    352   713
0.5    418   853
0.63   459   944
0.8    477   992
1      482   1011
1.25   484   1008
1.6    494   968
2      531   890
2.5    631   776
3.15   804   642
4      967   512
5      1039  409
6.3    1054  323
8      1036  253
10     988   212
12.5   902   161
16     768   125
20     636   100
25     513   80.0
31.5   405   63.2
40     314   49.4
50     246   38.8
63     186   29.5
80     132   21.1
100    88.7  14.1
125    54.0  8.63
160    28.5  4.55
200    15.2  2.43
250    7.90  1.26
315    3.98  0.64
400    1.95  0.31
"""

# The printed Wd entry at 10 Hz, 212, does not follow the standard's own Annex A
# definition (0.2017) nor its smooth neighbours (253 at 8 Hz, 161 at 12.5 Hz;
# Wd falls as 1/f there, giving ≈ 202); it is checked separately below.
WD_10HZ_PRINTED = "212"


def iso2631_table3() -> list[tuple[str, float, str]]:
    """Rows (weighting, nominal band centre frequency [Hz], printed factor x 1000 as text)."""
    rows = []
    for line in ISO2631_TABLE3.strip().splitlines():
        f, wk, wd = line.split()
        rows.append(("Wk", float(f), wk))
        rows.append(("Wd", float(f), wd))
    return rows


def sperling_by_hand(a_cm: float, f: float, corr: float) -> float:
    """GB 5599 / Sperling: W = 0.896 (A^3 F(f) / f)^0.1 for one sinusoid of amplitude A
    [cm/s^2] at f [Hz], F(f) the correction factor read from the standard's table."""
    return 0.896 * (a_cm**3 * corr / f) ** 0.1


#: (direction, f [Hz], F(f) evaluated by hand from the GB 5599 table)
SPERLING_CASES = [
    ("vertical", 2.0, 0.325 * 2.0**2),  # 0.5-5.9 Hz: 0.325 f^2
    ("vertical", 8.0, 400.0 / 8.0**2),  # 5.9-20 Hz: 400/f^2
    ("vertical", 30.0, 1.0),  # > 20 Hz
    ("lateral", 1.5, 0.8 * 1.5**2),  # 0.5-5.4 Hz: 0.8 f^2
    ("lateral", 10.0, 650.0 / 10.0**2),  # 5.4-26 Hz: 650/f^2
    ("lateral", 35.0, 1.0),  # > 26 Hz
]

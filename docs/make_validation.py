"""Write docs/validation.md from the table of checks in tests/validation_table.py.

python3 docs/make_validation.py    (with the package installed: pip install .)
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from validation_table import markdown  # noqa: E402

if __name__ == "__main__":
    out = ROOT / "docs" / "validation.md"
    out.write_text(markdown())
    print(f"wrote {out}")

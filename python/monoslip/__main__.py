"""``python -m monoslip``: the command line (:mod:`monoslip.interfaces.cli`)."""

from .interfaces.cli import main

if __name__ == "__main__":
    raise SystemExit(main())

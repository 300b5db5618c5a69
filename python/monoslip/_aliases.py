"""The module paths of monoslip 0.1 (``monoslip.plotting_sweep``, ``monoslip.substructure``,
``monoslip.fatigue``, ...), kept importable after the package was grouped by layer
(docs/architecture.md): each old path is the module that now holds its contents, imported
when first asked for.  ``monoslip.simulate`` and ``monoslip.sweep`` are not among them:
those names are the functions ``ms.simulate`` and ``ms.sweep``.  A name that moved up a
floor out of its module (``monoslip.fatigue.stiffness_trade_off``, now in the studies) is
put back on the old module (``MOVED_NAMES``): the lower floor cannot import it."""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys

#: old path (under monoslip) -> the module that holds it now
OLD_PATHS = {
    "section": "model.section",
    "beam": "model.beam",
    "substructure": "model.substructure",
    "vehicle": "model.vehicle",
    "irregularity": "model.irregularity",
    "speed_profile": "model.speed_profile",
    "indices": "assessment.indices",
    "fatigue": "assessment.fatigue",
    "recipe": "studies.recipe",
    "regions": "studies.regions",
    "search": "studies.search",
    "sweep_result": "studies.sweep_result",
    "scenario_file": "interfaces.scenario_file",
    "cli": "interfaces.cli",
    "plotting": "interfaces.plots",
    "plotting_sweep": "interfaces.plots",
    "_figstyle": "foundation.figstyle",
}

#: module (under monoslip) -> {name it exported in 0.1: the module above that holds it now}
MOVED_NAMES = {
    "assessment.fatigue": {"stiffness_trade_off": "studies.fatigue_study"},
}


class _OldPathFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    def find_spec(self, fullname, path=None, target=None):
        pkg, _, leaf = fullname.partition(".")
        if pkg == "monoslip" and leaf in OLD_PATHS:
            return importlib.util.spec_from_loader(fullname, self)
        return None

    def create_module(self, spec):
        return importlib.import_module(f"monoslip.{OLD_PATHS[spec.name.partition('.')[2]]}")

    def exec_module(self, module):
        """The module was executed under its own name: nothing more to run."""


def install() -> None:
    """Put the finder on ``sys.meta_path`` (once) and the moved names back on their old
    modules (in their ``__all__`` too)."""
    if not any(isinstance(f, _OldPathFinder) for f in sys.meta_path):
        sys.meta_path.append(_OldPathFinder())
    for old, names in MOVED_NAMES.items():
        module = importlib.import_module(f"monoslip.{old}")
        for name, home in names.items():
            setattr(module, name, getattr(importlib.import_module(f"monoslip.{home}"), name))
            if name not in module.__all__:
                module.__all__.append(name)

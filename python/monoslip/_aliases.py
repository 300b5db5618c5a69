"""The module paths of monoslip 0.1 (``monoslip.plotting_sweep``, ``monoslip.substructure``,
``monoslip.fatigue``, ...), kept importable after the package was grouped by layer
(docs/architecture.md): each old path is the module that now holds its contents, imported
when first asked for.  ``monoslip.simulate`` and ``monoslip.sweep`` are not among them:
those names are the functions ``ms.simulate`` and ``ms.sweep``."""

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
    """Put the finder on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, _OldPathFinder) for f in sys.meta_path):
        sys.meta_path.append(_OldPathFinder())

"""The summary table of a sweep (:class:`SweepResult`) and its exports."""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .recipe import ScenarioSpec
from .regions import SlipRegions, slip_regions


@dataclass(eq=False)  # columns are arrays: equality is identity, as for any result
class SweepResult:
    """Summary table of a sweep.

    Attributes
    ----------
    spec : ScenarioSpec
        The base recipe.
    axes : dict
        Axis name -> values in the order given (Cartesian sweeps) or the per-case values
        (explicit case lists).
    shape : tuple or None
        Grid shape of a Cartesian sweep (case order is row-major over ``axes``), None for an
        explicit case list.
    params : dict
        Axis name -> ndarray (n_cases,) of the per-case values.
    summary : dict
        Summary key -> ndarray (n_cases,) float64 (NaN where a case has no such key).
    keys : list of str
        The cases' store keys.
    seconds : ndarray
        Run time of each case [s] (as recorded when it was computed).
    store : Path or None
        Directory of the finished cases, if the sweep used one.
    search : dict or None
        For :func:`~monoslip.studies.search.slip_search`: the stiffness grid [N/m^2], the
        stiffnesses run in each round [N/m^2] and the search settings; None for a sweep.
    """

    spec: ScenarioSpec
    axes: dict
    shape: tuple | None
    params: dict
    summary: dict
    keys: list
    seconds: np.ndarray
    store: Path | None = None
    search: dict | None = None

    def __len__(self) -> int:
        return len(self.keys)

    def __repr__(self) -> str:
        return (
            f"SweepResult({len(self)} cases, axes={list(self.axes)}, {len(self.summary)} metrics)"
        )

    @property
    def metrics(self) -> list:
        """Names of the summary columns, sorted."""
        return sorted(self.summary)

    def __getitem__(self, name: str) -> np.ndarray:
        """A parameter or summary column by name."""
        if name in self.params:
            return self.params[name]
        if name in self.summary:
            return self.summary[name]
        raise KeyError(f"{name!r} is neither an axis ({list(self.params)}) nor a summary key")

    def grid(self, name: str) -> np.ndarray:
        """A column reshaped to the Cartesian grid ``shape``.

        Parameters
        ----------
        name : str
            An axis name or a summary key (values in that quantity's SI unit).

        Returns
        -------
        ndarray
            Of shape ``shape``, axes in the order of ``axes``.

        Raises
        ------
        ValueError
            The sweep is an explicit case list (no grid).
        KeyError
            ``name`` is neither an axis nor a summary key.
        """
        if self.shape is None:
            raise ValueError("grid() needs a Cartesian sweep; this one is a list of cases")
        return np.asarray(self[name]).reshape(self.shape)

    def columns(self, metrics: Iterable[str] | None = None) -> dict:
        """Parameter columns, then the chosen summary columns.

        Parameters
        ----------
        metrics : iterable of str or None
            Summary keys to include, in order; None (default): every metric, sorted.

        Returns
        -------
        dict
            Name -> ndarray (n_cases,).

        Raises
        ------
        KeyError
            A metric is not a summary key.
        """
        out = dict(self.params)
        for m in self.metrics if metrics is None else metrics:
            out[m] = self[m]
        return out

    def slip_regions(
        self,
        metrics: Sequence[str] | None = None,
        tol: float = 0.01,
        absolute: Iterable[str] | None = None,
        min_plateau: int = 2,
    ) -> SlipRegions:
        """Split this connection-stiffness sweep into fluctuating and smooth regions
        (:func:`~monoslip.studies.regions.slip_regions` of this table).

        Parameters
        ----------
        metrics : sequence of str, optional
            Summary keys to analyse (default: those of ``DEFAULT_SLIP_METRICS`` present).
        tol : float
            Tolerance [-] in (0, 1): relative to the limit, or to the largest value for the
            ``absolute`` metrics.
        absolute : iterable of str, optional
            Metrics whose band scale is their largest |value| (default: ``*.slip.peak`` and
            ``*.slip.dynamic``).
        min_plateau : int
            Fewest points [-] the smooth region must hold for a curve to count as settled,
            >= 1.

        Returns
        -------
        SlipRegions

        Raises
        ------
        ValueError
            The sweep has no ``connection_stiffness`` axis, or an argument is out of range.
        """
        return slip_regions(
            self, metrics=metrics, tol=tol, absolute=absolute, min_plateau=min_plateau
        )

    def to_pandas(self, metrics: Iterable[str] | None = None):
        """The table as a ``pandas.DataFrame``.

        Parameters
        ----------
        metrics : iterable of str or None
            Summary keys to include, in order; None (default): every metric, sorted.

        Returns
        -------
        pandas.DataFrame
            One row per case, axis columns then metric columns.

        Raises
        ------
        ImportError
            pandas is not installed.
        """
        try:
            import pandas as pd
        except ImportError as exc:
            raise ImportError("to_pandas() needs pandas (pip install pandas)") from exc
        return pd.DataFrame(self.columns(metrics))

    def to_xarray(self, metrics: Iterable[str] | None = None):
        """The table as an ``xarray.Dataset``.

        Parameters
        ----------
        metrics : iterable of str or None
            Summary keys to include, in order; None (default): every metric, sorted.

        Returns
        -------
        xarray.Dataset
            One variable per metric over the axes (Cartesian sweeps) or over a 'case'
            dimension with the axes as coordinates (case lists).

        Raises
        ------
        ImportError
            xarray is not installed.
        """
        try:
            import xarray as xr
        except ImportError as exc:
            raise ImportError("to_xarray() needs xarray (pip install xarray)") from exc
        names = self.metrics if metrics is None else list(metrics)
        if self.shape is not None:
            dims = list(self.axes)
            coords = {k: np.asarray(v) for k, v in self.axes.items()}
            return xr.Dataset({m: (dims, self.grid(m)) for m in names}, coords=coords)
        coords = {k: ("case", np.asarray(v)) for k, v in self.params.items()}
        return xr.Dataset({m: ("case", self.summary[m]) for m in names}, coords=coords)

    def to_csv(self, path, metrics: Iterable[str] | None = None) -> Path:
        """Write the table as CSV, one row per case.

        Parameters
        ----------
        path : str or os.PathLike
            Output file (overwritten); header row of column names.
        metrics : iterable of str or None
            Summary keys to include, in order; None (default): every metric, sorted.

        Returns
        -------
        pathlib.Path
            ``path``.
        """
        cols = self.columns(metrics)
        path = Path(path)
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(list(cols))
            for i in range(len(self)):
                w.writerow([_csv_value(cols[c][i]) for c in cols])
        return path

    def to_json(self, path, metrics: Iterable[str] | None = None) -> Path:
        """Write the table as JSON: ``{"axes": [...], "cases": [{axis..., metric...}]}``.

        Parameters
        ----------
        path : str or os.PathLike
            Output file (overwritten).
        metrics : iterable of str or None
            Summary keys to include, in order; None (default): every metric, sorted.

        Returns
        -------
        pathlib.Path
            ``path``.
        """
        cols = self.columns(metrics)
        rows = [{c: _json_value(cols[c][i]) for c in cols} for i in range(len(self))]
        path = Path(path)
        path.write_text(json.dumps({"axes": list(self.axes), "cases": rows}, indent=1))
        return path


def _csv_value(v):
    return repr(float(v)) if isinstance(v, (float, np.floating)) else str(v)


def _json_value(v):
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v

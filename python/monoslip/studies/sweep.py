"""Parameter sweeps: a scenario recipe, executors, a resumable store, the summary table.

A sweep runs one :class:`ScenarioSpec` (a recipe of plain parameters, see below) at every
combination of the values given on its *axes*, each case independently, and collects every
case's ``Result.summary()`` into a table of NumPy arrays.

Recipe
------
A :class:`ScenarioSpec` holds plain parameters (numbers, strings and, where a preset does not
fit, model objects such as a custom :class:`~monoslip.model.vehicle.Train`); ``spec.build()`` turns
it into a :class:`~monoslip.crossing.run.Scenario`.  An axis is any field of the spec
(``connection_stiffness``, ``speed``, ``load``, ``damping_ratio``, ``seed``, ``dt``, ...) or
the alias ``span`` (every span set to that length [m]).  A case is the base spec with the
axis values replaced (``dataclasses.replace``), so every other parameter is kept.  Specs
are frozen dataclasses and picklable: they travel to threads, processes or Dask workers and
each worker builds its own scenario.

Seeds
-----
The roughness is rebuilt from ``seed`` in every case, so a stiffness sweep sees the same
profile at every stiffness.  ``replicates=n`` adds a ``seed`` axis of ``n`` seeds derived
deterministically from the base seed (``numpy.random.SeedSequence(seed).spawn(n)``), so a
re-run draws the same seeds.

Store
-----
``store=DIR`` writes every finished case to ``DIR/cases/<key>.json`` (parameters, summary,
run time), each one written to a temporary file in the same directory, flushed to disk and
renamed over the final name, so a file is either absent or complete.  ``<key>`` is the
SHA-256 of the case's full recipe, so a re-run of the same sweep finds the finished cases
and computes only the rest: a killed sweep loses only the cases in flight.  ``DIR/sweep.json``
records the sweep key (hash of the base recipe without the swept fields, the axis names and
the package version); a run whose key differs (another scenario, other axes) raises
``ValueError`` naming the differing fields instead of mixing results.  The grid values on
the axes may change between runs (extending or refining a grid re-uses the cases it shares).
One sweep at a time may write to a store (an exclusive ``flock`` on ``DIR/.lock``).

Executors
---------
``executor`` is ``"serial"``, ``"threads"`` (the C stepper releases the GIL),
``"processes"``, any :class:`concurrent.futures.Executor`, or a Dask ``distributed.Client``
(its ``get_executor()`` is used).  Cases are sent in batches (``batch_size``; by default
about four batches per worker for processes and other executors, one case per task for
threads) so that thousands of short runs do not drown in task overhead.  Results do not
depend on the executor: every case is computed by the same deterministic code from the
same recipe.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from .._version import __version__
from ..crossing.scenario import Scenario
from ..foundation import validate as check
from ..foundation.blas import one_thread
from ..foundation.identity import content_hash, plain
from ..foundation.progress import bar as progress_bar
from .executors import dispatch
from .recipe import AXIS_ALIASES, ScenarioSpec, derive_seeds
from .regions import DEFAULT_SLIP_METRICS
from .store import STORE_FORMAT, Store
from .sweep_result import SweepResult

__all__ = [
    "ScenarioSpec",
    "SweepResult",
    "sweep",
    "load_sweep",
    "derive_seeds",
    "slip_study",
    "DEFAULT_SLIP_METRICS",
    "DEFAULT_STIFFNESSES",
]

#: the default slip study: 61 log-spaced connection stiffnesses [N/m^2]
DEFAULT_STIFFNESSES = np.logspace(5.0, 11.0, 61)
#: the most stiffnesses one slip study runs (a list or a log-spaced count)
MAX_STIFFNESSES = 10_000


def stiffness_list(name: str, values, min_len: int = 1) -> np.ndarray:
    """The slip study's stiffnesses ``values`` [N/m^2] checked: 1-D, finite, > 0, between
    ``min_len`` and :data:`MAX_STIFFNESSES` long (the length checked before the copy)."""
    n = len(values) if hasattr(values, "__len__") and np.ndim(values) == 1 else None
    if n is not None and n > MAX_STIFFNESSES:
        raise ValueError(
            f"{name} [N/m^2] has {n} values; a slip study takes at most {MAX_STIFFNESSES}"
        )
    return check.real_array(name, values, "N/m^2", ndim=1, low=0.0, low_open=True, min_len=min_len)


def _cases_from(axes: dict, cases) -> tuple[dict, tuple | None, list]:
    if cases is not None:
        if axes:
            raise ValueError("give either axes (keyword arrays) or cases=, not both")
        cases = [dict(c) for c in cases]
        if not cases:
            raise ValueError("cases must hold at least one case (a dict of axis values)")
        names = list(cases[0])
        for i, c in enumerate(cases):
            if list(c) != names:
                raise ValueError(
                    f"cases[{i}] has axes {list(c)}; every case must name the "
                    f"same axes {names} in the same order"
                )
        ax = {n: [c[n] for c in cases] for n in names}
        return ax, None, cases
    if not axes:
        raise ValueError(
            "a sweep needs at least one axis, e.g. connection_stiffness=[...] "
            "(N/m^2), or cases=[{...}, ...]"
        )
    ax = {}
    for name, values in axes.items():
        if isinstance(values, np.ndarray):
            vals = list(values.reshape(-1)) if values.ndim <= 1 else list(values)
        elif isinstance(values, (list, tuple, range)):
            vals = list(values)
        else:
            vals = [values]
        if not vals:
            raise ValueError(f"sweep axis {name!r} has no values")
        ax[name] = [plain(v) for v in vals]
    shape = tuple(len(v) for v in ax.values())
    combos = [dict(zip(ax, vals)) for vals in itertools.product(*ax.values())]
    return ax, shape, combos


def sweep(
    scenario=None,
    *,
    cases: Sequence[Mapping] | None = None,
    executor=None,
    workers: int | None = None,
    store=None,
    progress: bool = True,
    batch_size: int | None = None,
    replicates: int | None = None,
    moving_forces=None,
    **axes,
) -> SweepResult:
    """Run a scenario over parameter axes.

    Parameters
    ----------
    scenario : ScenarioSpec, Scenario or None
        The base case; a Scenario is turned into its recipe (``ScenarioSpec.from_scenario``);
        None is the default scenario (``ScenarioSpec()``).
    cases : sequence of dict, optional
        An explicit list of cases ({axis: value}), instead of the Cartesian product of
        ``axes``.
    executor : None, 'serial', 'threads', 'processes', Executor or dask Client
        Where cases run (default 'threads' on all cores).
    workers : int, optional
        Workers of the 'threads' / 'processes' pools (default ``os.cpu_count()``).
    store : path, optional
        Directory of finished cases; re-running the same sweep resumes (module docstring).
    progress : bool
        Show a tqdm progress bar.
    batch_size : int, optional
        Cases per task (default: one for serial and threads, else about four tasks per
        worker).
    replicates : int, optional
        Add a ``seed`` axis of this many seeds derived from the base seed.
    moving_forces : sequence of (offset [m], Fy [N]), optional
        With a Scenario: run moving forces instead of its train.
    **axes : array_like
        Axis name -> values; the cases are their Cartesian product, in row-major order.

    Returns
    -------
    SweepResult
    """
    if scenario is None:
        spec = (
            ScenarioSpec() if moving_forces is None else ScenarioSpec(moving_forces=moving_forces)
        )
    elif isinstance(scenario, ScenarioSpec):
        spec = (
            scenario
            if moving_forces is None
            else dataclasses.replace(scenario, moving_forces=moving_forces)
        )
    else:
        check.instance("scenario", scenario, Scenario, "None, a ScenarioSpec or a Scenario")
        spec = ScenarioSpec.from_scenario(scenario, moving_forces=moving_forces)
    if replicates is not None:
        if "seed" in axes or cases is not None:
            raise ValueError("replicates= adds the seed axis; do not give seed= or cases= too")
        axes["seed"] = derive_seeds(spec.seed, replicates)
    ax, shape, combos = _cases_from(axes, cases)
    swept = {AXIS_ALIASES.get(n, n) for n in ax}
    if "seed" in swept and not isinstance(spec.irregularity, str):
        raise ValueError(
            "the 'seed' axis rebuilds an ISO 8608 roughness; this scenario has "
            "its own Irregularity object (use ScenarioSpec(irregularity="
            "'iso8608', g0=..., seed=...))"
        )
    if batch_size is not None:
        batch_size = check.integer("batch_size", batch_size, low=1)
    check.boolean("progress", progress)
    if store is not None:
        store = check.path("store", store)

    specs = [_case(i, c, spec.with_values, **c) for i, c in enumerate(combos)]
    keys = [s.key() for s in specs]
    base_desc = {k: v for k, v in spec.describe().items() if k not in swept}
    manifest = {"format": STORE_FORMAT, "version": __version__, "axes": list(ax), "base": base_desc}
    sweep_key = content_hash(manifest)
    manifest["sweep_key"] = sweep_key

    st = Store(store, sweep_key, manifest) if store is not None else None
    try:
        records: dict[str, dict] = {}
        if st is not None:
            for k in dict.fromkeys(keys):
                rec = st.read(k, sweep_key)
                if rec is not None:
                    records[k] = rec
        todo: dict[str, tuple] = {}
        for i, (k, s, c) in enumerate(zip(keys, specs, combos)):
            if k not in records and k not in todo:
                _case(i, c, s.build)  # every model and relation check, before any case runs
                todo[k] = (s, c)
        _compute(
            todo,
            records,
            st,
            sweep_key,
            executor,
            workers,
            batch_size,
            progress,
            n_total=len(dict.fromkeys(keys)),
        )
    finally:
        if st is not None:
            st.close()
    return _assemble(
        spec, ax, shape, combos, keys, records, Path(store) if store is not None else None
    )


def _case(index: int, values: Mapping, make, /, **kwargs):
    """``make(**kwargs)`` (a case's recipe or its scenario), a bad input's error naming the
    case: every case is checked before the first one runs, so a bad case aborts the sweep
    with nothing computed (not after the cases before it, or in a worker)."""
    try:
        return make(**kwargs)
    except (TypeError, ValueError) as exc:
        kind = TypeError if isinstance(exc, TypeError) else ValueError
        where = ", ".join(f"{n}={v!r}" for n, v in values.items())
        raise kind(f"sweep case {index} ({where}): {exc}") from exc


class _NoBar:
    """The progress bar of a sweep that shows none (no tqdm instance: a disabled tqdm bar
    still starts tqdm's monitor thread and leaves it running)."""

    def update(self, n: int = 1) -> None:
        """Nothing to show.

        Parameters
        ----------
        n : int
            Cases finished [-].
        """

    def close(self) -> None:
        """Nothing to close."""


def _progress_bar(progress: bool, n_total: int, n_todo: int):
    if not progress or not n_todo:
        return _NoBar()
    return progress_bar(n_total, "sweep", "case", initial=n_total - n_todo, smoothing=0.1)


def _compute(todo, records, st, sweep_key, executor, workers, batch_size, progress, n_total):
    bar = _progress_bar(progress, n_total, len(todo))

    def finish(key, summary, seconds):
        spec, combo = todo[key]
        rec = {
            "key": key,
            "sweep_key": sweep_key,
            "params": {k: plain(v) for k, v in combo.items()},
            "summary": summary,
            "seconds": seconds,
        }
        if st is not None:
            st.write(rec)
        records[key] = rec
        bar.update(1)

    try:
        if not todo:
            return
        with one_thread():
            dispatch(todo, finish, executor, workers, batch_size)
    finally:
        bar.close()


def _assemble(spec, ax, shape, combos, keys, records, store) -> SweepResult:
    params = {}
    for n in ax:
        vals = [c[n] for c in combos]
        if all(isinstance(v, (int, float, np.number)) and not isinstance(v, bool) for v in vals):
            params[n] = np.array(vals)
        else:
            params[n] = np.array(vals, dtype=object)
    names: dict = {}
    for k in keys:
        for m in records[k]["summary"]:
            names.setdefault(m, None)
    summary = {}
    for m in names:
        col = np.full(len(keys), np.nan)
        for i, k in enumerate(keys):
            v = records[k]["summary"].get(m)
            if v is not None:
                col[i] = v
        summary[m] = col
    seconds = np.array([records[k].get("seconds", np.nan) for k in keys], dtype=float)
    axes = {
        n: (np.array(v) if params[n].dtype != object else np.array(v, dtype=object))
        for n, v in ax.items()
    }
    return SweepResult(spec, axes, shape, params, summary, list(keys), seconds, store)


def load_sweep(store) -> list:
    """Every case record in a store (list of dicts with 'key', 'params', 'summary',
    'seconds'), for inspection without re-running."""
    root = Path(store) / "cases"
    if not root.is_dir():
        raise ValueError(f"store {str(store)!r} has no cases/ directory")
    return [json.loads(p.read_text()) for p in sorted(root.glob("*.json"))]


# -- the slip study ---------------------------------------------------------------------------


def slip_study(scenario=None, stiffness=None, **kw) -> SweepResult:
    """The slip study: a scenario swept over the connection stiffness.

    Parameters
    ----------
    scenario : ScenarioSpec, Scenario or None
        The base case (see :func:`sweep`); None: the default scenario.
    stiffness : array_like or None
        1-D connection stiffnesses per unit length [N/m^2], > 0; None (default): 61
        log-spaced values from 1e5 to 1e11.
    **kw
        Further keywords of :func:`sweep` (``executor``, ``store``, ``replicates``, other
        axes ...).

    Returns
    -------
    SweepResult
        With a ``connection_stiffness`` axis, ready for :func:`slip_regions`.

    Raises
    ------
    ValueError
        ``stiffness`` is not a 1-D array of finite values > 0, at most
        :data:`MAX_STIFFNESSES` (10000) long.
    """
    k = DEFAULT_STIFFNESSES if stiffness is None else stiffness_list("stiffness", stiffness)
    return sweep(scenario, connection_stiffness=k, **kw)

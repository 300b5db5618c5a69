"""Parameter sweeps: a scenario recipe, executors, a resumable store, the summary table.

A sweep runs one :class:`ScenarioSpec` (a recipe of plain parameters, see below) at every
combination of the values given on its *axes*, each case independently, and collects every
case's ``Result.summary()`` into a table of NumPy arrays.

Recipe
------
A :class:`ScenarioSpec` holds plain parameters (numbers, strings and, where a preset does not
fit, model objects such as a custom :class:`~monoslip.vehicle.Train`); ``spec.build()`` turns
it into a :class:`~monoslip.simulate.Scenario`.  An axis is any field of the spec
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

import concurrent.futures as cf
import dataclasses
import hashlib
import itertools
import json
import math
import multiprocessing
import os
import tempfile
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from . import _validate as check
from ._blas import one_thread

__all__ = ["ScenarioSpec", "SweepResult", "sweep", "load_sweep", "derive_seeds",
           "slip_study", "DEFAULT_SLIP_METRICS", "DEFAULT_STIFFNESSES", "sweep_main"]

STORE_FORMAT = "monoslip-sweep/1"
#: the default slip study: 61 log-spaced connection stiffnesses [N/m^2]
DEFAULT_STIFFNESSES = np.logspace(5.0, 11.0, 61)
#: the responses of the default slip study (keys of ``Result.summary()``)
DEFAULT_SLIP_METRICS = ("beam.midspan.v.peak", "beam.left_support.slip.peak",
                        "car0.floor.mid.ay.peak", "car0.sperling_v",
                        "beam.midspan.v.impact_factor")
_LOADS = ("AW0", "AW2", "AW3")
_ALIASES = {"span": "spans"}


# -- the recipe ----------------------------------------------------------------------------

@dataclass(frozen=True)
class ScenarioSpec:
    """Plain parameters of a scenario; :meth:`build` makes the :class:`Scenario`.

    The defaults are the embedded default scenario (DESIGN 5): reference section, one 30 m
    span of 30 elements, two stud lines of 1.3e9 N/m^2 in total, 2 % damping, a 4-car
    ``hitachi_large`` train at AW2, 60 km/h, ISO 8608 roughness with seed 1, dt = 1 ms.

    Parameters
    ----------
    spans : tuple of float
        Span lengths [m], each > 0.  The sweep axis ``span`` sets every span.
    elements_per_span : int
        Elements per span, >= 1.
    connection_stiffness : float
        Connection stiffness per unit length, summed over stud lines [N/m^2], >= 0.
    connection_lines : int
        1 (one smeared line) or 2 (the section's stud lines).
    damping_ratio : float
        Rayleigh damping ratio [-] in [0, 1).
    damping_frequency : float
        Second Rayleigh anchor frequency [Hz], > 0.
    continuous : bool
        One beam continuous over the spans (True) or simply supported spans (False).
    nonstructural_mass : float
        Equipment mass on the beam axis [kg/m], >= 0.
    axial_inertia, rotary_inertia : bool
        Inertia terms of the beam (see ``TrackBeam``).
    element : {'conforming', 'paper'}
        Beam element layout (see ``TrackBeam``; default 'conforming').
    section : CompositeSection or None
        Cross-section; None is ``CompositeSection.reference()``.
    cars : int
        Number of ``hitachi_large`` cars, >= 1 (ignored when ``train`` is given).
    load : str
        Load case of the ``hitachi_large`` cars: 'AW0', 'AW2' or 'AW3'.
    train : Train or None
        A custom train; None builds ``Train.hitachi_large(cars, load)``.
    moving_forces : tuple of (offset [m], Fy [N]) or None
        Run constant moving forces (``simulate(..., moving_forces=...)``) instead of the train.
    speed : float
        Train speed [m/s], in (0, 300].
    irregularity : {'iso8608', 'none'} or Irregularity
        'iso8608': ``Irregularity.iso8608(g0, seed, wavelengths, alignment_g0, n_harmonics)``;
        'none': smooth track; an Irregularity object is used as it is (then ``seed`` is not
        a sweep axis).
    g0 : float
        ISO 8608 G0 of the running surface [m^3], >= 0.
    alignment_g0 : float
        ISO 8608 G0 of the side faces [m^3], >= 0 (0: smooth faces).
    seed : int
        Seed of the roughness, a non-negative integer.
    wavelengths : (float, float)
        Roughness band (shortest, longest) [m].
    n_harmonics : int
        Harmonics per roughness profile, >= 1.
    dt, approach, tail, gamma, beta, decimate, g, floor_height, reference, stations
        As in ``Scenario``: time step [s], approach length [m] (None: one car length),
        free-vibration tail [s], Newmark parameters [-], output decimation [-], gravity
        [m/s^2], floor height [m], quasi-static reference run, stations {name: z [m]}.
    method, n_modes, modal_cutoff, static_correction, tol, max_iter, integrator, rho_inf, park
        Solution options as in ``Scenario``: 'exact' | 'modal' | 'partitioned', modes kept
        [-] or cut-off [Hz], static correction, partitioned tolerance [-] and iterations,
        'newmark' | 'generalized-alpha', spectral radius [-], parked train.
    """

    spans: tuple = (30.0,)
    elements_per_span: int = 30
    connection_stiffness: float = 1.3e9
    connection_lines: int = 2
    damping_ratio: float = 0.02
    damping_frequency: float = 20.0
    continuous: bool = False
    nonstructural_mass: float = 0.0
    axial_inertia: bool = True
    rotary_inertia: bool = False
    element: str = "conforming"
    section: Any = None
    cars: int = 4
    load: str = "AW2"
    train: Any = None
    moving_forces: tuple | None = None
    speed: float = 60.0 / 3.6
    irregularity: Any = "iso8608"
    g0: float = 16e-6
    alignment_g0: float = 4e-6
    seed: int = 1
    wavelengths: tuple = (0.5, 80.0)
    n_harmonics: int = 2048
    dt: float = 1e-3
    approach: float | None = None
    tail: float = 2.0
    gamma: float = 0.5
    beta: float = 0.25
    decimate: int = 1
    g: float = 9.81
    floor_height: float = 1.1
    reference: bool = True
    stations: Any = None
    method: str = "exact"
    n_modes: int | None = None
    modal_cutoff: float | None = None
    static_correction: bool = True
    tol: float = 1e-9
    max_iter: int = 50
    integrator: str = "newmark"
    rho_inf: float = 0.8
    park: bool = False

    def __post_init__(self):
        # numbers to their declared kind, so 1e9 and 10**9 give the same recipe and key
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.type in ("float", "float | None") and isinstance(v, (int, float, np.number)) \
                    and not isinstance(v, bool):
                object.__setattr__(self, f.name, float(v))
            elif f.type == "int" and isinstance(v, (int, np.integer)) and not isinstance(v, bool):
                object.__setattr__(self, f.name, int(v))
        # cheap checks of the plain parameters; the model objects check the rest in build()
        spans = np.atleast_1d(check.real_array("spans", self.spans, "m", low=0.0,
                                               low_open=True))
        if spans.ndim != 1 or spans.size == 0:
            raise ValueError("spans must be a non-empty sequence of span lengths [m]")
        object.__setattr__(self, "spans", tuple(float(s) for s in spans))
        for key in ("elements_per_span", "connection_stiffness", "connection_lines",
                    "damping_ratio", "damping_frequency", "nonstructural_mass", "cars", "speed",
                    "g0", "alignment_g0", "seed", "n_harmonics", "dt", "tail", "decimate", "g",
                    "floor_height", "gamma", "method", "integrator", "tol", "max_iter",
                    "rho_inf", "element"):
            check.param(key, getattr(self, key), f"ScenarioSpec.{key}")
        if self.train is None:
            check.choice("ScenarioSpec.load", self.load, _LOADS)
        if isinstance(self.irregularity, str):
            check.choice("ScenarioSpec.irregularity", self.irregularity, ("iso8608", "none"))
        if self.moving_forces is not None:
            mf = np.asarray(self.moving_forces, dtype=np.float64)
            if mf.ndim != 2 or mf.shape[1] != 2 or mf.shape[0] == 0 or not np.isfinite(mf).all():
                raise ValueError("moving_forces must be a non-empty sequence of finite "
                                 "(offset [m], Fy [N]) pairs")
            object.__setattr__(self, "moving_forces",
                               tuple((float(a), float(b)) for a, b in mf))
        object.__setattr__(self, "wavelengths", check.band("ScenarioSpec.wavelengths",
                                                           self.wavelengths, "m"))
        for key in ("continuous", "axial_inertia", "rotary_inertia", "reference",
                    "static_correction", "park"):
            check.boolean(f"ScenarioSpec.{key}", getattr(self, key))

    # -- building --------------------------------------------------------------------------
    def build(self):
        """The :class:`~monoslip.simulate.Scenario` of this recipe."""
        from .beam import Connection, TrackBeam
        from .irregularity import Irregularity
        from .simulate import Scenario
        from .vehicle import Train

        beam = TrackBeam(spans=list(self.spans), section=self.section,
                         connection=Connection(float(self.connection_stiffness),
                                               int(self.connection_lines)),
                         elements_per_span=int(self.elements_per_span),
                         damping_ratio=float(self.damping_ratio),
                         damping_frequency=float(self.damping_frequency),
                         continuous=bool(self.continuous),
                         nonstructural_mass=float(self.nonstructural_mass),
                         axial_inertia=bool(self.axial_inertia),
                         rotary_inertia=bool(self.rotary_inertia),
                         element=self.element)
        train = self.train if self.train is not None else \
            Train.hitachi_large(cars=int(self.cars), load=self.load)
        if isinstance(self.irregularity, str):
            irr = None if self.irregularity == "none" else Irregularity.iso8608(
                g0=float(self.g0), seed=int(self.seed), wavelengths=self.wavelengths,
                alignment_g0=float(self.alignment_g0), n_harmonics=int(self.n_harmonics))
        else:
            irr = self.irregularity
        return Scenario(beam=beam, train=train, speed=float(self.speed), irregularity=irr,
                        dt=float(self.dt), approach=self.approach, tail=float(self.tail),
                        stations=None if self.stations is None else dict(self.stations),
                        gamma=float(self.gamma), beta=float(self.beta),
                        decimate=int(self.decimate), g=float(self.g),
                        floor_height=float(self.floor_height), reference=bool(self.reference),
                        method=self.method, n_modes=self.n_modes,
                        modal_cutoff=self.modal_cutoff,
                        static_correction=bool(self.static_correction), tol=float(self.tol),
                        max_iter=int(self.max_iter), integrator=self.integrator,
                        rho_inf=float(self.rho_inf), park=bool(self.park))

    def run(self) -> dict:
        """Build, simulate and return ``Result.summary()``."""
        from .simulate import simulate

        res = simulate(self.build(), moving_forces=self.moving_forces)
        return res.summary()

    def with_values(self, **values) -> "ScenarioSpec":
        """A copy with some fields replaced.

        Parameters
        ----------
        **values
            Field name -> new value, in the field's unit (e.g. ``speed`` [m/s],
            ``connection_stiffness`` [N/m^2]); the alias ``span`` [m] sets every span.

        Returns
        -------
        ScenarioSpec

        Raises
        ------
        ValueError
            A name is neither a field nor ``span``, ``span`` is not > 0, or the new
            values fail the field checks.
        """
        return dataclasses.replace(self, **_field_values(values, len(self.spans)))

    @classmethod
    def from_scenario(cls, sc, moving_forces=None) -> "ScenarioSpec":
        """The recipe of an existing Scenario: its beam parameters, its train (as the
        ``hitachi_large`` preset when it is one, so ``load`` and ``cars`` stay sweepable),
        its irregularity object (so ``seed`` is not sweepable) and its run parameters.

        Parameters
        ----------
        sc : Scenario
            The scenario to describe.
        moving_forces : sequence of (offset [m], Fy [N]) or None
            Run these constant moving forces instead of the train (as in
            :func:`simulate`); None (default): the train.

        Returns
        -------
        ScenarioSpec

        Raises
        ------
        TypeError
            ``sc`` is not a Scenario.
        """
        from . import _core
        from .simulate import Scenario, default_stations
        from .vehicle import Car

        if not isinstance(sc, Scenario):
            raise TypeError("from_scenario needs a Scenario")
        b = sc.beam
        kw: dict = dict(spans=tuple(float(s) for s in b.spans),
                        elements_per_span=b.elements_per_span,
                        connection_stiffness=float(b.connection.stiffness),
                        connection_lines=b.connection.lines, damping_ratio=b.damping_ratio,
                        damping_frequency=b.damping_frequency, continuous=b.continuous,
                        nonstructural_mass=b.nonstructural_mass,
                        axial_inertia=bool(b.inertia & _core.INERTIA_AXIAL),
                        rotary_inertia=bool(b.inertia & _core.INERTIA_ROTARY),
                        element=b.element, section=b.section, speed=float(sc.speed), dt=float(sc.dt),
                        approach=float(sc.approach), tail=float(sc.tail), gamma=sc.gamma,
                        beta=sc.beta, decimate=sc.decimate, g=sc.g,
                        floor_height=sc.floor_height, reference=sc.reference,
                        moving_forces=moving_forces, method=sc.method, n_modes=sc.n_modes,
                        modal_cutoff=sc.modal_cutoff, static_correction=sc.static_correction,
                        tol=sc.tol, max_iter=sc.max_iter, integrator=sc.integrator,
                        rho_inf=sc.rho_inf, park=sc.park)
        if sc.stations != default_stations(b):
            kw["stations"] = tuple(sorted(sc.stations.items()))
        tr = sc.train
        preset = None
        for load in _LOADS:
            car = Car.hitachi_large(load)
            if tr.couplers is None and all(c == car for c in tr.cars) and \
                    all(abs(p - car.length) < 1e-12 for p in tr.pitch):
                preset = load
                break
        if preset is not None:
            kw.update(cars=len(tr.cars), load=preset)
        else:
            kw["train"] = tr
        kw["irregularity"] = "none" if sc.irregularity is None else sc.irregularity
        return cls(**kw)

    # -- identity --------------------------------------------------------------------------
    def describe(self) -> dict:
        """A canonical JSON-able description (arrays by shape, dtype and SHA-256)."""
        return {f.name: _canonical(getattr(self, f.name)) for f in dataclasses.fields(self)}

    def key(self) -> str:
        """SHA-256 of :meth:`describe` (hex)."""
        return _hash(self.describe())


def _field_values(values: Mapping, n_spans: int) -> dict:
    names = {f.name for f in dataclasses.fields(ScenarioSpec)}
    out = {}
    for k, v in values.items():
        name = _ALIASES.get(k, k)
        if name not in names:
            raise ValueError(f"unknown sweep axis {k!r}; an axis is a ScenarioSpec field "
                             f"({', '.join(sorted(names))}) or 'span'")
        if k == "span":
            v = (check.positive("span", v, "m"),) * n_spans
        out[name] = _plain(v)
    return out


def _plain(v):
    """NumPy scalars to Python scalars (so recipes hash and print the same)."""
    if isinstance(v, np.generic):
        return v.item()
    return v


def _canonical(obj):
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj)
    if isinstance(obj, np.ndarray):
        a = np.ascontiguousarray(obj)
        return {"__array__": str(a.dtype), "shape": list(a.shape),
                "sha256": hashlib.sha256(a.tobytes()).hexdigest()}
    if isinstance(obj, Mapping):
        return {str(k): _canonical(v) for k, v in sorted(obj.items(), key=lambda kv: str(kv[0]))}
    if isinstance(obj, (list, tuple)):
        return [_canonical(v) for v in obj]
    if dataclasses.is_dataclass(obj):
        d = {f.name: _canonical(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
        d["__class__"] = type(obj).__qualname__
        return d
    if hasattr(obj, "__dict__"):
        d = {k: _canonical(v) for k, v in sorted(vars(obj).items()) if not k.startswith("_")}
        d["__class__"] = type(obj).__qualname__
        return d
    if callable(obj):
        return {"__callable__": getattr(obj, "__qualname__", repr(obj))}
    raise TypeError(f"cannot describe a {type(obj).__name__} in a sweep recipe")


def _hash(desc) -> str:
    text = json.dumps(desc, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


def derive_seeds(seed: int, n: int) -> np.ndarray:
    """``n`` roughness seeds derived deterministically from ``seed``
    (``SeedSequence(seed).spawn(n)``, the first 32-bit word of each child's state)."""
    seed = check.param("seed", seed)
    n = check.integer("replicates", n, low=1)
    kids = np.random.SeedSequence(seed).spawn(n)
    return np.array([int(k.generate_state(1, dtype=np.uint32)[0]) for k in kids],
                    dtype=np.int64)


# -- running cases -------------------------------------------------------------------------

_PROCESS_LIMITED = False
_BLAS_HOLD: list = []  # keeps the worker process's limit object alive


def _run_batch(batch: Sequence[tuple[str, ScenarioSpec]], parent_pid: int | None = None) -> list:
    """Worker task: run each (key, spec); returns [(key, summary, seconds)].

    In a worker process (pid differs from ``parent_pid``) BLAS is limited to one thread for
    the life of the process; in the parent, :func:`_compute` holds that limit while the
    sweep runs.  So a case's arithmetic never depends on the BLAS thread count of where it
    ran.
    """
    global _PROCESS_LIMITED
    if parent_pid is not None and os.getpid() != parent_pid and not _PROCESS_LIMITED:
        hold = one_thread()
        hold.__enter__()  # for the worker process's lifetime
        _BLAS_HOLD.append(hold)
        _PROCESS_LIMITED = True
    out = []
    for key, spec in batch:
        t0 = time.perf_counter()
        summary = spec.run()
        out.append((key, summary, time.perf_counter() - t0))
    return out


def _worker_count(executor) -> int:
    n = getattr(executor, "_max_workers", None)
    if isinstance(n, int) and n > 0:
        return n
    client = getattr(executor, "_client", None)
    if client is not None:
        try:
            return max(1, sum(client.nthreads().values()))
        except Exception:  # noqa: BLE001 - any failure: fall back to a guess
            pass
    return os.cpu_count() or 2


def _resolve_executor(executor, workers):
    """(executor or None for serial, owned, kind)."""
    if workers is not None:
        workers = check.integer("workers", workers, low=1, high=1024)
    if executor is None:
        executor = "threads"
    if isinstance(executor, str):
        check.choice("executor", executor, ("serial", "threads", "processes"))
        n = workers or os.cpu_count() or 1
        if executor == "serial" or n == 1 and executor == "threads":
            return None, False, "serial"
        if executor == "threads":
            return cf.ThreadPoolExecutor(max_workers=n), True, "threads"
        methods = multiprocessing.get_all_start_methods()
        ctx = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
        return cf.ProcessPoolExecutor(max_workers=n, mp_context=ctx), True, "processes"
    if isinstance(executor, cf.Executor):
        kind = "threads" if isinstance(executor, cf.ThreadPoolExecutor) else "executor"
        return executor, False, kind
    if hasattr(executor, "get_executor"):  # a dask.distributed Client
        return executor.get_executor(), False, "executor"
    raise TypeError("executor must be None, 'serial', 'threads', 'processes', a "
                    "concurrent.futures.Executor or a dask.distributed Client, not "
                    f"{type(executor).__name__}")


# -- the store -----------------------------------------------------------------------------

def _atomic_write(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".part")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


class _Store:
    def __init__(self, root, sweep_key: str, manifest: dict):
        self.root = Path(root)
        self.cases = self.root / "cases"
        self.cases.mkdir(parents=True, exist_ok=True)
        self._lock = open(self.root / ".lock", "a+")
        try:
            import fcntl

            fcntl.flock(self._lock.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except ImportError:  # no flock on this platform: no guard
            pass
        except OSError as exc:
            self._lock.close()
            raise RuntimeError(f"store {str(self.root)!r} is in use by another sweep") from exc
        for p in self.cases.glob(".tmp-*.part"):  # left by a killed run (we hold the lock)
            p.unlink(missing_ok=True)
        mpath = self.root / "sweep.json"
        if mpath.exists():
            old = json.loads(mpath.read_text())
            if old.get("sweep_key") != sweep_key:
                self.close()
                raise ValueError(_mismatch_message(self.root, old, manifest))
        else:
            _atomic_write(mpath, json.dumps(manifest, indent=1, sort_keys=True))

    def read(self, key: str, sweep_key: str):
        p = self.cases / f"{key}.json"
        if not p.exists():
            return None
        try:
            rec = json.loads(p.read_text())
        except (OSError, ValueError):
            warnings.warn(f"unreadable case file {p} is recomputed", RuntimeWarning)
            return None
        if rec.get("key") != key or rec.get("sweep_key") != sweep_key:
            warnings.warn(f"case file {p} does not belong to this sweep; recomputed",
                          RuntimeWarning)
            return None
        return rec

    def write(self, rec: dict) -> None:
        _atomic_write(self.cases / f"{rec['key']}.json",
                      json.dumps(rec, allow_nan=True))

    def close(self):
        if not self._lock.closed:
            self._lock.close()


def _mismatch_message(root, old: dict, new: dict) -> str:
    diffs = []
    ob, nb = old.get("base", {}), new.get("base", {})
    for k in sorted(set(ob) | set(nb)):
        if ob.get(k) != nb.get(k):
            diffs.append(k)
    if old.get("axes") != new.get("axes"):
        diffs.append(f"axes {old.get('axes')} -> {new.get('axes')}")
    if old.get("version") != new.get("version"):
        diffs.append(f"version {old.get('version')} -> {new.get('version')}")
    return (f"store {str(root)!r} holds a different sweep (key {old.get('sweep_key', '?')[:12]}, "
            f"this one {new['sweep_key'][:12]}; differing: {', '.join(diffs) or 'unknown'}); "
            "use another store directory or delete it")


# -- the result ----------------------------------------------------------------------------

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
    """

    def __init__(self, spec, axes, shape, params, summary, keys, seconds, store=None):
        self.spec = spec
        self.axes = axes
        self.shape = shape
        self.params = params
        self.summary = summary
        self.keys = keys
        self.seconds = seconds
        self.store = store

    def __len__(self) -> int:
        return len(self.keys)

    def __repr__(self) -> str:
        return (f"SweepResult({len(self)} cases, axes={list(self.axes)}, "
                f"{len(self.summary)} metrics)")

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
        for m in (self.metrics if metrics is None else metrics):
            out[m] = self[m]
        return out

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
        import csv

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


# -- sweep ---------------------------------------------------------------------------------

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
                raise ValueError(f"cases[{i}] has axes {list(c)}; every case must name the "
                                 f"same axes {names} in the same order")
        ax = {n: [c[n] for c in cases] for n in names}
        return ax, None, cases
    if not axes:
        raise ValueError("a sweep needs at least one axis, e.g. connection_stiffness=[...] "
                         "(N/m^2), or cases=[{...}, ...]")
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
        ax[name] = [_plain(v) for v in vals]
    shape = tuple(len(v) for v in ax.values())
    combos = [dict(zip(ax, vals)) for vals in itertools.product(*ax.values())]
    return ax, shape, combos


def sweep(scenario=None, *, cases: Sequence[Mapping] | None = None, executor=None,
          workers: int | None = None, store=None, progress: bool = True,
          batch_size: int | None = None, replicates: int | None = None,
          moving_forces=None, **axes) -> SweepResult:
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
    from . import __version__

    if scenario is None:
        spec = ScenarioSpec() if moving_forces is None else ScenarioSpec(
            moving_forces=moving_forces)
    elif isinstance(scenario, ScenarioSpec):
        spec = scenario if moving_forces is None else dataclasses.replace(
            scenario, moving_forces=moving_forces)
    else:
        spec = ScenarioSpec.from_scenario(scenario, moving_forces=moving_forces)
    if replicates is not None:
        if "seed" in axes or cases is not None:
            raise ValueError("replicates= adds the seed axis; do not give seed= or cases= too")
        axes["seed"] = derive_seeds(spec.seed, replicates)
    ax, shape, combos = _cases_from(axes, cases)
    swept = {_ALIASES.get(n, n) for n in ax}
    if "seed" in swept and not isinstance(spec.irregularity, str):
        raise ValueError("the 'seed' axis rebuilds an ISO 8608 roughness; this scenario has "
                         "its own Irregularity object (use ScenarioSpec(irregularity="
                         "'iso8608', g0=..., seed=...))")
    if batch_size is not None:
        batch_size = check.integer("batch_size", batch_size, low=1)
    check.boolean("progress", progress)
    if store is not None:
        store = check.path("store", store)

    specs = [spec.with_values(**c) for c in combos]
    keys = [s.key() for s in specs]
    base_desc = {k: v for k, v in spec.describe().items() if k not in swept}
    manifest = {"format": STORE_FORMAT, "version": __version__, "axes": list(ax),
                "base": base_desc}
    sweep_key = _hash(manifest)
    manifest["sweep_key"] = sweep_key

    st = _Store(store, sweep_key, manifest) if store is not None else None
    try:
        records: dict[str, dict] = {}
        if st is not None:
            for k in dict.fromkeys(keys):
                rec = st.read(k, sweep_key)
                if rec is not None:
                    records[k] = rec
        todo: dict[str, tuple] = {}
        for k, s, c in zip(keys, specs, combos):
            if k not in records and k not in todo:
                todo[k] = (s, c)
        _compute(todo, records, st, sweep_key, executor, workers, batch_size, progress,
                 n_total=len(dict.fromkeys(keys)))
    finally:
        if st is not None:
            st.close()
    return _assemble(spec, ax, shape, combos, keys, records,
                     Path(store) if store is not None else None)


def _compute(todo, records, st, sweep_key, executor, workers, batch_size, progress, n_total):
    from tqdm.auto import tqdm

    bar = tqdm(total=n_total, initial=n_total - len(todo), disable=not progress or not todo,
               desc="sweep", unit="case", smoothing=0.1)

    def finish(key, summary, seconds):
        spec, combo = todo[key]
        rec = {"key": key, "sweep_key": sweep_key, "params": {k: _plain(v) for k, v in
                                                              combo.items()},
               "summary": summary, "seconds": seconds}
        if st is not None:
            st.write(rec)
        records[key] = rec
        bar.update(1)

    try:
        if not todo:
            return
        with one_thread():
            _dispatch(todo, finish, executor, workers, batch_size)
    finally:
        bar.close()


def _dispatch(todo, finish, executor, workers, batch_size):
    """Run the cases of ``todo`` on the executor, calling ``finish`` as each arrives."""
    ex, owned, kind = _resolve_executor(executor, workers)
    items = [(k, s) for k, (s, _) in todo.items()]
    if ex is None:
        for k, s in items:
            for key, summ, sec in _run_batch([(k, s)]):
                finish(key, summ, sec)
        return
    try:
        if batch_size is None:
            batch_size = 1 if kind == "threads" else max(
                1, min(256, math.ceil(len(items) / (4 * _worker_count(ex)))))
        batches = [items[i:i + batch_size] for i in range(0, len(items), batch_size)]
        pid = os.getpid()
        futures = [ex.submit(_run_batch, b, pid) for b in batches]
        try:
            for fut in cf.as_completed(futures):
                for key, summ, sec in fut.result():
                    finish(key, summ, sec)
        except BaseException:
            for f in futures:
                f.cancel()
            raise
    finally:
        if owned:
            ex.shutdown(wait=True, cancel_futures=True)


def _assemble(spec, ax, shape, combos, keys, records, store) -> SweepResult:
    params = {}
    for n in ax:
        vals = [c[n] for c in combos]
        if all(isinstance(v, (int, float, np.number)) and not isinstance(v, bool)
               for v in vals):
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
    axes = {n: (np.array(v) if params[n].dtype != object else np.array(v, dtype=object))
            for n, v in ax.items()}
    return SweepResult(spec, axes, shape, params, summary, list(keys), seconds, store)


def load_sweep(store) -> list:
    """Every case record in a store (list of dicts with 'key', 'params', 'summary',
    'seconds'), for inspection without re-running."""
    root = Path(store) / "cases"
    if not root.is_dir():
        raise ValueError(f"store {str(store)!r} has no cases/ directory")
    return [json.loads(p.read_text()) for p in sorted(root.glob("*.json"))]


# -- the slip study and the command line -----------------------------------------------------

def slip_study(scenario=None, stiffness=None, **kw) -> SweepResult:
    """The slip study: a scenario swept over the connection stiffness.

    Parameters
    ----------
    scenario : ScenarioSpec, Scenario or None
        The base case (see :func:`sweep`); None: the default scenario.
    stiffness : array_like or None
        1-D connection stiffnesses per unit length [N/m^2], >= 0; None (default): 61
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
        ``stiffness`` is not a 1-D array of finite values >= 0.
    """
    k = DEFAULT_STIFFNESSES if stiffness is None else check.real_array(
        "stiffness", stiffness, "N/m^2", ndim=1, low=0.0)
    return sweep(scenario, connection_stiffness=k, **kw)


def sweep_main(args) -> int:
    """``monoslip sweep [scenario.toml] [--out DIR] [--scheduler ADDRESS] [--workers N]``.

    ``args`` has ``.scenario`` (Scenario, ScenarioSpec or None for the default), ``.out``
    (directory), ``.scheduler`` (Dask scheduler address or None), ``.workers`` (int or
    None); optional ``.stiffness`` (sequence [N/m^2]), ``.metrics``, ``.tol``,
    ``.progress``.  Runs the slip study, prints the critical stiffness per metric with
    alpha L, writes ``sweep.csv``/``sweep.json`` (every case), ``slip_regions.csv``/
    ``slip_regions.json``, the store ``store/`` and ``slip_regions.png`` under ``out``.
    """
    from .plotting_sweep import plot_slip_regions
    from .regions import slip_regions

    out = Path(getattr(args, "out", None) or "out")
    out.mkdir(parents=True, exist_ok=True)
    chosen = getattr(args, "metrics", None)
    metrics = list(chosen or DEFAULT_SLIP_METRICS)
    tol = float(getattr(args, "tol", None) or 0.01)
    stiffness = getattr(args, "stiffness", None)
    progress = bool(getattr(args, "progress", True))
    workers = getattr(args, "workers", None)
    scheduler = getattr(args, "scheduler", None)
    client = None
    if scheduler:
        try:
            from distributed import Client
        except ImportError as exc:
            raise ValueError("--scheduler needs dask.distributed "
                             "(pip install 'dask[distributed]')") from exc
        client = Client(scheduler)
        executor = client
    else:
        executor = None
    try:
        t0 = time.perf_counter()
        sw = slip_study(getattr(args, "scenario", None), stiffness=stiffness,
                        executor=executor, workers=workers, store=out / "store",
                        progress=progress)
        wall = time.perf_counter() - t0
    finally:
        if client is not None:
            client.close()
    missing = [m for m in metrics if m not in sw.summary]
    if missing and not chosen:  # e.g. Sperling needs runs of 2.5 s or longer
        print(f"monoslip sweep: the runs give no {', '.join(missing)}; left out")
        metrics = [m for m in metrics if m in sw.summary]
        missing = [] if metrics else missing
    if missing:
        raise ValueError(f"metrics {missing} are not in the run summaries (available: "
                         f"{sw.metrics[:8]}...)")
    reg = slip_regions(sw, metrics=metrics, tol=tol)
    sw.to_csv(out / "sweep.csv", metrics=["alpha_L"] + metrics)
    sw.to_json(out / "sweep.json", metrics=["alpha_L"] + metrics)
    reg.to_csv(out / "slip_regions.csv")
    reg.to_json(out / "slip_regions.json")
    fig = plot_slip_regions(reg)
    fig.savefig(out / "slip_regions.png", dpi=200)
    print(f"monoslip sweep: {len(sw)} cases in {wall:.1f} s, tolerance {tol:g}")
    print(f"  {'metric':34s} {'limit':>12s} {'critical k [N/m^2]':>19s} {'alpha L':>8s}")
    for m in metrics:
        kc = reg.critical_stiffness[m]
        if math.isfinite(kc):
            print(f"  {m:34s} {reg.limit[m]:12.4g} {kc:19.3g} {reg.alpha_L[m]:8.2f}")
        else:
            print(f"  {m:34s} {reg.limit[m]:12.4g} {'not settled':>19s} {'-':>8s}")
    kc = reg.critical_stiffness["overall"]
    if math.isfinite(kc):
        print(f"  {'overall (max over metrics)':34s} {'':12s} {kc:19.3g} "
              f"{reg.alpha_L['overall']:8.2f}")
    else:
        print(f"  {'overall (max over metrics)':34s} {'':12s} {'not settled':>19s} {'-':>8s}")
        print("  (a response has not settled inside the sweep: extend the stiffness range "
              "or refine it)")
    print(f"  wrote {out / 'sweep.csv'}, {out / 'slip_regions.csv'}, "
          f"{out / 'slip_regions.png'} and the store {out / 'store'}")
    return 0

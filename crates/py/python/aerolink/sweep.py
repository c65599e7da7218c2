"""Studies: one function evaluated over a grid or a seeded Monte Carlo sample of its parameters,
on a local process pool (default) or on Ray.

A :class:`Study` is a function of one parameter point -- a built-in (:data:`BUILTINS`:
``"flight"`` (:func:`aerolink.sim.run`), ``"oscillation"`` (the Fig. 6(c) pose with a gimbal servo
of natural frequency ``omega_n`` and damping ``zeta`` and the gimbal roll inertia
``roll_inertia``), ``"manipulation"`` and ``"grasp"``
(:func:`aerolink.sim.run_manipulation`), ``"placement"`` (:meth:`aerolink.rvm.Bar.place`),
``"allocate"`` (:meth:`aerolink.dragon.Robot.allocate`)) or any picklable function of keyword
arguments that returns a dict (or a scalar) -- plus the parameters:

* ``grid``: the Cartesian product of value lists (``{"zeta": [0.05, 0.1], "omega_n": ...}``),
* ``sample``: distributions (:class:`Uniform`, :class:`LogUniform`, :class:`Normal`,
  :class:`Choice`) drawn ``samples`` times per grid point,
* ``fixed``: constants.

Point ``i`` draws its sample and, if the function takes a ``seed`` parameter that the study does
not set, its integer ``seed`` from ``numpy.random.SeedSequence(study.seed, spawn_key=(i, ...))``:
a point's parameters and result depend on the study's seed and the point's index only, not on
the backend, the worker or the order.

:func:`run` evaluates the points: ``backend="local"`` on worker processes of this machine (a
worker that dies -- a crash, SIGKILL, the OOM killer -- is replaced and its point retried),
``backend="ray"`` on Ray (``ray.init(address=...)``, or a local Ray instance with ``workers`` CPUs
when no address is given; ``pip install ./crates/py[ray]``). Failed points are retried
``retries`` times. With ``out=PATH`` the rows are published to a Parquet file (pyarrow) as they
arrive: the whole file is rewritten to a temporary file and renamed over ``PATH`` at most every
``flush_interval`` seconds, so ``PATH`` is at every moment a complete Parquet file of the points
done so far (a kill of the driver loses at most the last interval's points). Running the same
study again with the same ``out`` (``resume=True``, the default) skips the points in the file.

A study file (TOML, read by :func:`load_study`; ``python -m aerolink.sweep STUDY.toml``)::

    function = "grasp"          # a name of BUILTINS
    seed = 0
    samples = 4                 # seeded samples per grid point
    [fixed]
    duration = 10.0
    [grid]
    scenario = ["grasp-box", "grasp-cylinder"]
    # or a range: omega_n = { start = 10.0, stop = 250.0, num = 8 }  (also: step = ...)
    [sample]
    # mass = { uniform = [0.2, 1.2] }   (also loguniform, normal = [mean, std], choice = [...])

Invalid studies (unknown function or key, a parameter the function does not take, a missing one,
an empty range, NaN, a value a built-in refuses: ``oscillation``'s ``omega_n`` <= 0, ``zeta`` < 0,
``roll_inertia`` outside :func:`aerolink.sim.roll_inertia_range`; ``grasp``'s ``object_mass``
outside (0, :data:`aerolink.sim.MAX_OBJECT_MASS`]; a ``duration`` or servo gain <= 0) raise
:class:`StudyError` (a ``ValueError``) naming the key, before anything is written; the entry point
exits with status 2.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import inspect
import itertools
import json
import math
import multiprocessing
import multiprocessing.connection
import os
import sys
import time
import traceback
from collections import deque
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

__all__ = [
    "BUILTINS",
    "Choice",
    "LogUniform",
    "Normal",
    "Point",
    "Results",
    "Study",
    "StudyError",
    "SweepError",
    "Uniform",
    "allocate",
    "flight",
    "grasp",
    "init_ray",
    "load_study",
    "main",
    "manipulation",
    "oscillation",
    "placement",
    "run",
]

#: Columns the sweep adds to every row (the function's parameters and results follow).
META_COLUMNS = ("index", "attempts", "worker", "wall_time", "cpu_time")
_FINGERPRINT_KEY = b"aerolink.sweep.function"
_RAY_HINT = "the ray backend needs ray: pip install './crates/py[ray]' (or pip install ray)"
_ARROW_HINT = "writing results (out=...) needs pyarrow: pip install './crates/py[ray]' (or pip install pyarrow)"


class StudyError(ValueError):
    """An invalid study; ``key`` names the parameter or study-file key at fault."""

    def __init__(self, key: str, message: str):
        self.key = key
        super().__init__(f"{key}: {message}")


class SweepError(RuntimeError):
    """Points that failed on every attempt; ``failed`` maps their index to the last error.

    The points done are in the results (and the output file) all the same; running the study
    again with the same ``out`` retries only the failed ones.
    """

    def __init__(self, failed: Dict[int, str], results: "Results"):
        self.failed = failed
        self.results = results
        first = min(failed)
        super().__init__(
            f"{len(failed)} point(s) failed on every attempt (indices {sorted(failed)[:20]}); "
            f"point {first}: {failed[first]}"
        )


# ------------------------------------------------------------------------------ distributions


def _finite(key: str, value: Any) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise StudyError(key, f"expected a number, got {value!r}") from None
    if not math.isfinite(x):
        raise StudyError(key, f"must be finite, got {value!r}")
    return x


@dataclasses.dataclass(frozen=True)
class Uniform:
    """Uniform on [low, high)."""

    low: float
    high: float

    def validate(self, key: str) -> None:
        """Raise :class:`StudyError` naming ``key`` unless low < high, both finite."""
        if not _finite(key, self.low) < _finite(key, self.high):
            raise StudyError(key, f"empty range: uniform low {self.low} >= high {self.high}")

    def draw(self, rng: np.random.Generator) -> float:
        """One value."""
        return float(rng.uniform(self.low, self.high))


@dataclasses.dataclass(frozen=True)
class LogUniform:
    """Log-uniform on [low, high), 0 < low < high."""

    low: float
    high: float

    def validate(self, key: str) -> None:
        """Raise :class:`StudyError` naming ``key`` unless 0 < low < high, both finite."""
        low, high = _finite(key, self.low), _finite(key, self.high)
        if not 0.0 < low < high:
            raise StudyError(key, f"empty range: loguniform needs 0 < low < high, got {low}, {high}")

    def draw(self, rng: np.random.Generator) -> float:
        """One value."""
        return float(math.exp(rng.uniform(math.log(self.low), math.log(self.high))))


@dataclasses.dataclass(frozen=True)
class Normal:
    """Normal with ``mean`` and standard deviation ``std`` > 0."""

    mean: float
    std: float

    def validate(self, key: str) -> None:
        """Raise :class:`StudyError` naming ``key`` unless mean finite and std > 0 finite."""
        _finite(key, self.mean)
        if not _finite(key, self.std) > 0.0:
            raise StudyError(key, f"normal std must be > 0, got {self.std}")

    def draw(self, rng: np.random.Generator) -> float:
        """One value."""
        return float(rng.normal(self.mean, self.std))


@dataclasses.dataclass(frozen=True)
class Choice:
    """One of ``values``, equally likely."""

    values: tuple

    def validate(self, key: str) -> None:
        """Raise :class:`StudyError` naming ``key`` if there are no values or one is NaN."""
        if len(self.values) == 0:
            raise StudyError(key, "empty range: choice of no values")
        for v in self.values:
            _check_value(key, v)

    def draw(self, rng: np.random.Generator) -> Any:
        """One value."""
        return self.values[int(rng.integers(len(self.values)))]


_DISTRIBUTIONS = {"uniform": Uniform, "loguniform": LogUniform, "normal": Normal}


def _check_value(key: str, value: Any) -> None:
    """NaN (or inf) anywhere in a parameter value is an error."""
    if isinstance(value, (float, np.floating)) and not math.isfinite(value):
        raise StudyError(key, f"must be finite, got {value!r}")
    if isinstance(value, (list, tuple, np.ndarray)):
        for v in np.asarray(value, dtype=object).ravel():
            _check_value(key, v)


def _plain(value: Any) -> Any:
    """numpy scalars and arrays as Python values (for JSON, Parquet and comparisons)."""
    if isinstance(value, np.ndarray):
        return [_plain(v) for v in value.tolist()]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


# ------------------------------------------------------------------------------------- study


@dataclasses.dataclass(frozen=True)
class Point:
    """One parameter point: its index, the keyword arguments of the call."""

    index: int
    params: Dict[str, Any]


@dataclasses.dataclass
class Study:
    """A function and its parameter points (see the module docstring).

    ``function`` is a callable (module-level, so that worker processes can import it) or a name
    of :data:`BUILTINS`. ``grid`` maps parameter names to value sequences (Cartesian product, in
    the order given; the last key varies fastest), ``sample`` to distributions drawn ``samples``
    times per grid point, ``fixed`` to constants. ``seed`` seeds every point (see
    :meth:`points`). ``seed_parameter``: the function's parameter that receives each point's
    integer seed when the study does not set it (``None``: never passed).
    """

    function: Union[str, Callable[..., Any]]
    grid: Mapping[str, Sequence[Any]] = dataclasses.field(default_factory=dict)
    sample: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    samples: int = 1
    fixed: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    seed: int = 0
    seed_parameter: Optional[str] = "seed"
    name: Optional[str] = None

    def resolve(self) -> Callable[..., Any]:
        """The function (a built-in's name resolved)."""
        if isinstance(self.function, str):
            try:
                return BUILTINS[self.function]
            except KeyError:
                raise StudyError(
                    "function", f"unknown built-in study function {self.function!r}; expected one of {sorted(BUILTINS)}"
                ) from None
        if not callable(self.function):
            raise StudyError("function", f"expected a callable or a name of {sorted(BUILTINS)}, got {self.function!r}")
        return self.function

    def function_name(self) -> str:
        """``module.qualname`` of the function (recorded in the output file)."""
        f = self.resolve()
        return f"{getattr(f, '__module__', '?')}.{getattr(f, '__qualname__', repr(f))}"

    def validate(self) -> None:
        """Raise :class:`StudyError` naming the key at fault: an unknown built-in, a parameter
        the function does not take or that is given twice, a missing required parameter, an
        empty range, NaN, a bad ``samples`` or ``seed``."""
        f = self.resolve()
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise StudyError("seed", f"must be an integer >= 0, got {self.seed!r}")
        if isinstance(self.samples, bool) or not isinstance(self.samples, (int, np.integer)) or self.samples < 1:
            raise StudyError("samples", f"must be an integer >= 1, got {self.samples!r}")
        seen: Dict[str, str] = {}
        for part, mapping in (("grid", self.grid), ("sample", self.sample), ("fixed", self.fixed)):
            if not isinstance(mapping, Mapping):
                raise StudyError(part, f"must be a mapping of parameter names, got {type(mapping).__name__}")
            for key in mapping:
                if not isinstance(key, str) or not key.isidentifier():
                    raise StudyError(f"{part}.{key}", "parameter names must be identifiers")
                if key in seen:
                    raise StudyError(key, f"given in both {seen[key]} and {part}")
                if key in META_COLUMNS:
                    raise StudyError(key, f"{key!r} is a column of the sweep itself ({', '.join(META_COLUMNS)})")
                seen[key] = part
        for key, values in self.grid.items():
            if isinstance(values, (str, bytes)) or not hasattr(values, "__len__"):
                raise StudyError(key, f"grid values must be a list, got {values!r}")
            if len(values) == 0:
                raise StudyError(key, "empty range: no grid values")
            for v in values:
                _check_value(key, v)
        for key, dist in self.sample.items():
            if not hasattr(dist, "draw") or not hasattr(dist, "validate"):
                raise StudyError(key, f"sample values must be distributions (Uniform, LogUniform, Normal, Choice), got {dist!r}")
            dist.validate(key)
        for key, v in self.fixed.items():
            _check_value(key, v)
        params, takes_any = _parameters(f)
        for key, part in seen.items():
            if not takes_any and key not in params:
                raise StudyError(key, f"{self.function_name()} takes no parameter {key!r} (it takes {', '.join(params) or 'none'})")
        for key, allowed in _builtin_choices(f).items():
            values = []
            if key in self.grid:
                values = list(self.grid[key])
            elif key in self.fixed:
                values = [self.fixed[key]]
            elif key in self.sample and isinstance(self.sample[key], Choice):
                values = list(self.sample[key].values)
            for v in values:
                if v not in allowed:
                    raise StudyError(key, f"expected one of {', '.join(map(repr, allowed))}, got {v!r}")
        for key, check in _builtin_ranges(f).items():
            values = []
            if key in self.grid:
                values = list(self.grid[key])
            elif key in self.fixed:
                values = [self.fixed[key]]
            elif key in self.sample:
                dist = self.sample[key]
                # Sampled values are checked as drawn (points()); the bounds of a bounded
                # distribution already here.
                values = list(dist.values) if isinstance(dist, Choice) else [
                    getattr(dist, a) for a in ("low", "high") if hasattr(dist, a)
                ]
            for v in values:
                _check_range(key, check, v)
        given = set(seen) | ({self.seed_parameter} if self._passes_seed(params, takes_any) else set())
        for key, p in params.items():
            if p.default is inspect.Parameter.empty and key not in given:
                raise StudyError(key, f"{self.function_name()} needs parameter {key!r}; give it in grid, sample or fixed")

    def _passes_seed(self, params: Mapping[str, inspect.Parameter], takes_any: bool) -> bool:
        sp = self.seed_parameter
        if sp is None or sp in self.grid or sp in self.sample or sp in self.fixed:
            return False
        return sp in params

    def __len__(self) -> int:
        n = self.samples
        for values in self.grid.values():
            n *= len(values)
        return n

    def points(self) -> List[Point]:
        """Every point, validated first. Point ``i`` = grid combination ``i // samples``,
        sample ``i % samples``; its distributions are drawn from
        ``default_rng(SeedSequence(seed, spawn_key=(i, 0)))`` in the order of ``sample``, its
        seed is ``SeedSequence(seed, spawn_key=(i, 1)).generate_state(1)[0]`` (a uint32)."""
        self.validate()
        params, takes_any = _parameters(self.resolve())
        passes_seed = self._passes_seed(params, takes_any)
        ranges = _builtin_ranges(self.resolve())
        keys = list(self.grid)
        out = []
        combos = itertools.product(*(list(self.grid[k]) for k in keys)) if keys else [()]
        index = 0
        for combo in combos:
            for _ in range(self.samples):
                p: Dict[str, Any] = {k: _plain(v) for k, v in zip(keys, combo)}
                if self.sample:
                    rng = np.random.default_rng(np.random.SeedSequence(int(self.seed), spawn_key=(index, 0)))
                    for k, dist in self.sample.items():
                        p[k] = _plain(dist.draw(rng))
                        if k in ranges:
                            _check_range(k, ranges[k], p[k])
                for k, v in self.fixed.items():
                    p[k] = _plain(v)
                if passes_seed:
                    ss = np.random.SeedSequence(int(self.seed), spawn_key=(index, 1))
                    p[self.seed_parameter] = int(ss.generate_state(1, np.uint32)[0])
                out.append(Point(index, p))
                index += 1
        return out


def _parameters(f: Callable[..., Any]):
    """The keyword-passable parameters of ``f`` and whether it takes ``**kwargs``."""
    try:
        sig = inspect.signature(f)
    except (TypeError, ValueError):
        return {}, True  # no signature to check against
    params = {}
    takes_any = False
    for p in sig.parameters.values():
        if p.kind is p.VAR_KEYWORD:
            takes_any = True
        elif p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY):
            params[p.name] = p
    return params, takes_any


# -------------------------------------------------------------------------- study files (TOML)

_STUDY_KEYS = {"name", "function", "seed", "samples", "grid", "sample", "fixed"}


def _toml_loads(text: str) -> Dict[str, Any]:
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover - Python < 3.11
        try:
            import tomli as tomllib  # type: ignore[no-redef]
        except ImportError:
            raise ImportError("study files need tomllib (Python >= 3.11) or tomli: pip install tomli") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise StudyError("file", f"not valid TOML: {e}") from None


def _grid_values(key: str, spec: Any) -> List[Any]:
    if isinstance(spec, list):
        return spec
    if not isinstance(spec, dict):
        raise StudyError(key, f"expected a list of values or {{start, stop, num|step}}, got {spec!r}")
    unknown = set(spec) - {"start", "stop", "num", "step"}
    if unknown:
        raise StudyError(f"{key}.{sorted(unknown)[0]}", "unknown range key (expected start, stop, num or step)")
    for k in ("start", "stop"):
        if k not in spec:
            raise StudyError(f"{key}.{k}", "missing")
    start, stop = _finite(f"{key}.start", spec["start"]), _finite(f"{key}.stop", spec["stop"])
    if ("num" in spec) == ("step" in spec):
        raise StudyError(key, "give exactly one of num and step")
    if "num" in spec:
        num = spec["num"]
        if isinstance(num, bool) or not isinstance(num, int):
            raise StudyError(f"{key}.num", f"must be an integer, got {num!r}")
        if num < 1:
            raise StudyError(f"{key}.num", f"empty range: num = {num}")
        if num == 1:
            return [start]
        return [float(v) for v in np.linspace(start, stop, num)]
    step = _finite(f"{key}.step", spec["step"])
    if step <= 0.0:
        raise StudyError(f"{key}.step", f"must be > 0, got {step}")
    if stop < start:
        raise StudyError(key, f"empty range: stop {stop} < start {start}")
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    return [start + i * step for i in range(n)]


def _distribution(key: str, spec: Any) -> Any:
    if not isinstance(spec, dict) or len(spec) != 1:
        raise StudyError(key, f"expected one of {{uniform|loguniform|normal = [a, b]}} or {{choice = [...]}}, got {spec!r}")
    (kind, args), = spec.items()
    if kind == "choice":
        if not isinstance(args, list):
            raise StudyError(f"{key}.choice", f"expected a list, got {args!r}")
        return Choice(tuple(args))
    if kind not in _DISTRIBUTIONS:
        raise StudyError(f"{key}.{kind}", f"unknown distribution (expected {', '.join(sorted(_DISTRIBUTIONS))} or choice)")
    if not isinstance(args, list) or len(args) != 2:
        raise StudyError(f"{key}.{kind}", f"expected [a, b], got {args!r}")
    return _DISTRIBUTIONS[kind](_finite(f"{key}.{kind}", args[0]), _finite(f"{key}.{kind}", args[1]))


def study_from_dict(data: Mapping[str, Any]) -> Study:
    """A :class:`Study` from the parsed study file (see the module docstring), validated."""
    unknown = set(data) - _STUDY_KEYS
    if unknown:
        raise StudyError(sorted(unknown)[0], f"unknown study key (expected {', '.join(sorted(_STUDY_KEYS))})")
    if "function" not in data:
        raise StudyError("function", f"missing: name a built-in study function ({', '.join(sorted(BUILTINS))})")
    if not isinstance(data["function"], str):
        raise StudyError("function", f"expected a name of {sorted(BUILTINS)}, got {data['function']!r}")
    for part in ("grid", "sample", "fixed"):
        if part in data and not isinstance(data[part], dict):
            raise StudyError(part, f"expected a table, got {data[part]!r}")
    study = Study(
        function=data["function"],
        grid={k: _grid_values(k, v) for k, v in data.get("grid", {}).items()},
        sample={k: _distribution(k, v) for k, v in data.get("sample", {}).items()},
        samples=data.get("samples", 1),
        fixed=dict(data.get("fixed", {})),
        seed=data.get("seed", 0),
        name=data.get("name"),
    )
    study.validate()
    return study


def load_study(path: Union[str, "os.PathLike[str]"]) -> Study:
    """Read and validate a study file (TOML); :class:`StudyError` names the key at fault."""
    with open(path, "rb") as fh:
        text = fh.read().decode("utf-8")
    return study_from_dict(_toml_loads(text))


# ---------------------------------------------------------------------------- point evaluation


def _flatten(prefix: str, value: Any, out: Dict[str, Any]) -> None:
    if isinstance(value, Mapping):
        for k, v in value.items():
            _flatten(f"{prefix}.{k}" if prefix else str(k), v, out)
    else:
        out[prefix] = _plain(value)


def _evaluate(function: Callable[..., Any], params: Dict[str, Any]) -> Dict[str, Any]:
    """Call the function on one point; its result as a flat dict (nested dicts joined with '.')."""
    value = function(**params)
    out: Dict[str, Any] = {}
    if isinstance(value, Mapping):
        _flatten("", value, out)
    else:
        out["value"] = _plain(value)
    return out


def _local_worker(conn) -> None:  # pragma: no cover - runs in the worker processes
    """Worker process loop: (index, function, params) in, ("ok"|"error", index, payload, (wall, cpu) s) out."""
    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError, KeyboardInterrupt):
            return  # the driver is gone
        if task is None:
            return
        index, function, params = task
        started, cpu = time.perf_counter(), time.process_time()
        try:
            result = _evaluate(function, params)
            msg = ("ok", index, result, (time.perf_counter() - started, time.process_time() - cpu))
        except BaseException as e:  # noqa: BLE001 - reported to the driver, retried there
            msg = ("error", index, f"{type(e).__name__}: {e}\n{traceback.format_exc(limit=8)}", None)
        try:
            conn.send(msg)
        except Exception as e:  # noqa: BLE001 - e.g. an unpicklable result
            conn.send(("error", index, f"result not picklable: {type(e).__name__}: {e}", None))


def _ray_point(function, params):  # pragma: no cover - runs in Ray workers
    import socket

    started, cpu = time.perf_counter(), time.process_time()
    result = _evaluate(function, params)
    times = (time.perf_counter() - started, time.process_time() - cpu)
    return result, f"ray:{socket.gethostname()}:{os.getpid()}", times


# ---------------------------------------------------------------------------------- results


class Results:
    """The rows of a study (one dict per point, sorted by index) and what the run did.

    Each row: ``index``, the parameters, the function's results, and the sweep's ``attempts``,
    ``worker``, ``wall_time`` and ``cpu_time`` [s] of the successful attempt (cpu_time well
    below wall_time: the point waited for a CPU).

    ``ran``: points evaluated in this run; ``skipped``: points found in the output file;
    ``retried``: extra attempts; ``wall_time`` [s]; ``path``: the Parquet file or None.
    """

    def __init__(self, rows, *, ran=0, skipped=0, retried=0, wall_time=0.0, path=None, workers=0, backend="local"):
        self.rows: List[Dict[str, Any]] = sorted(rows, key=lambda r: r["index"])
        self.ran = ran
        self.skipped = skipped
        self.retried = retried
        self.wall_time = wall_time
        self.path = path
        self.workers = workers
        self.backend = backend

    def __len__(self) -> int:
        return len(self.rows)

    def column(self, name: str) -> np.ndarray:
        """One column as a numpy array (object dtype where values are not all numbers)."""
        values = [r.get(name) for r in self.rows]
        try:
            arr = np.asarray(values)
            return arr if arr.dtype != object else np.asarray(values, dtype=object)
        except ValueError:
            return np.asarray(values, dtype=object)

    def results(self) -> List[Dict[str, Any]]:
        """Rows without the sweep's own columns (``attempts``, ``worker``, ``wall_time``, ``cpu_time``) --
        what must be equal between backends and runs."""
        drop = set(META_COLUMNS) - {"index"}
        return [{k: v for k, v in r.items() if k not in drop} for r in self.rows]

    def to_table(self):
        """The rows as a pyarrow Table."""
        return _table(self.rows, {})

    def __repr__(self) -> str:
        return (
            f"Results({len(self.rows)} points, ran {self.ran}, skipped {self.skipped}, retried {self.retried}, "
            f"{self.wall_time:.1f} s on {self.workers} {self.backend} worker(s))"
        )


def _import_arrow():
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise ImportError(_ARROW_HINT) from None
    return pa, pq


def _table(rows: List[Dict[str, Any]], metadata: Mapping[bytes, bytes]):
    pa, _ = _import_arrow()
    columns: Dict[str, List[Any]] = {}
    for r in rows:
        for k in r:
            columns.setdefault(k, [])
    for k in columns:
        columns[k] = [r.get(k) for r in rows]
    arrays, names = [], []
    for k, values in columns.items():
        try:
            arr = pa.array(values)
        except (pa.ArrowInvalid, pa.ArrowTypeError, TypeError, OverflowError):
            # Mixed types in one column: kept as JSON text rather than lost.
            arr = pa.array([None if v is None else json.dumps(v, default=repr) for v in values], pa.string())
        arrays.append(arr)
        names.append(k)
    table = pa.Table.from_arrays(arrays, names=names)
    return table.replace_schema_metadata(dict(metadata)) if metadata else table


class _Sink:
    """Publishes all rows to ``path`` atomically (temporary file, fsync, rename)."""

    def __init__(self, path, function_name: str, interval: float):
        self.path = os.fspath(path)
        self.function_name = function_name
        self.interval = interval
        self.last = 0.0
        self.dirty = False

    def maybe(self, rows, force=False) -> None:
        now = time.monotonic()
        if self.dirty and (force or now - self.last >= self.interval):
            self.publish(rows)
            self.last = now

    def publish(self, rows) -> None:
        _, pq = _import_arrow()
        table = _table(sorted(rows, key=lambda r: r["index"]), {_FINGERPRINT_KEY: self.function_name.encode()})
        directory = os.path.dirname(os.path.abspath(self.path))
        os.makedirs(directory, exist_ok=True)
        tmp = os.path.join(directory, f".{os.path.basename(self.path)}.tmp-{os.getpid()}")
        try:
            pq.write_table(table, tmp)
            with open(tmp, "rb") as fh:
                os.fsync(fh.fileno())
            os.replace(tmp, self.path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
        self.dirty = False


def _read_done(path, study: Study, points: List[Point]) -> List[Dict[str, Any]]:
    """Rows already in ``path`` that belong to this study; a row of another study is an error."""
    _, pq = _import_arrow()
    try:
        table = pq.read_table(path)
    except Exception as e:  # noqa: BLE001 - any unreadable file
        raise StudyError("out", f"{path} exists but is not a readable Parquet file ({e}); move it or pass resume=False") from None
    recorded = (table.schema.metadata or {}).get(_FINGERPRINT_KEY, b"").decode()
    if recorded != study.function_name():
        raise StudyError("out", f"{path} holds results of {recorded or 'an unknown function'}, not {study.function_name()}; move it or pass resume=False")
    by_index = {p.index: p for p in points}
    rows = []
    for row in table.to_pylist():
        index = row.get("index")
        point = by_index.get(index)
        if point is None:
            raise StudyError("out", f"{path}: row index {index} is not a point of this study (it has {len(points)}); move it or pass resume=False")
        for k, v in point.params.items():
            if row.get(k) != v:
                raise StudyError("out", f"{path}: row {index} has {k} = {row.get(k)!r}, this study {v!r}; move it or pass resume=False")
        rows.append(row)
    return rows


class _Progress:
    """A progress line on stderr: carriage returns on a terminal, a line every few seconds else."""

    def __init__(self, total: int, done: int, enabled: bool, stream=None):
        self.total, self.done0 = total, done
        self.enabled = enabled
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.started = time.monotonic()
        self.last = -1e9

    def update(self, done: int, retried: int, failed: int, final: bool = False) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if not final and now - self.last < (0.2 if self.tty else 5.0):
            return
        self.last = now
        elapsed = now - self.started
        ran = done - self.done0
        left = self.total - done
        eta = f", ETA {elapsed / ran * left:.0f} s" if ran and left else ""
        width = 24
        filled = int(width * done / self.total) if self.total else width
        bar = "#" * filled + "." * (width - filled)
        text = (
            f"sweep [{bar}] {done}/{self.total} points ({100.0 * done / max(self.total, 1):.0f} %), "
            f"{elapsed:.1f} s{eta}, {retried} retried, {failed} failed"
        )
        if self.tty:
            self.stream.write("\r" + text + ("\n" if final else ""))
        else:
            self.stream.write(text + "\n")
        self.stream.flush()


# ------------------------------------------------------------------------------------ backends


class _LocalPool:
    """Worker processes of this machine, one pipe each, so a dead worker's point is known."""

    def __init__(self, workers: int, context: str):
        self.ctx = multiprocessing.get_context(context)
        self.slots = [self._start() for _ in range(workers)]

    def _start(self):
        parent, child = self.ctx.Pipe(duplex=True)
        proc = self.ctx.Process(target=_local_worker, args=(child,), daemon=True, name="aerolink-sweep-worker")
        proc.start()
        child.close()
        return {"proc": proc, "conn": parent, "task": None, "started": 0.0, "timed_out": False}

    def run(self, function, queue: deque, on_done, on_fail, timeout: Optional[float] = None) -> None:
        """Evaluate the indices of ``queue`` (a deque of (index, params)); ``on_done(index,
        result, worker, (wall, cpu))``; ``on_fail(index, error) -> bool`` (True = put back).
        A point running longer than ``timeout`` s has its worker killed (and counts as failed)."""
        while queue or any(s["task"] is not None for s in self.slots):
            for s in self.slots:
                if s["task"] is None and queue:
                    index, params = queue.popleft()
                    s["task"] = (index, params)
                    s["started"] = time.monotonic()
                    try:
                        s["conn"].send((index, function, params))
                    except (BrokenPipeError, OSError):
                        pass  # the worker died already; its sentinel says so below
            busy = [s for s in self.slots if s["task"] is not None]
            waitables = [s["conn"] for s in busy] + [s["proc"].sentinel for s in busy]
            wait = 1.0 if timeout is None else max(0.01, min(1.0, timeout / 4))
            ready = set(multiprocessing.connection.wait(waitables, timeout=wait))
            if timeout is not None:
                now = time.monotonic()
                for s in busy:
                    if now - s["started"] > timeout and s["proc"].is_alive() and s["conn"] not in ready:
                        s["timed_out"] = True
                        s["proc"].kill()
                        s["proc"].join(5.0)
                        ready.add(s["proc"].sentinel)
            for i, s in enumerate(self.slots):
                if s["task"] is None or (s["conn"] not in ready and s["proc"].sentinel not in ready):
                    continue
                index, params = s["task"]
                msg = None
                try:
                    if s["conn"].poll():
                        msg = s["conn"].recv()
                except (EOFError, OSError):
                    msg = None
                if msg is not None:
                    s["task"] = None
                    status, _, payload, times = msg
                    if status == "ok":
                        on_done(index, payload, f"local:{s['proc'].pid}", times)
                    elif on_fail(index, payload):
                        queue.append((index, params))
                    continue
                if s["proc"].is_alive():
                    continue  # readable but nothing complete yet
                code = s["proc"].exitcode
                s["task"] = None
                s["conn"].close()
                self.slots[i] = self._start()
                if s.get("timed_out"):
                    reason = f"timed out after {timeout} s (worker process {s['proc'].pid} killed)"
                else:
                    reason = f"worker process {s['proc'].pid} died (exit code {code}" + (
                        f", signal {-code})" if code is not None and code < 0 else ")"
                    )
                if on_fail(index, reason):
                    queue.appendleft((index, params))

    def close(self) -> None:
        for s in self.slots:
            try:
                s["conn"].send(None)
            except (BrokenPipeError, OSError):
                pass
        deadline = time.monotonic() + 2.0
        for s in self.slots:
            s["proc"].join(max(0.0, deadline - time.monotonic()))
            if s["proc"].is_alive():
                s["proc"].terminate()
                s["proc"].join(1.0)
            s["conn"].close()


def init_ray(address: Optional[str] = None, workers: Optional[int] = None, **kwargs: Any) -> None:
    """``ray.init`` as :func:`run` does it: the cluster at ``address``, or a local instance with
    ``workers`` CPUs (default the CPU count) whose workers see this process's ``sys.path`` (so
    that a study function of a script or test module imports there too). No dashboard, worker
    logs not forwarded; ``kwargs`` go to ``ray.init``. For several studies on one instance:
    :func:`run` leaves an instance it did not start running."""
    try:
        import ray
    except ImportError:
        raise ImportError(_RAY_HINT) from None
    options: Dict[str, Any] = {"include_dashboard": False, "log_to_driver": False, "configure_logging": False}
    if address is None:
        # "local": a new instance even where RAY_ADDRESS or a running `ray start` would be found.
        options["address"] = "local"
        options["num_cpus"] = workers or os.cpu_count() or 1
        paths = [p for p in sys.path if p and os.path.isdir(p)]
        options["runtime_env"] = {"env_vars": {"PYTHONPATH": os.pathsep.join(paths)}}
    else:
        options["address"] = address
    options.update(kwargs)
    ray.init(**options)


def _run_ray(function, queue: deque, on_done, on_fail, address, workers, ray_init, timeout=None) -> int:
    try:
        import ray
    except ImportError:
        raise ImportError(_RAY_HINT) from None
    started_here = not ray.is_initialized()
    if started_here:
        init_ray(address, workers, **(ray_init or {}))
    try:
        cpus = int(ray.cluster_resources().get("CPU", workers or 1))
        remote = ray.remote(num_cpus=1, max_retries=0)(_ray_point)
        fn_ref = ray.put(function)
        inflight: Dict[Any, Any] = {}
        # With a timeout, no more tasks than CPUs, so that a task's clock starts about when it does.
        limit = max(cpus, 1) if timeout is not None else max(2 * cpus, 2)
        cancelled = set()
        while queue or inflight:
            while queue and len(inflight) < limit:
                index, params = queue.popleft()
                inflight[remote.remote(fn_ref, params)] = (index, params, time.monotonic())
            wait = 1.0 if timeout is None else max(0.01, min(1.0, timeout / 4))
            ready, _ = ray.wait(list(inflight), num_returns=1, timeout=wait)
            if timeout is not None:
                now = time.monotonic()
                for ref, (_, _, submitted) in inflight.items():
                    if ref not in cancelled and now - submitted > timeout:
                        ray.cancel(ref, force=True)
                        cancelled.add(ref)
            for ref in ready:
                index, params, _ = inflight.pop(ref)
                try:
                    result, worker, times = ray.get(ref)
                except Exception as e:  # noqa: BLE001 - task error or a dead worker: retried
                    why = f"timed out after {timeout} s" if ref in cancelled else f"{type(e).__name__}: {e}"
                    if on_fail(index, why):
                        queue.append((index, params))
                    continue
                on_done(index, result, worker, times)
        return cpus
    finally:
        if started_here:
            ray.shutdown()


# ------------------------------------------------------------------------------------ run


def run(
    study: Study,
    backend: str = "local",
    address: Optional[str] = None,
    workers: Optional[int] = None,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    *,
    retries: int = 2,
    resume: bool = True,
    progress: bool = True,
    flush_interval: float = 1.0,
    timeout: Optional[float] = None,
    start_method: str = "spawn",
    ray_init: Optional[Mapping[str, Any]] = None,
) -> Results:
    """Evaluate every point of ``study``; return :class:`Results` (rows sorted by index).

    ``backend``: ``"local"`` (worker processes, ``start_method`` ``"spawn"`` by default) or
    ``"ray"`` (``address`` of a cluster, or a local instance with ``workers`` CPUs; extra
    ``ray.init`` arguments in ``ray_init``). ``workers``: default the CPU count. A point that
    raises or whose worker dies is retried up to ``retries`` times; points that fail every
    attempt raise :class:`SweepError` at the end (the others are kept). ``out``: Parquet file,
    published atomically at most every ``flush_interval`` s and at the end; with ``resume`` the
    points already in it are skipped (a file of another study is a :class:`StudyError`;
    ``resume=False`` overwrites it). ``progress``: a progress line on stderr. ``timeout`` [s]:
    a point running longer is stopped (local: its worker is killed; Ray: the task is cancelled)
    and counts as a failed attempt.
    """
    points = study.points()  # validates: nothing is written for an invalid study
    function = study.resolve()
    if backend not in ("local", "ray"):
        raise StudyError("backend", f"expected 'local' or 'ray', got {backend!r}")
    if address is not None and backend != "ray":
        raise StudyError("address", "only the ray backend takes an address")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise StudyError("workers", f"must be an integer >= 1, got {workers!r}")
    if timeout is not None and not (isinstance(timeout, (int, float)) and math.isfinite(timeout) and timeout > 0):
        raise StudyError("timeout", f"must be a number > 0 [s], got {timeout!r}")
    if isinstance(retries, bool) or not isinstance(retries, int) or retries < 0:
        raise StudyError("retries", f"must be an integer >= 0, got {retries!r}")
    if backend == "ray":
        try:
            import ray  # noqa: F401
        except ImportError:
            raise ImportError(_RAY_HINT) from None
    if out is not None:
        _import_arrow()
    n_workers = workers or os.cpu_count() or 1

    started = time.monotonic()
    rows: Dict[int, Dict[str, Any]] = {}
    if out is not None and resume and os.path.exists(out):
        for r in _read_done(out, study, points):
            rows[r["index"]] = r
    skipped = len(rows)
    sink = _Sink(out, study.function_name(), flush_interval) if out is not None else None
    queue = deque((p.index, p.params) for p in points if p.index not in rows)
    by_index = {p.index: p for p in points}
    attempts: Dict[int, int] = {}
    failed: Dict[int, str] = {}
    counters = {"retried": 0}
    bar = _Progress(len(points), skipped, progress)

    def on_done(index, result, worker, times):
        params = by_index[index].params
        row: Dict[str, Any] = {"index": index}
        row.update(params)
        for k, v in result.items():
            row[k if k not in row and k not in META_COLUMNS else f"result_{k}"] = v
        row["attempts"] = attempts.get(index, 0) + 1
        row["worker"] = worker
        row["wall_time"] = float(times[0])
        row["cpu_time"] = float(times[1])
        rows[index] = row
        if sink is not None:
            sink.dirty = True
            sink.maybe(rows.values())
        bar.update(len(rows), counters["retried"], len(failed))

    def on_fail(index, error) -> bool:
        attempts[index] = attempts.get(index, 0) + 1
        if attempts[index] <= retries:
            counters["retried"] += 1
            bar.update(len(rows), counters["retried"], len(failed))
            return True
        failed[index] = error
        return False

    used = n_workers
    try:
        if queue:
            if backend == "local":
                pool = _LocalPool(min(n_workers, len(queue)), start_method)
                try:
                    pool.run(function, queue, on_done, on_fail, timeout)
                finally:
                    pool.close()
            else:
                used = _run_ray(function, queue, on_done, on_fail, address, workers, ray_init, timeout)
    finally:
        if sink is not None and sink.dirty:
            sink.publish(rows.values())
        bar.update(len(rows), counters["retried"], len(failed), final=True)
    results = Results(
        rows.values(),
        ran=len(rows) - skipped,
        skipped=skipped,
        retried=counters["retried"],
        wall_time=time.monotonic() - started,
        path=None if out is None else os.fspath(out),
        workers=used,
        backend=backend,
    )
    if failed:
        raise SweepError(failed, results)
    return results


# ------------------------------------------------------------------------- built-in functions

#: Keys of the simulators' summaries that depend on the machine, not on the point.
_TIMING_KEYS = ("wall_time", "real_time_factor")


def flight(
    scenario: str = "hover",
    controller: str = "proposed",
    duration: Optional[float] = None,
    seed: int = 0,
    servo_kp: Optional[float] = None,
    servo_kd: Optional[float] = None,
    rate: Optional[float] = None,
    large_thrust_avoidance: bool = False,
) -> Dict[str, Any]:
    """:func:`aerolink.sim.run`'s metrics (``SimResult.metrics`` without the wall-clock keys)."""
    from . import sim

    r = sim.run(
        scenario, controller, duration, seed, servo_kp=servo_kp, servo_kd=servo_kd, rate=rate,
        large_thrust_avoidance=large_thrust_avoidance,
    )
    return {k: v for k, v in r.metrics.items() if k not in _TIMING_KEYS}


#: Gyro power above 1 Hz [(rad/s)^2] above which a run oscillates ("O"), weakly ("o"): the
#: thresholds of docs/src/fidelity.md item 6 (the default servo's runs are at 1e-5).
OSCILLATION_THRESHOLDS = (1e-2, 1e-3)


def _roll_inertia_message(value: Any) -> Optional[str]:
    """Why ``value`` is no gimbal roll inertia :func:`aerolink.sim.run` takes (None: it is one)."""
    if value is None:
        return None
    from . import sim

    low, high, _ = sim.roll_inertia_range()
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) or not low <= float(value) <= high:
        return (
            f"must be a gimbal roll inertia in [{low:.4e}, {high:g}] kg m^2 (below, a pitch module of the "
            f"quad would be no physical body), got {value!r}"
        )
    return None


def _physics_dt_message(value: Any) -> Optional[str]:
    """Why ``value`` is no physics step :func:`aerolink.sim.run` takes (None: it is one)."""
    if value is None:
        return None
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
    if ok and 1e-5 <= float(value) <= 0.01:
        return None
    return f"must be a physics step in [1e-5, 0.01] s, got {value!r}"


def _number_message(bound: str) -> Callable[[Any], Optional[str]]:
    """A check that a value is a finite number ``bound`` ("> 0" or ">= 0")."""

    def check(value: Any) -> Optional[str]:
        ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool) and math.isfinite(value)
        ok = ok and (value > 0.0 if bound == "> 0" else value >= 0.0)
        return None if ok else f"must be a number {bound}, got {value!r}"

    return check


def oscillation(
    omega_n: float,
    zeta: float,
    controller: str = "conventional",
    duration: float = 6.0,
    seed: int = 0,
    roll_inertia: Optional[float] = None,
    physics_dt: Optional[float] = None,
) -> Dict[str, Any]:
    """The Fig. 6(c) pose (``vertical-rhombus``) with the gimbal roll servos of eq. 13 at
    natural frequency ``omega_n`` [rad/s] and damping ratio ``zeta`` (k_p = omega_n^2,
    k_d = 2 zeta omega_n; pitch servos at the default) and the gimbal roll inertia
    ``roll_inertia`` I_phi [kg m^2] (DRAGON (13), (15), (22), (33); None: the quad's own,
    5.68e-3; in :func:`aerolink.sim.roll_inertia_range`) and the physics step ``physics_dt``
    [s] (None: the simulator's 1 ms; ``oscillation_study.py --full`` uses 0.1 ms, its small grid
    1 ms, see docs/src/sweep.md):
    diverged (and when), the gyro power
    above 1 Hz, RMS ||e_R||, the I_phi simulated (``simulated_roll_inertia``, gimbal 1), and the
    verdict "D" (diverged), "O" / "o" (gyro power above 1 Hz > 1e-2 / 1e-3 (rad/s)^2) or "."."""
    from . import sim

    for key, value, bound in (("omega_n", omega_n, "> 0"), ("zeta", zeta, ">= 0"), ("duration", duration, "> 0")):
        message = _number_message(bound)(value)
        if message:
            raise ValueError(f"{key}: {message}")
    message = _roll_inertia_message(roll_inertia)
    if message:
        raise ValueError(f"roll_inertia: {message}")
    r = sim.run(
        "vertical-rhombus", controller, duration, seed, servo_kp=omega_n**2, servo_kd=2.0 * zeta * omega_n,
        roll_inertia=roll_inertia, physics_dt=physics_dt,
    )
    m = r.metrics
    diverged = bool(m["diverged"])
    bands = m.get("gyro_band_power")
    # None when the run ended before the metric window (the simulator reports no figure then):
    # a divergence, or a duration shorter than the window.
    power = None
    if bands is not None:
        power = float(sum(p for p, (low, _) in zip(bands, m["gyro_bands_hz"]) if low >= 1.0))
    if diverged:
        verdict = "D"
    elif power is None:
        raise ValueError(
            f"duration: {duration} s ends before the simulator's metric window; the verdict needs a longer run"
        )
    elif power > OSCILLATION_THRESHOLDS[0]:
        verdict = "O"
    elif power > OSCILLATION_THRESHOLDS[1]:
        verdict = "o"
    else:
        verdict = "."
    return {
        "verdict": verdict,
        "diverged": diverged,
        "diverged_at": m["diverged_at"],
        "gyro_power_above_1hz": power,
        "rms_e_R": None if m["rms_e_R"] is None else float(np.linalg.norm(m["rms_e_R"])),
        "gimbal_rate_rms": None if m["gimbal_rate_rms"] is None else float(m["gimbal_rate_rms"]),
        "simulated_roll_inertia": float(m["roll_inertia"][0]),
        "outcome": m["outcome"],
    }


def manipulation(scenario: str = "grasp-box", duration: Optional[float] = None, seed: int = 0) -> Dict[str, Any]:
    """:func:`aerolink.sim.run_manipulation`'s summary (without the wall-clock keys)."""
    from . import sim

    d = sim.run_manipulation(scenario, duration, seed)
    return {k: v for k, v in d.items() if k not in _TIMING_KEYS}


def grasp(
    scenario: str = "grasp-box",
    duration: Optional[float] = None,
    seed: int = 0,
    object_mass: Optional[float] = None,
) -> Dict[str, Any]:
    """A grasp (``"grasp-box"``, 0.32 kg, or ``"grasp-cylinder"``, 1.0 kg; ``object_mass`` [kg]
    in (0, 5] replaces the mass, same shape): ``held`` (the run completed, not diverged, the
    object did not slip), the object mass, Alg. 2's estimate and its error [kg], the attitude
    recovery time after the hand-over [s] (None where the run ended before the quantity exists)
    and the final errors."""
    from . import sim

    if not scenario.startswith("grasp-"):
        raise ValueError(f"scenario: expected 'grasp-box' or 'grasp-cylinder', got {scenario!r}")
    d = sim.run_manipulation(scenario, duration, seed, object_mass=object_mass)
    return {
        "held": d["outcome"] == "completed" and not d["diverged"] and not d["object_slipped"],
        "object_mass": d["object_mass"],
        "mass_estimate": d["mass_estimate"],
        "mass_estimate_error": d["mass_estimate_error"],
        "recovery_time": d["recovery_time"],
        "object_slipped": d["object_slipped"],
        "object_drift": d["object_drift"],
        "max_attitude_error_after_release": d["max_attitude_error_after_release"],
        "final_position_error": d["final_position_error"],
        "final_orientation_error": d["final_orientation_error"],
        "outcome": d["outcome"],
    }


#: The paper bar's modules (``models/rvm_paper_bar.toml``; ASSUMED there): mass [kg], inertia [kg m^2].
PAPER_MODULE = (0.6, 4.9e-3)


def placement(
    length: float = 2.0,
    count: int = 2,
    metric: str = "det",
    step: float = 0.05,
    margin: float = 0.05,
    modes: int = 2,
    gramian: str = "exact",
) -> Dict[str, Any]:
    """The optimal placement of ``count`` modules (0.6 kg, 4.9e-3 kg m^2 each, as the paper bar)
    on the paper's aluminium bar cut to ``length`` [m] (40 mm x 3 mm, D = 0.05 I, modules up to
    ``length - margin``): :meth:`aerolink.rvm.Bar.place` on a ``step`` grid, refined, single
    threaded. Returns the positions (also as ``l1``, ``l2``, ...), the metric's value, the grid
    optimum and the number of evaluations."""
    from . import rvm

    max_position = length - margin
    modules = [[max_position * (j + 1) / count, *PAPER_MODULE] for j in range(count)]
    bar = rvm.Bar(length=length, modes=modes, max_position=max_position, modules=modules)
    p = bar.place(count, metric, step, gramian=gramian, threads=1)
    positions = sorted(float(x) for x in p.positions)
    out: Dict[str, Any] = {f"l{j + 1}": x for j, x in enumerate(positions)}
    out.update(
        {
            "positions": positions,
            "value": float(p.value),
            "grid_positions": sorted(float(x) for x in p.grid_positions),
            "grid_value": float(p.grid_value),
            "evaluated": int(p.evaluated),
            "failed": int(p.failed),
        }
    )
    return out


#: The normal form q = [0, pi/2, 0, pi/2, 0, pi/2] of the quad.
NORMAL_FORM = (0.0, math.pi / 2, 0.0, math.pi / 2, 0.0, math.pi / 2)


def allocate(
    fx: float = 0.0,
    fy: float = 0.0,
    fz: Optional[float] = None,
    tx: float = 0.0,
    ty: float = 0.0,
    tz: float = 0.0,
    q: Sequence[float] = NORMAL_FORM,
    method: str = "two-stage",
) -> Dict[str, Any]:
    """:meth:`aerolink.dragon.Robot.allocate` of the quad for the CoG-frame wrench
    [fx, fy, fz, tx, ty, tz] [N, N m] (``fz`` default the weight) in pose ``q``: thrusts,
    gimbal angles, residual, status, iterations."""
    from . import dragon

    robot = dragon.Robot.quad()
    if fz is None:
        fz = robot.total_mass * robot.gravity
    a = robot.allocate(np.asarray(q, dtype=float), np.array([fx, fy, fz, tx, ty, tz], dtype=float), method)
    return {
        "lambda": a.lambda_.tolist(),
        "phi": a.phi.tolist(),
        "theta": a.theta.tolist(),
        "max_thrust": float(np.max(a.lambda_)),
        "residual": float(a.residual),
        "status": a.status,
        "iterations": int(a.iterations),
    }


def _builtin_choices(f: Callable[..., Any]) -> Dict[str, List[str]]:
    """The allowed values of the built-ins' name parameters (checked before anything runs)."""
    controllers = ["proposed", "conventional", "paper"]
    if f is flight or f is oscillation or f is manipulation or f is grasp:
        from . import sim

        flights = [n for n, _ in sim.scenarios()]
        manip = [n for n, _ in sim.manipulation_scenarios()]
        return {
            flight: {"scenario": flights, "controller": controllers},
            oscillation: {"controller": controllers},
            manipulation: {"scenario": manip},
            grasp: {"scenario": [n for n in manip if n.startswith("grasp-")]},
        }[f]
    if f is placement:
        return {"metric": ["det", "trace"], "gramian": ["exact", "theorem2"]}
    if f is allocate:
        return {"method": ["two-stage", "paper", "conventional"]}
    return {}


def _optional(check: Callable[[Any], Optional[str]]) -> Callable[[Any], Optional[str]]:
    """``check`` for a parameter whose None means the default."""
    return lambda value: None if value is None else check(value)


def _object_mass_message(value: Any) -> Optional[str]:
    """Why ``value`` is no object mass of the grasp scenarios (None: it is one), the range of
    :data:`aerolink.sim.MAX_OBJECT_MASS`."""
    if value is None:
        return None
    from . import sim

    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
    if ok and math.isfinite(value) and 0.0 < float(value) <= sim.MAX_OBJECT_MASS:
        return None
    return f"must be an object mass in (0, {sim.MAX_OBJECT_MASS:g}] kg, got {value!r}"


def _builtin_ranges(f: Callable[..., Any]) -> Dict[str, Callable[[Any], Optional[str]]]:
    """The value checks of the built-ins' numeric parameters (checked before anything runs): a
    function of the value returning why it is refused, or None."""
    if f is grasp:
        return {"duration": _optional(_number_message("> 0")), "object_mass": _object_mass_message}
    if f is manipulation:
        return {"duration": _optional(_number_message("> 0"))}
    if f is flight:
        return {
            "duration": _optional(_number_message("> 0")),
            "servo_kp": _optional(_number_message("> 0")),
            "servo_kd": _optional(_number_message("> 0")),
        }
    if f is oscillation:
        return {
            "omega_n": _number_message("> 0"),
            "zeta": _number_message(">= 0"),
            "duration": _number_message("> 0"),
            "roll_inertia": _roll_inertia_message,
            "physics_dt": _physics_dt_message,
        }
    return {}


def _check_range(key: str, check: Callable[[Any], Optional[str]], value: Any) -> None:
    message = check(value)
    if message:
        raise StudyError(key, message)


#: Built-in study functions by name (the ``function`` of a study file).
BUILTINS: Dict[str, Callable[..., Any]] = {
    "allocate": allocate,
    "flight": flight,
    "grasp": grasp,
    "manipulation": manipulation,
    "oscillation": oscillation,
    "placement": placement,
}


# -------------------------------------------------------------------------------- entry point


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m aerolink.sweep STUDY.toml [--backend local|ray] [--address A] [--workers N]
    [--out results.parquet] [--no-resume] [--retries K] [--quiet]``. Exit status 0 when every
    point is done, 1 when points failed on every attempt or no Ray cluster answered at
    ``--address``, 2 on a bad study file or argument (also ``--backend ray`` without ray)."""
    parser = argparse.ArgumentParser(
        prog="python -m aerolink.sweep", description="Run a study file (TOML) of a built-in study function."
    )
    parser.add_argument("study", help="the study file (TOML)")
    parser.add_argument("--backend", choices=("local", "ray"), default="local")
    parser.add_argument("--address", default=None, help="Ray cluster address (default: a local Ray instance)")
    parser.add_argument("--workers", type=int, default=None, help="worker processes / local Ray CPUs (default: CPU count)")
    parser.add_argument("--out", default=None, help="Parquet file (default: STUDY.parquet beside the study file)")
    parser.add_argument("--retries", type=int, default=2)
    parser.add_argument("--timeout", type=float, default=None, help="seconds per point before it is stopped and retried")
    parser.add_argument("--no-resume", action="store_true", help="overwrite --out instead of skipping its points")
    parser.add_argument("--quiet", action="store_true", help="no progress line")
    args = parser.parse_args(argv)
    try:
        study = load_study(args.study)
    except FileNotFoundError:
        print(f"error: study: no such file {args.study}", file=sys.stderr)
        return 2
    except StudyError as e:
        print(f"error: {args.study}: {e}", file=sys.stderr)
        return 2
    out = args.out or os.path.splitext(args.study)[0] + ".parquet"
    try:
        results = run(
            study, backend=args.backend, address=args.address, workers=args.workers, out=out,
            retries=args.retries, resume=not args.no_resume, progress=not args.quiet, timeout=args.timeout,
        )
    except StudyError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except ImportError as e:  # the ray backend without ray
        print(f"error: backend: {e}", file=sys.stderr)
        return 2
    except ConnectionError as e:  # ray.init(address=...) found no cluster
        print(f"error: address: {e}", file=sys.stderr)
        return 1
    except SweepError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(f"{results!r} -> {out}")
    return 0


if __name__ == "__main__":  # pragma: no cover - python -m aerolink.sweep
    # Run the package's module (not this __main__ copy), so that the built-in functions the
    # workers unpickle are aerolink.sweep's.
    from aerolink.sweep import main as _main

    sys.exit(_main())

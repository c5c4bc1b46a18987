"""Robustness studies at scale: seeded Monte Carlo over vehicle, wind and actuator
parameters, and full-factorial sweeps over any scenario or gain key. The runs go to the C++ batch
runner (worker threads, GIL released); with ``executor=`` (any ``concurrent.futures.Executor``,
e.g. a Dask ``Client.get_executor()``) they are split into chunks and spread over its workers.

Every run is a pure function of its scenario and its own seed (the noise is counter-based,
docs/theory.md#disturbances), and every draw is made before any run starts, so the table is the same whatever the number
of workers or the executor.
"""

from __future__ import annotations

import itertools
import math
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from . import _core, user

# The perturbable keys, their distributions and how a drawn value enters a scenario live in the
# one uncertainty model (quadsmc.uncertainty), which the verdict's draws use too; named here, where
# Monte Carlo's users look.
from .uncertainty import (NONNEGATIVE, PERTURBABLE, Choice, Distribution, Normal, Uniform,  # noqa: E402,F401
                          apply as _apply, check_distribution as _check_distribution, nominal_value as _nominal,
                          sample as _draw)


def _seeds(ss: np.random.SeedSequence) -> Tuple[int, int]:
    """A run's noise seed and its turbulence seed, both from the run's own seed sequence."""
    words = ss.generate_state(2, dtype=np.uint64) >> np.uint64(1)
    return int(words[0]), int(words[1])


# ------------------------------------------------------------------------------------------------
# Running


class _ChunkFailed(Exception):
    """A user controller's run failed: its message, and the chunk's results finished before it
    (None where a run did not finish), so that a study keeps them."""

    def __init__(self, index: int, message: str, results: List[Optional[Dict[str, Any]]]):
        super().__init__(message)
        self.index, self.message, self.results = index, message, results


def _run_chunk(scenarios, controllers, workers, engine="auto", report=None):
    """One chunk of runs (a module-level function, so executors can pickle it): the built-in
    controllers' runs on the batch engine, then the user controllers' runs one by one on the
    scalar engine (quadsmc.user)."""
    scenarios, controllers = list(scenarios), list(controllers)
    built = [i for i, c in enumerate(controllers) if isinstance(c, _core.Controller)]
    results: List[Optional[Dict[str, Any]]] = [None] * len(controllers)
    if built:
        part = _core._run_batch([scenarios[i] for i in built], [controllers[i] for i in built], workers, report, engine)
        for i, r in zip(built, part):
            results[i] = r
    for i, c in enumerate(controllers):
        if results[i] is None:
            try:
                raw = user.run(scenarios[i], c, max(1, scenarios[i].steps))
            except ValueError as e:
                raise _ChunkFailed(i, str(e), results) from None
            results[i] = {k: raw[k] for k in ("status", "status_detail", "stop_time", "engine", "metrics")}
            if report:
                report(1)
    return results


ENGINES = ("auto", "scalar", "baseline", "avx2", "avx512")


def _check_engine(engine) -> str:
    """The engine's name as given, after checking it can run here ('auto' is resolved per machine,
    honouring QUADSMC_SIMD)."""
    if not isinstance(engine, str) or engine not in ENGINES:
        raise ValueError(f"engine must be one of {', '.join(repr(e) for e in ENGINES)} (got {engine!r})")
    _core.engine(engine)  # raises ValueError naming the reason when the path cannot run here
    return engine


def _flatten(row: Dict[str, Any], metrics: Mapping[str, Any]) -> None:
    for key, value in metrics.items():
        if isinstance(value, Mapping):
            for ch, v in value.items():
                row[f"{key}_{ch}"] = v
        else:
            row[key] = value


def _table(rows: List[Dict[str, Any]], results: Iterable[Dict[str, Any]], block: int = 2000):
    """The study's DataFrame: each row's inputs with its run's status and flattened metrics.
    Built ``block`` rows at a time, so a long study never holds every run as Python dicts."""
    import pandas as pd

    frames, pending = [], []
    for row, res in zip(rows, results):
        # engine: the path that computed the run ("scalar", "avx512", ...; empty for results stored
        # before it was recorded), since engines agree to rounding only (docs/design.md#batch-agreement)
        flat = dict(row, status=res["status"], status_detail=res["status_detail"], stop_time=res["stop_time"],
                    engine=res.get("engine", ""))
        _flatten(flat, res["metrics"])
        pending.append(flat)
        if len(pending) == block:
            frames.append(pd.DataFrame(pending))
            pending = []
    if pending or not frames:
        frames.append(pd.DataFrame(pending))
    return frames[0] if len(frames) == 1 else pd.concat(frames, ignore_index=True)


def _execute(scenarios: List[_core.Scenario], controllers: List[_core.Controller], workers: int, executor,
             progress: bool, chunk_size: Optional[int], store=None, engine: str = "auto") -> Iterable[Dict[str, Any]]:
    """Every run's result, in run order (with a store: read back from it one at a time). Runs go in chunks (to the executor's workers, or to the
    C++ batch runner here); with a ``store``, each finished chunk is written before the next is
    awaited, runs already stored are not run again, and an interruption (KeyboardInterrupt) leaves
    every finished chunk on disk."""
    n = len(scenarios)
    finished: Dict[int, Dict[str, Any]] = {}  # without a store: the results; with one they live on disk
    stored = store.indices() if store is not None else set()
    pending = [i for i in range(n) if i not in stored]
    bar = None
    if progress:
        try:
            from tqdm.auto import tqdm

            bar = tqdm(total=n, initial=n - len(pending), unit="run", desc="quadsmc")
        except ImportError:  # pragma: no cover - tqdm is a dependency
            bar = None

    def keep(idx: Sequence[int], part: List[Dict[str, Any]], counted: bool = False) -> None:
        if store is not None:
            store.add(zip(idx, part))
        else:
            for i, r in zip(idx, part):
                finished[i] = r
        if bar and not counted:
            bar.update(len(part))

    def fail(idx: Sequence[int], f: "_ChunkFailed") -> None:
        """Keeps the chunk's finished runs (on disk with a store), then raises the user's error."""
        done = [(i, r) for i, r in zip(idx, f.results) if r is not None]
        if store is not None and done:
            store.add(done)
        kept = f" ({len(store.indices())} finished runs are in the results file)" if store is not None else ""
        raise ValueError(f"run {idx[f.index]}: {f.message}{kept}") from None

    try:
        if executor is None:
            # without a store one batch is fastest; with one, an eighth of the study per chunk, but
            # at most 256 runs per worker (a second or two of paper runs), at least 64 per worker
            # (the batch engine fills its packs: runs of one controller kind share a pack) and at
            # most 64 chunks in all; few chunks, because workers wait for a chunk's last pack
            size = chunk_size or (len(pending) if store is None else
                                  max(64 * workers, math.ceil(n / 64), min(256 * workers, math.ceil(n / 8))))
            for c in range(0, len(pending), max(1, size)):
                idx = pending[c:c + size]
                report = bar.update if bar else None  # the bar follows every run live, inside a chunk too
                try:
                    part = _run_chunk([scenarios[i] for i in idx], [controllers[i] for i in idx], workers, engine, report)
                except _ChunkFailed as f:
                    fail(idx, f)
                keep(idx, part, counted=report is not None)
        else:
            from concurrent.futures import FIRST_COMPLETED, wait

            size = chunk_size or max(1, math.ceil(n / 64))
            chunks = [pending[c:c + size] for c in range(0, len(pending), size)]
            futures = {executor.submit(_run_chunk, [scenarios[i] for i in idx], [controllers[i] for i in idx], workers, engine): idx
                       for idx in chunks}
            try:
                while futures:  # store chunks as they finish; the table is assembled in run order
                    done, _ = wait(list(futures), return_when=FIRST_COMPLETED)
                    for f in done:
                        idx = futures.pop(f)
                        try:
                            part = f.result()
                        except _ChunkFailed as e:
                            fail(idx, e)
                        keep(idx, part)
            finally:
                for f in futures:
                    f.cancel()
        return store.results() if store is not None else [finished[i] for i in range(n)]
    finally:
        if bar:
            bar.close()


def _open_store(out, resume: bool, definition: Mapping[str, Any]):
    if out is None:
        if resume:
            raise ValueError("resume=True needs out= (the results file to continue)")
        return None
    from .store import ResultStore

    return ResultStore(out, definition, resume)


def _controllers(controllers) -> Dict[str, _core.Controller]:
    if controllers is None:
        from ._simulate import PAPER_KINDS

        controllers = PAPER_KINDS
    if isinstance(controllers, str):
        controllers = [c.strip() for c in controllers.split(",")]
    if isinstance(controllers, Mapping):
        out = dict(controllers)
    else:
        out = {}
        for c in controllers:
            if isinstance(c, str):
                out[c] = _core.default_controller(c)
            else:
                c = user.as_controller(c)
                out[c.kind] = c
    for k, c in out.items():
        if not isinstance(c, (_core.Controller, user.UserController)):
            try:
                out[k] = user.UserController(c, name=k)
            except ValueError:
                raise ValueError(f"controllers['{k}'] must be a quadsmc.Controller or an object with "
                                 "update(t, state, reference) -> U") from None
    if not out:
        raise ValueError("controllers must name at least one controller")
    return out


def _check_workers(workers) -> int:
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or not 1 <= workers <= 256:
        raise ValueError(f"workers must be an integer in [1, 256] (got {workers!r})")
    return int(workers)


def montecarlo(scenario: Optional[_core.Scenario] = None, controllers=None, n: int = 100,
               perturb: Optional[Mapping[str, Distribution]] = None, seed: int = 0, workers: int = 1,
               executor=None, progress: bool = True, chunk_size: Optional[int] = None, out=None, resume: bool = False,
               engine: str = "auto"):
    """Seeded Monte Carlo: ``n`` draws of the ``perturb`` parameters, each run with every
    controller (same draws and same noise seed for all controllers); the controllers keep the
    nominal vehicle model while the plant's parameters vary. Returns a pandas DataFrame
    with one row per (run, controller): the run index and its seed, the drawn inputs, the status
    and every metric of docs/methods.md#metrics (``settling_time_x``, ``max_disturbance_error_y``, …).

    ``perturb`` maps parameter names (see ``PERTURBABLE``) to ``Uniform(fraction)``,
    ``Normal(sigma)`` or ``Choice([...])``; the default perturbs mass and inertias by ±20 % and
    the steady wind by ±50 %.

    ``out``: an SQLite results file that receives each chunk of runs as it finishes, with the
    study's definition (see ``quadsmc.store``); ``resume=True`` continues a study from it,
    skipping the runs already there, and refuses one whose definition differs. The table is the
    same with or without ``out``, and after any pattern of interruptions and resumes.

    ``engine``: ``"auto"`` (the widest SIMD batch path this CPU runs, or the environment
    variable ``QUADSMC_SIMD``), ``"scalar"`` (one run at a time), or a path: ``"baseline"``,
    ``"avx2"``, ``"avx512"``. Every engine gives each run's metrics to within 1e-9 relative of the
    scalar engine (docs/design.md#batch-agreement); ``quadsmc.engines()`` lists what this machine has."""
    import pandas as pd

    engine = _check_engine(engine)
    scenario = _core.Scenario.paper() if scenario is None else scenario
    if not isinstance(scenario, _core.Scenario):
        raise ValueError("scenario must be a quadsmc.Scenario")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n <= 0:
        raise ValueError(f"n must be an integer > 0 (got {n!r})")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0 (got {seed!r})")
    workers = _check_workers(workers)
    if perturb is None:
        perturb = {"mass": Uniform(0.2), "Ixx": Uniform(0.2), "Iyy": Uniform(0.2), "Izz": Uniform(0.2),
                   "steady_wind": Uniform(0.5)}
    for name, dist in perturb.items():
        if name not in PERTURBABLE:
            raise ValueError(f"perturb has an unknown key '{name}' (allowed: {', '.join(PERTURBABLE)})")
        _check_distribution(name, dist, _nominal(scenario, name))
    # The plant varies; each controller keeps the nominal model it was designed with (the
    # scenario's vehicle unless it names its own), which is what a robustness study asks.
    ctls = {k: (c if c.model is not None else c.replace(model=scenario.vehicle)) for k, c in _controllers(controllers).items()}

    root = np.random.SeedSequence(int(seed))
    run_seeds = root.spawn(int(n))
    turbulent = scenario.wind.turbulence != "none" or "turbulence" in perturb
    scenarios, controllers_list, rows = [], [], []
    for i, ss in enumerate(run_seeds):
        rng = np.random.default_rng(ss)
        values = {name: _draw(rng, dist, _nominal(scenario, name)) for name, dist in perturb.items()}
        noise_seed, wind_seed = _seeds(ss)
        try:
            sc = _apply(scenario, values, noise_seed, wind_seed)
        except ValueError as e:  # cannot happen for checked distributions; kept as a clear error
            raise ValueError(f"run {i}: drawn values {values} are invalid: {e}") from None
        for kind, ctl in ctls.items():
            scenarios.append(sc)
            controllers_list.append(ctl)
            rows.append({"run": i, "seed": noise_seed, "controller": kind, **values,
                         **({"wind_seed": sc.wind.seed} if turbulent else {})})
    definition = {"study": "montecarlo", "scenario": repr(scenario), "controllers": {k: repr(c) for k, c in ctls.items()},
                  "n": int(n), "seed": int(seed), "perturb": {k: repr(d) for k, d in perturb.items()},
                  "version": _core.__version__}
    return _run_study(rows, scenarios, controllers_list, workers, executor, progress, chunk_size, out, resume, definition,
                      engine)


def _run_study(rows, scenarios, controllers_list, workers, executor, progress, chunk_size, out, resume, definition,
               engine="auto"):
    store = _open_store(out, resume, definition)
    try:
        return _table(rows, _execute(scenarios, controllers_list, workers, executor, progress, chunk_size, store, engine))
    finally:
        if store is not None:
            store.close()


# Sweep keys: "dt", "duration", "plant", "control_every", "vehicle.<p>", "disturbance.<p>",
# "actuators.<p>", "reference.<p>", "controller" (a kind), "position.<gain>", "attitude.<gain>",
# "controller.<option>" (thrust_floor, max_tilt, ...).
SCENARIO_KEYS = ("dt", "duration", "plant", "control_every", "stack")  # stack: a FlightStack or a preset's name


def _set_key(scenario: _core.Scenario, ctl: _core.Controller, key: str, value):
    if key in SCENARIO_KEYS:
        return scenario.replace(**{key: value}), ctl
    if key == "controller":
        return scenario, (_core.default_controller(value) if isinstance(value, str) else user.as_controller(value))
    part, _, name = key.partition(".")
    if not name:
        raise ValueError(f"grid has an unknown key '{key}'")
    if part == "stack" and "." in name:  # stack.imu.gyro_noise_density, stack.position_sensor.latency, ...
        sub, _, leaf = name.partition(".")
        obj = getattr(scenario.stack, sub, None) if sub in ("imu", "position_sensor", "estimator") else None
        if obj is None or leaf not in obj.to_dict():
            raise ValueError(f"grid key '{key}': the stack has no part '{sub}' with a parameter '{leaf}'")
        return scenario.replace(stack=scenario.stack.replace(**{sub: obj.replace(**{leaf: value})})), ctl
    if part in ("vehicle", "disturbance", "actuators", "reference", "metrics", "bounds", "stack"):
        obj = getattr(scenario, part)
        if name not in obj.to_dict():
            raise ValueError(f"grid key '{key}': {type(obj).__name__} has no parameter '{name}'")
        return scenario.replace(**{part: obj.replace(**{name: value})}), ctl
    if part in ("position", "attitude"):
        law = getattr(ctl, part)
        if name not in law.to_dict():
            raise ValueError(f"grid key '{key}': the {part} law {type(law).__name__} has no gain '{name}'")
        return scenario, ctl.replace(**{part: law.replace(**{name: value})})
    if part == "controller":
        if not isinstance(ctl, _core.Controller):
            raise ValueError(f"grid key '{key}': the controller {ctl.kind!r} is a user controller, which has no options")
        if name not in ctl.to_dict() or name in ("position", "attitude", "model"):
            raise ValueError(f"grid key '{key}': Controller has no option '{name}'")
        return scenario, ctl.replace(**{name: value})
    raise ValueError(f"grid has an unknown key '{key}'")


def sweep(scenario: Optional[_core.Scenario] = None, grid: Optional[Mapping[str, Sequence[Any]]] = None,
          controllers=None, workers: int = 1, executor=None, progress: bool = True, chunk_size: Optional[int] = None,
          out=None, resume: bool = False, engine: str = "auto"):
    """Full-factorial sweep: every combination of the ``grid`` values (keys as in SCENARIO_KEYS or
    'vehicle.mass', 'disturbance.sigma_position', 'position.phi', 'controller.max_tilt',
    'controller' ...), run with every controller unless 'controller' is itself a grid key.
    Returns a DataFrame like ``montecarlo``: one row per combination and controller; ``out``,
    ``resume`` and ``engine`` as there."""
    import pandas as pd

    engine = _check_engine(engine)
    scenario = _core.Scenario.paper() if scenario is None else scenario
    if not grid:
        raise ValueError("grid must map at least one key to a list of values")
    workers = _check_workers(workers)
    keys = list(grid)
    for k in keys:
        vals = grid[k]
        if isinstance(vals, (str, bytes)) or not hasattr(vals, "__iter__") or len(list(vals)) == 0:
            raise ValueError(f"grid['{k}'] must be a non-empty list of values")
    ctls = {"": None} if "controller" in keys else _controllers(controllers)
    nominal = scenario.vehicle  # controllers keep the nominal model while vehicle.* keys vary the plant
    pin = lambda c: c if c.model is not None else c.replace(model=nominal)  # noqa: E731
    # A law gain (position.phi, attitude.k, ...) applies to the controllers whose law has it; the
    # others run with their own law unchanged and their rows say so (column not_applied). A key
    # that no controller's law has is an error.
    def has_gain(ctl, key):
        part, _, name = key.partition(".")
        return (isinstance(ctl, _core.Controller) and part in ("position", "attitude")
                and name in getattr(ctl, part).to_dict())

    law_keys = [k for k in keys if k.split(".", 1)[0] in ("position", "attitude")]
    if "controller" not in keys:
        for k in law_keys:
            if not any(has_gain(c, k) for c in ctls.values()):
                _set_key(scenario, next(iter(ctls.values())), k, grid[k][0])  # raises, naming the law and the gain
    scenarios, controllers_list, rows = [], [], []
    for combo in itertools.product(*[list(grid[k]) for k in keys]):
        for kind, base in ctls.items():
            sc, ctl = scenario, base if base is not None else _core.default_controller("gftsmc")
            skipped = []
            for k, v in zip(keys, combo):
                if k in law_keys and "controller" not in keys and not has_gain(ctl, k):
                    skipped.append(k)
                    continue
                sc, ctl = _set_key(sc, ctl, k, v)
            scenarios.append(sc)
            controllers_list.append(pin(ctl))
            rows.append({**{k: (v if isinstance(v, (str, int, float, bool)) or v is None else getattr(v, "kind", repr(v)))
                            for k, v in zip(keys, combo)},
                         **({"controller": kind} if kind else {}),
                         **({"not_applied": ",".join(skipped)} if law_keys and "controller" not in keys else {})})
    definition = {"study": "sweep", "scenario": repr(scenario),
                  "controllers": {k: repr(c) for k, c in ctls.items()} if "controller" not in keys else {},
                  "grid": {k: [repr(v) for v in grid[k]] for k in keys}, "version": _core.__version__}
    return _run_study(rows, scenarios, controllers_list, workers, executor, progress, chunk_size, out, resume, definition,
                      engine)


def dask_executor(address: Optional[str] = None, **cluster_kwargs):
    """A concurrent.futures executor on a Dask cluster: at ``address`` (a scheduler), or a new
    ``distributed.LocalCluster(**cluster_kwargs)``. Returns (executor, client); close the client
    when done."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ValueError('Dask needs the distributed package: pip install distributed '
                         '(from a checkout: pip install ".[dask]")') from None
    if not address:
        client = Client(LocalCluster(**cluster_kwargs))
        return client.get_executor(pure=False), client
    try:
        client = Client(address, timeout=10)
    except (OSError, TimeoutError) as e:
        raise ValueError(f"cannot reach the Dask scheduler at {address} within 10 s ({type(e).__name__})") from None
    return client.get_executor(pure=False), client


def summary(table, bound: float = 0.05):
    """Per controller and metric: median, 5th and 95th percentile over the runs with a finite
    value (for settling times: the runs that settled), how many those are (``settled``, "k/N"),
    and the share of runs whose value is within ``bound`` (for error metrics) or finite (for
    settling times)."""
    import pandas as pd

    metric_cols = [c for c in table.columns if c.startswith(("settling_time_", "max_disturbance_error_", "rmse_"))]
    out = []
    for kind, g in table.groupby("controller", sort=False):
        for col in metric_cols:
            v = g[col].to_numpy(dtype=float)
            finite = v[np.isfinite(v)]
            within = np.mean(np.isfinite(v)) if col.startswith("settling") else np.mean(np.nan_to_num(v, nan=np.inf) <= bound)
            out.append({"controller": kind, "metric": col,
                        "median": float(np.median(finite)) if finite.size else math.nan,
                        "p5": float(np.percentile(finite, 5)) if finite.size else math.nan,
                        "p95": float(np.percentile(finite, 95)) if finite.size else math.nan,
                        "settled": f"{finite.size}/{v.size}" if col.startswith("settling") else "",
                        "share_ok": float(within), "diverged": int((g["status"] != "ok").sum())})
    return pd.DataFrame(out)

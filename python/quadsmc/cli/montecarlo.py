"""quadsmc montecarlo: seeded Monte Carlo over vehicle, wind and actuator parameters (quadsmc.montecarlo)."""

from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path

from .. import _core
from .. import report as rep
from .. import scenario_file as sf
from . import common


def add_to(sub) -> None:
    mc = sub.add_parser("montecarlo", help="seeded Monte Carlo over vehicle, wind and actuator parameters",
                        description="Draws --n parameter sets (default: mass and inertias +-20 %, steady wind +-50 %, "
                        "or a --perturb TOML file such as  mass = { uniform = 0.2 }  steady_wind = { normal = 0.3 }), runs "
                        "every controller on each, and writes the table, a per-controller summary and figures.")
    mc.add_argument("--n", type=int, default=200, help="number of parameter draws; each runs every controller "
                    "(default: %(default)s)")
    mc.add_argument("--scenario", metavar="FILE", help="TOML scenario file to perturb, or a built-in study's name (crazyflie) (default: the paper scenario)")
    mc.add_argument("--perturb", metavar="FILE", help="TOML file of distributions per parameter "
                    "(default: mass and inertias +-20 %%, steady wind +-50 %%)")
    mc.add_argument("--controllers", metavar="LIST", help=f"comma-separated, any of {', '.join(sf.CONTROLLER_KINDS)}, in any case (default: the scenario file's, "
                   f"or the paper's {','.join(sf.PAPER_KINDS)})")
    mc.add_argument("--preset", choices=_core.PRESETS, help="the tuned set the controllers start from "
                    "(default: the file's [controllers] preset, else paper_flight_robust)")
    mc.add_argument("--workers", type=int, default=2, help="worker threads on this machine (default: %(default)s)")
    mc.add_argument("--seed", type=int, default=0, help="seed of the draws and of each run's noise (default: %(default)s)")
    mc.add_argument("--engine", default="auto", choices=common.ENGINES,
                    help="study engine: the widest SIMD batch path this CPU runs (auto, honours QUADSMC_SIMD), "
                         "one run at a time (scalar), or a named path (default: %(default)s)")
    mc.add_argument("--dask", metavar="ADDRESS", help="a Dask scheduler address to spread the runs over")
    mc.add_argument("--bound", type=float, default=0.05,
                    help="error bound (m) for the summary's share_ok column of error metrics (default: %(default)s)")
    mc.add_argument("--out", default="quadsmc-montecarlo", metavar="DIR", help="output folder (default: %(default)s)")
    mc.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    mc.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    mc.add_argument("--resume", action="store_true",
                    help="continue the study stored in DIR/montecarlo.sqlite (it must have the same definition)")
    mc.set_defaults(func=run)


def _load_perturb(path: str):
    from .. import study
    from ..scenario_file import ScenarioFileError, tomllib

    try:
        doc = tomllib.loads(Path(path).read_text())
    except OSError as e:
        raise ScenarioFileError(f"{path}: cannot read: {e.strerror}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise ScenarioFileError(f"{path}: not valid TOML: {e}") from None
    out = {}
    for key, spec in doc.items():
        if key not in study.PERTURBABLE:
            raise ScenarioFileError(f"{path}: unknown parameter '{key}' (allowed: {', '.join(study.PERTURBABLE)})")
        if not isinstance(spec, dict) or len(spec) != 1 or next(iter(spec)) not in ("uniform", "normal", "choice"):
            raise ScenarioFileError(f"{path}: {key} must be {{ uniform = fraction }}, {{ normal = sigma }} or {{ choice = [...] }}")
        kind, value = next(iter(spec.items()))
        out[key] = study.Uniform(value) if kind == "uniform" else study.Normal(value) if kind == "normal" else study.Choice(value)
    return out


def run(args: argparse.Namespace) -> int:
    from .. import study

    base = common.load_study(args.scenario, args.preset)
    perturb = _load_perturb(args.perturb) if args.perturb else None
    kinds = common.names(args.controllers, sf.CONTROLLER_KINDS, default=list(base.controllers))
    ctls = {k: base.controllers.get(k) or _core.default_controller(k) for k in kinds}
    out = common.output_folder(args.out, "montecarlo")
    results = out / "montecarlo.sqlite"
    executor, client = None, None
    if args.dask:
        executor, client = study.dask_executor(args.dask)
    previous = signal.signal(signal.SIGTERM, common.terminate)
    try:
        t0 = time.perf_counter()
        table = study.montecarlo(base.scenario, ctls, n=args.n, perturb=perturb, seed=args.seed, workers=args.workers,
                                 executor=executor, progress=not args.no_progress, out=results, resume=args.resume,
                                 engine=args.engine)
        elapsed = time.perf_counter() - t0
    except KeyboardInterrupt as stop:
        from ..store import read_results

        kept = len(read_results(results)) if results.exists() else 0
        why = "SIGTERM" if isinstance(stop, common.Terminated) else "interrupted"
        print(f"quadsmc: {why}: {kept} of {args.n * len(ctls)} runs are stored in {results}; "
              f"run the same command with --resume to finish the study", file=sys.stderr)
        return 143 if isinstance(stop, common.Terminated) else 130
    finally:
        signal.signal(signal.SIGTERM, previous)
        if client is not None:
            client.close()
    table.to_csv(out / "montecarlo.csv", index=False)
    try:
        table.to_parquet(out / "montecarlo.parquet", index=False)
    except (ImportError, ValueError):
        pass  # Parquet needs pyarrow or fastparquet; the CSV has the same table
    summ = study.summary(table, bound=args.bound)
    summ.to_csv(out / "summary.csv", index=False)
    runs = len(table)
    print(f"{args.n} draws x {len(ctls)} controllers = {runs} runs in {elapsed:.1f} s ({runs / elapsed:.0f} runs/s, "
          f"engine {_core.engine(args.engine)})")
    view = summ[summ["metric"].str.startswith(("settling_time_", "max_disturbance_error_"))]
    print(view.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    print("settling-time median, p5 and p95 cover the settled runs only (settled = k/N); share_ok is the settled share "
          f"for settling times and the share within --bound {args.bound:g} m for errors")
    drawn = [c for c in (perturb or {"mass": 0, "Ixx": 0, "Iyy": 0, "Izz": 0, "steady_wind": 0})]
    if not args.no_figures:
        rep.montecarlo_figures(table, out, drawn)
    print(f"wrote {out}/: montecarlo.sqlite (every run, as it finished), montecarlo.csv, summary.csv"
          + ("" if args.no_figures else ", mc_*.png"))
    return 0

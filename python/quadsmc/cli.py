"""The `quadsmc` command: the paper comparison and single runs from scenario files.

    quadsmc compare [--scenario FILE] [--out DIR] [--controllers gftsmc,ntsmc,smc,pid]
                    [--plant paper|rigid_body] [--actuators ideal|rotors] [--no-figures]
    quadsmc run FILE [--controller KIND] [--out DIR]
    quadsmc scenario --print-default
    quadsmc tune [--generations N] [--population N] [--write HEADER]
    quadsmc fmu export|path|variables [--out DIR] [--name NAME] [--fmi-version 2|3]
    quadsmc montecarlo [--n N] [--scenario FILE] [--perturb FILE] [--workers N] [--dask ADDRESS] [--out DIR]
    quadsmc bench [--source DIR] [-- run.py options]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence

from . import _core
from . import report as rep
from . import scenario_file as sf
from ._simulate import Result, simulate


def _progress(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _load_study(path: Optional[str]) -> sf.Study:
    return sf.Study.paper() if path is None else sf.load(path)


def _apply_overrides(study: sf.Study, plant: Optional[str], actuators: Optional[str]) -> sf.Study:
    sc = study.scenario
    if plant:
        sc = sc.replace(plant=plant)
    if actuators:
        sc = sc.replace(actuators=sc.actuators.replace(model=actuators))
    return sf.Study(sc, study.controllers, study.source)


def _run_all(study: sf.Study, kinds: Sequence[str], log_every: int) -> Dict[str, Result]:
    results: Dict[str, Result] = {}
    for i, kind in enumerate(kinds, 1):
        t0 = time.perf_counter()
        results[kind] = simulate(study.scenario, study.controllers[kind], log_every=log_every)
        r = results[kind]
        _progress(f"[{i}/{len(kinds)}] {kind:<7} {r.status}{' (' + r.status_detail + ')' if r.status != 'ok' else ''}"
                  f" in {time.perf_counter() - t0:.2f} s")
    return results


def _write_outputs(study: sf.Study, results: Dict[str, Result], out: Path, figures: bool, title: str) -> List[Path]:
    out.mkdir(parents=True, exist_ok=True)
    metrics = {k: dict(r.metrics, status=r.status, status_detail=r.status_detail, stop_time=r.stop_time)
               for k, r in results.items()}
    for k, r in results.items():
        rep.write_csv(out / f"timeseries_{k}.csv", r)
    sc = study.scenario
    t_on = sc.disturbance.t_on if sc.disturbance.enabled else None
    improvements = {
        key: {k: {c: rep.improvement(metrics["gftsmc"][key][c], metrics[k][key][c]) for c in chans}
              for k in metrics if k != "gftsmc"}
        for key, chans in (("settling_time", rep.SETTLING_CHANNELS), ("max_disturbance_error", rep.DISTURBANCE_CHANNELS))
    } if "gftsmc" in metrics else {}
    rep.write_json(out / "metrics.json", {"scenario": study.source, "plant": sc.plant, "actuators": sc.actuators.model,
                                          "metrics": metrics, "gftsmc_improvement_percent": improvements})
    scenario_text = sf.dumps(sf.Study(sc, {k: study.controllers[k] for k in results}, study.source))
    (out / "scenario.toml").write_text(scenario_text)
    paths: List[Path] = []
    if figures:
        t0 = time.perf_counter()
        paths = rep.figures(results, out, t_on, tol=sc.metrics.tol_position)
        _progress(f"figures written in {time.perf_counter() - t0:.2f} s")
    (out / "report.md").write_text(rep.report_markdown(metrics, paths, scenario_text, title))
    return paths


def cmd_compare(args: argparse.Namespace) -> int:
    study = _apply_overrides(_load_study(args.scenario), args.plant, args.actuators)
    kinds = [k.strip() for k in args.controllers.split(",")] if args.controllers else list(study.controllers)
    unknown = [k for k in kinds if k not in sf.CONTROLLER_KINDS]
    if unknown or not kinds:
        raise ValueError(f"--controllers takes a comma-separated list of {', '.join(sf.CONTROLLER_KINDS)} (got {args.controllers!r})")
    for k in kinds:
        if k not in study.controllers:
            study.controllers[k] = _core.default_controller(k)
    sc = study.scenario
    _progress(f"scenario {study.source}: plant {sc.plant}, actuators {sc.actuators.model}, reference {sc.reference.kind}, "
              f"{sc.duration:g} s at dt {sc.dt:g} s ({sc.steps} steps)")
    results = _run_all(study, kinds, args.log_every)
    metrics = {k: r.metrics for k, r in results.items()}
    print(rep.tables(metrics))
    out = Path(args.out)
    _write_outputs(study, results, out, not args.no_figures,
                   f"Scenario `{study.source}`, plant `{sc.plant}`, actuators `{sc.actuators.model}`.")
    print(f"\nwrote {out}/: report.md, metrics.json, timeseries_*.csv, scenario.toml"
          + ("" if args.no_figures else ", fig*.png"))
    return 0 if all(r.status == "ok" for r in results.values()) else 1


def cmd_run(args: argparse.Namespace) -> int:
    study = sf.load(args.file)
    kind = args.controller or next(iter(study.controllers))
    if kind not in sf.CONTROLLER_KINDS:
        raise ValueError(f"--controller must be one of {', '.join(sf.CONTROLLER_KINDS)} (got {kind!r})")
    if kind not in study.controllers:
        study.controllers[kind] = _core.default_controller(kind)
    results = _run_all(study, [kind], args.log_every)
    r = results[kind]
    m = r.metrics
    print(f"{kind}: status {r.status}{' (' + r.status_detail + ')' if r.status != 'ok' else ''}, stop time {r.stop_time:g} s")
    for key in ("settling_time", "max_disturbance_error", "rmse"):
        print(f"  {key:<22}" + "  ".join(f"{c} {rep._fmt(m[key][c])}" for c in rep.SETTLING_CHANNELS))
    out = Path(args.out)
    _write_outputs(study, results, out, not args.no_figures, f"Scenario `{study.source}`, controller `{kind}`.")
    print(f"wrote {out}/")
    return 0 if r.status == "ok" else 1


def cmd_scenario(args: argparse.Namespace) -> int:
    if args.print_default:
        sys.stdout.write(sf.default_text())
        return 0
    if args.check:
        study = sf.load(args.check)
        print(f"{args.check}: valid ({', '.join(study.controllers)}; plant {study.scenario.plant}, "
              f"{study.scenario.steps} steps)")
        return 0
    raise ValueError("quadsmc scenario needs --print-default or --check FILE")


def cmd_tune(args: argparse.Namespace) -> int:
    from . import tune as tn

    kinds = [k.strip() for k in args.controllers.split(",")]
    for k in kinds:
        if k not in tn.TUNED:
            raise ValueError(f"--controllers takes a comma-separated list of {', '.join(tn.TUNED)} (got {k!r})")
    results = {}
    for k in kinds:
        t0 = time.perf_counter()
        res = tn.tune(k, generations=args.generations, population=args.population, seed=args.seed, workers=args.workers,
                      progress=lambda kind, g, n, c: _progress(f"  {kind}: generation {g}/{n}, best cost {c:.5g}")
                      if g % 5 == 0 or g == n else None)
        results[k] = res
        _progress(f"{k}: cost {res.cost:.5g} after {res.evaluations} evaluations in {time.perf_counter() - t0:.1f} s")
        print(f"{k}: " + ", ".join(f"{v:.4g}" for v in tn.vector_from_gains(k, res.controller)))
    note = (f"cross-entropy search, seed {args.seed}, {args.generations} generations x {args.population} "
            f"candidates per controller, paper scenario with noise seeds {', '.join(map(str, tn.SEEDS))}")
    if args.write:
        header = Path(args.write)
        tn.write_defaults(header, results, note)
        print(f"wrote the tuned gains into {header}; rebuild (pip install .) to use them")
    return 0


def cmd_fmu(args: argparse.Namespace) -> int:
    from . import fmu

    if args.action == "export":
        for p in fmu.export(args.out):
            print(p)
        return 0
    if args.action == "path":
        print(fmu.path(args.name, args.fmi_version))
        return 0
    kinds = ("input", "output") if args.io_only else ("parameter", "input", "output")
    print(fmu.variables_markdown(args.name, kinds))
    return 0


def _load_perturb(path: str):
    from . import study
    from .scenario_file import ScenarioFileError, tomllib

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


def cmd_montecarlo(args: argparse.Namespace) -> int:
    from . import study

    base = _load_study(args.scenario)
    perturb = _load_perturb(args.perturb) if args.perturb else None
    kinds = [k.strip() for k in args.controllers.split(",")] if args.controllers else list(base.controllers)
    ctls = {k: base.controllers.get(k) or _core.default_controller(k) for k in kinds}
    executor, client = None, None
    if args.dask:
        executor, client = study.dask_executor(args.dask)
    try:
        t0 = time.perf_counter()
        table = study.montecarlo(base.scenario, ctls, n=args.n, perturb=perturb, seed=args.seed, workers=args.workers,
                                 executor=executor, progress=not args.no_progress)
        elapsed = time.perf_counter() - t0
    finally:
        if client is not None:
            client.close()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    table.to_csv(out / "montecarlo.csv", index=False)
    try:
        table.to_parquet(out / "montecarlo.parquet", index=False)
    except (ImportError, ValueError):
        pass  # Parquet needs pyarrow or fastparquet; the CSV has the same table
    summ = study.summary(table, bound=args.bound)
    summ.to_csv(out / "summary.csv", index=False)
    runs = len(table)
    print(f"{args.n} draws x {len(ctls)} controllers = {runs} runs in {elapsed:.1f} s ({runs / elapsed:.0f} runs/s)")
    view = summ[summ["metric"].str.startswith(("settling_time_", "max_disturbance_error_"))]
    print(view.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    drawn = [c for c in (perturb or {"mass": 0, "Ixx": 0, "Iyy": 0, "Izz": 0, "steady_wind": 0})]
    if not args.no_figures:
        rep.montecarlo_figures(table, out, drawn)
    print(f"wrote {out}/: montecarlo.csv, summary.csv" + ("" if args.no_figures else ", mc_*.png"))
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    import subprocess

    script = Path(args.source) / "benchmarks" / "run.py"
    if not script.is_file():
        raise ValueError(f"quadsmc bench runs benchmarks/run.py of a source checkout; none under {Path(args.source).resolve()} "
                         "(use --source DIR)")
    rest = args.rest[1:] if args.rest[:1] == ["--"] else args.rest
    return subprocess.call([sys.executable, str(script), *rest])


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="quadsmc", description="Quadrotor trajectory tracking with sliding-mode controllers: "
                                "the GFTSMC paper comparison, single runs and scenario files.")
    p.add_argument("--cmake-prefix", action="store_true", help="print a CMAKE_PREFIX_PATH for find_package(quadsmc) and exit")
    sub = p.add_subparsers(dest="command")

    c = sub.add_parser("compare", help="run the controllers on a scenario; print Tables 2-3, write figures and data",
                       description="Runs each controller on the scenario (default: the paper scenario), prints Table 2 "
                       "(settling time) and Table 3 (max error after the wind) with GFTSMC's improvement, and writes "
                       "figures (PNG), time series (CSV), metrics (JSON) and report.md into --out.")
    c.add_argument("--scenario", metavar="FILE", help="TOML scenario file (default: the built-in paper scenario)")
    c.add_argument("--out", default="quadsmc-out", metavar="DIR", help="output folder (default: %(default)s)")
    c.add_argument("--controllers", metavar="LIST", help="comma-separated, e.g. gftsmc,smc (default: the file's, or all four)")
    c.add_argument("--plant", choices=["paper", "rigid_body"], help="override the scenario's plant model")
    c.add_argument("--actuators", choices=["ideal", "rotors"], help="override the scenario's actuator model")
    c.add_argument("--log-every", type=int, default=10, metavar="N",
                   help="keep every N-th step in figures and CSV; metrics always use every step (default: %(default)s)")
    c.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    c.set_defaults(func=cmd_compare)

    r = sub.add_parser("run", help="run one scenario file with one controller",
                       description="Runs one controller (default: the file's first) on a scenario file and writes the "
                       "same outputs as compare.")
    r.add_argument("file", metavar="FILE", help="TOML scenario file")
    r.add_argument("--controller", metavar="KIND", help="gftsmc, ntsmc, smc or pid")
    r.add_argument("--out", default="quadsmc-out", metavar="DIR", help="output folder (default: %(default)s)")
    r.add_argument("--log-every", type=int, default=10, metavar="N", help="keep every N-th step (default: %(default)s)")
    r.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    r.set_defaults(func=cmd_run)

    s = sub.add_parser("scenario", help="print the default scenario file, or check one",
                       description="--print-default prints the paper scenario with the four default controllers as a "
                       "TOML file to start from; --check FILE validates a file without running it.")
    s.add_argument("--print-default", action="store_true", help="print the default scenario file")
    s.add_argument("--check", metavar="FILE", help="validate FILE and report")
    s.set_defaults(func=cmd_scenario)

    t = sub.add_parser("tune", help="re-run the fair tuning procedure behind the default gains",
                       description="Tunes every controller with the same optimiser, budget, cost and limits "
                       "(see quadsmc.tune). --write FILE puts the result into defaults.hpp.")
    t.add_argument("--controllers", default="gftsmc,ntsmc,smc,pid", metavar="LIST")
    t.add_argument("--generations", type=int, default=100)
    t.add_argument("--population", type=int, default=16)
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--workers", type=int, default=2)
    t.add_argument("--write", metavar="HEADER", help="the defaults.hpp to update, e.g. cpp/include/quadsmc/defaults.hpp")
    t.set_defaults(func=cmd_tune)

    f = sub.add_parser("fmu", help="the co-simulation FMUs shipped with this package",
                       description="export copies every shipped FMU into --out; path prints one FMU's file; "
                       "variables prints its variable table as Markdown.")
    f.add_argument("action", choices=["export", "path", "variables"])
    f.add_argument("--out", default="quadsmc-fmus", metavar="DIR", help="folder for export (default: %(default)s)")
    f.add_argument("--name", default="closed_loop", choices=["closed_loop", "controller", "plant"])
    f.add_argument("--fmi-version", type=int, default=2, choices=[2, 3])
    f.add_argument("--io-only", action="store_true", help="variables: inputs and outputs only")
    f.set_defaults(func=cmd_fmu)

    mc = sub.add_parser("montecarlo", help="seeded Monte Carlo over vehicle, wind and actuator parameters",
                        description="Draws --n parameter sets (default: mass and inertias +-20 %, steady wind +-50 %, "
                        "or a --perturb TOML file such as  mass = { uniform = 0.2 }  steady_wind = { normal = 0.3 }), runs "
                        "every controller on each, and writes the table, a per-controller summary and figures.")
    mc.add_argument("--n", type=int, default=200)
    mc.add_argument("--scenario", metavar="FILE")
    mc.add_argument("--perturb", metavar="FILE")
    mc.add_argument("--controllers", metavar="LIST")
    mc.add_argument("--workers", type=int, default=2)
    mc.add_argument("--seed", type=int, default=0)
    mc.add_argument("--dask", metavar="ADDRESS", help="a Dask scheduler address to spread the runs over")
    mc.add_argument("--bound", type=float, default=0.05, help="error bound for the summary's share column (m)")
    mc.add_argument("--out", default="quadsmc-montecarlo", metavar="DIR")
    mc.add_argument("--no-figures", action="store_true")
    mc.add_argument("--no-progress", action="store_true")
    mc.set_defaults(func=cmd_montecarlo)

    bn = sub.add_parser("bench", help="run the benchmark suite of a source checkout (benchmarks/run.py)",
                        description="Runs benchmarks/run.py of the source checkout in --source (default: here); "
                        "arguments after -- go to it, e.g. quadsmc bench -- --repeat 3 --skip-rotorpy.")
    bn.add_argument("--source", default=".", metavar="DIR")
    bn.add_argument("rest", nargs=argparse.REMAINDER)
    bn.set_defaults(func=cmd_bench)
    return p


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.cmake_prefix:
        from ._paths import cmake_prefix

        print(cmake_prefix())
        return 0
    if not args.command:
        parser.print_help()
        return 2
    if getattr(args, "log_every", 1) < 1:
        parser.error("--log-every must be >= 1")
    try:
        return args.func(args)
    except (ValueError, FileNotFoundError) as e:  # includes ScenarioFileError: one clear line, no traceback
        print(f"quadsmc: error: {e}", file=sys.stderr)
        return 2

"""The `quadsmc` command: the paper comparison and single runs from scenario files.

    quadsmc compare [--scenario FILE] [--out DIR] [--controllers gftsmc,ntsmc,smc,pid]
                    [--plant paper|rigid_body] [--actuators ideal|rotors] [--no-figures]
    quadsmc run FILE [--controller KIND] [--out DIR]
    quadsmc scenario --print-default
    quadsmc tune [--controllers LIST] [--budget-per-parameter N] [--tuner-seeds LIST] [--storage URL] [--write HEADER]
    quadsmc pareto [--controllers LIST] [--generations N] [--population N] [--out DIR]
    quadsmc fmu export|path|variables [--out DIR] [--name NAME] [--fmi-version 2|3]
    quadsmc montecarlo [--n N] [--scenario FILE] [--perturb FILE] [--workers N] [--dask ADDRESS] [--out DIR]
    quadsmc bench [--source DIR] [-- run.py options]
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
import threading
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

from . import _core
from . import report as rep
from . import scenario_file as sf
from ._simulate import Result, simulate


def _progress(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _live_progress():
    """A progress callback for studies: a line per finished run; the per-generation lines (those
    starting with two spaces) overwrite each other on a terminal and are dropped elsewhere."""
    tty = sys.stderr.isatty()

    def show(msg: str) -> None:
        if not msg.startswith("  "):
            print(("\r\033[K" if tty else "") + msg, file=sys.stderr, flush=True)
        elif tty:
            print("\r\033[K" + msg.strip(), end="", file=sys.stderr, flush=True)
    return show


def _load_study(path: Optional[str], preset: Optional[str] = None) -> sf.Study:
    """The scenario file's study, or the paper's; `preset` (--preset) replaces the tuned set the
    controllers start from (a file's [controllers] preset, else robust)."""
    return sf.Study.paper(preset or "robust") if path is None else sf.load(path, preset)


def _apply_overrides(study: sf.Study, plant: Optional[str], actuators: Optional[str]) -> sf.Study:
    sc = study.scenario
    if plant:
        sc = sc.replace(plant=plant)
    if actuators:
        sc = sc.replace(actuators=sc.actuators.replace(model=actuators))
    return sf.Study(sc, study.controllers, study.source, study.uncertainty, study.formation, study.preset)


def _run_all(study: sf.Study, kinds: Sequence[str], log_every: int) -> Dict[str, Result]:
    results: Dict[str, Result] = {}
    for i, kind in enumerate(kinds, 1):
        t0 = time.perf_counter()
        results[kind] = simulate(study.scenario, study.controllers[kind], log_every=log_every)
        r = results[kind]
        _progress(f"[{i}/{len(kinds)}] {kind:<7} {r.status}{' (' + r.status_detail + ')' if r.status != 'ok' else ''}"
                  f" in {time.perf_counter() - t0:.2f} s")
    return results


def _thrust_limit(sc) -> float:  # the U1 limit every controller is tuned under (docs/theory.md §10.2)
    return 2.0 * sc.vehicle.mass * sc.vehicle.gravity


def _output_folder(path: str, command: str) -> Path:
    """The output folder, checked and made before any work: a file in its place, or a folder that
    cannot be created, is one clear error naming --out. A folder holds one command's results: its
    manifest (quadsmc-output.txt) says which; results of another command are refused rather than
    mixed with the new ones."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: a file is there; the output must be a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ValueError(f"--out {out}: cannot create the output folder ({e.strerror})") from None
    manifest = out / "quadsmc-output.txt"
    if manifest.exists():
        previous = manifest.read_text().split("\n", 1)[0].strip()
        if previous and previous != command:
            raise ValueError(f"--out {out} holds the results of `quadsmc {previous}`; give another folder "
                             f"(or remove that one) so the two are not mixed")
    manifest.write_text(f"{command}\nthis folder holds the results of `quadsmc {command}`\n")
    return out


def _sampling(args: argparse.Namespace) -> Tuple[int, int, int]:
    """(steps per logged sample, figure stride, CSV stride): the run logs at the finest of the
    two intervals and each output keeps every stride-th sample of it."""
    for name in ("log_every", "csv_every"):
        if getattr(args, name) < 1:
            raise ValueError(f"--{name.replace('_', '-')} must be an integer >= 1 (got {getattr(args, name)})")
    base = math.gcd(args.log_every, args.csv_every)
    return base, args.log_every // base, args.csv_every // base


def _write_outputs(study: sf.Study, results: Dict[str, Result], out: Path, figures: bool, title: str,
                   figure_stride: int = 1, csv_stride: int = 1) -> List[Path]:
    out.mkdir(parents=True, exist_ok=True)
    metrics = {k: dict(r.metrics, status=r.status, status_detail=r.status_detail, stop_time=r.stop_time)
               for k, r in results.items()}
    for k, r in results.items():
        rep.write_csv(out / f"timeseries_{k}.csv", r.every(csv_stride))
    results = {k: r.every(figure_stride) for k, r in results.items()}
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
        paths = rep.figures(results, out, t_on, tol=sc.metrics.tol_position, max_thrust=_thrust_limit(sc))
        _progress(f"figures written in {time.perf_counter() - t0:.2f} s")
    (out / "report.md").write_text(rep.report_markdown(metrics, paths, scenario_text, title,
                                                           (sc.metrics.variation_window_start, sc.metrics.variation_window_end)))
    return paths


def cmd_compare(args: argparse.Namespace) -> int:
    study = _apply_overrides(_load_study(args.scenario, args.preset), args.plant, args.actuators)
    out = _output_folder(args.out, "compare")
    kinds = _names(args.controllers, sf.CONTROLLER_KINDS, default=list(study.controllers))
    for k in kinds:
        if k not in study.controllers:
            study.controllers[k] = _core.default_controller(k, study.preset)
    sc = study.scenario
    _progress(f"scenario {study.source}: plant {sc.plant}, actuators {sc.actuators.model}, reference {sc.reference.kind}, "
              f"{sc.duration:g} s at dt {sc.dt:g} s ({sc.steps} steps)")
    print(f"controllers: the {study.preset} defaults ("
          + ("tuned for the vehicles and winds of the uncertainty set, docs/theory.md §14.4; --preset nominal gives the "
             "set tuned on this exact scenario, the paper's setting" if study.preset == "robust" else
             "tuned on the exact paper scenario, docs/theory.md §10: the paper's setting; the library's defaults are the "
             "robust set") + ")")
    base, fig_stride, csv_stride = _sampling(args)
    results = _run_all(study, kinds, base)
    metrics = {k: dict(r.metrics, status=r.status) for k, r in results.items()}
    print(rep.tables(metrics))
    print(rep.epsilon_share_text(study.controllers, results))
    _write_outputs(study, results, out, not args.no_figures,
                   f"Scenario `{study.source}`, plant `{sc.plant}`, actuators `{sc.actuators.model}`.", fig_stride, csv_stride)
    if args.animate:
        t0 = time.perf_counter()
        gif = rep.animate({k: r.every(max(1, 100 // base)) for k, r in results.items()}, out / "flight.gif",
                          progress=True)
        _progress(f"animation written in {time.perf_counter() - t0:.1f} s ({gif.stat().st_size / 1e6:.1f} MB)")
    print(f"\nwrote {out}/: report.md, metrics.json, timeseries_*.csv, scenario.toml"
          + ("" if args.no_figures else ", fig*.png") + (", flight.gif" if args.animate else ""))
    return 0 if all(r.status == "ok" for r in results.values()) else 1


def cmd_run(args: argparse.Namespace) -> int:
    study = sf.load(args.file)
    kind = _names(args.controller, sf.CONTROLLER_KINDS, "--controller", default=[next(iter(study.controllers))])[0]
    if kind not in study.controllers:
        study.controllers[kind] = _core.default_controller(kind)
    out = _output_folder(args.out, "run")
    base, fig_stride, csv_stride = _sampling(args)
    results = _run_all(study, [kind], base)
    r = results[kind]
    m = r.metrics
    print(f"{kind}: status {r.status}{' (' + r.status_detail + ')' if r.status != 'ok' else ''}, stop time {r.stop_time:g} s")
    for key in ("settling_time", "max_disturbance_error", "rmse"):
        print(f"  {key:<22}" + "  ".join(f"{c} {rep._fmt(m[key][c])}" for c in rep.SETTLING_CHANNELS))
    _write_outputs(study, results, out, not args.no_figures, f"Scenario `{study.source}`, controller `{kind}`.",
                   fig_stride, csv_stride)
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


def _names(text: Optional[str], allowed: Sequence[str], option: str = "--controllers",
           default: Optional[Sequence[str]] = None) -> List[str]:
    """The one parser of a comma-separated list of names (any case): ``default`` when the option
    is not given; an unknown name is named, with the known ones."""
    if text is None and default is not None:
        return list(default)
    names = [k.strip().lower() for k in (text or "").split(",") if k.strip()]
    for k in names:
        if k not in allowed:
            raise ValueError(f"{option}: unknown name {k!r} (known: {', '.join(allowed)})")
    if not names:
        raise ValueError(f"{option} needs at least one of {', '.join(allowed)}")
    return names


def _seeds(text: str, option: str) -> List[int]:
    try:
        seeds = [int(s) for s in text.split(",") if s.strip()]
    except ValueError:
        raise ValueError(f"{option} takes comma-separated integers >= 0 (got {text!r})") from None
    if not seeds or any(s < 0 for s in seeds):
        raise ValueError(f"{option} takes comma-separated integers >= 0 (got {text!r})")
    return seeds


def cmd_tune(args: argparse.Namespace) -> int:
    from . import tune as tn

    variants = _names(args.controllers, list(tn.VARIANTS))
    seeds = _seeds(args.tuner_seeds, "--tuner-seeds")
    tn.optuna_or_error("quadsmc tune")  # before anything is made
    out = _output_folder(args.out, "tune")
    storage = args.storage or str(out / "tune.db")
    args.kept = (f"every finished generation is stored in {storage}; run the same command again to resume "
                 "where it stopped")
    t0 = time.perf_counter()
    study_file = _load_study(args.scenario)
    base = study_file.scenario
    if args.robust:
        # docs/theory.md §14.4: the nominal scenario plus training draws, the limits as rotor
        # saturation, the worst tenth counted twice; the tuner seeds are compared on validation
        # draws of their own stream (the verdict's held-out draws stay unseen)
        from . import robust

        uset = study_file.uncertainty or robust.UncertaintySet()
        rb = robust.robust_scenario(base, limits=args.limits)
        scenarios = robust.training(uset, args.training_draws, 0, rb, design=args.training_design)
        held = [d.scenario for d in robust.draws(uset, args.validation_draws, 0, rb, robust.VALIDATION_STREAM)]
        kw = dict(risk="cvar", limits=args.limits, model=rb.vehicle)
    else:
        scenarios, held, kw = tn.tuning_scenarios(base), tn.tuning_scenarios(base, tn.HELD_OUT_SEEDS), {}
    _progress(f"tuning {', '.join(variants)} from tuner seed(s) {', '.join(map(str, seeds))}, "
              f"{args.budget_per_parameter} evaluations per tuned parameter; the study is stored in {storage} as it "
              "goes (Ctrl-C keeps it, the same command resumes)")
    reports = tn.fair_study(variants, seeds, args.budget_per_parameter, args.workers, storage,
                            scenarios=scenarios, held_out=held, progress=_live_progress(),
                            select=args.select, restarts=args.restarts, **kw)
    seconds = time.perf_counter() - t0
    print(tn.report_table(reports))
    print(f"study: {seconds:.0f} s on {args.workers} worker(s); stored in {storage}")
    settings = {"select": args.select, "restarts": args.restarts, "tuner_seeds": seeds}
    if args.robust:
        settings.update(robust=True, training_draws=args.training_draws, training_design=args.training_design,
                        validation_draws=args.validation_draws, limits=args.limits)
    tn.write_report(out / "tune.json", reports, seconds, args.budget_per_parameter, settings)
    print(f"wrote {out / 'tune.json'}")
    if args.write:
        header = Path(args.write)
        chosen = {v: (reports[v].best.controller, reports[v].best.held_out_cost) for v in variants if v in tn.KINDS}
        note = (f"Optuna CMA-ES, {args.budget_per_parameter} evaluations per tuned parameter, tuner seeds "
                f"{', '.join(map(str, seeds))}, paper scenario with noise seeds {', '.join(map(str, tn.SEEDS))}; "
                f"best of the seeds on held-out noise seeds {', '.join(map(str, tn.HELD_OUT_SEEDS))}") if not args.robust else (
                f"robust: Optuna CMA-ES, {args.budget_per_parameter} evaluations per tuned parameter, tuner seeds "
                f"{', '.join(map(str, seeds))}, mean + CVaR10 over the nominal scenario and {args.training_draws} "
                f"training draws ({args.training_design}), limits as "
                f"{'rotor saturation' if args.limits == 'saturation' else 'a peak-input penalty'}; "
                f"{'the checkpoint along each run and ' if args.select == 'validation' else ''}the best of the seeds "
                f"on {args.validation_draws} validation draws")
        tn.write_defaults(header, chosen, note, "robust" if args.robust else "nominal")
        print(f"wrote the tuned parameters of {', '.join(chosen)} into {header}; rebuild (pip install .) to use them")
    return 0


def cmd_pareto(args: argparse.Namespace) -> int:
    from . import pareto as pa
    from . import tune as tn

    default = "gftsmc,ntsmc,smc,pid,stsmc" if args.robust else "gftsmc,ntsmc,smc,pid,gftsmc_eps_fixed,gftsmc_saturated"
    variants = _names(args.controllers or default, list(tn.VARIANTS))
    tn.optuna_or_error("quadsmc pareto")
    out = _output_folder(args.out, "pareto")
    storage = args.storage or str(out / "pareto.db")
    args.kept = (f"every finished generation is stored in {storage}; run the same command again to resume "
                 "where it stopped")
    results = {}
    t0 = time.perf_counter()
    if args.robust:
        return _robust_fronts(args, variants, out, storage, t0)
    for v in variants:
        results[v] = pa.pareto(v, args.generations, args.population, args.seed, args.workers, storage=storage,
                               scenarios=tn.tuning_scenarios(_load_study(args.scenario).scenario))
        fr = results[v].front(0, 2)
        _progress(f"{v}: {len(results[v].points)} evaluations in {results[v].seconds:.0f} s, "
                  f"{sum(p.feasible for p in results[v].points)} feasible, {len(fr)} on the settling/effort front")
    pa.write_csv(out / "pareto.csv", results)
    paths = [] if args.no_figures else pa.figures(results, out)
    print(f"study: {time.perf_counter() - t0:.0f} s; wrote {out / 'pareto.csv'}" +
          "".join(f"\n  {p}" for p in paths))
    return 0


def _robust_fronts(args: argparse.Namespace, variants: List[str], out: Path, storage: str, t0: float) -> int:
    """quadsmc pareto --robust: the robust fronts of docs/theory.md §14.5."""
    import json

    from . import pareto as pa
    from . import robust

    weights = _floats(args.weights, "--weights")
    cold = _floats(args.cold_weights, "--cold-weights") if args.cold_weights else []
    for name, val, lo in (("--training-draws", args.training_draws, 1), ("--held-out-draws", args.held_out_draws, 1),
                          ("--budget-per-parameter", args.budget_per_parameter, 1)):
        if val < lo:
            raise ValueError(f"{name} must be >= {lo} (got {val})")
    study_file = _load_study(args.scenario)
    uset = study_file.uncertainty or robust.UncertaintySet()
    base = robust.robust_scenario(study_file.scenario)
    scenarios = robust.training(uset, args.training_draws, 0, base, design="lhs")
    held = [d.scenario for d in robust.held_out(uset, args.held_out_draws, 0, base)]
    independent = {}
    if args.sweep_from_independent and not args.independent:
        raise ValueError("--sweep-from-independent needs --independent TUNE_JSON, the points the sweeps begin at")
    if args.independent:
        try:
            report = json.loads(Path(args.independent).read_text())
        except (OSError, ValueError) as e:
            raise ValueError(f"--independent {args.independent}: cannot read a tune.json ({e})") from None
        independent = {v: {f"tuner seed {r['seed']}": r["values"] for r in rec["runs"]}
                       for v, rec in report.get("variants", {}).items()}
    if not (0.0 < args.sigma0 <= 1.0):
        raise ValueError(f"--sigma0 must be in (0, 1] (got {args.sigma0})")
    fronts, summary = {}, {}
    for v in variants:
        f = pa.robust_front(v, scenarios, base.vehicle, weights, args.budget_per_parameter, args.seed, args.workers,
                            cold, args.generations, args.population, storage, progress=_progress, sigma0=args.sigma0,
                            independent=independent.get(v), sweep_from_independent=args.sweep_from_independent)
        pa.score_held_out(f, held, base.vehicle, args.workers)
        fronts[v] = f
        ref = f.reference()
        hv_sweep, hv_all = f.hypervolume(["sweep w="], ref), f.hypervolume(None, ref)
        hv_each = {"defaults": hv_sweep, **{k: f.hypervolume(["sweep w="] if sw is f.sweep else [f"sweep from {k} w="], ref)
                                            for k, sw in f.sweeps_from.items()}}  # a seed the defaults came from: their sweep
        hv_sweeps = f.hypervolume(["sweep w=", "sweep from"], ref)  # every sweep together, without NSGA-II
        checks = {f"cold w={w:g}": {"weight": w, "warm": f.sweep[w].values[0] + w * f.sweep[w].values[1],
                                    "other": c.values[0] + w * c.values[1]} for w, c in f.cold.items()}
        w0 = pa._sweep_order(weights)[0][0]  # the independent tunings' own weight, nearest the tuner's
        for label, c in f.independent.items():
            checks[label] = {"weight": w0, "warm": f.sweep[w0].values[0] + w0 * f.sweep[w0].values[1],
                             "other": c.values[0] + w0 * c.values[1],
                             "on_front": any(p is c for p in f.front())}
        summary[v] = {"evaluations": f.evaluations, "seconds": f.seconds, "front_points": len(f.front()),
                      "hypervolume_sweep": hv_sweep, "hypervolume_all": hv_all, "cold_vs_warm": checks,
                      "hypervolume_per_sweep_start": hv_each, "hypervolume_all_sweeps": hv_sweeps,
                      "front_sources": {src: sum(p.source.startswith(src + (" w=" if src == "sweep" else ""))
                                                 for p in f.front())
                                        for src in ("sweep", "sweep from", "cold", "nsga2", "independent")}}
        _progress(f"{v}: {f.evaluations} evaluations in {f.seconds:.0f} s, {len(f.front())} points on the front "
                  f"(from " + ", ".join(f"{src} {n}" for src, n in summary[v]["front_sources"].items()) +
                  f"); hypervolume of the sweep alone {hv_sweep:.4g}, of everything {hv_all:.4g}" +
                  "".join(f"; of the sweep from {k} {h:.4g}" for k, h in hv_each.items() if k != "defaults") +
                  (f"; of all sweeps together {hv_sweeps:.4g}" if f.sweeps_from else "") +
                  "".join(f"; {k}: T + {c['weight']:g} E {c['other']:.4g} against the sweep's {c['warm']:.4g}"
                          for k, c in checks.items()))
    import pandas as pd

    pd.DataFrame(pa.robust_front_rows(fronts)).to_csv(out / "robust_fronts.csv", index=False)
    (out / "robust_fronts.json").write_text(json.dumps({"weights": weights, "training_draws": args.training_draws,
                                                        "held_out_draws": args.held_out_draws,
                                                        "budget_per_parameter": args.budget_per_parameter,
                                                        "variants": summary}, indent=2))
    written = ["robust_fronts.csv", "robust_fronts.json"]
    if not args.no_figures:
        written.append(pa.robust_front_figure(fronts, out / "robust_fronts.png").name)
    print(f"study: {time.perf_counter() - t0:.0f} s; wrote {out}/: {', '.join(written)}")
    return 0


def _floats(text: str, option: str) -> List[float]:
    try:
        vals = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"{option} takes comma-separated numbers > 0 (got {text!r})") from None
    if not vals or any(not (math.isfinite(v) and v > 0) for v in vals):
        raise ValueError(f"{option} takes comma-separated numbers > 0 (got {text!r})")
    return vals


def cmd_fmu(args: argparse.Namespace) -> int:
    from . import fmu

    if args.action == "export":
        _output_folder(args.out, "fmu export")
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


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised where Ctrl-C would be, so a study stops the same clean way."""


def _terminate(signum, frame):  # noqa: ARG001 - a signal handler's signature
    raise _Terminated()


def cmd_montecarlo(args: argparse.Namespace) -> int:
    from . import study

    base = _load_study(args.scenario)
    perturb = _load_perturb(args.perturb) if args.perturb else None
    kinds = _names(args.controllers, sf.CONTROLLER_KINDS, default=list(base.controllers))
    ctls = {k: base.controllers.get(k) or _core.default_controller(k) for k in kinds}
    out = _output_folder(args.out, "montecarlo")
    results = out / "montecarlo.sqlite"
    executor, client = None, None
    if args.dask:
        executor, client = study.dask_executor(args.dask)
    previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        t0 = time.perf_counter()
        table = study.montecarlo(base.scenario, ctls, n=args.n, perturb=perturb, seed=args.seed, workers=args.workers,
                                 executor=executor, progress=not args.no_progress, out=results, resume=args.resume,
                                 engine=args.engine)
        elapsed = time.perf_counter() - t0
    except KeyboardInterrupt as stop:
        from .store import read_results

        kept = len(read_results(results)) if results.exists() else 0
        why = "SIGTERM" if isinstance(stop, _Terminated) else "interrupted"
        print(f"quadsmc: {why}: {kept} of {args.n * len(ctls)} runs are stored in {results}; "
              f"run the same command with --resume to finish the study", file=sys.stderr)
        return 143 if isinstance(stop, _Terminated) else 130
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


def cmd_robust(args: argparse.Namespace) -> int:
    import json

    from . import robust

    base = _load_study(args.scenario, args.preset)
    kinds = _names(args.controllers, sf.CONTROLLER_KINDS, default=list(base.controllers))
    for name, val, lo in (("--draws", args.draws, 2), ("--workers", args.workers, 1), ("--resamples", args.resamples, 100)):
        if val < lo:
            raise ValueError(f"{name} must be >= {lo} (got {val})")
    out = _output_folder(args.out, "robust")
    args.kept = ("nothing is kept: the verdict needs every draw; run the command again (a smaller --draws "
                 "gives a shorter run with wider intervals)")
    uncertainty = base.uncertainty or robust.UncertaintySet()
    scenario = robust.robust_scenario(base.scenario, omega_max=args.omega_max, limits=args.limits)
    chosen = {k: base.controllers.get(k) or _core.default_controller(k, base.preset) for k in kinds}
    print(f"controllers: the {base.preset} defaults")
    if args.tuned:  # the best tuner seed of each kind in a tune.json, beside the defaults
        from . import tune as tn

        try:
            report = json.loads(Path(args.tuned).read_text())
        except (OSError, ValueError) as e:
            raise ValueError(f"--tuned {args.tuned}: cannot read a tune.json ({e})") from None
        for k, v in report.get("variants", {}).items():
            if k in kinds or (k in tn.VARIANTS and tn.VARIANTS[k].kind in kinds and k not in tn.KINDS):
                best = next(r for r in v["runs"] if r["seed"] == v["best_seed"])
                chosen[f"{k}_tuned"] = tn.controller_from(k, best["values"])
    ctls = robust.nominal_models(chosen, scenario)
    t0 = time.perf_counter()
    draws = robust.held_out(uncertainty, args.draws, args.seed, scenario)
    results, costs = robust.judge(ctls, [d.scenario for d in draws], args.workers, args.engine, args.limits)
    elapsed = time.perf_counter() - t0
    v = robust.verdict(results, resamples=args.resamples, seed=args.seed)
    text = robust.verdict_text(v) + "\n\nrobust cost J = mean + CVaR10 of the tuning cost over these draws " + (
        "(docs/theory.md §14.4" + (", with the peak-input penalty" if args.limits == "penalty" else "") + "): "
        + ", ".join(f"{k} {c:.3f}" for k, c in costs.items()))
    print(text)
    runs = args.draws * len(ctls)
    print(f"\n{args.draws} draws x {len(ctls)} controllers = {runs} runs in {elapsed:.1f} s ({runs / elapsed:.0f} runs/s); "
          f"uncertainty {'from ' + base.source if base.uncertainty else 'the default set (docs/theory.md §14.1)'}; "
          + (f"input limits as rotor saturation (omega_max {args.omega_max:g} rad/s)" if args.limits == "saturation" else
             f"no rotor speed limit (omega_max {robust.UNSATURATED_OMEGA_MAX:g} rad/s; limits as a penalty)")
          + "; controllers keep the nominal model")
    (out / "verdict.txt").write_text(text + "\n")
    payload = dict(v.to_dict(), uncertainty=uncertainty.to_dict(), seed=args.seed, limits=args.limits, robust_cost=costs,
                   omega_max=scenario.actuators.omega_max)
    rep.write_json(out / "verdict.json", payload)
    import pandas as pd

    rows = [dict(d.values, draw=d.index, controller=k, **{m: results[k][d.index, j] for j, m in enumerate(robust.METRICS)})
            for k in ctls for d in draws]
    pd.DataFrame(rows).to_csv(out / "robust_draws.csv", index=False)
    written = ["verdict.txt", "verdict.json", "robust_draws.csv"]
    if not args.no_curves:
        curves = robust.curves(ctls, scenario, workers=args.workers, engine=args.engine)
        curves.to_csv(out / "robust_curves.csv", index=False)
        written.append("robust_curves.csv")
        if not args.no_figures:
            written.append(rep.robustness_figure(curves, out / "robustness_curves.png").name)
    print(f"wrote {out}/: {', '.join(written)}")
    return 0


def cmd_formation(args: argparse.Namespace) -> int:
    from . import swarm

    study = _load_study(args.scenario)
    kinds = _names(args.controllers, sf.CONTROLLER_KINDS, default=list(study.controllers) if args.scenario else ["gftsmc"])
    opts = swarm.file_arguments(study.formation or {}, args.n)
    out = _output_folder(args.out, "formation")
    results, rows = {}, []
    for kind in kinds:
        ctl = study.controllers.get(kind) or _core.default_controller(kind)
        t0 = time.perf_counter()
        r = swarm.formation(scenario=study.scenario, controllers=ctl, log_every=args.log_every, **opts)
        r.controllers = [kind] * len(r.status)
        results[kind] = r
        rows.append((kind, r.summary(), time.perf_counter() - t0))
        _progress(f"{kind}: {r.message()}")
    n = len(next(iter(results.values())).status)
    print(f"formation of {n} on {study.source}: RMS and max distance from the slot from metrics_from on (mean over "
          f"vehicles / worst), t_form (every vehicle within tolerance from then on), the closest pair, separations below d_min")
    print(f"{'controller':<12}{'RMS mm':>9}{'max mm':>9}{'t_form s':>9}{'closest m':>10}{'pair':>9}{'at s':>7}"
          f"{'viol':>6}{'relaxed':>9}{'TV U2+U3':>10}{'run s':>7}")
    for kind, sm, sec in rows:
        print(f"{kind:<12}{1e3 * sm['rms_error_mean']:>9.2f}{1e3 * sm['max_error']:>9.2f}{sm['formation_time']:>9.2f}"
              f"{sm['min_distance']:>10.3f}{str(sm['min_pair'][0]) + '-' + str(sm['min_pair'][1]):>9}{sm['min_time']:>7.2f}"
              f"{sm['violations']:>6d}{sm['infeasible_samples']:>9d}{sm['tv_u2_u3_mean']:>10.2f}{sec:>7.1f}")
    payload = {k: dict(r.summary(), status=r.status, rms_error=r.rms_error.tolist(), max_error=r.max_error.tolist(),
                       time_in_formation=r.time_in_formation.tolist(), first_infeasible_time=r.first_infeasible_time,
                       first_infeasible_vehicle=r.first_infeasible_vehicle, message=r.message()) for k, r in results.items()}
    rep.write_json(out / "formation.json", payload)
    written = ["formation.json"]
    if not args.no_figures and args.log_every > 0:
        written.append(rep.formation_figure(results, out / "formation.png", t_on=study.scenario.disturbance.t_on if study.scenario.disturbance.enabled else None).name)
        if args.animate:
            written.append(rep.formation_animation(results[kinds[0]], out / "formation.gif").name)
    print(f"wrote {out}/: {', '.join(written)}")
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
    p.add_argument("--version", action="version", version=f"quadsmc {_core.__version__}")
    p.add_argument("--cmake-prefix", action="store_true", help="print a CMAKE_PREFIX_PATH for find_package(quadsmc) and exit")
    sub = p.add_subparsers(dest="command")

    c = sub.add_parser("compare", help="run the controllers on a scenario; print Tables 2-3, write figures and data",
                       description="Runs each controller on the scenario (default: the paper scenario), prints Table 2 "
                       "(settling time) and Table 3 (max error after the wind) with GFTSMC's improvement, and writes "
                       "figures (PNG), time series (CSV), metrics (JSON) and report.md into --out.")
    c.add_argument("--scenario", metavar="FILE", help="TOML scenario file (default: the built-in paper scenario)")
    c.add_argument("--out", default="quadsmc-out", metavar="DIR", help="output folder (default: %(default)s)")
    c.add_argument("--controllers", metavar="LIST", help=f"comma-separated, any of {', '.join(sf.CONTROLLER_KINDS)}, in any case (default: the scenario file's, "
                   f"or the paper's {','.join(sf.PAPER_KINDS)})")
    c.add_argument("--plant", choices=["paper", "rigid_body"], help="override the scenario's plant model")
    c.add_argument("--actuators", choices=["ideal", "rotors"], help="override the scenario's actuator model")
    c.add_argument("--log-every", type=int, default=10, metavar="N",
                   help="keep every N-th step in the figures; metrics always use every step (default: %(default)s)")
    c.add_argument("--csv-every", type=int, default=100, metavar="N",
                   help="keep every N-th step in timeseries_*.csv (default: %(default)s, 100 Hz at dt = 1e-4 s; "
                   "1 writes every step)")
    c.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    c.add_argument("--animate", action="store_true", help="also write flight.gif, the vehicles flying the run")
    c.add_argument("--preset", choices=("robust", "nominal"), help="the tuned set of defaults the controllers start from: "
                   "robust (the library's default, tuned for the uncertainty set) or nominal (tuned on the exact paper "
                   "scenario, the paper's setting); default: the file's [controllers] preset, else robust")
    c.set_defaults(func=cmd_compare)

    r = sub.add_parser("run", help="run one scenario file with one controller",
                       description="Runs one controller (default: the file's first) on a scenario file and writes the "
                       "same outputs as compare.")
    r.add_argument("file", metavar="FILE", help="TOML scenario file")
    r.add_argument("--controller", metavar="KIND", help=f"one of {', '.join(sf.CONTROLLER_KINDS)} (default: the file's first)")
    r.add_argument("--out", default="quadsmc-run", metavar="DIR", help="output folder (default: %(default)s)")
    r.add_argument("--log-every", type=int, default=10, metavar="N",
                   help="keep every N-th step in the figures (default: %(default)s)")
    r.add_argument("--csv-every", type=int, default=100, metavar="N",
                   help="keep every N-th step in the CSV (default: %(default)s; 1 writes every step)")
    r.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    r.set_defaults(func=cmd_run)

    s = sub.add_parser("scenario", help="print the default scenario file, or check one",
                       description="--print-default prints the paper scenario with the four default controllers as a "
                       "TOML file to start from; --check FILE validates a file without running it.")
    s.add_argument("--print-default", action="store_true", help="print the default scenario file")
    s.add_argument("--check", metavar="FILE", help="validate FILE and report")
    s.set_defaults(func=cmd_scenario)

    t = sub.add_parser("tune", help="re-run the fair tuning procedure behind the default parameters",
                       description="Tunes every controller with the same optimiser (Optuna CMA-ES), budget per tuned "
                       "parameter, cost and limits, from several tuner seeds, and scores each result on held-out "
                       "noise seeds (see quadsmc.tune). The study is stored in SQLite (or the --storage URL) and "
                       "resumes when run again. --write FILE puts the chosen parameters into defaults.hpp.")
    from .tune import VARIANTS

    t.add_argument("--controllers", default="gftsmc,ntsmc,smc,pid,stsmc", metavar="LIST",
                   help=f"variants to tune, any of {', '.join(VARIANTS)} (default: %(default)s)")
    t.add_argument("--scenario", metavar="FILE", help="tune on this scenario file's scenario (default: the paper's); "
                   "the noise seeds are the tuner's own")
    t.add_argument("--budget-per-parameter", type=int, default=60, metavar="N",
                   help="evaluations per tuned parameter, the same for every controller (default: %(default)s)")
    t.add_argument("--tuner-seeds", default="0,1,2", metavar="LIST", help="seeds of the optimiser (default: %(default)s)")
    t.add_argument("--workers", type=int, default=2, help="worker threads per batch (default: %(default)s)")
    t.add_argument("--out", default="quadsmc-tune", metavar="DIR", help="folder for tune.json and tune.db (default: %(default)s)")
    t.add_argument("--storage", metavar="URL", help="Optuna storage: a file (SQLite), sqlite:///FILE or "
                   "postgresql://user:pass@host/db (default: DIR/tune.db)")
    t.add_argument("--robust", action="store_true",
                   help="tune for the uncertainty set (docs/theory.md §14.4): mean + CVaR10 of the cost over the nominal "
                        "scenario and --training-draws draws, limits as rotor saturation, controllers on the nominal model")
    t.add_argument("--training-draws", type=int, default=24, metavar="N", help="with --robust (default: %(default)s)")
    t.add_argument("--training-design", choices=("lhs", "random"), default="lhs",
                   help="with --robust: the training draws as a Latin hypercube (every range cut into N strata, one "
                        "draw in each) or independent (default: %(default)s)")
    t.add_argument("--limits", choices=("saturation", "penalty"), default="saturation",
                   help="with --robust: how the input limits enter (docs/theory.md §14.2): the rotors' speed limit "
                        "in the loop, or the peak-input penalty with the speed limit lifted (default: %(default)s)")
    t.add_argument("--validation-draws", type=int, default=64, metavar="N",
                   help="with --robust: draws that choose among the tuner seeds (default: %(default)s)")
    t.add_argument("--select", choices=("final", "validation"), default="final",
                   help="each run's result: its best candidate at the end of the budget, or the best-so-far candidate "
                        "at the checkpoint along the run that the held-out (with --robust: validation) draws score "
                        "best, i.e. early stopping (docs/theory.md §14.4; default: %(default)s)")
    t.add_argument("--restarts", choices=("ipop",),
                   help="restart CMA-ES when a run stalls, with twice the population, at a random point of the box, "
                        "within the same budget (docs/theory.md §10.2; default: no restarts)")
    t.add_argument("--write", metavar="HEADER", help="the defaults.hpp to update, e.g. cpp/include/quadsmc/defaults.hpp")
    t.set_defaults(func=cmd_tune)

    pr = sub.add_parser("pareto", help="Pareto fronts of tracking against control effort for every controller",
                        description="Tunes each controller for three objectives (settling time, error under wind, "
                        "total variation of U2 and U3) with Optuna's NSGA-II under the same input limits, and "
                        "draws the fronts of all controllers on shared axes with the default gains marked.")
    pr.add_argument("--controllers", metavar="LIST", help="variants (default: gftsmc,ntsmc,smc,pid,gftsmc_eps_fixed,"
                    "gftsmc_saturated; with --robust gftsmc,ntsmc,smc,pid,stsmc)")
    pr.add_argument("--scenario", metavar="FILE", help="scenario file (default: the paper scenario)")
    pr.add_argument("--generations", type=int, default=40, help="NSGA-II generations (default: %(default)s)")
    pr.add_argument("--population", type=int, default=24, help="NSGA-II population (default: %(default)s)")
    pr.add_argument("--seed", type=int, default=0, help="sampler seed (default: %(default)s)")
    pr.add_argument("--workers", type=int, default=2, help="worker threads per batch (default: %(default)s)")
    pr.add_argument("--out", default="quadsmc-pareto", metavar="DIR", help="output folder (default: %(default)s)")
    pr.add_argument("--storage", metavar="URL", help="Optuna storage (default: DIR/pareto.db)")
    pr.add_argument("--no-figures", action="store_true", help="write the CSV only")
    pr.add_argument("--robust", action="store_true",
                    help="the robust fronts (docs/theory.md §14.5): robust tracking cost T (mean + CVaR10 of Σ ITAE "
                         "over the nominal scenario and --training-draws draws, rotors saturating) against mean "
                         "TV(U2)+TV(U3); a CMA-ES run on T + w E per effort weight, each warm-started at its "
                         "neighbour's optimum, cold starts at --cold-weights as a check, then --generations of "
                         "NSGA-II; the front scored on --held-out-draws draws")
    from .pareto import WEIGHTS

    pr.add_argument("--weights", default=",".join(f"{w:g}" for w in WEIGHTS),
                    metavar="LIST", help="with --robust: effort weights w, 1/N (default: %(default)s)")
    pr.add_argument("--cold-weights", default="0.01", metavar="LIST",
                    help="with --robust: weights also run from the box centre with another seed; '' for none "
                         "(default: %(default)s)")
    pr.add_argument("--sigma0", type=float, default=0.03,
                    help="with --robust: the warm starts' CMA-ES step, in the box scaled to [0, 1] (default: %(default)s)")
    pr.add_argument("--independent", metavar="TUNE_JSON",
                    help="with --robust: also place every tuner seed of this tune.json (each a complete search from "
                         "the box centre) among the points, as a check that the front is not local")
    pr.add_argument("--sweep-from-independent", action="store_true",
                    help="with --robust --independent: run the whole warm sweep again from each of those points; "
                         "sweeps from different starts that reach the same hypervolume show the front is not local")
    pr.add_argument("--budget-per-parameter", type=int, default=20, metavar="N",
                    help="with --robust: CMA-ES evaluations per tuned parameter and weight (default: %(default)s)")
    pr.add_argument("--training-draws", type=int, default=24, metavar="N", help="with --robust (default: %(default)s)")
    pr.add_argument("--held-out-draws", type=int, default=64, metavar="N", help="with --robust (default: %(default)s)")
    pr.set_defaults(func=cmd_pareto)

    f = sub.add_parser("fmu", help="the co-simulation FMUs shipped with this package",
                       description="export copies every shipped FMU into --out; path prints one FMU's file; "
                       "variables prints its variable table as Markdown.")
    f.add_argument("action", choices=["export", "path", "variables"])
    f.add_argument("--out", default="quadsmc-fmus", metavar="DIR", help="folder for export (default: %(default)s)")
    f.add_argument("--name", default="closed_loop", choices=["closed_loop", "controller", "plant"],
                   help="which FMU, for path and variables (default: %(default)s)")
    f.add_argument("--fmi-version", type=int, default=2, choices=[2, 3], help="FMI 2.0 or 3.0 (default: %(default)s)")
    f.add_argument("--io-only", action="store_true", help="variables: inputs and outputs only")
    f.set_defaults(func=cmd_fmu)

    mc = sub.add_parser("montecarlo", help="seeded Monte Carlo over vehicle, wind and actuator parameters",
                        description="Draws --n parameter sets (default: mass and inertias +-20 %, steady wind +-50 %, "
                        "or a --perturb TOML file such as  mass = { uniform = 0.2 }  steady_wind = { normal = 0.3 }), runs "
                        "every controller on each, and writes the table, a per-controller summary and figures.")
    mc.add_argument("--n", type=int, default=200, help="number of parameter draws; each runs every controller "
                    "(default: %(default)s)")
    mc.add_argument("--scenario", metavar="FILE", help="TOML scenario file to perturb (default: the paper scenario)")
    mc.add_argument("--perturb", metavar="FILE", help="TOML file of distributions per parameter "
                    "(default: mass and inertias +-20 %%, steady wind +-50 %%)")
    mc.add_argument("--controllers", metavar="LIST", help=f"comma-separated, any of {', '.join(sf.CONTROLLER_KINDS)}, in any case (default: the scenario file's, "
                   f"or the paper's {','.join(sf.PAPER_KINDS)})")
    mc.add_argument("--workers", type=int, default=2, help="worker threads on this machine (default: %(default)s)")
    mc.add_argument("--seed", type=int, default=0, help="seed of the draws and of each run's noise (default: %(default)s)")
    mc.add_argument("--engine", default="auto", choices=["auto", "scalar", "baseline", "avx2", "avx512"],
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
    mc.set_defaults(func=cmd_montecarlo)

    rb = sub.add_parser("robust", help="the verdict under uncertainty: every controller on held-out draws of the plant and wind",
                        description="Draws --draws plants and winds from the uncertainty set (the scenario file's "
                        "[uncertainty], else the default of docs/theory.md §14.1), runs every controller on each (paired; "
                        "the controllers keep the nominal model, the input limits act as rotor saturation), and prints "
                        "medians and 90th percentiles with 95 %% bootstrap intervals, pairwise win shares and the "
                        "winner of each metric (or a tie); then the robustness curves against mass error and wind.")
    rb.add_argument("--draws", type=int, default=256, help="held-out draws (default: %(default)s)")
    rb.add_argument("--scenario", metavar="FILE", help="TOML scenario file (default: the paper scenario)")
    rb.add_argument("--controllers", metavar="LIST", help=f"comma-separated, any of {', '.join(sf.CONTROLLER_KINDS)}, in any case (default: the scenario file's, "
                   f"or the paper's {','.join(sf.PAPER_KINDS)})")
    rb.add_argument("--seed", type=int, default=0, help="seed of the draws and of the bootstrap (default: %(default)s)")
    rb.add_argument("--workers", type=int, default=2, help="worker threads (default: %(default)s)")
    rb.add_argument("--omega-max", type=float, default=500.0, help="rotor speed limit, rad/s (default: %(default)s)")
    rb.add_argument("--limits", choices=("saturation", "penalty"), default="saturation",
                    help="saturation: the rotors' speed limit --omega-max acts in the loop; penalty: judge the world "
                         "of the rejected alternative, the speed limit lifted (docs/theory.md §14.2) (default: %(default)s)")
    rb.add_argument("--resamples", type=int, default=2000, help="bootstrap resamples (default: %(default)s)")
    rb.add_argument("--engine", default="auto", choices=["auto", "scalar", "baseline", "avx2", "avx512"],
                    help="study engine (default: %(default)s)")
    rb.add_argument("--out", default="quadsmc-robust", metavar="DIR", help="output folder (default: %(default)s)")
    rb.add_argument("--tuned", metavar="TUNE_JSON", help="also judge the best tuner seed of each kind in this "
                    "tune.json (e.g. of quadsmc tune --robust), as <kind>_tuned")
    rb.add_argument("--no-curves", action="store_true", help="skip the robustness curves")
    rb.add_argument("--preset", choices=("robust", "nominal"), help="the tuned set the controllers start from "
                    "(default: the file's [controllers] preset, else robust)")
    rb.add_argument("--no-figures", action="store_true", help="skip the figure")
    rb.set_defaults(func=cmd_robust)

    fm = sub.add_parser("formation", help="formation flight: N vehicles keep slots about the reference, with collision avoidance",
                        description="Flies a formation (docs/theory.md §15, docs/formation.md) with each controller kind in "
                        "turn: the scenario file's [formation] section gives the slots (shape, n, spacing or slots), the "
                        "strategy (consensus or leader_follower), the graph, d_min and the safety filter; its [controllers] "
                        "the laws. Prints the formation error, the closest pair and every separation below d_min.")
    fm.add_argument("scenario", nargs="?", help="scenario file (default: the paper scenario, a V of 5 at 0.5 m)")
    fm.add_argument("--controllers", metavar="LIST", help="kinds to fly, one formation each (default: the file's, "
                    "or gftsmc)")
    fm.add_argument("--n", type=int, help="vehicles (with a shape; default: the file's n, or 5)")
    fm.add_argument("--out", default="quadsmc-formation", metavar="DIR", help="output folder (default: %(default)s)")
    fm.add_argument("--log-every", type=int, default=100, metavar="N", help="log every N steps for the figures (default: %(default)s)")
    fm.add_argument("--no-figures", action="store_true", help="skip the figure")
    fm.add_argument("--animate", action="store_true", help="also write formation.gif (the first controller, top view)")
    fm.set_defaults(func=cmd_formation)

    bn = sub.add_parser("bench", help="run the benchmark suite of a source checkout (benchmarks/run.py)",
                        description="Runs benchmarks/run.py of the source checkout in --source (default: here); "
                        "arguments after -- go to it, e.g. quadsmc bench -- --repeat 3 --skip-rotorpy.")
    bn.add_argument("--source", default=".", metavar="DIR")
    bn.add_argument("rest", nargs=argparse.REMAINDER)
    bn.set_defaults(func=cmd_bench)
    p.subcommands = sub.choices  # for errors in the words of the command that was given
    return p


def _interrupted(args: argparse.Namespace, stop: KeyboardInterrupt) -> int:
    """One line on Ctrl-C (or SIGTERM): what the command keeps and how to go on; the shell's
    status for the signal (130, or 143 for SIGTERM)."""
    why = "SIGTERM" if isinstance(stop, _Terminated) else "interrupted"
    kept = getattr(args, "kept", None) or "nothing more is written; what was written before is kept"
    print(f"quadsmc {args.command}: {why}: {kept}", file=sys.stderr)
    return 143 if isinstance(stop, _Terminated) else 130


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:  # an unknown option of a command: that command's usage, not the top level's
        sub = parser.subcommands.get(getattr(args, "command", None) or "")
        (sub or parser).error(f"unrecognized arguments: {' '.join(extra)}")
    if args.cmake_prefix:
        from ._paths import cmake_prefix

        print(cmake_prefix())
        return 0
    if not args.command:
        parser.print_help()
        return 2
    if getattr(args, "log_every", 1) < 1:
        parser.error("--log-every must be >= 1")
    main_thread = threading.current_thread() is threading.main_thread()  # signal handlers live there only
    previous = signal.signal(signal.SIGTERM, _terminate) if main_thread else None  # stops as on Ctrl-C
    try:
        return args.func(args)
    except KeyboardInterrupt as stop:
        return _interrupted(args, stop)
    except BrokenPipeError:  # the output went to a pager or `head` that closed early: nothing to say
        sys.stderr.close()
        return 141
    except (ValueError, FileNotFoundError) as e:  # includes ScenarioFileError: one clear line, no traceback
        print(f"quadsmc: error: {e}", file=sys.stderr)
        return 2
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)

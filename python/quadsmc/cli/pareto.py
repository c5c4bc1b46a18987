"""quadsmc pareto: fronts of tracking against effort (quadsmc.pareto), nominal or robust."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import List

from . import common


def add_to(sub) -> None:
    pr = sub.add_parser("pareto", help="Pareto fronts of tracking against control effort for every controller",
                        description="Tunes each controller for three objectives (settling time, error under wind, "
                        "total variation of U2 and U3) with Optuna's NSGA-II under the same input limits, and "
                        "draws the fronts of all controllers on shared axes with the default gains marked.")
    pr.add_argument("--controllers", metavar="LIST", help="variants (default: gftsmc,ntsmc,smc,pid,gftsmc_eps_fixed,"
                    "gftsmc_saturated; with --robust gftsmc,ntsmc,smc,pid,stsmc)")
    pr.add_argument("--scenario", metavar="FILE", help="scenario file, or a built-in study's name (crazyflie) (default: the paper scenario)")
    pr.add_argument("--generations", type=int, default=40, help="NSGA-II generations (default: %(default)s)")
    pr.add_argument("--population", type=int, default=24, help="NSGA-II population (default: %(default)s)")
    pr.add_argument("--seed", type=int, default=0, help="sampler seed (default: %(default)s)")
    pr.add_argument("--workers", type=int, default=2, help="worker threads per batch (default: %(default)s)")
    pr.add_argument("--out", default="quadsmc-pareto", metavar="DIR", help="output folder (default: %(default)s)")
    pr.add_argument("--storage", metavar="URL", help="Optuna storage (default: DIR/pareto.db)")
    pr.add_argument("--no-figures", action="store_true", help="write the CSV only")
    pr.add_argument("--robust", action="store_true",
                    help="the robust fronts (docs/methods.md#robust-fronts): robust tracking cost T (mean + CVaR10 of Σ ITAE "
                         "over the nominal scenario and --training-draws draws, rotors saturating) against mean "
                         "TV(U2)+TV(U3); a CMA-ES run on T + w E per effort weight, each warm-started at its "
                         "neighbour's optimum, cold starts at --cold-weights as a check, then --generations of "
                         "NSGA-II; the front scored on --held-out-draws draws")
    from ..pareto import WEIGHTS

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
    pr.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from .. import pareto as pa
    from .. import tune as tn

    default = "gftsmc,ntsmc,smc,pid,stsmc" if args.robust else "gftsmc,ntsmc,smc,pid,gftsmc_eps_fixed,gftsmc_saturated"
    variants = common.names(args.controllers or default, list(tn.VARIANTS))
    tn.optuna_or_error("quadsmc pareto")
    out = common.output_folder(args.out, "pareto")
    storage = args.storage or str(out / "pareto.db")
    args.kept = (f"every finished generation is stored in {storage}; run the same command again to resume "
                 "where it stopped")
    results = {}
    t0 = time.perf_counter()
    if args.robust:
        return _robust_fronts(args, variants, out, storage, t0)
    for v in variants:
        results[v] = pa.pareto(v, args.generations, args.population, args.seed, args.workers, storage=storage,
                               scenarios=tn.tuning_scenarios(common.load_study(args.scenario).scenario))
        fr = results[v].front(0, 2)
        common.progress(f"{v}: {len(results[v].points)} evaluations in {results[v].seconds:.0f} s, "
                  f"{sum(p.feasible for p in results[v].points)} feasible, {len(fr)} on the settling/effort front")
    pa.write_csv(out / "pareto.csv", results)
    paths = [] if args.no_figures else pa.figures(results, out)
    print(f"study: {time.perf_counter() - t0:.0f} s; wrote {out / 'pareto.csv'}" +
          "".join(f"\n  {p}" for p in paths))
    return 0


def _robust_fronts(args: argparse.Namespace, variants: List[str], out: Path, storage: str, t0: float) -> int:
    """quadsmc pareto --robust: the robust fronts of docs/methods.md#robust-fronts."""
    import json

    from .. import pareto as pa
    from .. import robust

    weights = common.floats(args.weights, "--weights")
    cold = common.floats(args.cold_weights, "--cold-weights") if args.cold_weights else []
    for name, val, lo in (("--training-draws", args.training_draws, 1), ("--held-out-draws", args.held_out_draws, 1),
                          ("--budget-per-parameter", args.budget_per_parameter, 1)):
        if val < lo:
            raise ValueError(f"{name} must be >= {lo} (got {val})")
    study_file = common.load_study(args.scenario)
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
                            cold, args.generations, args.population, storage, progress=common.progress, sigma0=args.sigma0,
                            independent=independent.get(v), sweep_from_independent=args.sweep_from_independent)
        pa.score_held_out(f, held, base.vehicle, args.workers)
        fronts[v] = f
        summary[v] = s = pa.robust_front_summary(f, weights)
        hv_sweep, hv_all, hv_each = s["hypervolume_sweep"], s["hypervolume_all"], s["hypervolume_per_sweep_start"]
        hv_sweeps, checks = s["hypervolume_all_sweeps"], s["cold_vs_warm"]
        common.progress(f"{v}: {f.evaluations} evaluations in {f.seconds:.0f} s, {len(f.front())} points on the front "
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

"""quadsmc tune: the fair tuning procedure behind the default parameters (quadsmc.tune)."""

from __future__ import annotations

import argparse
import time

from .. import scenario_file as sf
from . import common


def add_to(sub) -> None:
    t = sub.add_parser("tune", help="re-run the fair tuning procedure behind the default parameters",
                       description="Tunes every controller with the same optimiser (Optuna CMA-ES), budget per tuned "
                       "parameter, cost and limits, from several tuner seeds, and scores each result on held-out "
                       "noise seeds (see quadsmc.tune). The study is stored in SQLite (or the --storage URL) and "
                       "resumes when run again. tools/write_defaults.py of a source checkout puts the chosen parameters into "
                       "defaults.hpp.")
    from ..tune import VARIANTS

    t.add_argument("--controllers", default="gftsmc,ntsmc,smc,pid,stsmc", metavar="LIST",
                   help=f"variants to tune, any of {', '.join(VARIANTS)} (default: %(default)s)")
    t.add_argument("--scenario", metavar="FILE", help="tune on this scenario file's scenario, or a built-in study's (crazyflie) (default: the paper's); "
                   "the noise seeds are the tuner's own")
    t.add_argument("--budget-per-parameter", type=int, default=60, metavar="N",
                   help="evaluations per tuned parameter, the same for every controller (default: %(default)s)")
    t.add_argument("--tuner-seeds", default="0,1,2", metavar="LIST", help="seeds of the optimiser (default: %(default)s)")
    t.add_argument("--workers", type=int, default=2, help="worker threads per batch (default: %(default)s)")
    t.add_argument("--out", default="quadsmc-tune", metavar="DIR", help="folder for tune.json and tune.db (default: %(default)s)")
    t.add_argument("--storage", metavar="URL", help="Optuna storage: a file (SQLite), sqlite:///FILE or "
                   "postgresql://user:pass@host/db (default: DIR/tune.db)")
    t.add_argument("--robust", action="store_true",
                   help="tune for the uncertainty set (docs/methods.md#robust-tuning): mean + CVaR10 of the cost over the nominal "
                        "scenario and --training-draws draws, limits as rotor saturation, controllers on the nominal model")
    t.add_argument("--training-draws", type=int, default=24, metavar="N", help="with --robust (default: %(default)s)")
    t.add_argument("--training-design", choices=("lhs", "random"), default="lhs",
                   help="with --robust: the training draws as a Latin hypercube (every range cut into N strata, one "
                        "draw in each) or independent (default: %(default)s)")
    t.add_argument("--tail-draws", type=int, default=0, metavar="N",
                   help="with --robust: N more training draws from the set's hard corner (the hardest fifth of mass, "
                        "thrust, motor lag, wind, sensing and rate; docs/methods.md#tail-training) (default: %(default)s)")
    t.add_argument("--cost", choices=("tv", "chattering"), default="tv",
                   help="the per-run cost: tracking plus TV(U2 + U3) in newtons, or also the share of time at a rotor "
                        "limit and the high-frequency share of U2 and U3 (docs/methods.md#chattering-in-the-cost) "
                        "(default: %(default)s)")
    t.add_argument("--limits", choices=("saturation", "penalty"), default="saturation",
                   help="with --robust: how the input limits enter (docs/methods.md#input-limits): the rotors' speed limit "
                        "in the loop, or the peak-input penalty with the speed limit lifted (default: %(default)s)")
    t.add_argument("--validation-draws", type=int, default=64, metavar="N",
                   help="with --robust: draws that choose among the tuner seeds (default: %(default)s)")
    t.add_argument("--select", choices=("final", "validation"), default="final",
                   help="each run's result: its best candidate at the end of the budget, or the best-so-far candidate "
                        "at the checkpoint along the run that the held-out (with --robust: validation) draws score "
                        "best, i.e. early stopping (docs/methods.md#robust-tuning; default: %(default)s)")
    t.add_argument("--restarts", choices=("ipop",),
                   help="restart CMA-ES when a run stalls, with twice the population, at a random point of the box, "
                        "within the same budget (docs/methods.md#tuning-procedure; default: no restarts)")
    t.add_argument("--start", metavar="[smc/]PRESET",
                   help="begin each run's CMA-ES at that preset's gains instead of at the centre of the box (the "
                        "same law's, or for GFTSMC smc/PRESET: that SMC embedded in GFTSMC's box, "
                        "docs/methods.md#warm-start; default: the centre)")
    t.add_argument("--write", metavar="HEADER", help=argparse.SUPPRESS)  # moved to tools/write_defaults.py: a clear error
    t.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from .. import tune as tn

    if args.write:  # before anything runs
        raise ValueError("--write moved out of the installed package (it rewrites a source file): run the study, then "
                         "from a source checkout python tools/write_defaults.py OUT/tune.json " + args.write)
    variants = common.names(args.controllers, list(tn.VARIANTS))
    seeds = common.seeds(args.tuner_seeds, "--tuner-seeds")
    tn.optuna_or_error("quadsmc tune")  # before anything is made
    out = common.output_folder(args.out, "tune")
    storage = args.storage or str(out / "tune.db")
    args.kept = (f"every finished generation is stored in {storage}; run the same command again to resume "
                 "where it stopped")
    start = {v: tn.start_values(v, args.start) for v in variants} if args.start else None
    t0 = time.perf_counter()
    study_file = common.load_study(args.scenario)
    base = study_file.scenario
    if args.robust:
        # docs/methods.md#robust-tuning: the nominal scenario plus training draws, the limits as rotor
        # saturation, the worst tenth counted twice; the tuner seeds are compared on validation
        # draws of their own stream (the verdict's held-out draws stay unseen)
        from .. import robust

        uset = study_file.uncertainty or robust.UncertaintySet()
        rb = robust.robust_scenario(base, limits=args.limits)
        if args.tail_draws < 0:
            raise ValueError(f"--tail-draws must be >= 0 (got {args.tail_draws})")
        scenarios = robust.training(uset, args.training_draws, 0, rb, design=args.training_design, tail=args.tail_draws)
        held = [d.scenario for d in robust.draws(uset, args.validation_draws, 0, rb, robust.VALIDATION_STREAM)]
        kw = dict(risk="cvar", limits=args.limits, model=rb.vehicle)
    else:
        scenarios, held, kw = tn.tuning_scenarios(base), tn.tuning_scenarios(base, tn.HELD_OUT_SEEDS), {}
    common.progress(f"tuning {', '.join(variants)} from tuner seed(s) {', '.join(map(str, seeds))}, "
              f"{args.budget_per_parameter} evaluations per tuned parameter; the study is stored in {storage} as it "
              "goes (Ctrl-C keeps it, the same command resumes)")
    reports = tn.fair_study(variants, seeds, args.budget_per_parameter, args.workers, storage,
                            scenarios=scenarios, held_out=held, progress=common.live_progress(),
                            select=args.select, restarts=args.restarts, cost=args.cost, start=start, **kw)
    seconds = time.perf_counter() - t0
    print(tn.report_table(reports))
    print(f"study: {seconds:.0f} s on {args.workers} worker(s); stored in {storage}")
    settings = {"select": args.select, "restarts": args.restarts, "start": args.start, "tuner_seeds": seeds, "cost": args.cost,
                "scenario": args.scenario if args.scenario in sf.BUILTIN_STUDIES else None,
                "preset": tn.preset_of(args.robust, args.scenario if args.scenario in sf.BUILTIN_STUDIES else None)}
    if args.robust:
        settings.update(robust=True, training_draws=args.training_draws, training_design=args.training_design,
                        validation_draws=args.validation_draws, limits=args.limits, tail_draws=args.tail_draws)
    tn.write_report(out / "tune.json", reports, seconds, args.budget_per_parameter, settings)
    print(f"wrote {out / 'tune.json'}")
    print(f"to ship these as the {settings['preset']} defaults, from a source checkout: "
          f"python tools/write_defaults.py {out / 'tune.json'} cpp/include/quadsmc/defaults.hpp, then pip install .")
    return 0

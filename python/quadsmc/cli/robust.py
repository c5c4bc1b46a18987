"""quadsmc robust: the verdict under uncertainty (quadsmc.robust)."""

from __future__ import annotations

import argparse
from pathlib import Path

from .. import _core
from .. import report as rep
from .. import scenario_file as sf
from . import common


def add_to(sub) -> None:
    rb = sub.add_parser("robust", help="the verdict under uncertainty: every controller on held-out draws of the plant and wind",
                        description="Draws --draws plants and winds from the uncertainty set (the scenario file's "
                        "[uncertainty], else the default of docs/methods.md#uncertainty-set), runs every controller on each (paired; "
                        "the controllers keep the nominal model, the input limits act as rotor saturation), and prints "
                        "medians and 90th percentiles with 95 %% bootstrap intervals, pairwise win shares and the "
                        "winner of each metric (or a tie); then the robustness curves against mass error and wind.")
    rb.add_argument("--draws", type=int, default=256, help="held-out draws (default: %(default)s)")
    rb.add_argument("--scenario", metavar="FILE", help="TOML scenario file, or a built-in study's name (crazyflie) (default: the paper scenario)")
    rb.add_argument("--controllers", metavar="LIST", help=f"comma-separated, any of {', '.join(sf.CONTROLLER_KINDS)}, in any case (default: the scenario file's, "
                   f"or the paper's {','.join(sf.PAPER_KINDS)})")
    rb.add_argument("--seed", type=int, default=0, help="seed of the draws and of the bootstrap (default: %(default)s)")
    rb.add_argument("--workers", type=int, default=2, help="worker threads (default: %(default)s)")
    rb.add_argument("--omega-max", type=float, help="rotor speed limit, rad/s (default: the scenario's own with the "
                    "rotor model, e.g. a Crazyflie's, else 500)")
    rb.add_argument("--limits", choices=("saturation", "penalty"), default="saturation",
                    help="saturation: the rotors' speed limit --omega-max acts in the loop; penalty: judge the world "
                         "of the rejected alternative, the speed limit lifted (docs/methods.md#input-limits) (default: %(default)s)")
    rb.add_argument("--benchmark", action="store_true",
                    help="widen the uncertainty set by the adaptive-control benchmark's payload (up to 50 %%), rotor "
                         "efficiencies (x0.7-1.3 each), steady torques and, with air drag, a 0-3 m/s wind with gusts "
                         "(docs/methods.md#benchmark-uncertainty)")
    rb.add_argument("--cost", choices=("tv", "chattering"), default="tv",
                    help="the per-run cost of the robust cost J, as the tuner's --cost (default: %(default)s)")
    rb.add_argument("--resamples", type=int, default=2000, help="bootstrap resamples (default: %(default)s)")
    rb.add_argument("--engine", default="auto", choices=common.ENGINES,
                    help="study engine (default: %(default)s)")
    rb.add_argument("--out", default="quadsmc-robust", metavar="DIR", help="output folder (default: %(default)s)")
    rb.add_argument("--tuned", metavar="TUNE_JSON", help="also judge the best tuner seed of each kind in this "
                    "tune.json (e.g. of quadsmc tune --robust), as <kind>_tuned")
    rb.add_argument("--mixer", choices=common.MIXERS, help="override the scenario's rotor mixer at the speed limits: "
                    "clip each rotor, or keep the thrust and reduce the moments (docs/theory.md#mixer-priorities)")
    rb.add_argument("--stack", choices=_core.FlightStack.presets(), help="override the scenario's flight stack with a "
                    "preset: the verdict in the flight loop (loop rates, sensors, estimator, delay: "
                    "docs/theory.md#flight-loop), each draw with its own sensor noise")
    rb.add_argument("--no-curves", action="store_true", help="skip the robustness curves")
    rb.add_argument("--preset", choices=_core.PRESETS, help="the tuned set the controllers start from "
                    "(default: the file's [controllers] preset, else paper_flight_robust)")
    rb.add_argument("--no-figures", action="store_true", help="skip the figure")
    rb.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import json

    from .. import robust

    base = common.apply_overrides(common.load_study(args.scenario, args.preset), None, None, args.stack, args.mixer)
    kinds = common.names(args.controllers, sf.CONTROLLER_KINDS, default=list(base.controllers))
    for name, val, lo in (("--draws", args.draws, 2), ("--workers", args.workers, 1), ("--resamples", args.resamples, 100)):
        if val < lo:
            raise ValueError(f"{name} must be >= {lo} (got {val})")
    out = common.output_folder(args.out, "robust")
    args.kept = ("nothing is kept: the verdict needs every draw; run the command again (a smaller --draws "
                 "gives a shorter run with wider intervals)")
    chosen = {k: base.controllers.get(k) or _core.default_controller(k, base.preset) for k in kinds}
    print(f"controllers: the {base.preset} defaults")
    if args.tuned:  # the best tuner seed of each kind in a tune.json, beside the defaults
        from .. import tune as tn

        try:
            report = json.loads(Path(args.tuned).read_text())
        except (OSError, ValueError) as e:
            raise ValueError(f"--tuned {args.tuned}: cannot read a tune.json ({e})") from None
        for k, v in report.get("variants", {}).items():
            if k in kinds or (k in tn.VARIANTS and tn.VARIANTS[k].kind in kinds and k not in tn.KINDS):
                best = next(r for r in v["runs"] if r["seed"] == v["best_seed"])
                chosen[f"{k}_tuned"] = tn.controller_from(k, best["values"])
    uset = base.uncertainty
    if args.benchmark:
        uset = (uset or robust.UncertaintySet()).with_benchmark(robust.robust_scenario(base.scenario))
    study = robust.run(chosen, base.scenario, uset, draws=args.draws, seed=args.seed, workers=args.workers,
                       engine=args.engine, limits=args.limits, omega_max=args.omega_max, resamples=args.resamples,
                       cost=args.cost)
    text = study.text()
    print(text)
    runs = args.draws * len(chosen)
    print(f"\n{args.draws} draws x {len(chosen)} controllers = {runs} runs in {study.seconds:.1f} s "
          f"({runs / study.seconds:.0f} runs/s); "
          f"uncertainty {'from ' + base.source if base.uncertainty else 'the default set (docs/methods.md#uncertainty-set)'}"
          f"{' with the benchmark' + chr(39) + 's additions' if args.benchmark else ''}; "
          + (f"input limits as rotor saturation (omega_max {study.scenario.actuators.omega_max:g} rad/s)" if args.limits == "saturation" else
             f"no rotor speed limit (omega_max {robust.UNSATURATED_OMEGA_MAX:g} rad/s; limits as a penalty)")
          + "; controllers keep the nominal model"
          + ("" if study.scenario.stack.ideal_loop else f"; flight stack: attitude {study.scenario.stack.attitude_rate:g} Hz, "
             f"position {study.scenario.stack.position_rate:g} Hz, estimator {study.scenario.stack.estimator.kind}"))
    (out / "verdict.txt").write_text(text + "\n")
    rep.write_json(out / "verdict.json", study.to_dict())
    study.to_frame().to_csv(out / "robust_draws.csv", index=False)
    written = ["verdict.txt", "verdict.json", "robust_draws.csv"]
    if not args.no_curves:
        curves = robust.curves(robust.nominal_models(chosen, study.scenario), study.scenario, workers=args.workers,
                               engine=args.engine)
        curves.to_csv(out / "robust_curves.csv", index=False)
        written.append("robust_curves.csv")
        if not args.no_figures:
            written.append(rep.robustness_figure(curves, out / "robustness_curves.png").name)
    print(f"wrote {out}/: {', '.join(written)}")
    return 0

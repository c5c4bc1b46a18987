"""quadsmc compare: the controllers on a scenario, the paper's Tables 2 and 3, figures and data."""

from __future__ import annotations

import argparse
import time

from .. import _core
from .. import report as rep
from .. import scenario_file as sf
from . import common


def add_to(sub) -> None:
    c = sub.add_parser("compare", help="run the controllers on a scenario; print Tables 2-3, write figures and data",
                       description="Runs each controller on the scenario (default: the paper scenario), prints Table 2 "
                       "(settling time) and Table 3 (max error after the wind) with GFTSMC's improvement, and writes "
                       "figures (PNG), time series (CSV), metrics (JSON) and report.md into --out.")
    c.add_argument("--scenario", metavar="FILE", help="TOML scenario file, or a built-in study's name (crazyflie) (default: the paper scenario)")
    c.add_argument("--out", default="quadsmc-out", metavar="DIR", help="output folder (default: %(default)s)")
    c.add_argument("--controllers", metavar="LIST", help=f"comma-separated, any of {', '.join(sf.CONTROLLER_KINDS)}, in any case (default: the scenario file's, "
                   f"or the paper's {','.join(sf.PAPER_KINDS)})")
    c.add_argument("--plant", choices=["paper", "rigid_body"], help="override the scenario's plant model")
    c.add_argument("--actuators", choices=["ideal", "rotors"], help="override the scenario's actuator model")
    c.add_argument("--mixer", choices=common.MIXERS, help="override the scenario's rotor mixer at the speed limits: "
                    "clip each rotor, or keep the thrust and reduce the moments (docs/theory.md#mixer-priorities)")
    c.add_argument("--stack", choices=_core.FlightStack.presets(), help="override the scenario's flight stack with a "
                   "preset (loop rates, sensors, estimator, delay: docs/theory.md#flight-loop)")
    c.add_argument("--log-every", type=int, default=10, metavar="N",
                   help="keep every N-th step in the figures; metrics always use every step (default: %(default)s)")
    c.add_argument("--csv-every", type=int, default=100, metavar="N",
                   help="keep every N-th step in timeseries_*.csv (default: %(default)s, 100 Hz at dt = 1e-4 s; "
                   "1 writes every step)")
    c.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    c.add_argument("--animate", action="store_true", help="also write flight.gif, the vehicles flying the run")
    c.add_argument("--preset", choices=_core.PRESETS, help="the tuned set of defaults the controllers start from: "
                   "paper_flight_robust (the library's default, tuned for the uncertainty set in the paper vehicle's flight "
                   "loop), crazyflie_flight_robust (the same in the Crazyflie's), robust (the same procedure in the ideal "
                   "loop) or nominal (tuned on the exact paper scenario, the paper's setting), and the last two of the "
                   "Crazyflie study (crazyflie_robust, crazyflie_nominal); default: the file's [controllers] preset, else "
                   "paper_flight_robust")
    c.set_defaults(func=run)


PRESET_WORDS = {
    "robust": "tuned for the vehicles and winds of the uncertainty set in the ideal loop, docs/methods.md#robust-tuning; "
              "--preset nominal gives the set tuned on this exact scenario, the paper's setting",
    "nominal": "tuned on the exact paper scenario, docs/methods.md#tuning: the paper's setting; the library's defaults are "
               "the paper_flight_robust set",
    "crazyflie_robust": "tuned for the Crazyflie study's uncertainty set, docs/methods.md#crazyflie-study",
    "crazyflie_nominal": "tuned on the exact Crazyflie scenario, docs/methods.md#crazyflie-study",
    "paper_flight_robust": "the library's default: tuned for the paper vehicle's uncertainty set in a PX4-like flight loop, "
                           "docs/methods.md#flight-loop-study; --preset robust gives the set tuned in the ideal loop",
    "crazyflie_flight_robust": "tuned for the Crazyflie study's uncertainty set in its own flight loop, "
                               "docs/methods.md#flight-loop-study",
}


def run(args: argparse.Namespace) -> int:
    study = common.apply_overrides(common.load_study(args.scenario, args.preset), args.plant, args.actuators,
                                   args.stack, args.mixer)
    out = common.output_folder(args.out, "compare")
    kinds = common.names(args.controllers, sf.CONTROLLER_KINDS, default=list(study.controllers))
    for k in kinds:
        if k not in study.controllers:
            study.controllers[k] = _core.default_controller(k, study.preset)
    sc = study.scenario
    common.progress(f"scenario {study.source}: plant {sc.plant}, actuators {sc.actuators.model}, reference {sc.reference.kind}, "
              f"{sc.duration:g} s at dt {sc.dt:g} s ({sc.steps} steps)"
              + ("" if sc.stack.ideal_loop else f"; flight stack: attitude {sc.stack.attitude_rate:g} Hz, position "
                 f"{sc.stack.position_rate:g} Hz, estimator {sc.stack.estimator.kind}"))
    print(f"controllers: the {study.preset} defaults (" + PRESET_WORDS[study.preset] + ")")
    base, fig_stride, csv_stride = common.sampling(args)
    results = common.run_all(study, kinds, base)
    metrics = {k: dict(r.metrics, status=r.status) for k, r in results.items()}
    print(rep.tables(metrics))
    print(rep.epsilon_share_text(study.controllers, results))
    common.write_outputs(study, results, out, not args.no_figures,
                   f"Scenario `{study.source}`, plant `{sc.plant}`, actuators `{sc.actuators.model}`.", fig_stride, csv_stride)
    if args.animate:
        t0 = time.perf_counter()
        gif = rep.animate({k: r.every(max(1, 100 // base)) for k, r in results.items()}, out / "flight.gif",
                          progress=True)
        common.progress(f"animation written in {time.perf_counter() - t0:.1f} s ({gif.stat().st_size / 1e6:.1f} MB)")
    print(f"\nwrote {out}/: report.md, metrics.json, timeseries_*.csv, scenario.toml"
          + ("" if args.no_figures else ", fig*.png") + (", flight.gif" if args.animate else ""))
    return 0 if all(r.status == "ok" for r in results.values()) else 1

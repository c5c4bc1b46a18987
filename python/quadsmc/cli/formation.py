"""quadsmc formation: a formation of vehicles on one scenario (quadsmc.formation)."""

from __future__ import annotations

import argparse
import time

from .. import _core
from .. import report as rep
from .. import scenario_file as sf
from . import common


def add_to(sub) -> None:
    fm = sub.add_parser("formation", help="formation flight: N vehicles keep slots about the reference, with collision avoidance",
                        description="Flies a formation (docs/methods.md#formation, docs/formation.md) with each controller kind in "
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
    fm.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from .. import swarm

    study = common.load_study(args.scenario)
    kinds = common.names(args.controllers, sf.CONTROLLER_KINDS, default=list(study.controllers) if args.scenario else ["gftsmc"])
    opts = swarm.file_arguments(study.formation or {}, args.n)
    out = common.output_folder(args.out, "formation")
    results, rows = {}, []
    for kind in kinds:
        ctl = study.controllers.get(kind) or _core.default_controller(kind)
        t0 = time.perf_counter()
        r = swarm.formation(scenario=study.scenario, controllers=ctl, log_every=args.log_every, **opts)
        r.controllers = [kind] * len(r.status)
        results[kind] = r
        rows.append((kind, r.summary(), time.perf_counter() - t0))
        common.progress(f"{kind}: {r.message()}")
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

"""quadsmc run: one controller on one scenario file."""

from __future__ import annotations

import argparse

from .. import _core
from .. import report as rep
from .. import scenario_file as sf
from . import common


def add_to(sub) -> None:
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
    r.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    study = sf.load(args.file)
    kind = common.names(args.controller, sf.CONTROLLER_KINDS, "--controller", default=[next(iter(study.controllers))])[0]
    if kind not in study.controllers:
        study.controllers[kind] = _core.default_controller(kind)
    out = common.output_folder(args.out, "run")
    base, fig_stride, csv_stride = common.sampling(args)
    results = common.run_all(study, [kind], base)
    r = results[kind]
    m = r.metrics
    print(f"{kind}: status {r.status}{' (' + r.status_detail + ')' if r.status != 'ok' else ''}, stop time {r.stop_time:g} s")
    for key in ("settling_time", "max_disturbance_error", "rmse"):
        print(f"  {key:<22}" + "  ".join(f"{c} {rep._fmt(m[key][c])}" for c in rep.SETTLING_CHANNELS))
    common.write_outputs(study, results, out, not args.no_figures, f"Scenario `{study.source}`, controller `{kind}`.",
                   fig_stride, csv_stride)
    print(f"wrote {out}/")
    return 0 if r.status == "ok" else 1

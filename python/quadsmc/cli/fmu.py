"""quadsmc fmu: export the shipped FMUs, print their paths or their variables."""

from __future__ import annotations

import argparse

from . import common


def add_to(sub) -> None:
    f = sub.add_parser("fmu", help="the co-simulation FMUs shipped with this package",
                       description="export copies every shipped FMU into --out; path prints one FMU's file; "
                       "variables prints its variable table as Markdown.")
    f.add_argument("action", choices=["export", "path", "variables"])
    f.add_argument("--out", default="quadsmc-fmus", metavar="DIR", help="folder for export (default: %(default)s)")
    f.add_argument("--name", default="closed_loop", choices=["closed_loop", "controller", "plant"],
                   help="which FMU, for path and variables (default: %(default)s)")
    f.add_argument("--fmi-version", type=int, default=2, choices=[2, 3], help="FMI 2.0 or 3.0 (default: %(default)s)")
    f.add_argument("--io-only", action="store_true", help="variables: inputs and outputs only")
    f.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from .. import fmu

    if args.action == "export":
        common.output_folder(args.out, "fmu export")
        for p in fmu.export(args.out):
            print(p)
        return 0
    if args.action == "path":
        print(fmu.path(args.name, args.fmi_version))
        return 0
    kinds = ("input", "output") if args.io_only else ("parameter", "input", "output")
    print(fmu.variables_markdown(args.name, kinds))
    return 0

"""quadsmc scenario: print the default scenario file, or check one."""

from __future__ import annotations

import argparse
import sys

from .. import scenario_file as sf


def add_to(sub) -> None:
    s = sub.add_parser("scenario", help="print the default scenario file, or check one",
                       description="--print-default prints the paper scenario with the four default controllers as a "
                       "TOML file to start from; --check FILE validates a file without running it.")
    s.add_argument("--print-default", action="store_true", help="print the default scenario file")
    s.add_argument("--check", metavar="FILE", help="validate FILE and report")
    s.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.print_default:
        sys.stdout.write(sf.default_text())
        return 0
    if args.check:
        study = sf.load(args.check)
        print(f"{args.check}: valid ({', '.join(study.controllers)}; plant {study.scenario.plant}, "
              f"{study.scenario.steps} steps)")
        return 0
    raise ValueError("quadsmc scenario needs --print-default or --check FILE")

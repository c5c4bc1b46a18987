"""quadsmc bench: the benchmark suite of a source checkout."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path



def add_to(sub) -> None:
    bn = sub.add_parser("bench", help="run the benchmark suite of a source checkout (benchmarks/run.py)",
                        description="Runs benchmarks/run.py of the source checkout in --source (default: here); "
                        "arguments after -- go to it, e.g. quadsmc bench -- --repeat 3 --skip-rotorpy.")
    bn.add_argument("--source", default=".", metavar="DIR")
    bn.add_argument("rest", nargs=argparse.REMAINDER)
    bn.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import subprocess

    script = Path(args.source) / "benchmarks" / "run.py"
    if not script.is_file():
        raise ValueError(f"quadsmc bench runs benchmarks/run.py of a source checkout; none under {Path(args.source).resolve()} "
                         "(use --source DIR)")
    rest = args.rest[1:] if args.rest[:1] == ["--"] else args.rest
    return subprocess.call([sys.executable, str(script), *rest])

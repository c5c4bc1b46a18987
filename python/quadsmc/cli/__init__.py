"""The `quadsmc` command: the paper comparison and single runs from scenario files.

    quadsmc compare [--scenario FILE] [--out DIR] [--controllers gftsmc,ntsmc,smc,pid]
                    [--plant paper|rigid_body] [--actuators ideal|rotors] [--no-figures]
    quadsmc run FILE [--controller KIND] [--out DIR]
    quadsmc scenario --print-default
    quadsmc tune [--controllers LIST] [--budget-per-parameter N] [--tuner-seeds LIST] [--storage URL] [--robust]
    quadsmc pareto [--controllers LIST] [--generations N] [--population N] [--out DIR]
    quadsmc fmu export|path|variables [--out DIR] [--name NAME] [--fmi-version 2|3]
    quadsmc montecarlo [--n N] [--scenario FILE] [--perturb FILE] [--workers N] [--dask ADDRESS] [--out DIR]
    quadsmc bench [--source DIR] [-- run.py options]
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from typing import Optional, Sequence

from .. import _core
from . import bench, common, compare, fmu, formation, montecarlo, pareto, robust, run, scenario, tune

# one module per command, each with add_to(subparsers) (its parser) and run(args); the order is the help's
COMMANDS = (compare, run, scenario, tune, pareto, fmu, montecarlo, robust, formation, bench)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="quadsmc", description="Quadrotor trajectory tracking with sliding-mode controllers: "
                                "the GFTSMC paper comparison, single runs and scenario files.")
    p.add_argument("--version", action="version", version=f"quadsmc {_core.__version__}")
    p.add_argument("--cmake-prefix", action="store_true", help="print a CMAKE_PREFIX_PATH for find_package(quadsmc) and exit")
    sub = p.add_subparsers(dest="command")
    for command in COMMANDS:
        command.add_to(sub)
    p.subcommands = sub.choices  # for errors in the words of the command that was given
    return p


def _interrupted(args: argparse.Namespace, stop: KeyboardInterrupt) -> int:
    """One line on Ctrl-C (or SIGTERM): what the command keeps and how to go on; the shell's
    status for the signal (130, or 143 for SIGTERM)."""
    why = "SIGTERM" if isinstance(stop, common.Terminated) else "interrupted"
    kept = getattr(args, "kept", None) or "nothing more is written; what was written before is kept"
    print(f"quadsmc {args.command}: {why}: {kept}", file=sys.stderr)
    return 143 if isinstance(stop, common.Terminated) else 130


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:  # an unknown option of a command: that command's usage, not the top level's
        sub = parser.subcommands.get(getattr(args, "command", None) or "")
        (sub or parser).error(f"unrecognized arguments: {' '.join(extra)}")
    if args.cmake_prefix:
        from .._paths import cmake_prefix

        print(cmake_prefix())
        return 0
    if not args.command:
        parser.print_help()
        return 2
    if getattr(args, "log_every", 1) < 1:
        parser.error("--log-every must be >= 1")
    main_thread = threading.current_thread() is threading.main_thread()  # signal handlers live there only
    previous = signal.signal(signal.SIGTERM, common.terminate) if main_thread else None  # stops as on Ctrl-C
    try:
        with common.interrupts_not_lost():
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

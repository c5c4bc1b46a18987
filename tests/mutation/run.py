"""Mutation testing: apply each mutant of tests/mutation/mutants.toml alone to a copy of the project,
rebuild, run the tests, and report which mutants the suite kills.

    python tests/mutation/run.py                 # every mutant (offline; about an hour here)
    python tests/mutation/run.py --ci            # the small fixed sample CI runs
    python tests/mutation/run.py --only itae-as-iae,pid-lower-clamp
    python tests/mutation/run.py --list

How: the tracked files are copied to WORKDIR/src once (refreshed from the checkout on every run),
installed with pip into WORKDIR/site (its CMake build folder persists in WORKDIR/src/build, so a
header mutant rebuilds incrementally), and the tests of the copy run with that install first on
PYTHONPATH. The unmutated copy must pass the focus tests first (a broken baseline would make every
mutant look killed). Per mutant: the focus tests with -x, then, if they all pass, the whole suite
with -x; killed means a test failed or errored. The copy is restored and rebuilt at the end. The report (Markdown) lists every
mutant with its result, the first failing test and the time; a survivor is either explained in
mutants.toml as equivalent or a gap in the tests, and a mutant that does not compile is an error
of the list (neither counts as killed; both make the harness exit non-zero).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Optional

try:
    import tomllib
except ImportError:  # Python < 3.11
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[2]
LIST = Path(__file__).with_name("mutants.toml")


@dataclass
class Mutant:
    id: str
    file: str
    find: str
    replace: str
    what: str
    focus: List[str] = field(default_factory=list)
    ci: bool = False
    equivalent: str = ""


@dataclass
class Outcome:
    mutant: Mutant
    result: str  # killed, survived, equivalent, build failed
    by: str
    seconds: float


def load(path: Path = LIST) -> List[Mutant]:
    """The mutant list; a mutant whose `find` does not occur exactly once in its file is an error
    (the list must follow the code, or it silently tests nothing)."""
    with open(path, "rb") as f:
        raw = tomllib.load(f)["mutant"]
    mutants, seen = [], set()
    for m in raw:
        mut = Mutant(**m)
        if mut.id in seen:
            raise SystemExit(f"{path}: mutant id {mut.id!r} appears twice")
        seen.add(mut.id)
        text = (ROOT / mut.file).read_text()
        count = text.count(mut.find)
        if count != 1:
            raise SystemExit(f"{path}: mutant {mut.id!r}: its text occurs {count} times in {mut.file} (must be once); "
                             "update the list to the code")
        for f in mut.focus:
            if not (ROOT / f).exists():
                raise SystemExit(f"{path}: mutant {mut.id!r}: focus test {f} does not exist")
        mutants.append(mut)
    return mutants


def tracked_files() -> List[str]:
    out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    return [p for p in out.decode().split("\0") if p]


def refresh_copy(src: Path) -> None:
    """WORKDIR/src holds the checkout's tracked files as they are now (working tree included)."""
    src.mkdir(parents=True, exist_ok=True)
    for rel in tracked_files():
        a, b = ROOT / rel, src / rel
        if not a.exists():
            continue
        if b.exists() and b.stat().st_size == a.stat().st_size and b.read_bytes() == a.read_bytes():
            continue
        b.parent.mkdir(parents=True, exist_ok=True)
        # a fresh modification time (not the checkout's): the persistent build must see the change
        shutil.copy(a, b)


def ensure_build_requirements() -> None:
    """The incremental builds run without build isolation (an isolated environment per mutant
    would cost more than the build), so the build system's requirements must be here: install
    those of pyproject.toml that are missing, once."""
    import importlib.util

    with open(ROOT / "pyproject.toml", "rb") as f:
        requires = tomllib.load(f)["build-system"]["requires"]
    modules = {"scikit-build-core": "scikit_build_core", "pybind11": "pybind11", "cmeel-eigen": "cmeel", "fmpy": "fmpy"}
    missing = [r for r in requires
               if importlib.util.find_spec(modules.get(re.split(r"[<>=! ]", r)[0], re.split(r"[<>=! ]", r)[0])) is None]
    if missing:
        print(f"installing the build requirements {', '.join(missing)} ...", flush=True)
        subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", *missing], check=True)


class Workdir:
    def __init__(self, path: Path, verbose: bool):
        self.path, self.verbose = path, verbose
        self.src, self.site = path / "src", path / "site"
        self.env = dict(os.environ, PYTHONPATH=str(self.site) + os.pathsep + os.environ.get("PYTHONPATH", ""),
                        PATH=str(self.site / "bin") + os.pathsep + os.environ["PATH"])
        self.env.pop("PYTEST_ADDOPTS", None)

    def build(self) -> Optional[str]:
        """Installs the copy into the site folder; returns the build log's tail on failure."""
        cmd = [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation", "--upgrade",
               "--target", str(self.site), str(self.src)]
        p = subprocess.run(cmd, capture_output=True, text=True, env=self.env)
        if p.returncode != 0:
            return (p.stdout + p.stderr)[-2000:]
        return None

    def pytest(self, targets: List[str], timeout: float) -> Optional[str]:
        """Runs pytest on `targets` (paths in the copy) with -x; None if all passed, else the first
        failing test (or the reason)."""
        cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "--no-header", "-rfE", *targets]
        try:
            p = subprocess.run(cmd, cwd=self.src, capture_output=True, text=True, env=self.env, timeout=timeout)
        except subprocess.TimeoutExpired:
            return f"timeout after {timeout:.0f} s"
        if p.returncode == 0:
            return None
        if p.returncode == 5:
            return "no tests collected"
        m = re.search(r"^FAILED (\S+)", p.stdout, re.M) or re.search(r"^ERROR (\S+)", p.stdout, re.M)
        return m.group(1) if m else (p.stdout + p.stderr).strip().splitlines()[-1][:200]

    def check_imports_the_copy(self) -> None:
        p = subprocess.run([sys.executable, "-c", "import quadsmc; print(quadsmc.__file__)"], cwd=self.src,
                           capture_output=True, text=True, env=self.env)
        if not p.stdout.strip().startswith(str(self.site)):
            raise SystemExit(f"the tests would not import the mutated build (quadsmc comes from {p.stdout.strip()})")


def run_mutant(wd: Workdir, m: Mutant, timeout: float) -> Outcome:
    t0 = time.perf_counter()
    target = wd.src / m.file
    original = target.read_text()
    try:
        target.write_text(original.replace(m.find, m.replace, 1))
        failed = wd.build()
        if failed:  # not a kill: the list must hold mutants that compile, and the harness says so
            return Outcome(m, "does not compile", failed.strip().splitlines()[-1][:160] if failed.strip() else "",
                           time.perf_counter() - t0)
        by = wd.pytest(m.focus, timeout) if m.focus else None
        if by is None:  # the list's own check would see the mutant as a list that no longer applies
            by = wd.pytest(["tests", "--ignore", "tests/docs/test_mutation_list.py"], timeout)
        if by is not None:
            return Outcome(m, "killed", by, time.perf_counter() - t0)
        return Outcome(m, "equivalent" if m.equivalent else "survived", m.equivalent, time.perf_counter() - t0)
    finally:
        target.write_text(original)


def report(outcomes: List[Outcome], seconds: float) -> str:
    killed = sum(o.result == "killed" for o in outcomes)
    equivalent = sum(o.result == "equivalent" for o in outcomes)
    survived = [o for o in outcomes if o.result == "survived"]
    broken = [o for o in outcomes if o.result == "does not compile"]
    lines = [f"# Mutation testing: {killed} of {len(outcomes)} mutants killed, {equivalent} equivalent, "
             f"{len(survived)} surviving ({seconds / 60:.1f} min)", "",
             "| mutant | file | what | result | first failing test | s |", "|---|---|---|---|---|---:|"]
    for o in outcomes:
        by = o.by.replace("|", "\\|")
        lines.append(f"| {o.mutant.id} | {o.mutant.file} | {o.mutant.what} | {o.result} | {by} | {o.seconds:.0f} |")
    if survived:
        lines += ["", "Surviving mutants (gaps in the tests): " + ", ".join(o.mutant.id for o in survived)]
    if broken:
        lines += ["", "Mutants that do not compile (fix the list): " + ", ".join(o.mutant.id for o in broken)]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ci", action="store_true", help="only the mutants marked ci = true (the sample CI runs)")
    ap.add_argument("--only", help="comma-separated mutant ids")
    ap.add_argument("--list", action="store_true", help="list the mutants and exit")
    ap.add_argument("--workdir", type=Path, default=ROOT / "build-mutation", help="copy, build and install folder (kept)")
    ap.add_argument("--report", type=Path, help="write the Markdown report here")
    ap.add_argument("--timeout", type=float, default=1200, help="seconds for one pytest run (default %(default)s)")
    ap.add_argument("--verbose", action="store_true")
    args = ap.parse_args(argv)

    mutants = load()
    if args.list:
        for m in mutants:
            print(f"{m.id:28s} {m.file:40s} {m.what}{'  [ci]' if m.ci else ''}")
        return 0
    if args.only:
        wanted = args.only.split(",")
        unknown = [w for w in wanted if w not in {m.id for m in mutants}]
        if unknown:
            ap.error(f"--only: unknown mutant ids {', '.join(unknown)}")
        mutants = [m for m in mutants if m.id in wanted]
    elif args.ci:
        mutants = [m for m in mutants if m.ci]

    t0 = time.perf_counter()
    ensure_build_requirements()
    wd = Workdir(args.workdir.resolve(), args.verbose)
    refresh_copy(wd.src)
    print(f"building the unmutated copy in {wd.path} ...", flush=True)
    failed = wd.build()
    if failed:
        print(failed, file=sys.stderr)
        raise SystemExit("the unmutated copy does not build")
    wd.check_imports_the_copy()
    focus = sorted({f for m in mutants for f in m.focus})
    baseline = wd.pytest(focus, args.timeout)
    if baseline is not None:
        raise SystemExit(f"the unmutated copy fails its focus tests ({baseline}): fix that first")
    outcomes = []
    for i, m in enumerate(mutants, 1):
        o = run_mutant(wd, m, args.timeout)
        outcomes.append(o)
        print(f"[{i}/{len(mutants)}] {m.id}: {o.result} ({o.by or '-'}, {o.seconds:.0f} s)", flush=True)
    wd.build()  # leave the copy built as the checkout is
    text = report(outcomes, time.perf_counter() - t0)
    if args.report:
        args.report.write_text(text)
    print(text)
    return 1 if any(o.result in ("survived", "does not compile") for o in outcomes) else 0


if __name__ == "__main__":
    sys.exit(main())

"""What the commands share: the output folder and its manifest, the one parser of a name list,
progress lines, the scenario a command starts from, and the outputs a run writes."""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

from .. import _core
from .. import report as rep
from .. import scenario_file as sf
from .._simulate import Result, simulate

ENGINES = ["auto", "scalar", "baseline", "avx2", "avx512"]  # the batch engines a command may choose


def progress(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def live_progress():
    """A progress callback for studies: a line per finished run; the per-generation lines (those
    starting with two spaces) overwrite each other on a terminal and are dropped elsewhere."""
    tty = sys.stderr.isatty()

    def show(msg: str) -> None:
        if not msg.startswith("  "):
            print(("\r\033[K" if tty else "") + msg, file=sys.stderr, flush=True)
        elif tty:
            print("\r\033[K" + msg.strip(), end="", file=sys.stderr, flush=True)
    return show


def load_study(path: Optional[str], preset: Optional[str] = None) -> sf.Study:
    """The scenario file's study, or the paper's; `preset` (--preset) replaces the tuned set the
    controllers start from (a file's [controllers] preset, else the default, _core.DEFAULT_PRESET)."""
    return sf.Study.paper(preset or _core.DEFAULT_PRESET) if path is None else sf.load(path, preset)


MIXERS = ("clip", "prioritized")  # Actuators.mixer (docs/theory.md#mixer-priorities)


def apply_overrides(study: sf.Study, plant: Optional[str], actuators: Optional[str], stack: Optional[str] = None,
                    mixer: Optional[str] = None) -> sf.Study:
    sc = study.scenario
    if mixer:
        sc = sc.replace(actuators=sc.actuators.replace(mixer=mixer))
    if stack:
        sc = sc.replace(stack=stack)
    if plant:
        sc = sc.replace(plant=plant)
    if actuators:
        sc = sc.replace(actuators=sc.actuators.replace(model=actuators))
    return sf.Study(sc, study.controllers, study.source, study.uncertainty, study.formation, study.preset)


def run_all(study: sf.Study, kinds: Sequence[str], log_every: int) -> Dict[str, Result]:
    results: Dict[str, Result] = {}
    for i, kind in enumerate(kinds, 1):
        t0 = time.perf_counter()
        results[kind] = simulate(study.scenario, study.controllers[kind], log_every=log_every)
        r = results[kind]
        progress(f"[{i}/{len(kinds)}] {kind:<7} {r.status}{' (' + r.status_detail + ')' if r.status != 'ok' else ''}"
                  f" in {time.perf_counter() - t0:.2f} s")
    return results


def thrust_limit(sc) -> float:  # the U1 limit every controller is tuned under (docs/methods.md#tuning-procedure)
    return 2.0 * sc.vehicle.mass * sc.vehicle.gravity


def output_folder(path: str, command: str) -> Path:
    """The output folder, checked and made before any work: a file in its place, or a folder that
    cannot be created, is one clear error naming --out. A folder holds one command's results: its
    manifest (quadsmc-output.txt) says which; results of another command are refused rather than
    mixed with the new ones."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: a file is there; the output must be a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ValueError(f"--out {out}: cannot create the output folder ({e.strerror})") from None
    manifest = out / "quadsmc-output.txt"
    if manifest.exists():
        previous = manifest.read_text().split("\n", 1)[0].strip()
        if previous and previous != command:
            raise ValueError(f"--out {out} holds the results of `quadsmc {previous}`; give another folder "
                             f"(or remove that one) so the two are not mixed")
    manifest.write_text(f"{command}\nthis folder holds the results of `quadsmc {command}`\n")
    return out


def sampling(args: argparse.Namespace) -> Tuple[int, int, int]:
    """(steps per logged sample, figure stride, CSV stride): the run logs at the finest of the
    two intervals and each output keeps every stride-th sample of it."""
    for name in ("log_every", "csv_every"):
        if getattr(args, name) < 1:
            raise ValueError(f"--{name.replace('_', '-')} must be an integer >= 1 (got {getattr(args, name)})")
    base = math.gcd(args.log_every, args.csv_every)
    return base, args.log_every // base, args.csv_every // base


def write_outputs(study: sf.Study, results: Dict[str, Result], out: Path, figures: bool, title: str,
                   figure_stride: int = 1, csv_stride: int = 1) -> List[Path]:
    out.mkdir(parents=True, exist_ok=True)
    metrics = {k: dict(r.metrics, status=r.status, status_detail=r.status_detail, stop_time=r.stop_time)
               for k, r in results.items()}
    for k, r in results.items():
        rep.write_csv(out / f"timeseries_{k}.csv", r.every(csv_stride))
    results = {k: r.every(figure_stride) for k, r in results.items()}
    sc = study.scenario
    t_on = sc.disturbance.t_on if sc.disturbance.enabled else None
    improvements = {
        key: {k: {c: rep.improvement(metrics["gftsmc"][key][c], metrics[k][key][c]) for c in chans}
              for k in metrics if k != "gftsmc"}
        for key, chans in (("settling_time", rep.SETTLING_CHANNELS), ("max_disturbance_error", rep.DISTURBANCE_CHANNELS))
    } if "gftsmc" in metrics else {}
    rep.write_json(out / "metrics.json", {"scenario": study.source, "plant": sc.plant, "actuators": sc.actuators.model,
                                          "metrics": metrics, "gftsmc_improvement_percent": improvements})
    scenario_text = sf.dumps(sf.Study(sc, {k: study.controllers[k] for k in results}, study.source))
    (out / "scenario.toml").write_text(scenario_text)
    paths: List[Path] = []
    if figures:
        t0 = time.perf_counter()
        paths = rep.figures(results, out, t_on, tol=sc.metrics.tol_position, max_thrust=thrust_limit(sc))
        progress(f"figures written in {time.perf_counter() - t0:.2f} s")
    (out / "report.md").write_text(rep.report_markdown(metrics, paths, scenario_text, title,
                                                           (sc.metrics.variation_window_start, sc.metrics.variation_window_end)))
    return paths


def names(text: Optional[str], allowed: Sequence[str], option: str = "--controllers",
           default: Optional[Sequence[str]] = None) -> List[str]:
    """The one parser of a comma-separated list of names (any case): ``default`` when the option
    is not given; an unknown name is named, with the known ones."""
    if text is None and default is not None:
        return list(default)
    names = [k.strip().lower() for k in (text or "").split(",") if k.strip()]
    for k in names:
        if k not in allowed:
            raise ValueError(f"{option}: unknown name {k!r} (known: {', '.join(allowed)})")
    if not names:
        raise ValueError(f"{option} needs at least one of {', '.join(allowed)}")
    return names


def _number_list(text: str, option: str, convert, ok, rule: str) -> list:
    """A comma-separated list of numbers, each converted and checked; one message for any fault."""
    try:
        values = [convert(s) for s in text.split(",") if s.strip()]
    except ValueError:
        values = []
    if not values or not all(ok(v) for v in values):
        raise ValueError(f"{option} takes comma-separated {rule} (got {text!r})")
    return values


def seeds(text: str, option: str) -> List[int]:
    return _number_list(text, option, int, lambda s: s >= 0, "integers >= 0")


def floats(text: str, option: str) -> List[float]:
    return _number_list(text, option, float, lambda v: math.isfinite(v) and v > 0, "numbers > 0")


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where Ctrl-C would be, so a study stops the same clean way."""


def terminate(signum, frame):  # noqa: ARG001 - a signal handler's signature
    raise Terminated()


class interrupts_not_lost:
    """While a command runs: a Ctrl-C (or SIGTERM) whose exception is raised inside a finalizer
    (a ``__del__`` or weakref callback run by the garbage collector, as SQLAlchemy's registry has
    during a study) is swallowed by Python, which prints "Exception ignored" and goes on, so the
    study would finish as if nothing were pressed. The hook sends the same signal again, so it
    is raised in the command's own code: sent from a timer thread a moment later, since a
    signal sent from the hook itself would be handled, and swallowed, inside the hook."""

    def __enter__(self):
        self.previous = sys.unraisablehook
        sys.unraisablehook = self._hook
        return self

    def __exit__(self, *exc):
        sys.unraisablehook = self.previous
        return False

    def _hook(self, unraisable) -> None:
        import signal
        import threading

        kind = unraisable.exc_type
        if kind is not None and issubclass(kind, KeyboardInterrupt):
            signum = signal.SIGTERM if issubclass(kind, Terminated) else signal.SIGINT
            threading.Timer(0.01, signal.pthread_kill, (threading.main_thread().ident, signum)).start()
        else:
            self.previous(unraisable)

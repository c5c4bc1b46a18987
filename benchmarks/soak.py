"""Soak: a long Monte Carlo study into an SQLite results file, with the process's resident memory,
open file descriptors and threads sampled while it runs. Prints figures; asserts nothing.

    python benchmarks/soak.py                      # 2,500 draws x 4 controllers = 10,000 paper runs
    python benchmarks/soak.py --draws 50 --duration 2   # the short version CI runs

Reports: resident memory at the start, after the first tenth of the runs and at the end (the
growth over the study is the figure to watch: the table of a finished chunk goes to disk, and a
run's buffers are freed when it ends), the peak, file descriptors and threads before and after,
and whether the stored table is complete.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import threading
import time
from pathlib import Path


def rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6


def open_fds() -> int:
    return len(os.listdir("/proc/self/fd"))


def os_threads() -> int:
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("Threads:"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--draws", type=int, default=2500, help="Monte Carlo draws; each runs 4 controllers (default: %(default)s)")
    ap.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run (default: the paper's 10)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--every", type=float, default=0.5, help="sampling period of the memory, s")
    args = ap.parse_args()

    import quadsmc as q
    from quadsmc import study
    from quadsmc.store import read_results

    sc = q.Scenario.paper().replace(duration=args.duration)
    total = 4 * args.draws
    samples = []  # (t, rss)
    stop = threading.Event()
    fds0, threads0 = open_fds(), os_threads()
    t0 = time.perf_counter()

    def sample():
        while not stop.is_set():
            samples.append((time.perf_counter() - t0, rss_mb()))
            stop.wait(args.every)

    sampler = threading.Thread(target=sample, daemon=True)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "soak.sqlite"
        sampler.start()
        table = study.montecarlo(sc, n=args.draws, workers=args.workers, progress=False, out=out)
        elapsed = time.perf_counter() - t0
        stop.set()
        sampler.join()
        stored = len(read_results(out))
    fds1, threads1 = open_fds(), os_threads()
    rss = [r for _, r in samples]
    tenth = next((r for t, r in samples if t >= elapsed / 10), rss[0])
    print(f"soak: {total} runs ({args.draws} draws x 4 controllers, {args.duration:g} s each) in {elapsed:.1f} s "
          f"({total / elapsed:.0f} runs/s, {args.workers} workers)")
    print(f"  resident memory: start {rss[0]:.1f} MB, after 10 % {tenth:.1f} MB, end {rss[-1]:.1f} MB, peak {max(rss):.1f} MB; "
          f"growth from 10 % to the end {rss[-1] - tenth:+.1f} MB over {len(samples)} samples")
    print(f"  open file descriptors {fds0} -> {fds1}; threads {threads0} -> {threads1}")
    print(f"  table rows {len(table)}, stored runs {stored}, complete: {len(table) == stored == total}")


if __name__ == "__main__":
    main()

"""Draws every figure in docs/ from the current defaults, and records what each was drawn from.

    python docs/figures.py                  # redraw the quick figures, update docs/figures.json
    python docs/figures.py --all            # also the long studies (Pareto fronts, RotorPy: about 40 min)
    python docs/figures.py --check          # recompute what each figure was drawn from; fail if stale

docs/figures.json holds, per figure, the command that draws it and a digest of the numbers it
shows (rounded to 6 significant digits, so the digest does not depend on which engine rounded
the last bit) or, for a study too long to recompute in a test, of the defaults it starts from.
tests/docs/test_docs_figures.py runs --check: a figure drawn with other defaults fails CI until it is
redrawn.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
RECORD = DOCS / "figures.json"


def digest(*arrays, digits: int = 6) -> str:
    h = hashlib.sha256()
    for a in arrays:
        a = np.asarray(a, dtype=float)
        h.update(np.array2string(a, precision=digits, floatmode="fixed", threshold=sys.maxsize,
                                 formatter={"float_kind": lambda v: f"{v:.{digits}g}"}).encode())
    return h.hexdigest()[:16]


def defaults_digest(preset: str = "robust") -> str:
    """What a long study starts from: every default controller's parameters in `preset`."""
    import quadsmc as q

    return digest(*[np.concatenate([np.ravel(v) for v in _values(q.default_controller(k, preset))])
                    for k in q.PAPER_KINDS])


def _values(ctl):
    out = []
    for law in (ctl.position, ctl.attitude):
        for v in law.to_dict().values():
            if isinstance(v, (int, float)) or hasattr(v, "__len__") and not isinstance(v, str):
                out.append(np.asarray(v, dtype=float))
    return out


# --- the figures: (data, draw) per name; data() is what the digest covers ----------------------

def fig4_data():
    import quadsmc as q

    res = {k: q.simulate(q.Scenario.paper(), q.default_controller(k), log_every=100) for k in q.PAPER_KINDS}
    return res, digest(*[r.error[:, :3] for r in res.values()])


def fig4_draw(res, out: Path) -> Path:
    import quadsmc as q
    from quadsmc import report

    with tempfile.TemporaryDirectory() as tmp:
        report.figures(res, Path(tmp), q.Scenario.paper().disturbance.t_on)
        shutil.copy(Path(tmp) / "fig4_position_errors.png", out)
    return out


def mc_data():
    import quadsmc as q

    table = q.montecarlo(q.Scenario.paper(), controllers={k: q.default_controller(k, "robust") for k in q.PAPER_KINDS},
                         n=100, seed=0, workers=2, progress=False)  # the ideal-loop sets the studies page describes
    return table, digest(*[table[f"max_disturbance_error_{c}"].to_numpy() for c in ("x", "y", "z")])


def mc_draw(table, out: Path) -> Path:
    from quadsmc import report

    with tempfile.TemporaryDirectory() as tmp:
        report.montecarlo_figures(table, Path(tmp), ["mass", "Ixx", "Iyy", "Izz", "steady_wind"])
        shutil.copy(Path(tmp) / "mc_disturbance_error.png", out)
    return out


def curves_data():
    import quadsmc as q
    from quadsmc import robust

    ctls = {k: q.default_controller(k, "robust") for k in q.PAPER_KINDS}  # the verdict's ideal-loop sets
    c = robust.curves(ctls, workers=2)
    return c, digest(c["max_error"].to_numpy(), c["z_offset"].to_numpy())


def curves_draw(c, out: Path) -> Path:
    from quadsmc import report

    return report.robustness_figure(c, out)


def wind_data():
    sys.path.insert(0, str(DOCS))
    import wind_study

    rows = wind_study.study()
    # the table the figure shows, to 4 digits: turbulence amplifies the engines' last-bit
    # differences to about 1e-9 relative, which 6 digits of 512 runs would sometimes see
    return rows, digest(wind_study.table(rows)[["median_mm", "p90_mm"]].to_numpy(), digits=4)


def wind_draw(rows, out: Path) -> Path:
    import wind_study

    return wind_study.draw(rows, wind_study.gust_runs(), out)


def formation_data():
    sys.path.insert(0, str(DOCS))
    import formation_study

    runs = formation_study.v_runs()
    swaps = [(formation_study.swap(True), "-", "swap, filter on"), (formation_study.swap(False), "--", "swap, filter off")]
    numbers = [[r.summary()["rms_error_mean"], r.summary()["max_error"], r.min_distance] for r in
               list(runs.values()) + [s[0] for s in swaps]]
    return (runs, swaps), digest(np.array(numbers), digits=4)


def formation_draw(value, out: Path) -> Path:
    import formation_study

    runs, swaps = value
    return formation_study.draw(runs, swaps, out)


def convergence_data():
    sys.path.insert(0, str(DOCS))
    import tuning_study

    return None, tuning_study.figure_digest()


def convergence_draw(_, out: Path) -> Path:
    import tuning_study

    return tuning_study.convergence_figure(out)


def nominal_defaults_only():
    return None, defaults_digest("nominal")


def pareto_draw(_, out: Path) -> Path:
    import subprocess

    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([sys.executable, "-m", "quadsmc", "pareto", "--out", tmp], check=True)
        shutil.copy(Path(tmp) / "pareto_settling_effort.png", out)
    return out


ROBUST_FRONTS = ["--controllers", "gftsmc,ntsmc,smc,pid", "--weights", "0.001,0.01,0.03,0.1,1", "--cold-weights", "",
                 "--independent", str(DOCS / "data" / "tune_robust_b60.json"), "--sweep-from-independent", "--sigma0", "0.03",
                 "--budget-per-parameter", "10", "--generations", "10", "--population", "24", "--held-out-draws", "64"]


def robust_defaults_only():
    return None, defaults_digest("robust")


def robust_fronts_draw(_, out: Path) -> Path:
    import subprocess

    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([sys.executable, "-m", "quadsmc", "pareto", "--robust", *ROBUST_FRONTS, "--out", tmp], check=True)
        shutil.copy(Path(tmp) / "robust_fronts.png", out)
    return out


def rotorpy_draw(_, out: Path) -> Path:
    from quadsmc import rotorpy as qr

    _, series = qr.study(rate=1000.0, preset="nominal")
    qr.study_figure(series, out)
    return out


def flight_loop_data():
    sys.path.insert(0, str(DOCS))
    import flight_loop_study

    rows = flight_loop_study.study()
    return rows, digest(rows[["max_error", "saturation_share", "hf_share"]].to_numpy(), digits=3)


def flight_loop_draw(rows, out: Path) -> Path:
    import flight_loop_study

    return flight_loop_study.draw(rows, out)


FIGURES = {
    "fig4_position_errors.png": ("quadsmc compare (its Fig. 4)", fig4_data, fig4_draw, True),
    "mc_disturbance_error.png": ("quadsmc montecarlo --n 100 --seed 0 --preset robust", mc_data, mc_draw, True),
    "robustness_curves.png": ("quadsmc robust --preset robust (its robustness curves)", curves_data, curves_draw, True),
    "wind_study.png": ("python docs/wind_study.py --figure docs/wind_study.png", wind_data, wind_draw, True),
    "flight_loop.png": ("python docs/flight_loop_study.py --figure docs/flight_loop.png", flight_loop_data, flight_loop_draw, True),
    "formation.png": ("python docs/formation_study.py --figure docs/formation.png", formation_data, formation_draw, True),
    "tuning_convergence.png": ("python docs/tuning_study.py convergence --figure docs/tuning_convergence.png "
                               "(from the tuning reports in docs/data)", convergence_data, convergence_draw, True),
    "pareto_settling_effort.png": ("quadsmc pareto (long: about 30 min; from the nominal set)", nominal_defaults_only,
                                   pareto_draw, False),
    "robust_fronts.png": ("quadsmc pareto --robust --controllers gftsmc,ntsmc,smc,pid --weights 0.001,0.01,0.03,0.1,1 "
                          "--cold-weights '' --independent docs/data/tune_robust_b60.json --sweep-from-independent "
                          "--budget-per-parameter 10 (long: about 50 min)", robust_defaults_only, robust_fronts_draw, False),
    "rotorpy_errors.png": ("python -m quadsmc.rotorpy --rate 1000 --preset nominal (about 6 min)", nominal_defaults_only,
                           rotorpy_draw, False),
}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="recompute the digests and compare with docs/figures.json")
    ap.add_argument("--all", action="store_true", help="also redraw the long studies")
    ap.add_argument("--only", help="comma-separated figure names")
    args = ap.parse_args(argv)
    record = json.loads(RECORD.read_text()) if RECORD.exists() else {}
    names = args.only.split(",") if args.only else list(FIGURES)
    stale = []
    for name in names:
        command, data, draw, quick = FIGURES[name]
        value, d = data()
        if args.check:
            if record.get(name, {}).get("digest") != d:
                stale.append(f"{name}: drawn from {record.get(name, {}).get('digest')}, the defaults now give {d}; "
                             f"redraw with `python docs/figures.py --only {name}{'' if quick else ' --all'}` ({command})")
            continue
        if not quick and not args.all and not args.only:
            print(f"{name}: skipped (a long study; --all or --only {name} redraws it)")
            continue
        draw(value, DOCS / name)
        record[name] = {"command": command, "digest": d}
        print(f"{name}: drawn ({command}), digest {d}")
    if args.check:
        for line in stale:
            print("stale: " + line)
        return 1 if stale else 0
    RECORD.write_text(json.dumps(record, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The robust tuning's evidence (docs/methods.md#input-limits, methods.md#robust-tuning): does doubling the budget change the
result, and how would the verdict read had the input limits entered as a penalty?

    python docs/tuning_study.py convergence [--draws 256] [--figure docs/tuning_convergence.png]
    python docs/tuning_study.py limits [--draws 256]
    python docs/tuning_study.py checkpoints --storage TUNE_DB     # the validation curves (about 3 min)
    python docs/tuning_study.py early [--draws 256]                # early stopping on those checkpoints
    python docs/tuning_study.py retune [--draws 256]               # 48 training draws, selection along the run

Both read the reports (tune.json) of the robust tuning runs, kept in docs/data/ because each took
one to two hours on two cores:

* ``tune_robust_b60.json``: ``quadsmc tune --robust --controllers gftsmc,ntsmc,smc,pid,stsmc,
  gftsmc_observer,smc_observer --budget-per-parameter 60 --tuner-seeds 0,1,2`` (the defaults);
* ``tune_robust_b120.json``: the same command with ``--budget-per-parameter 120`` on the same
  storage, so every CMA-ES run goes on where the 60-budget run stopped;
* ``tune_robust_penalty_b60.json``: ``quadsmc tune --robust --limits penalty --controllers
  gftsmc,ntsmc,smc,pid --budget-per-parameter 60 --tuner-seeds 0,1,2``;
* ``tune_robust_lhs48_b60.json``: the re-tuning, ``quadsmc tune --robust --controllers
  gftsmc,ntsmc,smc,pid,stsmc,smc_observer --budget-per-parameter 60 --training-draws 48
  --select validation --validation-draws 128``;
* ``tune_robust_lhs48_ipop_gftsmc_seed1.json``: its stuck GFTSMC seed 1 again, with
  ``--restarts ipop``.

``convergence`` judges the chosen tuner seed of every law at both budgets on the same held-out
draws: its robust cost J (mean + CVaR10 of the tuning cost), its change, and the verdict's winners
at each budget; it draws the best training cost against evaluations per law and tuner seed.
``checkpoints`` scores the best-so-far candidates along every run on the validation draws
(``tune_robust_checkpoints.json``), the figure's dashed lines; ``early`` judges the checkpoint of
each law that the validation draws choose. ``retune`` judges the re-tuning's final and chosen candidates against the defaults.
``limits`` judges the saturation-tuned and the penalty-tuned laws in the world each was tuned for
and the penalty-tuned ones also where the rotors saturate.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Dict, Mapping

import numpy as np

import quadsmc as q
from quadsmc import robust
from quadsmc import tune as tn
from quadsmc.report import save

DATA = Path(__file__).resolve().parent / "data"
REPORTS = {"b60": DATA / "tune_robust_b60.json", "b120": DATA / "tune_robust_b120.json",
           "penalty": DATA / "tune_robust_penalty_b60.json", "checkpoints": DATA / "tune_robust_checkpoints.json",
           "lhs48": DATA / "tune_robust_lhs48_b60.json"}


def load(name: str) -> dict:
    return json.loads(REPORTS[name].read_text())


def chosen(report: Mapping) -> Dict[str, q.Controller]:
    """The tuner seed of every variant that the validation draws chose, as a controller."""
    out = {}
    for v, rec in report["variants"].items():
        best = next(r for r in rec["runs"] if r["seed"] == rec["best_seed"])
        out[v] = tn.controller_from(v, best["values"])
    return out


def judged(controllers: Mapping[str, q.Controller], draws: int, limits: str = "saturation", workers: int = 2):
    """(verdict, J per controller, per-run costs per controller) on the verdict's held-out draws,
    every controller on the nominal model."""
    base = robust.robust_scenario(limits=limits)
    ctls = robust.nominal_models(controllers, base)
    scenarios = [d.scenario for d in robust.held_out(robust.UncertaintySet(), draws, 0, base)]
    results, costs, each = robust.judge(ctls, scenarios, workers, limits=limits, per_run=True)
    return robust.verdict(results), costs, each


def change(before, after) -> str:
    """J's relative change with its paired 95 % bootstrap interval over the held-out draws."""
    if max(max(before), max(after)) >= tn.FAILED:
        return "n/a (a run diverged)"
    c = robust.cost_change(before, after)
    return f"{c.value:+.1%} [{c.low:+.0%}, {c.high:+.0%}]"


def ranking(v, metric: str):
    """The controllers ordered by median, then 90th percentile, on one metric."""
    return sorted(v.controllers, key=lambda k: (v.median[metric][k].value, v.p90[metric][k].value))


def convergence(draws: int, workers: int = 2):
    before, after = load("b60"), load("b120")
    kinds = [k for k in after["variants"] if k in before["variants"]]
    vb, jb, cb = judged({k: c for k, c in chosen(before).items() if k in kinds}, draws, workers=workers)
    va, ja, ca = judged({k: c for k, c in chosen(after).items() if k in kinds}, draws, workers=workers)
    print(f"Budget doubling, {before['budget_per_parameter']} -> {after['budget_per_parameter']} evaluations per tuned "
          f"parameter; J on {draws} held-out draws (mean + CVaR10 of the tuning cost; 1e6: a run diverged)")
    print(f"{'controller':<17}{'seed':>5}{'->':>3}{'seed':>5}{'validation':>12}{'->':>3}{'validation':>11}"
          f"{'held-out J':>12}{'->':>3}{'held-out J':>11}{'change [95 % interval]':>26}")
    for k in kinds:
        rb, ra = before["variants"][k], after["variants"][k]
        print(f"{k:<17}{rb['best_seed']:>5}{'':>3}{ra['best_seed']:>5}{rb['held_out_cost']['best']:>12.4g}{'':>3}"
              f"{ra['held_out_cost']['best']:>11.4g}{jb[k]:>12.4g}{'':>3}{ja[k]:>11.4g}{change(cb[k], ca[k]):>26}")
    print("\nVerdict per metric at each budget: winner, and the order of the medians")
    same = True
    for m in robust.METRICS:
        rb_, ra_ = ranking(vb, m), ranking(va, m)
        same &= vb.winner[m] == va.winner[m]
        print(f"  {m:<16} {vb.winner[m]:<34} {' < '.join(rb_)}")
        print(f"  {'':<16} {va.winner[m]:<34} {' < '.join(ra_)}{'' if rb_ == ra_ else '   (order changed)'}")
    print(f"\nwinners {'unchanged' if same else 'CHANGED'} by the doubling; diverged runs "
          f"{dict(vb.diverged)} -> {dict(va.diverged)}")
    return vb, va, jb, ja


def convergence_figure(out: Path) -> Path:
    """Best training cost against evaluations per tuned parameter: one panel per law, one line per
    tuner seed, the chosen seed thick; the dotted line marks the 60-budget run that set the defaults."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter

    report = load("b120")
    first = load("b60")["budget_per_parameter"]
    checks = load("checkpoints") if REPORTS["checkpoints"].exists() else {}
    names = list(report["variants"])
    cols = 4
    rows = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.4 * cols, 2.8 * rows), squeeze=False, sharex=True)
    for ax, name in zip(axes.flat, names):
        rec = report["variants"][name]
        dim = rec["tuned_parameters"]
        finals, diverged = [], []
        for r, color in zip(rec["runs"], ("#1f77b4", "#d62728", "#2ca02c")):
            h = np.asarray(r["history"], dtype=float)
            x = np.asarray(tn.history_evaluations(dim, r["evaluations"], len(h)), dtype=float) / dim
            ok = h < tn.FAILED
            lw = 2.0 if r["seed"] == rec["best_seed"] else 1.0
            ax.semilogy(x[ok], h[ok], lw=lw, color=color, label=f"seed {r['seed']}, training")
            finals.append(h[-1])
            pts = np.asarray([row[:3] for row in checks.get(name, {}).get(str(r["seed"]), [])], dtype=float).reshape(-1, 3)
            if len(pts):
                # the last checkpoint's candidate stays the best to the end of the run
                pts = np.vstack([pts, [r["evaluations"], pts[-1, 1], pts[-1, 2]]])
                good = pts[:, 2] < tn.FAILED
                ax.semilogy(pts[good, 0] / dim, pts[good, 2], ls=(0, (3, 2)), marker="o", ms=2.5, lw=lw * 0.8,
                            color=color, label=f"seed {r['seed']}, validation")
                diverged += [(xb, color) for xb in pts[:-1][~good[:-1], 0] / dim]
        low = 0.8 * min(finals)
        top = max(12 * low, 1.6 * max(finals))
        ax.set_ylim(low, top)  # the first generations' costs (up to 1e5) would flatten the rest
        for xb, color in diverged:  # a checkpoint that diverged on a validation draw, at the top
            ax.plot(xb, top, "v", color=color, ms=5, clip_on=False)
        ax.axvline(first, color="0.6", lw=0.8, ls=":")
        ax.set_title(f"{name} ({dim} parameters)", fontsize=9)
        ax.grid(True, which="both", lw=0.3, alpha=0.5)
        ax.tick_params(labelsize=8, which="both")
        plain = FuncFormatter(lambda y, _: f"{y:g}")
        ax.yaxis.set_major_formatter(plain)
        ax.yaxis.set_minor_formatter(FuncFormatter(lambda y, _: f"{y:g}" if str(f"{y:g}")[0] in "25" else ""))
    for ax in axes.flat[len(names):]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("evaluations per tuned parameter", fontsize=8)
    for ax in axes[:, 0]:
        ax.set_ylabel("robust cost J", fontsize=8)
    axes.flat[0].legend(fontsize=6, loc="upper right", ncol=1)
    fig.suptitle("Robust tuning: the best cost J on the training scenarios (solid) and that candidate's J on the 64 "
                 "validation draws (dashed; ▼: it diverged on one)\nagainst evaluations; thick: the seed the validation "
                 "draws chose at 120; dotted line: the 60-budget run that set the defaults", fontsize=9)
    return save(fig, out, dpi=110)


def figure_digest() -> str:
    """What the figure shows, for docs/figures.json."""
    import figures

    report = load("b120")
    checks = load("checkpoints") if REPORTS["checkpoints"].exists() else {}
    return figures.digest(*[np.asarray(r["history"], dtype=float) for v in report["variants"].values()
                            for r in v["runs"]],
                          *[np.asarray([row[:3] for row in c], dtype=float) for v in checks.values() for c in v.values()])


def checkpoints(storage: str, per_run: int = 24, workers: int = 2) -> dict:
    """For every (law, tuner seed) study of the doubled run in ``storage`` (its tune.db), the
    best-so-far candidate at up to ``per_run`` points of the run, spaced evenly in the logarithm of
    the evaluations, scored on the 64 validation draws the tuner seeds are compared on: {law:
    {seed: [[evaluations, training J, validation J], ...]}}. Where the validation cost stops
    falling while the training cost still falls, more budget fits the training draws, not the set."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    url = storage if "://" in storage else f"sqlite:///{Path(storage).resolve()}"
    base = robust.robust_scenario()
    val = [d.scenario for d in robust.draws(robust.UncertaintySet(), 64, 0, base, robust.VALIDATION_STREAM)]
    report = load("b120")
    out: dict = {}
    for v, rec in report["variants"].items():
        out[v] = {}
        for r in rec["runs"]:
            study = optuna.load_study(study_name=f"{v}-seed{r['seed']}", storage=url)
            trials = sorted((t for t in study.get_trials(deepcopy=False) if t.value is not None), key=lambda t: t.number)
            picks = tn.checkpoints([(t.params, t.value) for t in trials], per_run)
            ctls = [tn.controller_from(v, p).replace(model=base.vehicle) for _, _, p in picks]
            runs = tn.run_many(ctls, val, workers)
            names = [n for n, *_ in tn.search_space(v)]
            out[v][str(r["seed"])] = [[m, j, tn.cost_of([x["metrics"] for x in rs], [x["status"] for x in rs], "cvar",
                                                         "saturation"), [p[n] for n in names]]
                                      for (m, j, p), rs in zip(picks, runs)]
            print(f"{v} seed {r['seed']}: " + ", ".join(f"{m}: {j:.3g}/{jv:.3g}" for m, j, jv, _ in out[v][str(r["seed"])][-4:]),
                  flush=True)
    return out


def early_selection(max_per_parameter: float = math.inf) -> Dict[str, tuple]:
    """Per variant, the checkpoint of the doubled run (any tuner seed, any point along it up to
    ``max_per_parameter`` evaluations per tuned parameter) with the lowest validation J: (seed,
    evaluations, validation J, controller). Choosing a run's candidate by the validation draws along
    the run, not at its end, is early stopping (quadsmc.tune.select_along_run)."""
    out = {}
    for v, seeds in load("checkpoints").items():
        names = [n for n, *_ in tn.search_space(v)]
        cap = max_per_parameter * len(names)
        jv, seed, m, values = min(((row[2], int(s), row[0], row[3]) for s, rows in seeds.items() for row in rows
                                   if row[0] <= cap), key=lambda t: (t[0], t[1], t[2]))
        out[v] = (seed, m, jv, tn.controller_from(v, dict(zip(names, values))))
    return out


def early(draws: int, workers: int = 2):
    """Early stopping judged on the held-out draws, and its own budget doubling: the validation
    draws choose among the checkpoints up to 60 evaluations per parameter, then among all up to 120."""
    half, picks = early_selection(60), early_selection()
    shipped = chosen(load("b60"))
    vs, js, cs = judged({k: shipped[k] for k in picks}, draws, workers=workers)
    vh, jh, ch = judged({k: c for k, (_, _, _, c) in half.items()}, draws, workers=workers)
    ve, je, ce = judged({k: c for k, (_, _, _, c) in picks.items()}, draws, workers=workers)
    print(f"Early stopping: each law's candidate chosen by the 64 validation draws among the checkpoints of all "
          f"three seeds, up to 60 and up to 120 evaluations per parameter, against the 60-budget defaults (final "
          f"candidates); J on {draws} held-out draws")
    print(f"{'controller':<17}{'held-out J (60)':>16}{'early<=60: at':>15}{'J':>8}{'early<=120: at':>16}{'J':>8}"
          f"{'vs defaults [95 %]':>24}{'60->120 [95 %]':>24}")
    dims = {k: len(tn.search_space(k)) for k in picks}
    for k, (seed, m, jv, _) in picks.items():
        sh, mh = half[k][0], half[k][1]
        print(f"{k:<17}{js[k]:>16.4g}{f's{sh} {mh / dims[k]:.0f}':>15}{jh[k]:>8.4g}{f's{seed} {m / dims[k]:.0f}':>16}"
              f"{je[k]:>8.4g}{change(cs[k], ce[k]):>24}{change(ch[k], ce[k]):>24}")
    print("winners (defaults -> early<=60 -> early<=120): " + "; ".join(
        f"{m} {vs.winner[m]} -> {vh.winner[m]} -> {ve.winner[m]}" for m in robust.METRICS))
    same = all(vh.winner[m] == ve.winner[m] for m in robust.METRICS)
    print(f"early stopping's doubling 60 -> 120 {'keeps every winner' if same else 'CHANGES a winner'}")
    return js, jh, je


def retuned(report: Mapping) -> Dict[str, Dict[str, q.Controller]]:
    """The two results of a run with selection along it (quadsmc tune --select validation): per
    variant, "final" (each seed's last checkpoint, the best training candidate at the end of the
    budget, the seeds compared on its validation J) and "early" (the candidate the report chose)."""
    final, early = {}, {}
    for v, rec in report["variants"].items():
        last = min(((r["checkpoints"][-1][2], r["seed"], r["checkpoints"][-1][3]) for r in rec["runs"]),
                   key=lambda t: (t[0], t[1]))
        final[v] = tn.controller_from(v, last[2])
        early[v] = tn.controller_from(v, next(r for r in rec["runs"] if r["seed"] == rec["best_seed"])["values"])
    return {"final": final, "early": early}


def retune(draws: int, workers: int = 2):
    """The re-tuning with 48 Latin-hypercube training draws, judged on the held-out draws against
    the shipped defaults (24 draws, final candidates): the final candidates of the new run, and the
    candidates its validation draws chose along each run."""
    report = load("lhs48")
    sets = retuned(report)
    shipped = {k: c for k, c in chosen(load("b60")).items() if k in report["variants"]}
    vs, js, cs = judged(shipped, draws, workers=workers)
    vf, jf, cf = judged(sets["final"], draws, workers=workers)
    ve, je, ce = judged(sets["early"], draws, workers=workers)
    print(f"Re-tuning: 48 training draws, {report['budget_per_parameter']} evaluations per parameter, "
          f"candidates chosen along each run by the validation draws; J on {draws} held-out draws")
    print(f"{'controller':<17}{'defaults (24)':>14}{'48, final':>11}{'48, early':>11}{'at evals/param':>16}"
          f"{'early vs defaults [95 %]':>27}")
    for k, rec in report["variants"].items():
        best = next(r for r in rec["runs"] if r["seed"] == rec["best_seed"])
        at = f"s{best['seed']} {best['selected_at'] / rec['tuned_parameters']:.0f}"
        print(f"{k:<17}{js[k]:>14.4g}{jf[k]:>11.4g}{je[k]:>11.4g}{at:>16}{change(cs[k], ce[k]):>27}")
    print("winners (defaults -> 48 final -> 48 early):")
    for m in robust.METRICS:
        print(f"  {m:<16} {vs.winner[m]} -> {vf.winner[m]} -> {ve.winner[m]}")
    print("diverged runs: " + ", ".join(f"{k} {vs.diverged[k]}/{vf.diverged[k]}/{ve.diverged[k]}" for k in vs.controllers))
    return js, jf, je


def limits(draws: int, workers: int = 2):
    sat = {k: c for k, c in chosen(load("b60")).items() if k in q.PAPER_KINDS}
    pen = chosen(load("penalty"))
    cases = {
        "chosen: saturation-tuned, rotors saturate": (sat, "saturation"),
        "rejected: penalty-tuned, no rotor limit": (pen, "penalty"),
        "penalty-tuned, rotors saturate": (pen, "saturation"),
    }
    out = {}
    for title, (ctls, lim) in cases.items():
        v, j, _ = judged(ctls, draws, lim, workers)
        out[title] = v
        print(f"\n== {title} ({draws} held-out draws) ==")
        print("J: " + ", ".join(f"{k} {c:.4g}" for k, c in j.items()) + "; diverged: " + str(dict(v.diverged)))
        for m in ("max_error", "z_offset", "settling_z", "tv", "peak_roll_pitch"):
            unit = robust.METRICS[m][1]
            scale, u = (1e3, "mm") if unit == "m" else (1.0, unit)
            cells = ", ".join(f"{k} {scale * v.median[m][k].value:.3g}/{scale * v.p90[m][k].value:.3g}" for k in v.controllers)
            print(f"  {m:<16} winner {v.winner[m]:<28} median/p90 {u}: {cells}")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("what", choices=("convergence", "limits", "checkpoints", "early", "retune"))
    ap.add_argument("--storage", help="with checkpoints: the doubled run's tune.db")
    ap.add_argument("--draws", type=int, default=256, help="held-out draws (default: %(default)s)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--figure", type=Path, help="with convergence: also draw this figure")
    args = ap.parse_args(argv)
    if args.what == "convergence":
        convergence(args.draws, args.workers)
        if args.figure:
            print(f"wrote {convergence_figure(args.figure)}")
    elif args.what == "checkpoints":
        if not args.storage:
            ap.error("checkpoints needs --storage, the tune.db of the doubled run")
        data = checkpoints(args.storage, workers=args.workers)
        REPORTS["checkpoints"].write_text(json.dumps(data))
        print(f"wrote {REPORTS['checkpoints']}")
    elif args.what == "early":
        early(args.draws, args.workers)
    elif args.what == "retune":
        retune(args.draws, args.workers)
    else:
        limits(args.draws, args.workers)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

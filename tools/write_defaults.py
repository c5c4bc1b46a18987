"""Writes the tuned parameters of a ``quadsmc tune`` study into defaults.hpp.

A development tool of the source checkout, not of the installed package (which never rewrites a
source file): ``quadsmc tune`` leaves its report in ``tune.json``; this script takes each kind's
chosen tuner seed from it, rebuilds the controller from the stored values and replaces that
preset's block of the header (docs/methods.md#tuning, methods.md#robust-tuning). Rebuild the
package (``pip install .``) for the new defaults to take effect.

    python tools/write_defaults.py quadsmc-tune/tune.json [more/tune.json ...] cpp/include/quadsmc/defaults.hpp

Each kind's table comes from the best of its shippable variants (tune.shipped_variants: the law, and
the law with the position loop's observer) over every report given, ranked as the seeds are
(tune.BEST_SEED_RULE); an observer variant's table carries its bandwidth as an option row
(docs/methods.md#observer-in-the-defaults). Several reports are for a study run in parts (the same
scenario, draws and cost; e.g. a part warm-started, methods.md#warm-start).

The preset is the study's: ``quadsmc tune --robust`` writes the robust block, plain ``quadsmc
tune`` the nominal one, and a study on a built-in scenario (``--scenario crazyflie``) that scenario's
pair (``crazyflie_robust``, ``crazyflie_nominal``); ``--preset`` names it for a tune.json that does
not record it.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path
from typing import Dict, Mapping, Optional, Sequence, Tuple

from quadsmc import _core
from quadsmc import tune as tn

PRESETS = tn.PRESETS
MARKERS = tn.MARKERS


def _number(v: float) -> str:
    """A table entry: six digits, or the infinity of a clamp that is absent (Mellinger's limit)."""
    return "std::numeric_limits<T>::infinity()" if v == float("inf") else f"T({v:.6g})"


def cpp_block(controllers: Mapping[str, tuple], budget_note: str, preset: str = "nominal") -> str:
    """One preset's block of defaults.hpp: a named table per law kind (tune.header_entries), from
    (controller, held-out cost[, variant]) per kind."""
    begin, end = MARKERS[preset]
    lines = [begin, f"// {budget_note}"]
    for kind in tn.SHIPPED:
        if kind not in controllers:
            continue
        ctl, cost, *rest = controllers[kind]
        variant = rest[0] if rest else kind
        what = f" ({variant})" if variant != kind else ""
        lines.append(f"template <class T> constexpr Tuned<T> {preset}_{kind}[] = {{  // held-out cost {cost:.6g}{what}")
        lines += [f'    {{"{n}", ' + ", ".join(_number(v) for v in values) + "},"
                  for n, *values in tn.header_entries(kind, ctl, variant)]
        lines.append("};")
    lines.append(end)
    return "\n".join(lines)


def write_defaults(header: Path, controllers: Mapping[str, Tuple[_core.Controller, float]], budget_note: str,
                   preset: str = "nominal") -> None:
    """Replaces the block of one preset ("robust" or "nominal") in defaults.hpp; kinds not given
    keep their lines."""
    if preset not in PRESETS:
        raise ValueError(f"preset must be one of {', '.join(PRESETS)} (got {preset!r})")
    begin, end = MARKERS[preset]
    text = header.read_text()
    pattern = re.compile(re.escape(begin) + ".*?" + re.escape(end), re.S)
    m = pattern.search(text)
    if not m:
        raise ValueError(f"{header}: no {preset.upper()} GAINS markers to replace")
    block = cpp_block(controllers, budget_note, preset)
    for kind in tn.SHIPPED:
        if kind not in controllers:
            old = re.search(rf"^template <class T> constexpr Tuned<T> {preset}_{kind}\[\] = \{{.*?^\}};$", m.group(0), re.M | re.S)
            if old:
                block = block.replace(end, old.group(0) + "\n" + end)
    header.write_text(pattern.sub(lambda _: block, text))


def _rank(run: Mapping) -> Tuple[float, int, float]:
    """tune.selection_key of a stored run (a report written before the divergence counts were kept
    ranks by its held-out cost alone)."""
    cost = float(run["held_out_cost"])
    kept = run.get("held_out_kept_cost")
    return (cost, int(run.get("validation_divergences", 0)), float(kept) if kept is not None and kept == kept else cost)


def chosen(*reports: Mapping) -> Dict[str, Tuple[_core.Controller, float, str]]:
    """Each law kind's table over one or more tune.json reports, as (controller, held-out cost, variant):
    the chosen tuner seed of each of the kind's shippable variants, the best of them by the seeds' rule."""
    candidates: Dict[str, list] = {}
    for report in reports:
        for variant, record in report.get("variants", {}).items():
            kind = tn.VARIANTS[variant].kind if variant in tn.VARIANTS else None
            if kind not in tn.SHIPPED or variant not in tn.shipped_variants(kind):  # ablations: studied, never shipped
                continue
            best = next(r for r in record["runs"] if r["seed"] == record["best_seed"])
            candidates.setdefault(kind, []).append((_rank(best), variant, best))
    out = {}
    for kind, found in candidates.items():
        _, variant, best = min(found, key=lambda c: (c[0], c[1]))
        out[kind] = (tn.controller_from(variant, best["values"]), float(best["held_out_cost"]), variant)
    return out


def note(report: Mapping, preset: str = "robust") -> str:
    """The header's line on how the study was run, from the settings tune.json records."""
    budget, seeds = report["budget_per_parameter"], ", ".join(map(str, report.get("tuner_seeds", [])))
    scenario = "the Crazyflie study's scenario" if preset.startswith("crazyflie") else "paper scenario"
    if not report.get("robust"):
        return (f"Optuna CMA-ES, {budget} evaluations per tuned parameter, tuner seeds {seeds}, {scenario} with "
                f"noise seeds {', '.join(map(str, tn.SEEDS))}; best of the seeds on held-out noise seeds "
                f"{', '.join(map(str, tn.HELD_OUT_SEEDS))}")
    flight = " in its flight loop" if "flight" in preset else ""
    tail = f" + {report['tail_draws']} of the hard corner" if report.get("tail_draws") else ""
    cost = ", chattering priced" if report.get("cost") == "chattering" else ""
    return (f"robust: Optuna CMA-ES, {budget} evaluations per tuned parameter, tuner seeds {seeds}, mean + CVaR10 over "
            f"the nominal {'Crazyflie ' if preset.startswith('crazyflie') else ''}scenario{flight} and {report['training_draws']} "
            f"training draws ({report['training_design']}){tail}, limits as "
            f"{'rotor saturation' if report['limits'] == 'saturation' else 'a peak-input penalty'}{cost}; "
            f"{'the checkpoint along each run and ' if report.get('select') == 'validation' else ''}the best of the seeds "
            f"on {report['validation_draws']} validation draws")


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("report", nargs="+", help="the tune.json of a quadsmc tune study (several: one study run in parts)")
    ap.add_argument("header", help="the defaults.hpp to update, e.g. cpp/include/quadsmc/defaults.hpp")
    ap.add_argument("--preset", choices=PRESETS, help="the block to write (default: the one tune.json records, else "
                    "robust or nominal by the study's procedure)")
    a = ap.parse_args(argv)
    try:
        reports = [json.loads(Path(r).read_text()) for r in a.report]
        report = reports[0]
        for other, path in zip(reports[1:], a.report[1:]):
            differs = [k for k in ("robust", "preset", "scenario", "cost", "training_draws", "tail_draws", "validation_draws",
                                   "limits", "budget_per_parameter") if other.get(k) != report.get(k)]
            if differs:
                raise ValueError(f"{path} is not a part of the study of {a.report[0]}: {', '.join(differs)} differ")
        controllers = chosen(*reports)
        if not controllers:
            raise ValueError(f"{', '.join(a.report)}: no law kind of {', '.join(tn.SHIPPED)} was tuned")
        preset = a.preset or report.get("preset") or tn.preset_of(bool(report.get("robust")), None)
        if preset.endswith("robust") != bool(report.get("robust")):
            raise ValueError(f"{a.report[0]} is a {'robust' if report.get('robust') else 'nominal'} study: it cannot "
                             f"become the {preset} preset")
        write_defaults(Path(a.header), controllers, note(report, preset), preset)
    except (OSError, ValueError, KeyError) as e:
        print(f"write_defaults: error: {e}", file=sys.stderr)
        return 2
    print(f"wrote the {preset} parameters of {', '.join(controllers)} into {a.header}; rebuild (pip install .) to use them")
    return 0


if __name__ == "__main__":
    sys.exit(main())

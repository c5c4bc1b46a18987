"""The disturbance observer against a mass mismatch (docs/theory.md#observer): the paper scenario with
the plant 10 % lighter than the model every controller keeps, each built-in law with and without
the position loop's observer. Prints, per law and bandwidth, the mean error over the last 3 s (the
steady offset) and the maximum error after the wind, in millimetres.

    python docs/observer_study.py [--bandwidths 0,10,20,40] [--mass-factor 0.9] [--preset nominal|robust]
"""

from __future__ import annotations

import argparse

import numpy as np

import quadsmc as q


def study(bandwidths=(0.0, 10.0, 20.0, 40.0), mass_factor=0.9, kinds=q.CONTROLLER_KINDS, preset="nominal"):
    sc = q.Scenario.paper()
    model = sc.vehicle
    plant = sc.replace(vehicle=model.replace(mass=mass_factor * model.mass))
    rows = []
    for kind in kinds:
        for w in bandwidths:
            ctl = q.default_controller(kind, preset).replace(model=model, position_observer_bandwidth=w)
            r = q.simulate(plant, ctl)
            late = r.t > sc.duration - 3.0
            offset = r.error[late, :3].mean(axis=0)
            worst = max(r.metrics["max_disturbance_error"][c] for c in ("x", "y", "z"))
            rows.append((kind, w, r.status, offset, worst))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bandwidths", default="0,10,20,40")
    ap.add_argument("--mass-factor", type=float, default=0.9)
    ap.add_argument("--preset", choices=("nominal", "robust"), default="nominal",
                    help="the set of defaults (the study's text in docs/theory.md#observer is the nominal set)")
    a = ap.parse_args()
    rows = study(tuple(float(x) for x in a.bandwidths.split(",")), a.mass_factor, preset=a.preset)
    print(f"plant mass = {a.mass_factor:g} x the model's; paper scenario, wind from 5 s; the {a.preset} defaults")
    print(f"{'law':<8}{'omega_o':>8}  {'offset x':>9}{'offset y':>9}{'offset z':>9}  {'max after wind':>14}  (mm)")
    for kind, w, status, off, worst in rows:
        o = np.round(off * 1e3, 3)
        print(f"{kind:<8}{w:>8g}  {o[0]:>9.3f}{o[1]:>9.3f}{o[2]:>9.3f}  {worst * 1e3:>14.2f}  {'' if status == 'ok' else status}")


if __name__ == "__main__":
    main()

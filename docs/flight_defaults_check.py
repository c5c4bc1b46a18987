"""What a shipped default must do in the flight loop (docs/methods.md#flight-loop-study), checked for
the laws of one or more presets on the paper vehicle:

1. hold the paper's spiral at every loop rate from 250 Hz up (the true state, rotors that saturate
   at 500 rad/s and lag 20 ms): the largest error after the wind at 250, 500, 1000, 2000 and 10000 Hz,
   held when below 10 cm;
2. at 1 kHz through the BMI088 and the error-state filter with motion capture, the same 20 ms lag:
   the share of samples at a rotor limit (below 10 %) and TV(U2 + U3) over PID's of the same preset;
3. in RotorPy (Hummingbird, aerodynamics on, 1 kHz; ``--rotorpy``): hover within 1 cm, a 1 m circle at
   0.2 Hz within 10 cm and the paper's spiral with its wind, each after a settling time.

    python docs/flight_defaults_check.py --presets robust,paper_flight_robust [--kinds gftsmc,...] [--rotorpy]

Prints one row per (preset, law) and the requirement each figure is held to.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

import quadsmc as q

sys.path.insert(0, str(Path(__file__).resolve().parent))
import flight_loop_study as fls  # noqa: E402

RATES = ("250 Hz", "500 Hz", "1000 Hz", "2000 Hz", "10000 Hz")
SATURATION_LIMIT = 0.10  # share of samples at a rotor limit
TV_FACTOR = 3.0          # "within a few times PID's"
HOLD = 0.10              # m: the track is held when the largest error after the wind stays below this
SETTLE = 3.0             # s before the RotorPy errors count
LIMITS = {"hover": 0.01, "circle": 0.10, "spiral": 0.10}  # m


def flight_loop(kinds, presets, duration: float = 10.0):
    rows = fls.study(duration, kinds=kinds, presets=presets)
    out = {}
    for ctl in dict.fromkeys(rows["controller"]):
        r = rows[rows["controller"] == ctl]
        rate = r[r["sweep"] == "control rate"].set_index("level")
        mocap = r[(r["sweep"] == "sensing") & (r["level"] == "motion capture")].iloc[0]
        out[ctl] = {"rates": {lv: (rate.loc[lv, "max_error"] if rate.loc[lv, "status"] == "ok" else math.inf) for lv in RATES},
                    "saturation": mocap["saturation_share"] if mocap["status"] == "ok" else math.inf,
                    "tv": mocap["tv_U2_U3"] if mocap["status"] == "ok" else math.inf}
    return out


def rotorpy_checks(kind: str, preset: str):
    from quadsmc import rotorpy as qr
    from rotorpy.vehicles.hummingbird_params import quad_params as hb

    out = {}
    cases = {"hover": (q.Reference(kind="hover", center=[0.0, 0.0, 1.0], yaw=0.3), (0.0, 0.0, 1.0), None),
             "circle": (q.Reference(kind="circle", amplitude=1.0, angular_rate=2 * math.pi * 0.2, climb_rate=0.0, yaw=0.0),
                        (1.0, 0.0, 0.0), None),
             "spiral": (None, (0.0, 0.0, 0.0), qr.OnsetWind(qr.paper_wind(hb), t_on=5.0))}
    for name, (ref, x0, wind) in cases.items():
        res = qr.run(kind, hb, aero=True, wind=wind, t_final=10.0, rate=1000.0, reference=ref, initial_position=x0,
                     preset=preset)
        t = res["time"]
        err = np.linalg.norm(res["state"]["x"] - res["flat"]["x"], axis=1)
        late = err[t >= SETTLE]
        out[name] = float(np.max(late)) if np.all(np.isfinite(late)) else math.inf
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--kinds", default=",".join(q.CONTROLLER_KINDS))
    ap.add_argument("--presets", default="robust")
    ap.add_argument("--rotorpy", action="store_true", help="also the RotorPy checks (about 10 s per run)")
    a = ap.parse_args()
    kinds, presets = a.kinds.split(","), a.presets.split(",")
    fl = flight_loop(kinds, presets)
    head = ["preset", "law", *[f"{r} (mm)" for r in RATES], "sat. 1 kHz mocap", "TV / PID's"]
    if a.rotorpy:
        head += [f"RotorPy {n} (mm)" for n in LIMITS]
    print(" | ".join(head))
    print(f"requirements: every rate held (error after the wind < {1e3 * HOLD:g} mm), saturation < {SATURATION_LIMIT:.0%}, TV within {TV_FACTOR:g} x PID's"
          + (", RotorPy hover < 10 mm, circle and spiral < 100 mm after 3 s" if a.rotorpy else ""))
    for p in presets:
        pid_tv = fl.get(f"pid/{p}", {}).get("tv", math.nan)
        for k in kinds:
            f = fl[f"{k}/{p}"]
            cells = [p, k] + [("lost" if not math.isfinite(v) else f"{1e3 * v:.3g}") for v in f["rates"].values()]
            cells += [f"{100 * f['saturation']:.2g} %" if math.isfinite(f["saturation"]) else "lost",
                      f"{f['tv'] / pid_tv:.3g}" if math.isfinite(f["tv"]) and pid_tv > 0 else "-"]
            ok = all(v < HOLD for v in f["rates"].values()) and f["saturation"] < SATURATION_LIMIT and (
                not pid_tv > 0 or f["tv"] <= TV_FACTOR * pid_tv)
            if a.rotorpy:
                rp = rotorpy_checks(k, p)
                cells += [("lost" if not math.isfinite(v) else f"{1e3 * v:.3g}") for v in rp.values()]
                ok = ok and all(rp[n] < LIMITS[n] for n in LIMITS)
            print(" | ".join(cells) + (" | meets all" if ok else " | fails"), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

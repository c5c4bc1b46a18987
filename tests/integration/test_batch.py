"""The SIMD batch engine (docs/design.md#batch-engine): every path this machine runs agrees with the scalar
engine lane by lane, stops a diverging run at the same sample, and gives each run a result that
does not depend on how runs were packed."""

import numpy as np
import pytest

import quadsmc as q
from quadsmc import _core

PATHS = [e["name"] for e in q.engines() if e["name"] != "scalar" and e["available"]]
KINDS = ["gftsmc", "ntsmc", "smc", "pid", "mellinger", "se3", "indi", "l1"]
# Vector math (libmvec) is accurate to a few ulp where libm rounds correctly; over 60,000 RK4 steps
# of a contracting closed loop those differences stay near 1e-12 relative in the tracking metrics
# (measured worst 3e-11), so 1e-9 holds for them. Two figures are ill-conditioned by the laws
# themselves (docs/design.md#batch-agreement): the chattering index sums |u(k+1) - u(k)| over 40,000 steps,
# and the terminal laws' fractional powers of a rate near zero (|de|^(2-p/q), |s|^rho2) have
# unbounded slope there, so a last-bit difference in a rate moves the index by up to ~4e-4
# (NTSMC, measured) and GFTSMC's start-up peak by ~6e-9; SMC and PID keep 1e-9 everywhere. The
# chattering figures of docs/methods.md#chattering-metrics (the rotor command's total variation, the attitude
# command's high-frequency power) sum the same differences and share the same tolerance.
RTOL = 1e-9
TERMINAL = {"control_variation": 2e-3, "peak_abs_U": 1e-7, "rotor_command_variation": 2e-3, "high_frequency_share": 2e-3}
# Mellinger's rate difference (ω − ω_prev)/dt divides a last-bit difference of the rates by dt = 1e-4 s
# (docs/design.md#batch-agreement): on the paper plant its tracking figures agree to about 1e-6
# (measured worst 5.7e-7, ITAE, over these nine vehicles), its chattering figures to 1e-4 (worst
# 2.1e-5, the high-frequency share of U4), and a
# rotor-limit count may move by one step (6e-4 of them); on the rigid body and for SE(3) everything
# keeps 1e-9.
MELLINGER = {"control_variation": 1e-4, "high_frequency_share": 1e-4, "rotor_command_variation": 1e-4, "saturated_steps": 2e-3,
             "saturation_share": 2e-3}
MELLINGER_RTOL = 2e-6


# The tolerances above were measured on the ideal-loop sets: the flight-loop defaults' low powers
# (k2 rho2 |s|^(rho2-1) near s = 0, docs/theory.md#gftsmc-smc-limit) amplify the engines' last-bit
# differences beyond them, so the agreement is checked on those sets, by name
PRESET = "robust"


def _rtol(kind, name):
    if kind in ("gftsmc", "ntsmc"):
        return TERMINAL.get(name, RTOL)
    if kind == "mellinger":
        return MELLINGER.get(name, MELLINGER_RTOL)
    return RTOL

pytestmark = pytest.mark.skipif(not PATHS, reason="no SIMD batch path on this machine (needs x86-64 and glibc libmvec)")


def short(plant="paper", seed=0, **kw):
    sc = q.Scenario.paper().replace(plant=plant, duration=6.0, **kw)
    return sc.replace(disturbance=sc.disturbance.replace(seed=seed))


def assert_agree(scalar, batch, kind="smc"):
    assert batch["status"] == scalar["status"] and batch["status_detail"] == scalar["status_detail"]
    assert batch["stop_time"] == scalar["stop_time"]
    for name, value in scalar["metrics"].items():
        other = batch["metrics"][name]
        if isinstance(value, dict):
            for ch, v in value.items():
                w = other[ch]
                if name == "settling_time":  # a sample index times dt: equal, or the lanes differ qualitatively
                    assert w == v or (np.isnan(v) and np.isnan(w)), (name, ch, v, w)
                else:
                    np.testing.assert_allclose(w, v, rtol=_rtol(kind, name), atol=1e-300, err_msg=f"{kind} {name}.{ch}")
        else:
            np.testing.assert_allclose(other, value, rtol=_rtol(kind, name), err_msg=name)


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("plant", ["paper", "rigid_body"])
def test_every_lane_agrees_with_the_scalar_engine(path, plant):
    # 9 runs per kind: one full pack of 8 and a partial one, each with its own seed and vehicle
    scs, ctls, kinds = [], [], []
    for kind in KINDS:
        for i in range(9):
            kinds.append(kind)
            sc = short(plant, seed=100 + i)
            scs.append(sc.replace(vehicle=sc.vehicle.replace(mass=0.65 * (1 + 0.02 * (i - 4)))))
            ctls.append(q.default_controller(kind, PRESET).replace(model=sc.vehicle))
    scalar = _core._run_batch(scs, ctls, 2, None, "scalar")
    batch = _core._run_batch(scs, ctls, 2, None, path)
    for kind, a, b in zip(kinds, scalar, batch):
        assert_agree(a, b, kind)


@pytest.mark.parametrize("path", PATHS)
def test_rotor_lag_control_rate_and_sampled_reference_agree(path):
    sc = short().replace(control_every=4)
    lagged = sc.replace(actuators=sc.actuators.replace(model="rotors", motor_time_constant=0.02))
    t = np.linspace(0.0, 6.0, 61)
    sampled = sc.replace(reference=q.Reference(kind="sampled", times=t, positions=np.c_[np.sin(t), np.cos(t), 0.3 * t]))
    scs = [lagged] * len(KINDS) + [sampled] * len(KINDS) + [lagged.replace(disturbance=lagged.disturbance.replace(seed=s)) for s in range(3)]
    kinds = KINDS * 2 + ["gftsmc"] * 3
    ctls = [q.default_controller(k, PRESET) for k in kinds]
    for kind, a, b in zip(kinds, _core._run_batch(scs, ctls, 1, None, "scalar"), _core._run_batch(scs, ctls, 1, None, path)):
        assert_agree(a, b, kind)


@pytest.mark.parametrize("path", PATHS)
def test_results_do_not_depend_on_packing(path):
    scs = [short(seed=s) for s in range(11)]
    ctls = [q.default_controller("gftsmc" if s % 3 else "smc", PRESET) for s in range(11)]
    together = _core._run_batch(scs, ctls, 2, None, path)
    alone = [_core._run_batch([s], [c], 1, None, path)[0] for s, c in zip(scs, ctls)]
    backwards = _core._run_batch(scs[::-1], ctls[::-1], 1, None, path)[::-1]
    assert together == alone == backwards  # bit for bit: each lane computes only its own run


@pytest.mark.parametrize("path", PATHS)
def test_diverging_and_short_runs_leave_their_pack_mates_alone(path):
    base = short()
    unstable = q.default_controller("smc", PRESET)
    unstable = unstable.replace(attitude=unstable.attitude.replace(c=[1e6, 1e6, 1e6], k=[1e6, 1e6, 1e6]))
    tight = base.replace(bounds=base.bounds.replace(max_position=1.05))  # leaves the bounds on the spiral
    runs = [(base, q.default_controller("smc", PRESET)), (base, unstable), (tight, q.default_controller("smc", PRESET)),
            (base.replace(duration=2.5), q.default_controller("smc", PRESET)), (base, q.default_controller("smc", PRESET))]
    scs, ctls = [r[0] for r in runs], [r[1] for r in runs]
    scalar = _core._run_batch(scs, ctls, 1, None, "scalar")
    batch = _core._run_batch(scs, ctls, 1, None, path)
    assert [r["status"] for r in scalar] == ["ok", "diverged", "diverged", "ok", "ok"]
    assert scalar[3]["stop_time"] == 2.5
    for a, b in zip(scalar, batch):
        assert_agree(a, b)
    # the healthy lanes are exactly what they are without the failing mates
    assert batch[0] == batch[4] == _core._run_batch([base], [q.default_controller("smc", PRESET)], 1, None, path)[0]


def test_auto_picks_the_widest_path_and_the_environment_can_force_one(monkeypatch):
    monkeypatch.delenv("QUADSMC_SIMD", raising=False)
    assert q.engine() == PATHS[-1]  # paths are listed narrowest first
    monkeypatch.setenv("QUADSMC_SIMD", "scalar")
    assert q.engine() == "scalar"
    monkeypatch.setenv("QUADSMC_SIMD", PATHS[0])
    assert q.engine() == PATHS[0]
    assert q.engine("scalar") == "scalar"  # an explicit engine wins over the variable
    monkeypatch.setenv("QUADSMC_SIMD", "sse9")
    with pytest.raises(ValueError, match="QUADSMC_SIMD must be 'auto', 'scalar', 'baseline', 'avx2' or 'avx512'"):
        q.engine()


def test_a_single_run_takes_the_avx2_kernel_unless_told_otherwise(monkeypatch):
    """simulate()'s "auto" prefers the AVX2 kernel (faster for one vehicle than the AVX-512 build,
    docs/design.md#channel-packs); QUADSMC_SIMD or engine= still choose. The result names the kernel that
    ran (the AVX2 and AVX-512 builds give the same bits here, so the states cannot tell them apart),
    and a run that falls back to the scalar engine is that engine's, bit for bit."""
    monkeypatch.delenv("QUADSMC_SIMD", raising=False)
    available = {e["name"] for e in q.engines() if e["available"] and e["single_run"]}
    expected = "avx2" if "avx2" in available else (max(available, key=PATHS.index) if available else "scalar")
    assert q.engine(single_run=True) == expected
    sc, ctl = short(), q.default_controller("gftsmc", PRESET)
    assert q.simulate(sc, ctl, log_every=100).engine == expected
    assert q.simulate(sc, ctl, log_every=100, engine="scalar").engine == "scalar"
    if "avx512" in available:
        assert q.simulate(sc, ctl, log_every=100, engine="avx512").engine == "avx512"
        monkeypatch.setenv("QUADSMC_SIMD", "avx512")
        assert q.engine(single_run=True) == "avx512"
        assert q.simulate(sc, ctl, log_every=100).engine == "avx512"
    monkeypatch.setenv("QUADSMC_SIMD", "baseline")  # no single-run entry in the 2-lane kernel
    assert q.engine(single_run=True) == "scalar"
    fallback = q.simulate(sc, ctl, log_every=100)
    assert fallback.engine == "scalar"
    np.testing.assert_array_equal(fallback.state, q.simulate(sc, ctl, log_every=100, engine="scalar").state)
    if expected != "scalar":  # and the kernels do differ from the scalar engine, by rounding
        monkeypatch.delenv("QUADSMC_SIMD")
        assert not np.array_equal(q.simulate(sc, ctl, log_every=100).state, fallback.state)


def test_bad_engine_names_the_parameter_and_the_choices():
    with pytest.raises(ValueError, match="engine must be one of"):
        q.montecarlo(short(), n=1, engine="gpu", progress=False)
    assert all(e["detail"] == "ok" for e in q.engines() if e["available"])
    missing = [e for e in q.engines() if not e["available"]]
    for e in missing:  # a path this CPU or build lacks says why (none on an AVX-512 machine)
        with pytest.raises(ValueError, match=f"engine '{e['name']}' cannot run here"):
            q.engine(e["name"])


def test_montecarlo_tables_of_the_engines_agree():
    kw = dict(controllers={k: q.default_controller(k, PRESET) for k in KINDS}, n=3, seed=5, progress=False)
    scalar = q.montecarlo(short(), engine="scalar", **kw)
    batch = q.montecarlo(short(), **kw)
    numeric = [c for c in scalar.columns if scalar[c].dtype.kind == "f" and not c.startswith(tuple(TERMINAL))]
    np.testing.assert_allclose(batch[numeric].to_numpy(), scalar[numeric].to_numpy(), rtol=RTOL)
    assert (batch["status"] == scalar["status"]).all()


def test_single_runs_take_the_channel_packs_and_agree_with_the_scalar_engine():
    """simulate() on an AVX2 or AVX-512 kernel (the laws' three channels as one pack) against the
    scalar engine: states to 1e-9 m, tracking metrics to 1e-9 relative, inputs to 1e-6 N (the
    terminal laws' |s|^rho2 near s = 0 magnifies rounding there, docs/design.md#batch-agreement)."""
    wide = [e for e in q.engines() if e["available"] and e["width"] >= 4]
    if not wide:
        pytest.skip("no AVX2 kernel here: simulate() runs on the scalar engine")
    assert all(e["single_run"] for e in wide)
    for plant in ("paper", "rigid_body"):
        for kind in KINDS:
            sc, ctl = short(plant), q.default_controller(kind, PRESET)
            a = q.simulate(sc, ctl, log_every=50, engine="scalar")
            b = q.simulate(sc, ctl, log_every=50)
            np.testing.assert_allclose(b.state, a.state, rtol=0, atol=1e-9)
            np.testing.assert_allclose(b.U, a.U, rtol=0, atol=1e-6)
            assert_agree({"status": a.status, "status_detail": a.status_detail, "stop_time": a.stop_time, "metrics": a.metrics},
                         {"status": b.status, "status_detail": b.status_detail, "stop_time": b.stop_time, "metrics": b.metrics}, kind)
    with pytest.raises(ValueError, match="engine must be one of"):
        q.simulate(short(), engine="fast")


@pytest.mark.parametrize("path", PATHS)
def test_wind_switching_off_the_step_grid_agrees(path):
    """The batch engine refreshes a lane's held wind only when it can change (docs/design.md#one-definition):
    start, end and noise hold times that are not multiples of dt, mixed in one pack, give the
    scalar engine's runs."""
    base = short()
    timings = [(0.4321, 3.3, 0.0137), (0.0, float("inf"), 0.01), (1.00005, 1.5, 0.00333), (2.0, 2.0, 0.01),
               (0.25, 5.5, 0.5), (5.0, float("inf"), 0.01)]
    scs = [base.replace(disturbance=base.disturbance.replace(t_on=a, t_off=b, sample_time=c, seed=i, sigma_position=0.5))
           for i, (a, b, c) in enumerate(timings)]
    scs.append(base.replace(disturbance=base.disturbance.replace(enabled=False)))
    ctls = [q.default_controller("smc", PRESET)] * len(scs)
    for a, b in zip(_core._run_batch(scs, ctls, 1, None, "scalar"), _core._run_batch(scs, ctls, 1, None, path)):
        assert_agree(a, b, "smc")


def test_a_run_whose_rotor_speeds_overflow_mid_run_stops_at_the_same_sample_in_every_engine():
    """A thrust coefficient so small that the rotor speeds of inverse mixing overflow once a
    downward wind asks for more thrust (at 0.52 s): the controller's command is refused mid-run,
    and the batch engine stops the lane at the last valid sample, as the scalar engine does."""
    sc = q.Scenario.paper().replace(vehicle=q.QuadParams(thrust_coeff=1e-308), duration=1.0,
                                    reference=q.Reference(kind="hover", yaw=0.0),
                                    disturbance=q.Disturbance(t_on=0.5, steady_position=[0, 0, -3.0], sigma_position=0.0))
    scalar = q.simulate(sc, q.default_controller("smc", PRESET), log_every=1000, engine="scalar")
    assert scalar.status == "diverged" and 0.5 < scalar.stop_time < 0.6
    for engine in [e["name"] for e in q.engines() if e["available"]]:
        t = q.montecarlo(sc, {"smc": q.default_controller("smc", PRESET)}, n=1, perturb={}, progress=False, engine=engine)
        assert t["status"][0] == "diverged" and t["status_detail"][0] == scalar.status_detail, engine
        assert t["stop_time"][0] == scalar.stop_time, engine

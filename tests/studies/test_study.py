"""Robustness studies: reproducible Monte Carlo and sweeps over threads, executors and
a real Dask LocalCluster of two worker processes; bad input before any run starts."""

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pandas as pd
import pytest

import quadsmc as q

SHORT = q.Scenario.paper().replace(duration=6.0, dt=2e-4)


def test_montecarlo_rows_inputs_and_metrics():
    # the scalar engine is simulate() run by run, so a row equals a direct simulation exactly
    # (the batch engine's agreement is tests/integration/test_batch.py's subject)
    t = q.montecarlo(SHORT, controllers=["gftsmc", "smc"], n=5, seed=3, progress=False, engine="scalar")
    assert len(t) == 10 and list(t["controller"][:2]) == ["gftsmc", "smc"]
    for col in ("run", "seed", "mass", "Ixx", "steady_wind", "status", "settling_time_x", "max_disturbance_error_z",
                "rmse_yaw", "peak_rotor_speed"):
        assert col in t.columns
    # the same draw and the same noise seed for every controller of a run
    for _, g in t.groupby("run"):
        assert g["mass"].nunique() == 1 and g["seed"].nunique() == 1
    # draws within the default +-20 % of the nominal mass
    assert np.all(np.abs(t["mass"] / 0.65 - 1) <= 0.2)
    # one row equals a direct simulation of the drawn scenario with the nominal-model controller
    row = t.iloc[3]
    sc = SHORT.replace(vehicle=SHORT.vehicle.replace(mass=row["mass"], Ixx=row["Ixx"], Iyy=row["Iyy"], Izz=row["Izz"]),
                       disturbance=SHORT.disturbance.replace(seed=int(row["seed"]),
                                                             steady_position=SHORT.disturbance.steady_position * row["steady_wind"]))
    ctl = q.default_controller(row["controller"]).replace(model=SHORT.vehicle)
    direct = q.simulate(sc, ctl, log_every=sc.steps, engine="scalar").metrics
    assert row["max_disturbance_error_x"] == direct["max_disturbance_error"]["x"]
    assert row["settling_time_y"] == direct["settling_time"]["y"]


def test_same_call_same_table_whatever_the_workers_or_executor():
    kw = dict(controllers=["gftsmc", "pid"], n=6, seed=11, progress=False)
    one = q.montecarlo(SHORT, workers=1, **kw)
    two = q.montecarlo(SHORT, workers=2, **kw)
    with ThreadPoolExecutor(2) as ex:
        pooled = q.montecarlo(SHORT, executor=ex, chunk_size=2, **kw)
    pd.testing.assert_frame_equal(one, two)
    pd.testing.assert_frame_equal(one, pooled)
    other = q.montecarlo(SHORT, workers=2, **{**kw, "seed": 12})
    assert not other["mass"].equals(one["mass"])


def test_dask_local_cluster_gives_the_single_process_table():
    distributed = pytest.importorskip("distributed")
    kw = dict(controllers=["gftsmc", "smc"], n=8, seed=5, progress=False)
    local = q.montecarlo(SHORT, **kw)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            assert len(client.scheduler_info()["workers"]) == 2
            spread = q.montecarlo(SHORT, executor=client.get_executor(), chunk_size=3, **kw)
    pd.testing.assert_frame_equal(local, spread)


def test_sweep_is_full_factorial_and_matches_direct_runs():
    grid = {"position.phi": [0.05, 0.2], "disturbance.sigma_position": [0.0, 0.4]}
    t = q.sweep(SHORT, grid, controllers=["smc"], progress=False, engine="scalar")  # exact: see above
    assert len(t) == 4 and set(t["position.phi"]) == {0.05, 0.2}
    ctl = q.default_controller("smc")
    ctl = ctl.replace(position=ctl.position.replace(phi=0.2), model=SHORT.vehicle)
    sc = SHORT.replace(disturbance=SHORT.disturbance.replace(sigma_position=0.4))
    direct = q.simulate(sc, ctl, log_every=sc.steps, engine="scalar").metrics
    row = t[(t["position.phi"] == 0.2) & (t["disturbance.sigma_position"] == 0.4)].iloc[0]
    assert row["rmse_x"] == direct["rmse"]["x"]
    # a thinner boundary layer rejects the wind better (SMC's e_ss is proportional to Phi)
    e = t.groupby("position.phi")["max_disturbance_error_x"].mean()
    assert e[0.05] < e[0.2]


def test_sweep_over_controllers_and_wind():
    t = q.sweep(SHORT, {"controller": ["gftsmc", "pid"], "disturbance.steady_position": [0.5, 2.0]}, progress=False)
    assert len(t) == 4 and set(t["controller"]) == {"gftsmc", "pid"}
    for kind in ("gftsmc", "pid"):
        g = t[t["controller"] == kind].set_index("disturbance.steady_position")["max_disturbance_error_x"]
        assert g[2.0] > g[0.5]


def test_a_diverging_run_is_a_row_not_an_exception():
    grid = {"disturbance.steady_position": [1.0, 400.0]}
    t = q.sweep(SHORT.replace(bounds=q.DivergenceBounds(max_position=20.0)), grid, controllers=["smc"], progress=False)
    assert list(t["status"]) == ["ok", "diverged"] and t["status_detail"].iloc[1]


@pytest.mark.parametrize("call,needle", [
    (lambda: q.montecarlo(SHORT, n=0), "n must be an integer > 0"),
    (lambda: q.montecarlo(SHORT, n=-3), "n must be an integer > 0"),
    (lambda: q.montecarlo(SHORT, perturb={"weight": q.Uniform(0.1)}), "unknown key 'weight'"),
    (lambda: q.montecarlo(SHORT, perturb={"mass": q.Normal(0.05)}), "a Normal can make mass negative"),
    (lambda: q.montecarlo(SHORT, perturb={"Ixx": q.Uniform(1.5)}), "can make Ixx <= 0"),
    (lambda: q.montecarlo(SHORT, perturb={"mass": q.Choice([0.6, -0.1])}), "Choice value -0.1 is not allowed"),
    (lambda: q.montecarlo(SHORT, perturb={"mass": 0.2}), "must be Uniform(fraction), Normal(sigma) or Choice"),
    (lambda: q.montecarlo(SHORT, workers=0), "workers must be an integer in [1, 256]"),
    (lambda: q.montecarlo(SHORT, controllers=["lqr"]), "kind must be one of"),
    (lambda: q.sweep(SHORT, {}), "grid must map at least one key"),
    (lambda: q.sweep(SHORT, {"vehicle.weight": [1.0]}), "QuadParams has no parameter 'weight'"),
    (lambda: q.sweep(SHORT, {"position.alpha": [1.0]}, controllers=["smc"]), "SMC has no gain 'alpha'"),
    (lambda: q.sweep(SHORT, {"dt": []}), "must be a non-empty list"),
    (lambda: q.sweep(SHORT, {"vehicle.mass": [0.65, -1.0]}), "QuadParams.mass must be finite and > 0"),
])
def test_bad_input_is_a_value_error_before_any_run(call, needle):
    with pytest.raises(ValueError) as info:
        call()
    assert needle in str(info.value)


def test_a_law_gain_in_a_sweep_applies_to_the_laws_that_have_it_and_says_so():
    sc = q.Scenario.paper().replace(duration=1.0)
    t = q.sweep(sc, grid={"position.phi": [0.2, 0.4], "dt": [1e-4]}, controllers=["smc", "pid"], progress=False)
    assert len(t) == 4
    smc, pid = t[t["controller"] == "smc"], t[t["controller"] == "pid"]
    assert set(smc["not_applied"]) == {""} and set(pid["not_applied"]) == {"position.phi"}
    assert smc["rmse_x"].nunique() == 2  # phi changed the SMC runs
    assert pid["rmse_x"].nunique() == 1  # and not the PID ones
    with pytest.raises(ValueError, match="has no gain 'kp'"):
        q.sweep(sc, grid={"position.kp": [1.0]}, controllers=["smc"], progress=False)


def test_uniform_draws_spread_both_ways_around_the_nominal_value():
    sc = q.Scenario.paper().replace(duration=0.02)
    t = q.montecarlo(sc, ["smc"], n=60, seed=2, progress=False,
                     perturb={"mass": q.Uniform(0.2), "steady_wind": q.Choice([0.5, 1.5])})
    m, nominal = t["mass"].to_numpy(), sc.vehicle.mass
    assert np.all(m >= 0.8 * nominal) and np.all(m <= 1.2 * nominal)
    assert m.min() < 0.9 * nominal and m.max() > 1.1 * nominal  # both sides of the nominal
    assert abs(m.mean() / nominal - 1) < 0.05
    assert set(t["steady_wind"]) == {0.5, 1.5}


def test_a_monte_carlo_of_wind_as_physics_gives_every_run_its_own_turbulence():
    """Turbulence, gust and drag drawn per run: each run its own turbulence seed (the same for
    every controller of the run), and a row equals a direct simulation of the drawn scenario."""
    base = SHORT.replace(vehicle=SHORT.vehicle.replace(air_drag_linear=0.2, air_drag_quadratic=0.02),
                         wind=q.Wind(steady=[2.0, 0.0, 0.0], turbulence="light", gust=True, gust_amplitude=[0.0, 3.0, 0.0],
                                     gust_start=4.0))
    perturb = {"steady_air": q.Uniform(0.5), "turbulence": q.Choice([3.0, 10.0]), "gust_amplitude": q.Uniform(0.5),
               "gust_start": q.Choice([3.5, 4.5]), "air_drag_linear": q.Uniform(0.5)}
    t = q.montecarlo(base, controllers=["gftsmc", "smc"], n=4, seed=5, perturb=perturb, progress=False, engine="scalar")
    assert t["wind_seed"].nunique() == 4 and not (t["wind_seed"] == t["seed"]).any()
    for _, g in t.groupby("run"):
        assert g["wind_seed"].nunique() == 1 and g["turbulence"].nunique() == 1
    assert set(t["turbulence"]) <= {3.0, 10.0} and np.all(np.abs(t["air_drag_linear"] / 0.2 - 1) <= 0.5)
    row = t.iloc[5]
    w = base.wind
    sc = base.replace(vehicle=base.vehicle.replace(air_drag_linear=row["air_drag_linear"]),
                      disturbance=base.disturbance.replace(seed=int(row["seed"])),
                      wind=w.replace(steady=np.asarray(w.steady) * row["steady_air"], turbulence=row["turbulence"],
                                     gust_amplitude=np.asarray(w.gust_amplitude) * row["gust_amplitude"],
                                     gust_start=row["gust_start"], seed=int(row["wind_seed"])))
    ctl = q.default_controller(row["controller"]).replace(model=SHORT.vehicle)
    direct = q.simulate(sc, ctl, log_every=sc.steps, engine="scalar").metrics
    assert row["max_disturbance_error_y"] == direct["max_disturbance_error"]["y"]
    other = q.simulate(sc.replace(wind=sc.wind.replace(seed=int(row["wind_seed"]) + 1)), ctl, log_every=sc.steps,
                       engine="scalar").metrics
    assert other["max_disturbance_error"]["y"] != direct["max_disturbance_error"]["y"]  # the seed matters
    # without turbulence the table has no wind seed and the noise seeds are those of before
    calm = q.montecarlo(SHORT, controllers=["smc"], n=3, seed=5, progress=False, engine="scalar")
    assert "wind_seed" not in calm.columns and list(calm["seed"]) == list(t["seed"][::2][:3])
    with pytest.raises(ValueError, match="turbulence"):
        q.montecarlo(base, n=2, perturb={"turbulence": q.Normal(1.0)}, progress=False)

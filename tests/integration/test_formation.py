"""Formation flight (docs/methods.md#formation): the safety filter's projection against the variational
characterisation of a projection, one vehicle against simulate(), consensus and leader–follower
against what their definitions imply, the separation guarantee in a crossing swap, and the
reports of violations and infeasibility."""

import numpy as np
import pytest

import quadsmc as q
from quadsmc import _core
from quadsmc import swarm as F

CALM = q.Scenario.paper().replace(duration=6.0, disturbance=q.Disturbance(enabled=False))


def test_the_projection_is_the_closest_point_of_the_constraints():
    """A point u of a convex set C is the projection of u0 onto C iff (u0 − u)·(v − u) ≤ 0 for every
    v in C: checked against points of C sampled at random, for random constraint sets."""
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(300):
        m = int(rng.integers(1, 9))
        a = rng.normal(size=(m, 3))
        inside = rng.normal(size=3)  # a point of C: the constraints are built to contain it
        b = a @ inside - rng.uniform(0, 1, m)
        u0 = rng.normal(size=3) * 3
        u = _core._formation_project(u0, a.tolist(), b.tolist())
        assert u is not None
        assert np.all(a @ u >= b - 1e-8)
        v = inside + rng.normal(size=(400, 3))
        v = v[np.all(v @ a.T >= b, axis=1)]
        assert np.all((v - u) @ (u0 - u) <= 1e-8 * (1 + np.linalg.norm(u0 - u)))
        if np.all(a @ u0 >= b):
            np.testing.assert_array_equal(u, u0)  # nothing to do: the nominal command is kept exactly
        checked += len(v)
    assert checked > 10000
    # an empty set: u ≥ 1 and u ≤ −1 on one axis
    assert _core._formation_project([0, 0, 0], [[1, 0, 0], [-1, 0, 0]], [1.0, 1.0]) is None


def test_a_formation_of_one_flies_what_simulate_flies():
    slot = np.array([[0.3, -0.2, 0.1]])
    sc = q.Scenario.paper().replace(duration=4.0)
    r = F.formation(slot, scenario=sc, safety_filter=False, log_every=100)
    x0 = np.array(sc.initial_state)
    x0[:3] += slot[0]
    seed = F.np.random.SeedSequence([0, 0x466F726D]).spawn(1)[0].generate_state(2, dtype=np.uint64) >> np.uint64(1)
    alone = sc.replace(initial_state=x0, reference=sc.reference.replace(center=slot[0]),
                       disturbance=sc.disturbance.replace(seed=int(seed[0])))
    ctl = q.default_controller("gftsmc").replace(model=sc.vehicle)
    direct = q.simulate(alone, ctl, log_every=100, engine="scalar")
    np.testing.assert_allclose(r.positions[:, 0, :], direct.state[:, :3], rtol=0, atol=1e-9)
    assert r.metrics[0]["itae"]["x"] == pytest.approx(direct.metrics["itae"]["x"], rel=1e-6)


def test_consensus_shares_one_vehicles_error_with_its_neighbours():
    """One vehicle 10 % heavier than every model, on a chain: alone, its steady z error differs from
    the others'; the coupling −κ Σ (e_i − e_j) pulls its neighbour towards it and it towards the
    neighbour, more the larger κ, while the Laplacian term, which sums to zero, leaves the
    vehicles' mean error where it was."""
    base = q.Scenario.paper().replace(duration=8.0)
    heavy = [base.vehicle.replace(mass=base.vehicle.mass * 1.1)] + [base.vehicle] * 4

    def steady(kappa):
        r = F.formation("line", 5, scenario=base, vehicles=heavy, coupling=kappa, graph_kind="chain", safety_filter=False,
                        controllers=q.default_controller("gftsmc", "robust"))  # the law alone: an observer removes the offset
        late = r.t >= 5.0
        return (r.positions[late] - r.slot_positions[late])[:, :, 2].mean(axis=0)

    e = {k: steady(k) for k in (0.0, 10.0, 20.0)}
    gap = {k: e[k][1] - e[k][0] for k in e}
    assert gap[0.0] > 5e-3  # alone, the heavy vehicle sits 5+ mm apart from its neighbour
    assert gap[0.0] > gap[10.0] > gap[20.0] and gap[20.0] < 0.85 * gap[0.0]
    assert abs(e[20.0].mean() - e[0.0].mean()) < 0.2 * (gap[0.0] - gap[20.0])  # the mean barely moves


def test_followers_keep_their_offset_from_the_leader():
    """Leader–follower on a tree (0 leads 1 and 2; 3 follows 1): a follower's reference is its
    leader's position plus the slots' difference, so in calm air with identical vehicles each
    follower's offset from its leader converges to that difference."""
    slots = F.shape("v", 4, 0.6)
    r = F.formation(slots, scenario=CALM, strategy="leader_follower", leader=[-1, 0, 0, 1], safety_filter=False,
                    controllers=q.default_controller("gftsmc", "robust"))  # settled by 4 s (the default settles in about 3)
    late = r.t >= 4.0
    for i, L in ((1, 0), (2, 0), (3, 1)):
        offset = r.positions[late, i] - r.positions[late, L]
        np.testing.assert_allclose(offset, np.broadcast_to(slots[i] - slots[L], offset.shape), atol=2e-3)
    assert r.rms_error[3] > r.rms_error[0]  # errors add down the tree


def crossing_swap(**kw):
    grid = F.shape("grid", 15, 0.5, columns=5)
    mirror = grid * [-1, -1, 1]  # every straight path crosses the centre
    sc = q.Scenario.paper().replace(reference=q.Reference(kind="hover", center=[0, 0, 1.0], yaw=0.0),
                                    disturbance=q.Disturbance(enabled=False), duration=5.0,
                                    initial_state=np.r_[0, 0, 1.0, np.zeros(9)])
    return F.formation(mirror, scenario=sc, initial_positions=grid + [0, 0, 1.0], graph_kind="complete", coupling=0.0,
                       metrics_from=4.0, **kw)


@pytest.mark.slow
def test_the_safety_filter_keeps_every_pair_apart_in_a_crossing_swap():
    safe = crossing_swap()
    assert safe.violations == 0 and safe.min_distance >= safe.d_min
    assert safe.formation_time < 4.0 and np.all(safe.max_error < 0.05)  # and the swap completes (no deadlock)
    assert "no pair closer than d_min" in safe.message()
    blind = crossing_swap(safety_filter=False)
    assert blind.violations > 0 and blind.min_distance < 0.05  # without it they fly through each other
    assert f"vehicles {blind.min_pair[0]} and {blind.min_pair[1]}" in blind.message()


def test_a_violation_and_an_infeasible_filter_are_reported_with_when():
    """Two vehicles started closer than d_min: the separation is below d_min from t = 0 and the run
    says so; an acceleration box too small to separate them in time makes the filter infeasible,
    and the first such sample is reported."""
    slots = np.array([[0.0, -0.5, 0.0], [0.0, 0.5, 0.0]])
    start = np.array([[0.0, -0.1, 1.0], [0.0, 0.1, 1.0]])
    sc = CALM.replace(reference=q.Reference(kind="hover", center=[0, 0, 1.0], yaw=0.0), duration=2.0,
                      initial_state=np.r_[0, 0, 1.0, np.zeros(9)])
    r = F.formation(slots, scenario=sc, initial_positions=start, d_min=0.3, accel_limit=0.1)
    assert r.violations >= 1 and r.min_time == 0.0 and r.min_distance == pytest.approx(0.2)
    assert r.infeasible_samples > 0 and r.first_infeasible_time == 0.0
    assert "had no solution" in r.message() and "t = 0.0000 s" in r.message()


def test_lost_messages_are_reproducible_by_seed():
    kw = dict(scenario=q.Scenario.paper().replace(duration=3.0), strategy="consensus", coupling=2.0, drop_probability=0.5,
              safety_filter=False, graph_kind="ring")
    a, b, c = F.formation("circle", 4, seed=1, **kw), F.formation("circle", 4, seed=1, **kw), F.formation("circle", 4, seed=2, **kw)
    np.testing.assert_array_equal(a.positions, b.positions)
    assert not np.array_equal(a.positions, c.positions)
    late = F.formation("circle", 4, seed=1, delay_samples=50, **{**kw, "drop_probability": 0.0})
    assert np.all(np.isfinite(late.positions)) and set(late.status) == {"ok"}


def test_shapes_and_graphs():
    v = F.shape("v", 5, 0.5)
    assert np.linalg.norm(v[1] - v[0]) == pytest.approx(0.5) and np.linalg.norm(v[3] - v[1]) == pytest.approx(0.5)
    np.testing.assert_allclose(v.mean(axis=0), 0, atol=1e-12)
    c = F.shape("circle", 100, 0.5)
    chord = np.linalg.norm(c[1] - c[0])
    assert 0.499 < chord < 0.5  # the arc is 0.5 m
    g = F.graph("nearest", 5, k=2, slots=v)
    assert all(i in g[j] for i in range(5) for j in g[i])  # undirected
    assert F.graph("ring", 4) == [[1, 3], [0, 2], [1, 3], [0, 2]]


@pytest.mark.parametrize("call,needle", [
    (lambda: F.formation("v", 3, d_min=-1.0), r"formation\.d_min must be in \[0, 100\] m"),
    (lambda: F.formation("v", 3, graph_kind=[[1], [], [1]]), r"formation\.neighbours must be an undirected graph"),
    (lambda: F.formation("v", 3, strategy="leader_follower", leader=[1, 2, 0]), r"formation\.leader must be a tree"),
    (lambda: F.formation("v", 3, drop_probability=1.0), r"formation\.drop_probability must be in \[0, 1\)"),
    (lambda: F.formation(np.zeros((3, 2))), r"slots must be a shape name"),
    (lambda: F.formation("hexagon", 3), r"shape must be one of line, v, grid, circle"),
    (lambda: F.formation("v", 3, controllers=["gftsmc", "smc"]), r"controllers must be one value or one per vehicle \(3\)"),
    (lambda: F.formation("v", 3, strategy="flock"), r"strategy must be one of consensus, leader_follower"),
])
def test_bad_formation_input_is_a_value_error_naming_it(call, needle):
    with pytest.raises(ValueError, match=needle):
        call()


SWAP_FILE = """
[simulation]
duration = 4.0
initial_state = [0, 0, 1.0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
[reference]
kind = "hover"
center = [0.0, 0.0, 1.0]
yaw = 0.0
[disturbance]
enabled = false
[controllers]
kinds = ["gftsmc", "pid"]
[formation]
slots = [[-0.5, 0.0, 0.0], [0.5, 0.0, 0.0], [0.0, 0.5, 0.0]]
initial_positions = [[0.5, 0.0, 1.0], [-0.5, 0.0, 1.0], [0.0, -0.5, 1.0]]
graph = "complete"
coupling = 0.0
d_min = 0.3
metrics_from = 3.0
"""


@pytest.mark.slow
def test_quadsmc_formation_flies_the_file_and_writes_its_results(tmp_path, run_quadsmc):
    import json

    (tmp_path / "swap.toml").write_text(SWAP_FILE)
    out = tmp_path / "out"
    p = run_quadsmc("formation", tmp_path / "swap.toml", "--out", out, "--animate")
    assert p.returncode == 0, p.stderr
    assert "gftsmc" in p.stdout and "pid" in p.stdout and "closest m" in p.stdout
    data = json.loads((out / "formation.json").read_text())
    assert set(data) == {"gftsmc", "pid"}
    assert data["gftsmc"]["violations"] == 0 and data["gftsmc"]["min_distance"] >= 0.3  # the head-on pair passes
    assert (out / "formation.png").stat().st_size > 10000 and (out / "formation.gif").stat().st_size > 10000
    # the file's [formation] is what quadsmc.formation flies
    from quadsmc import scenario_file as sf

    st = sf.loads(SWAP_FILE)
    direct = F.formation(np.array(st.formation["slots"]), scenario=st.scenario, controllers="gftsmc",
                         initial_positions=np.array(st.formation["initial_positions"]), graph_kind="complete",
                         coupling=0.0, d_min=0.3, metrics_from=3.0, log_every=0)
    assert data["gftsmc"]["min_distance"] == pytest.approx(direct.min_distance, rel=1e-12)


def test_a_bad_formation_section_is_one_line_naming_the_key(tmp_path, run_quadsmc):

    from quadsmc import scenario_file as sf

    with pytest.raises(sf.ScenarioFileError, match=r"formation.*d_mim"):
        sf.loads("[formation]\nd_mim = 0.3\n")
    with pytest.raises(sf.ScenarioFileError, match=r"safety_filter must be true or false"):
        sf.loads("[formation]\nsafety_filter = 1\n")
    (tmp_path / "bad.toml").write_text("[formation]\nd_min = -0.3\n")
    p = run_quadsmc("formation", tmp_path / "bad.toml", "--out", tmp_path / "o", "--no-figures")
    assert p.returncode != 0 and "[formation] d_min must be in [0, 100] m (got -0.3) (line" in p.stderr and "Traceback" not in p.stderr

"""Scenario files (TOML): the default file is the paper scenario, round trips, and every bad key,
type or value is an error naming the file and the key."""

from pathlib import Path

import numpy as np
import pytest

import quadsmc as q
from quadsmc import scenario_file as sf


def test_default_file_is_the_paper_scenario_with_the_default_controllers():
    study = sf.loads(sf.default_text())
    assert study.scenario == q.Scenario.paper()
    assert list(study.controllers) == ["gftsmc", "ntsmc", "smc", "pid"]
    for kind, ctl in study.controllers.items():
        assert ctl == q.default_controller(kind)


def test_round_trip_of_a_changed_study():
    s = q.Scenario.paper().replace(plant="rigid_body", dt=2e-4,
                                   disturbance=q.Disturbance(seed=5, steady_position=[0.5, -1.0, 2.0], t_off=8.0),
                                   actuators=q.Actuators(model="rotors", motor_time_constant=0.03))
    ctl = q.default_controller("smc").replace(position=q.SMC(c=[1.0, 2.0, 3.0], k=4.0), max_tilt=0.5)
    mixed = q.default_controller("gftsmc").replace(attitude=q.SMC(c=10.0, k=20.0))
    text = sf.dumps(sf.Study(s, {"smc": ctl, "gftsmc": mixed}))
    back = sf.loads(text)
    assert back.scenario == s
    assert back.controllers["smc"] == ctl and back.controllers["gftsmc"] == mixed
    assert list(back.controllers) == ["smc", "gftsmc"]


def test_super_twisting_a_composite_law_and_the_observer_round_trip():
    comp = q.Composite(surface=q.IntegralSurface(c=[3.0, 3.0, 2.5], ci=1.5, i_max=0.4),
                       reaching=q.SuperTwisting(k1=1.2, k2=[2.0, 2.0, 3.0]))
    mixed = q.default_controller("stsmc").replace(position=comp, position_observer_bandwidth=15.0)
    study = sf.Study(q.Scenario.paper(), {"stsmc": q.default_controller("stsmc"), "smc": mixed})
    back = sf.loads(sf.dumps(study))
    assert back.controllers["stsmc"] == study.controllers["stsmc"]
    assert back.controllers["smc"] == mixed and back.controllers["smc"].position.pieces == ("integral", "super_twisting")
    text = """
[controllers]
kinds = ["smc"]
[controllers.smc.position]
law = "composite"
[controllers.smc.position.surface]
kind = "linear"
c = 2.0
[controllers.smc.position.reaching]
kind = "super_twisting"
k1 = 1.0
k2 = 0.5
"""
    ctl = sf.loads(text).controllers["smc"]
    assert ctl.position == q.Composite(surface=q.LinearSurface(c=2.0), reaching=q.SuperTwisting(k1=1.0, k2=0.5))
    with pytest.raises(ValueError, match=r"controllers\.smc\.position\.reaching.*kind must be one of exponential"):
        sf.loads(text.replace('kind = "super_twisting"', 'kind = "twisting"'))
    with pytest.raises(ValueError, match="super-twisting reaching law needs a surface"):
        sf.loads(text.replace('kind = "linear"\nc = 2.0', 'kind = "nonsingular_terminal"'))
    with pytest.raises(ValueError, match=r"unknown key 'ci'"):
        sf.loads(text.replace("c = 2.0", "c = 2.0\nci = 1.0"))


def test_sampled_reference_round_trips():
    t = np.linspace(0, 4, 9)
    ref = q.Reference(kind="sampled", times=t, positions=np.column_stack([t, t**2, np.zeros_like(t)]))
    s = q.Scenario.paper().replace(reference=ref, duration=4.0)
    back = sf.loads(sf.dumps(sf.Study(s, {"pid": q.default_controller("pid")})))
    assert back.scenario == s


def test_partial_file_takes_defaults_for_what_it_leaves_out():
    study = sf.loads('[simulation]\nplant = "rigid_body"\n[disturbance]\nseed = 3\n')
    assert study.scenario == q.Scenario.paper().replace(plant="rigid_body", disturbance=q.Disturbance(seed=3))
    assert list(study.controllers) == ["gftsmc", "ntsmc", "smc", "pid"]


@pytest.mark.parametrize("text,needle", [
    ("", "the file is empty"),
    ("[simulation\nplant = 1", "not valid TOML"),
    ("[vehicle]\nmas = 0.6\n", "[vehicle] unknown key 'mas'"),
    ("[vehicle]\nmass = -0.6\n", "[vehicle] mass must be finite and > 0"),
    ("[vehicle]\nmass = \"heavy\"\n", "[vehicle] mass must be a number"),
    ("[simulation]\ndt = 0.0\n", "[simulation] dt must be finite and > 0"),
    ("[simulation]\nplant = \"full\"\n", "[simulation] plant must be one of"),
    ("[simulation]\nsteps = 3\n", "[simulation] unknown key 'steps'"),
    ("[gusts]\nc = 1\n", "unknown section [gusts]"),
    ("vehicle = 3\n", "[vehicle] must be a table"),
    ("[controllers]\nkinds = [\"lqr\"]\n", "[controllers] kinds: unknown controller 'lqr' (known: gftsmc, ntsmc, smc, pid, stsmc, mellinger, se3, indi, l1) (line 2)"),
    ("[controllers]\nkinds = []\n", "[controllers] kinds must be a non-empty list"),
    # [formation] is checked as `quadsmc formation` checks it, so a file that loads also flies
    ("[formation]\nd_min = -0.3\n", "[formation] d_min must be in [0, 100] m (got -0.3) (line 2)"),
    ("[formation]\nshape = \"vv\"\n", "[formation] shape must be one of line, v, grid, circle (got 'vv') (line 2)"),
    ("[formation]\nn = 0\n", "[formation] n must be an integer >= 1 (got 0) (line 2)"),
    ("[formation]\nstrategy = \"flock\"\n", "[formation] strategy must be one of consensus, leader_follower (got 'flock') (line 2)"),
    ("[formation]\ndrop_probability = 1.0\n", "[formation] drop_probability must be in [0, 1)"),
    ("[controllers.smc.position]\nc = 0.0\n", "[controllers.smc.position] c must be in (0, 1e6]"),
    ("[controllers.smc.position]\nalpha = 1.0\n", "[controllers.smc.position] unknown key 'alpha'"),
    ("[controllers.gftsmc.attitude]\ngamma2 = [0.5, 0.5, 1.5]\n", "[controllers.gftsmc.attitude] gamma2[2] must be in (0, 1)"),
    ("[controllers.gftsmc]\nmax_tilt = 3.0\n", "[controllers.gftsmc] controller.max_tilt must be in (0, 1.5) rad"),
    ("[controllers.pid.position]\nlaw = \"magic\"\n", "law must be one of"),
    ("format = \"other/2\"\n", "format must be 'quadsmc-scenario/1'"),
    ("[disturbance]\nseed = 1.5\n", "seed must be an integer"),
])
def test_bad_files_are_rejected_naming_the_key(text, needle):
    with pytest.raises(sf.ScenarioFileError) as info:
        sf.loads(text, "bad.toml")
    assert "bad.toml" in str(info.value) and needle in str(info.value), str(info.value)


def test_binary_and_missing_files_are_rejected(tmp_path: Path):
    p = tmp_path / "garbage.toml"
    p.write_bytes(bytes(range(256)))
    with pytest.raises(sf.ScenarioFileError, match="garbage.toml: not a UTF-8 text file"):
        sf.load(p)
    with pytest.raises(sf.ScenarioFileError, match="cannot read"):
        sf.load(tmp_path / "missing.toml")


CORPUS = Path(__file__).resolve().parents[1] / "data" / "bad_scenarios"
EXPECTED = {
    "empty.toml": "the file is empty",
    "only_comment.toml": "the file is empty",
    "duration_string.toml": "[simulation] duration must be a number (got str) (line 3)",
    "unknown_key.toml": "[vehicle] unknown key 'mas' (allowed: mass,",
    "negative_mass.toml": "[vehicle] mass must be finite and > 0 (got -1) (line 2)",
    "broken_header.toml": "not valid TOML",
    "huge_sigma.toml": "[disturbance] sigma_position must be finite and >= 0 (got inf) (line 2)",
    "gamma2_out_of_range.toml": "[controllers.gftsmc.position] gamma2 must be in (0, 1) (got 2) (line 2)",
    "section_not_table.toml": "[vehicle] must be a table",
    "sampled_without_samples.toml": "reference.kind 'sampled' needs times and positions",
    "no_controllers.toml": "kinds must be a non-empty list",
    "absurd_duration.toml": "duration must be at most 2e9 * dt (s), 2e9 steps",
    "fractional_control_every.toml": "control_every must be an integer >= 1",
    "short_initial_state.toml": "initial_state must be an array of shape (12,)",
    "binary_garbage.toml": "not a UTF-8 text file",
    "bad_utf8.toml": "not a UTF-8 text file",
    "wrong_format.toml": "format must be 'quadsmc-scenario/1'",
    "duplicate_section.toml": "not valid TOML",
}


def test_every_corpus_file_is_listed():
    assert sorted(p.name for p in CORPUS.iterdir()) == sorted(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_malformed_corpus_file_is_rejected_with_a_message_naming_the_problem(name):
    path = CORPUS / name
    with pytest.raises(sf.ScenarioFileError) as info:
        sf.load(path)
    msg = str(info.value)
    assert msg.startswith(str(path)) and EXPECTED[name] in msg, msg
    assert "\n" not in msg.strip() or "TOML" in msg


def test_controller_model_section_sets_the_model_every_controller_assumes():
    text = ('format = "quadsmc-scenario/1"\n[vehicle]\nmass = 0.9\n[controller_model]\nmass = 0.65\nIxx = 0.008\n'
            '[controllers]\nkinds = ["gftsmc", "smc"]\n')
    study = sf.loads(text, "payload.toml")
    assert study.scenario.vehicle.mass == 0.9
    for ctl in study.controllers.values():
        assert ctl.model == q.QuadParams(mass=0.65, Ixx=0.008)  # unset keys: the vehicle's values
    again = sf.loads(sf.dumps(study), "again.toml")
    assert again.scenario == study.scenario and again.controllers == study.controllers
    # without the section the controllers know the vehicle exactly
    plain = sf.loads('format = "quadsmc-scenario/1"\n[vehicle]\nmass = 0.9\n', "plain.toml")
    assert all(c.model is None for c in plain.controllers.values())
    assert "[controller_model]" not in sf.dumps(plain)


def test_an_unknown_payload_shows_in_the_tracking_only_through_the_controller_model():
    """The wind is an acceleration, so a heavier vehicle the controllers know about tracks the
    same; the same vehicle with the nominal model leaves a steady z error (no integrator)."""
    short = q.Scenario.paper().replace(duration=4.0, disturbance=q.Disturbance(enabled=False))
    heavy = short.replace(vehicle=q.QuadParams(mass=0.9))
    smc = q.default_controller("smc", "robust")  # the law alone (the default's observer removes the offset)
    known = q.simulate(heavy, smc, log_every=100)
    nominal = q.simulate(short, smc, log_every=100)
    unknown = q.simulate(heavy, smc.replace(model=q.QuadParams()), log_every=100)
    assert abs(known.error[-1, 2] - nominal.error[-1, 2]) < 1e-6
    # steady state of the z channel: the missing thrust dm g / m_model is balanced by the law
    assert unknown.error[-1, 2] < -0.01


def test_misspelt_section_is_named_as_a_section_with_its_line():
    with pytest.raises(sf.ScenarioFileError, match=r"unknown section \[vehicel\] .* \(line 2\)"):
        sf.loads('format = "quadsmc-scenario/1"\n[vehicel]\nmass = 1\n', "typo.toml")
    with pytest.raises(sf.ScenarioFileError, match=r"unknown section \[controllers.smc.positon\]"):
        sf.loads('[controllers.smc.positon]\nc = 1\n', "typo.toml")

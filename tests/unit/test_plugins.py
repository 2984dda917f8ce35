"""Control laws as plug-ins: the registry, law_params, the bench-owned OFF, the example law.

The example law package (examples/pd_rate_law) is installed into the venv by the set-up, so
it is found through its entry point exactly as a user's own package would be.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from auv_controller import registry
from auv_controller.law import Input, LawContext, LawParamError, Sample, make_params, param_names
from auv_controller.params import ControlMode
from auv_sil.errors import ScenarioError
from auv_sil.sim import engine
from auv_sil.sim.scenario import Scenario, build_law

from support import rogue_law


@pytest.fixture
def rogue(monkeypatch):
    """Register tests/support/rogue_law.py as the law test_rogue for one test."""
    monkeypatch.setitem(registry.BUILTIN, 'test_rogue', 'support.rogue_law:RogueLaw')
    registry.get.cache_clear()
    rogue_law.BUILT.clear()
    rogue_law.STEPS.clear()
    yield rogue_law
    registry.get.cache_clear()


def test_the_registry_has_the_builtins_and_the_installed_example():
    names = registry.names()
    assert names[:4] == ['lqg', 'mpc', 'observer_smc', 'paper_smc'] and 'pd_rate' in names
    cls = registry.get('pd_rate')
    assert cls.name == 'pd_rate' and cls.__module__ == 'pd_rate_law'
    assert param_names(cls) == ['k_rate_roll', 'k_angle_roll', 'k_rate_pitch', 'k_angle_pitch', 'slew_s']
    # the paper law's bench-owned fields are not law_params
    assert not {'mode', 'T', 'disturbance', 'model_terms'} & set(param_names(registry.get('paper_smc')))


def test_an_unknown_law_is_one_line_naming_the_registered_ones():
    with pytest.raises(ScenarioError) as err:
        Scenario.from_mapping({'law': 'no_such_law'})
    msg = str(err.value)
    assert '\n' not in msg and "law = 'no_such_law'" in msg and 'pd_rate' in msg and 'paper_smc' in msg


@pytest.mark.parametrize('values, needle', [
    ({'law_params.kp': 1.0}, 'law_params.kp is not a parameter of law pd_rate: allowed k_rate_roll'),
    ({'law_params.slew_s': 0.0}, 'slew_s = 0: allowed 0 < slew_s <= 10 (s)'),
    ({'law_params': '{"k_rate_roll": '}, 'law_params = '),
])
def test_bad_law_params_are_one_line(values, needle):
    with pytest.raises(ScenarioError) as err:
        Scenario.from_mapping({'law': 'pd_rate', **values})
    assert needle in str(err.value) and '\n' not in str(err.value)


def test_law_params_nest_parse_and_round_trip():
    s = Scenario.from_mapping({'law': 'pd_rate', 'law_params.k_rate_roll': '6', 'law_params': {'slew_s': 0.1}})
    assert s.law_params_dict() == {'k_rate_roll': 6.0, 'slew_s': 0.1}
    assert s.to_mapping()['law_params'] == '{"k_rate_roll":6.0,"slew_s":0.1}'
    again = Scenario.from_mapping(s.to_mapping())
    assert again == s and again.label != Scenario.from_mapping({'law': 'pd_rate'}).label
    law = build_law(dataclasses.replace(s, mode=ControlMode.INTEGRATED))
    assert law.params.k_rate_roll == 6.0 and law.params.k_angle_roll == 1.0  # the others: the law's defaults


def test_observer_gains_are_law_params_now():
    s = Scenario.from_mapping({'preset': 'realistic', 'law': 'observer_smc', 'law_params.observer_bandwidth': 8})
    law = build_law(s)
    assert law.params.observer_bandwidth == 8.0 and law.core.law.observer_bandwidth == 8.0
    assert registry.get('observer_smc').required_inputs(law.params) == frozenset()  # IMU and fins only
    paper = build_law(Scenario())
    assert registry.get('paper_smc').required_inputs(paper.params) == {Input.ODOMETRY, Input.WAVE_WRENCH}


@pytest.mark.parametrize('preset', ['paper', 'realistic'])
def test_off_runs_call_no_law_and_equal_a_run_with_no_law(rogue, preset):
    """Whatever a law does in mode off, the OFF baseline is the bench's: bit for bit."""
    base = Scenario.from_mapping({'preset': preset, 'duration_s': 2.0, 'transient_s': 0.5, 'mode': 'off',
                                  'encounter_deg': 90.0})
    ref = engine.run(base, record=True)  # the default law, paper_smc, also uncalled in OFF
    bad = engine.run(base.replace(law='test_rogue', law_params={'rate': 0.5}), record=True)
    assert rogue.BUILT == [] and rogue.STEPS == []
    for name in ('phi', 'theta', 'fin_angle', 'fin_rate', 'rate_cmd', 'nu'):
        np.testing.assert_array_equal(getattr(bad.record, name), getattr(ref.record, name), err_msg=name)
    assert not ref.record.rate_cmd.any()
    # and the same law in a controlled mode is built once and stepped every period
    on = engine.run(base.replace(law='test_rogue', mode='integrated'), record=True)
    assert len(rogue.BUILT) == 1 and len(rogue.STEPS) == base.n_steps
    assert np.all(on.record.rate_cmd[:, 0] == 0.2)


def test_a_law_learns_the_mode_through_its_inputs(rogue):
    s = Scenario.from_mapping({'duration_s': 0.01, 'mode': 'roll_only', 'law': 'test_rogue'})
    engine.run(s)
    assert rogue.BUILT == [ControlMode.ROLL_ONLY]
    with pytest.raises(LawParamError, match='mode = off'):
        LawContext(T=0.01, mode=ControlMode.OFF)


def test_the_example_law_runs_by_name_and_beats_off_in_roll():
    """realistic preset (the example needs lifting fins), beam sea, 60 s from 20 s, seed 1."""
    s = Scenario.from_mapping({'preset': 'realistic', 'law': 'pd_rate', 'duration_s': 60.0, 'transient_s': 20.0,
                               'encounter_deg': 90.0})
    off = engine.run(s.replace(mode='off'))
    on = engine.run(s)
    assert on.stats.roll_var_deg2 < 0.8 * off.stats.roll_var_deg2, (on.stats.roll_var_deg2, off.stats.roll_var_deg2)


def test_the_example_law_commands_against_the_roll_rate():
    cls = registry.get('pd_rate')
    ctx = LawContext(T=0.01, mode=ControlMode.ROLL_ONLY)
    law = cls(make_params(cls), ctx)
    zero = law.step(Sample(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, (0.0,) * 4, (0.0,) * 4, ControlMode.ROLL_ONLY))
    assert zero.omega_cmd == (0.0, 0.0, 0.0, 0.0)
    out = law.step(Sample(0.0, 0.0, 0.0, 0.01, 0.05, 0.0, (0.0,) * 4, (0.0,) * 4, ControlMode.ROLL_ONLY))
    c, d = ctx.lift.moment_rows(ctx.vehicle.U0)
    # the roll moment rate of the command opposes the roll rate; roll only: no pitch moment
    assert float(np.dot(c, out.omega_cmd)) < 0.0
    assert float(np.dot(d, out.omega_cmd)) == pytest.approx(0.0, abs=1e-12)


def test_sil_experiment_and_sil_laws_take_an_installed_law_by_name(tmp_path, capsys):
    """``--set law=pd_rate`` in ``sil experiment`` (in-process, the paper's 18-run grid) and the
    law listing; a misspelt name is one ERROR line and exit 2."""
    import csv

    from auv_sil import cli

    out = tmp_path / 'exp'
    assert cli.main(['experiment', '--preset', 'realistic', '--set', 'law=pd_rate', '--set',
                     'law_params.k_rate_roll=5', '--duration', '2', '--transient', '0.5', '--jobs', '1',
                     '--out', str(out)]) == 0
    rows = list(csv.DictReader((out / 'results.csv').open()))
    assert len(rows) == 18 and {r['law'] for r in rows} == {'pd_rate'}
    assert {r['law_params'] for r in rows} == {'{"k_rate_roll":5.0}'}
    capsys.readouterr()
    assert cli.main(['laws']) == 0
    listing = capsys.readouterr().out
    assert 'pd_rate: PD fin angles on the roll and pitch rates' in listing and 'k_rate_roll (s)' in listing
    assert cli.main(['run', '--set', 'law=pd_ratee']) == 2
    err = capsys.readouterr().err
    assert err.startswith('ERROR: ') and err.count('\n') == 1 and 'pd_rate' in err

"""Sweep spec ``cases`` (named scenario overlays): parsing, plan size, OFF pairing within a
case, the ``case`` columns, the shipped realism sensitivity spec.

Nothing here runs the engine or Dask: the runs' rows are made up (the end-to-end sweep of
cases is in tests/integration/test_sweep.py).
"""
from __future__ import annotations

import csv
import pathlib

import pytest
import yaml

from auv_sil.cli import main as sil_main
from auv_sil.sim.scenario import Scenario
from auv_sil.sweeps.sweep import SUMMARY_STATS, _record, run_columns, summarise, write_summary
from auv_sil.sweeps.spec import SpecError, load_spec, parse_spec, plan, run_id
from support.sweep_rows import synthetic_rows

REPO = pathlib.Path(__file__).resolve().parents[2]
SHORT = {'duration_s': 2.0, 'transient_s': 0.5, 'control_rate_hz': 200.0}
CASES = [{'name': 'paper'}, {'name': 'servo', 'actuator': 'servo'},
         {'name': 'lift', 'steady_lift': True, 'H13': 1.5}]
SPEC = {'base': SHORT, 'grid': {'encounter_deg': [45.0, 90.0], 'mode': ['off', 'integrated']},
        'cases': CASES, 'seeds': 2}


def _write(path: pathlib.Path, spec: dict) -> pathlib.Path:
    path.write_text(yaml.safe_dump(spec))
    return path


# ---------------------------------------------------------------------- the spec
def test_cases_are_one_more_axis_of_the_product():
    spec = parse_spec(SPEC)
    assert [c.name for c in spec.cases] == ['paper', 'servo', 'lift']
    assert spec.cases[2].fields == {'steady_lift': True, 'H13': 1.5}
    assert (spec.n_cases, spec.n_points, spec.n_conditions) == (3, 4, 12)
    assert spec.case_fields == ('actuator', 'steady_lift', 'H13')
    p = plan(spec)
    assert len(p.runs) == p.n_grid_runs == 3 * 4 * 2 and p.baselines_added == 0
    assert [r.case for r in p.runs] == ['paper'] * 8 + ['servo'] * 8 + ['lift'] * 8  # cases outermost
    for r in p.runs:  # base | case | grid point | seed, through Scenario.from_mapping
        case = next(c for c in CASES if c['name'] == r.case)
        overlay = {k: v for k, v in case.items() if k != 'name'}
        expected = Scenario.from_mapping(SHORT | overlay | r.point | {'seed': r.scenario.seed})
        assert r.scenario == expected and r.run_id == run_id(expected)
    assert len({r.condition_id for r in p.runs}) == 12


def test_without_cases_nothing_changes():
    spec = parse_spec({'base': SHORT, 'grid': {'mode': ['off', 'integrated']}, 'seeds': 2})
    assert spec.cases == () and spec.n_cases == 1 and spec.n_conditions == 2
    p = plan(spec)
    assert {r.case for r in p.runs} == {''} and len(p.runs) == 4


def test_a_case_may_override_base_and_a_preset_in_a_case_goes_under_base():
    spec = parse_spec({'base': SHORT | {'H13': 2.0}, 'grid': {'mode': ['off', 'integrated']},
                       'cases': [{'name': 'calm', 'H13': 0.5}, {'name': 'real', 'preset': 'realistic'}]})
    p = plan(spec)
    by = {r.case: r.scenario for r in p.runs}
    assert by['calm'].H13 == 0.5
    # the realistic preset's overlay first, base's control_rate_hz (200) on top of its 100 Hz
    assert by['real'].preset == 'realistic' and by['real'].actuator.name == 'SERVO'
    assert by['real'].control_rate_hz == 200.0 and by['real'].H13 == 2.0


def test_cases_without_a_grid_and_with_added_off_baselines_pair_within_their_case():
    spec = parse_spec({'base': SHORT, 'cases': [{'name': 'a'}, {'name': 'b', 'actuator': 'servo'}],
                       'seeds': [1, 2]})
    assert spec.n_points == 1
    p = plan(spec)
    # every run is integrated (the default): each case's OFF run is added, of its own case
    assert p.n_grid_runs == 4 and p.baselines_added == 4 and len(p.runs) == 8
    for b in p.batches:
        assert {r.case for r in b.runs} == {b.off.case} and not b.off.in_grid
        for r in b.runs[1:]:
            assert r.scenario.replace(mode='off') == b.off.scenario


def test_the_off_partner_of_a_run_is_its_own_cases_scenario_with_mode_off():
    p = plan(parse_spec(SPEC))
    assert len(p.batches) == 3 * 2 * 2
    for b in p.batches:
        assert b.off is b.runs[0] and b.off.scenario.mode.name == 'OFF'
        assert len({r.case for r in b.runs}) == 1
        for r in b.runs[1:]:
            assert r.scenario.replace(mode='off') == b.off.scenario
            rec = _record(p, b, {'run_id': r.run_id, 'status': 'ok'})
            assert rec['case'] == r.case and rec['off_run_id'] == b.off.run_id


@pytest.mark.parametrize('cases, grid, message', [
    ({'name': 'a'}, None, 'cases = '),
    ([], None, 'cases = []'),
    (['a'], None, "cases[0] = 'a' is not a mapping"),
    ([{'actuator': 'servo'}], None, 'cases[0].name = None: allowed a letter'),
    ([{'name': '1st'}], None, "cases[0].name = '1st': allowed a letter"),
    ([{'name': 'a b'}], None, "cases[0].name = 'a b'"),
    ([{'name': 'x' * 49}], None, 'at most 48 characters'),
    ([{'name': True}], None, 'cases[0].name = True'),
    ([{'name': 'a'}, {'name': 'a', 'actuator': 'servo'}], None, "cases[1].name = 'a' is also cases[0].name"),
    ([{'name': 'a', 'encounter_deg': 45.0}], None, 'encounter_deg is in both cases[0] (a) and grid'),
    ([{'name': 'a', 'H13': 1.0}], {'zip': [{'H13': [1.0, 2.0], 'T1': [4.0, 5.0]}]},
     'H13 is in both cases[0] (a) and zip[0]'),
    ([{'name': 'a', 'seed': 3}], None, 'cases[0] (a).seed: the seeds are given by the spec key seeds'),
    ([{'name': 'a', 'actuator': ['servo']}], None, 'cases[0].actuator = '),
    ([{'name': 'a'}, {'name': 'b', 'actuatr': 'servo'}], None, 'case b, grid point encounter_deg=45.0, '
                                                               'mode=off, seed 1: actuatr is not a scenario field'),
    ([{'name': 'a'}, {'name': 'b', 'actuator': 'sideways'}], None, "actuator = 'sideways'"),
    ([{'name': 'a'}, {'name': 'b', 'actuator': 'ideal'}], None,
     'cases a and b give the same scenario at grid point encounter_deg=45.0, mode=off, seed 1'),
    ([{'name': 'a', 'preset': 'nope'}], None, 'case a'),
])
def test_a_bad_case_is_one_line_and_exit_2(tmp_path, capsys, cases, grid, message):
    spec = {'base': SHORT, 'grid': {'encounter_deg': [45.0], 'mode': ['off', 'integrated']}, 'cases': cases}
    spec.update(grid or {})
    out = tmp_path / 'out'
    rc = sil_main(['sweep', str(_write(tmp_path / 'spec.yaml', spec)), '--out', str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and err[0].startswith('ERROR: ') and message in err[0], err
    assert not out.exists()


def test_cases_differing_only_in_the_mode_are_refused():
    spec = parse_spec({'base': SHORT, 'cases': [{'name': 'ctl', 'mode': 'integrated'},
                                                 {'name': 'roll', 'mode': 'roll_only'}]})
    with pytest.raises(SpecError, match='the OFF partner of case roll at seed 1 is a run of case ctl'):
        plan(spec)
    spec = parse_spec({'base': SHORT, 'cases': [{'name': 'off', 'mode': 'off'}, {'name': 'ctl'}]})
    with pytest.raises(SpecError, match='the OFF partner of case ctl at seed 1 is a run of case off'):
        plan(spec)


def test_the_run_limit_counts_the_cases(tmp_path, capsys):
    spec = {'base': SHORT, 'grid': {'mode': ['off']}, 'seeds': 1000, 'cases': [{'name': 'a'}, {'name': 'b',
                                                                                        'H13': 2.0}, {'name': 'c', 'H13': 3.0}]}
    rc = sil_main(['sweep', str(_write(tmp_path / 's.yaml', spec)), '--out', str(tmp_path / 'o')])
    err = capsys.readouterr().err
    assert rc == 2 and '3000 runs (3 cases x 1 grid points x 1000 seeds), more than 2000' in err


def test_dry_run_says_the_cases(tmp_path, capsys):
    rc = sil_main(['sweep', str(_write(tmp_path / 's.yaml', SPEC)), '--out', str(tmp_path / 'o'), '--dry-run'])
    out = capsys.readouterr().out.splitlines()
    assert rc == 0 and not (tmp_path / 'o').exists()
    assert out[0].startswith('sweep: 24 runs (3 cases x 4 grid points x 2 seeds); skipped 0') and out[0].endswith(
        '24 to run')
    assert out[1] == 'cases: paper, servo, lift'


# ---------------------------------------------------------------------- the columns
def test_runs_csv_and_summary_csv_name_the_case(tmp_path):
    assert run_columns()[:2] == ['run_id', 'case']
    p = plan(parse_spec(SPEC))
    summary = summarise(p, synthetic_rows(p))
    assert len(summary) == 12
    assert list(summary[0])[:8] == ['condition_id', 'case', 'encounter_deg', 'mode', 'actuator', 'steady_lift',
                                   'H13', 'in_grid']
    assert [(r['case'], r['encounter_deg'], r['mode']) for r in summary[:4]] == [
        ('paper', 45.0, 'off'), ('paper', 45.0, 'integrated'), ('paper', 90.0, 'off'), ('paper', 90.0, 'integrated')]
    assert {r['case']: r['actuator'] for r in summary} == {'paper': 'ideal', 'servo': 'servo', 'lift': 'ideal'}
    write_summary(tmp_path / 'summary.csv', summary)
    with (tmp_path / 'summary.csv').open() as fh:
        back = list(csv.DictReader(fh))
    assert [r['case'] for r in back] == [r['case'] for r in summary]
    # without cases the column is there, empty
    plain = plan(parse_spec({'base': SHORT, 'grid': {'mode': ['off', 'integrated']}}))
    assert [r['case'] for r in summarise(plain, synthetic_rows(plain))] == ['', '']


def test_a_renamed_case_keeps_its_run_ids():
    renamed = SPEC | {'cases': [{'name': 'ideal'}, *CASES[1:]]}
    a, b = plan(parse_spec(SPEC)), plan(parse_spec(renamed))
    assert [r.run_id for r in a.runs] == [r.run_id for r in b.runs]
    assert {r.case for r in b.runs} == {'ideal', 'servo', 'lift'}


# ---------------------------------------------------------------------- the shipped spec
def test_the_realism_sensitivity_spec_switches_one_element_per_case():
    spec = load_spec(REPO / 'auv_sil/config/sweeps/realism_sensitivity.yaml')
    p = plan(spec)
    assert (spec.n_cases, spec.n_points, len(spec.seeds), len(p.runs), p.baselines_added) == (16, 6, 1, 96, 0)
    ref = Scenario.from_mapping({'duration_s': 200.0, 'transient_s': 50.0, 'depth_m': 5.0, 'encounter_deg': 45.0,
                                'mode': 'integrated', 'seed': 1})
    first = {r.case: r.scenario for r in p.runs
             if (r.scenario.mode.name, r.scenario.encounter_deg, r.scenario.seed) == ('INTEGRATED', 45.0, 1)}
    changed = {case: {k for k, v in s.to_mapping().items() if v != ref.to_mapping()[k]} for case, s in first.items()}
    sensors_on = {'sensors'}
    assert changed == {
        'paper': set(),
        'ahrs_error': sensors_on | {'gyro_noise_density', 'gyro_bias_instability', 'encoder_bits', 'encoder_rate'},
        'gyro_noise': sensors_on | {'roll_pitch_accuracy', 'attitude_white_std', 'encoder_bits', 'encoder_rate'},
        'encoder': sensors_on | {'gyro_noise_density', 'gyro_bias_instability', 'roll_pitch_accuracy',
                                 'attitude_white_std'},
        'encoder_angle_only': sensors_on | {'gyro_noise_density', 'gyro_bias_instability', 'roll_pitch_accuracy',
                                            'attitude_white_std', 'encoder_rate'},
        'encoder_rate_only': sensors_on | {'gyro_noise_density', 'gyro_bias_instability', 'roll_pitch_accuracy',
                                           'attitude_white_std', 'encoder_bits'},
        'dvl': sensors_on | {'gyro_noise_density', 'gyro_bias_instability', 'roll_pitch_accuracy',
                             'attitude_white_std', 'encoder_bits', 'encoder_rate'},
        'lag': {'actuator', 'fin_rate_max', 'fin_angle_max'},
        'rate_limit': {'actuator', 'fin_angle_max', 'fin_accel_max'},
        'angle_limit': {'actuator', 'fin_rate_max', 'fin_accel_max'},
        'lift': {'steady_lift'},
        'paper_terms': {'model_terms'},
        'rate_100hz': {'control_rate_hz', 'model_terms'},
        'no_feedforward': {'disturbance'},
        'measured_terms': {'model_terms'},
        'realistic': {'preset', 'sensors', 'actuator', 'steady_lift', 'control_rate_hz', 'disturbance',
                      'model_terms'},
    }
    assert first['realistic'] == Scenario.from_mapping({'preset': 'realistic', 'duration_s': 200.0, 'transient_s': 50.0,
                                                        'depth_m': 5.0, 'encounter_deg': 45.0, 'seed': 1})


def test_summary_stats_are_not_taken_for_fields():
    p = plan(parse_spec(SPEC))
    rec = summarise(p, synthetic_rows(p))[0]
    assert not set(SUMMARY_STATS) - set(rec)

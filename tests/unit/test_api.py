"""Tests of the public Python API (``import auv_sil``) and the ``to_pandas()`` conversions.

- the exported names exist, are documented, and ``import auv_sil`` imports none of the cores;
- ``auv_sil.simulate`` of a short scenario equals ``auv_sil.sim.engine.run`` bit for bit;
- ``to_pandas()`` round trips: every column equals its array exactly, the index is the time in
  seconds (``t_s``; t_k = k Tc for the engine, the message stamps for a bag), the units are in
  the column names;
- the experiment's and the sweep's tables as DataFrames (numbers read back bit for bit).
"""
from __future__ import annotations

import csv
import dataclasses
import inspect
import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import auv_sil
from auv_bag import MissingTopicError
from auv_sil.errors import NoRecordError
from auv_sil.sim import engine

SHORT = {'duration_s': 0.4, 'transient_s': 0.1}  # 400 control steps at the paper's 1 kHz


@pytest.fixture(scope='module')
def short_run():
    return auv_sil.simulate(**SHORT, mode='integrated', encounter_deg=135.0)


# ---------------------------------------------------------------------- the surface
def test_exported_names_exist_and_are_documented():
    expected = {'Scenario', 'SilError', 'ExperimentResult', 'simulate', 'experiment', 'sweep', 'read_sweep',
                'load_bag', 'presets'}
    assert set(auv_sil.__all__) == expected
    assert auv_sil.__doc__ and 'simulate' in auv_sil.__doc__
    for name in auv_sil.__all__:
        obj = getattr(auv_sil, name)
        doc = inspect.getdoc(obj)
        assert doc and len(doc) > 40, f'auv_sil.{name} has no docstring'
        assert name in dir(auv_sil)
    for name in ('simulate', 'experiment', 'sweep', 'load_bag'):  # the run functions state units or shapes
        doc = inspect.getdoc(getattr(auv_sil, name))
        assert any(u in doc for u in ('(n,)', ' s,', 'deg', 'rad')), name
    with pytest.raises(AttributeError, match='no attribute'):
        auv_sil.not_a_name  # noqa: B018


def test_import_auv_sil_is_cheap():
    """``import auv_sil`` loads no core, numpy or pandas: the names are imported on first use."""
    code = ('import sys, auv_sil; heavy = [m for m in ("numpy", "pandas", "auv_sil.sim.engine", "auv_plant", '
            '"auv_waves", "matplotlib") if m in sys.modules]; print(heavy)')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, timeout=60, check=True)
    assert out.stdout.strip() == '[]'


def test_presets():
    presets = auv_sil.presets()
    assert list(presets) == sorted(presets) and {'paper', 'realistic'} <= set(presets)
    assert all(isinstance(d, str) and d for d in presets.values())


# ---------------------------------------------------------------------- simulate
def test_simulate_equals_the_engine_bit_for_bit(short_run):
    s = auv_sil.Scenario.from_mapping({**SHORT, 'mode': 'integrated', 'encounter_deg': 135.0})
    assert short_run.scenario == s
    ref = engine.run(s, record=True)
    assert short_run.stats == ref.stats
    for f in dataclasses.fields(engine.RunRecord):
        np.testing.assert_array_equal(getattr(short_run.record, f.name), getattr(ref.record, f.name), strict=True)
    assert short_run.steps == ref.steps == 400


def test_simulate_takes_a_scenario_fields_and_a_law():
    base = auv_sil.Scenario.from_mapping(SHORT)
    res = auv_sil.simulate(base, record=False, encounter_deg=45.0, law='paper_smc')
    assert res.record is None
    assert res.scenario == base.replace(encounter_deg=45.0)
    assert res.stats == engine.run(base.replace(encounter_deg=45.0)).stats
    with pytest.raises(auv_sil.SilError, match='no_such_field'):
        auv_sil.simulate(base, no_such_field=1.0)
    # a law by name, with its own parameters nested (law_params), as the scenario takes them
    obs = auv_sil.simulate(base, law='observer_smc', law_params={'observer_bandwidth': 3.0}, record=False)
    ref = auv_sil.Scenario.from_mapping({**SHORT, 'law': 'observer_smc', 'law_params': {'observer_bandwidth': 3.0}})
    assert obs.scenario == ref and obs.scenario.law_params_dict() == {'observer_bandwidth': 3.0}
    assert obs.stats == engine.run(ref).stats
    with pytest.raises(NoRecordError, match='record=False'):
        res.to_pandas()


# ---------------------------------------------------------------------- to_pandas
def test_run_record_to_pandas_round_trip(short_run):
    rec = short_run.record
    df = short_run.to_pandas()
    n = short_run.scenario.n_steps
    tc = short_run.scenario.control_period
    assert df.shape == (n, 4 + 3 * 4 + 6)
    assert df.index.name == 't_s'
    np.testing.assert_array_equal(df.index.to_numpy(), np.arange(n) * tc, strict=True)
    assert df.index[1] - df.index[0] == pytest.approx(tc)
    np.testing.assert_array_equal(df['phi_rad'].to_numpy(), rec.phi, strict=True)
    np.testing.assert_array_equal(df['theta_rad'].to_numpy(), rec.theta, strict=True)
    np.testing.assert_array_equal(df['wave_roll_moment_N_m'].to_numpy(), rec.wave_roll_moment, strict=True)
    np.testing.assert_array_equal(df['wave_pitch_moment_N_m'].to_numpy(), rec.wave_pitch_moment, strict=True)
    for i in range(4):
        np.testing.assert_array_equal(df[f'fin{i + 1}_angle_rad'].to_numpy(), rec.fin_angle[:, i], strict=True)
        np.testing.assert_array_equal(df[f'fin{i + 1}_rate_rad_s'].to_numpy(), rec.fin_rate[:, i], strict=True)
        np.testing.assert_array_equal(df[f'fin{i + 1}_rate_cmd_rad_s'].to_numpy(), rec.rate_cmd[:, i], strict=True)
    np.testing.assert_array_equal(df[list(engine.NU_COLUMNS)].to_numpy(), rec.nu, strict=True)
    # the record's own statistics from the frame: the same variance (deg^2) over the window
    window = df.loc[df.index >= short_run.scenario.statistics_from_s - 1e-12, 'phi_rad']
    assert len(window) == short_run.stats.n_samples
    assert np.var(np.degrees(window.to_numpy())) == pytest.approx(short_run.stats.roll_var_deg2, rel=1e-9)


def test_bag_to_pandas_round_trip(tmp_path):
    from support.sine_bags import sine_scenario, write_sine_bag

    topics = ('/auv/fins/state', '/auv/fins/cmd', '/controller/state', '/waves/elevation', '/waves/wrench')
    bag = write_sine_bag(tmp_path / 'run', roll_amp_deg=10.0, pitch_amp_deg=2.0, scenario=sine_scenario('off'),
                         extra_topics=True, duration=1.0, dt=0.02)
    data = auv_sil.load_bag(bag, optional=topics)
    df = data.to_pandas()
    assert list(df.columns) == ['phi_rad', 'theta_rad'] and df.index.name == 't_s'
    np.testing.assert_array_equal(df.index.to_numpy(), data.t, strict=True)
    np.testing.assert_allclose(df.index.to_numpy(), np.arange(51) * 0.02, rtol=0, atol=1e-9)  # the stamps, s
    np.testing.assert_array_equal(df['phi_rad'].to_numpy(), data.phi, strict=True)
    np.testing.assert_array_equal(df['theta_rad'].to_numpy(), data.theta, strict=True)
    np.testing.assert_allclose(df['phi_rad'].to_numpy(), np.radians(10.0) * np.sin(np.pi * data.t), atol=1e-12)

    fins = data.to_pandas('/auv/fins/state')
    series = data.series['/auv/fins/state']
    assert fins.index.name == 't_s'
    np.testing.assert_array_equal(fins.index.to_numpy(), series.t, strict=True)
    for i in range(4):
        np.testing.assert_array_equal(fins[f'fin{i + 1}_position_rad'].to_numpy(), series.fields['position'][:, i])
        np.testing.assert_array_equal(fins[f'fin{i + 1}_velocity_rad_s'].to_numpy(), series.fields['velocity'][:, i])
        np.testing.assert_array_equal(fins[f'fin{i + 1}_effort_N_m'].to_numpy(), series.fields['effort'][:, i])
    assert set(data.to_pandas('/auv/fins/cmd').columns) == {f'fin{i}_rate_rad_s' for i in range(1, 5)}
    odom = data.to_pandas('/auv/odom')
    assert {'position_z_m', 'orientation_w', 'linear_x_m_s', 'angular_z_rad_s'} <= set(odom.columns)
    np.testing.assert_array_equal(odom['linear_x_m_s'].to_numpy(), np.full(51, 1.832))
    state = data.to_pandas('/controller/state')
    np.testing.assert_array_equal(state['reaching_gain_pitch_rad_s2'].to_numpy(),
                                  data.series['/controller/state'].fields['reaching_gain_pitch'])
    assert state['saturated'].dtype == np.uint8 and state['fault'].tolist()[:4] == [0, 1, 2, 0]
    wrench = data.to_pandas('/waves/wrench')
    np.testing.assert_array_equal(wrench['torque_x_N_m'].to_numpy(),
                                  data.series['/waves/wrench'].fields['torque'][:, 0])
    assert 'force_y_N' in wrench
    assert list(data.to_pandas('/waves/elevation').columns) == ['elevation_m']
    with pytest.raises(MissingTopicError, match='not read'):
        data.to_pandas('/auv/imu')


# ---------------------------------------------------------------------- experiment and sweep tables
def test_experiment_to_pandas():
    res = auv_sil.experiment(duration_s=0.2, transient_s=0.05, jobs=1)
    df = res.to_pandas()
    assert len(df) == len(res.rows) == 18
    assert list(df.columns[:7]) == ['preset', 'law', 'depth_m', 'encounter_deg', 'mode', 'disturbance',
                                    'roll_var_deg2']
    assert set(df['law']) == {'paper_smc'} and set(df['law_params']) == {'{}'}
    assert df['roll_var_deg2'].tolist() == [r.stats.roll_var_deg2 for r in res.rows]
    assert df['roll_efficiency_pct'].tolist()[1] == res.rows[1].roll_efficiency_pct
    assert sorted(set(df['mode'])) == ['integrated', 'off', 'roll_only']
    assert 'Table' in res.tables() or 'roll' in res.tables()


def test_read_sweep_reads_numbers_back_bit_for_bit(tmp_path):
    from auv_sil.sweeps.sweep import RunLog, SweepResult, run_columns

    values = [0.1 + 0.2, math.pi / 3.0, 1e-17]
    columns = run_columns()
    log = RunLog(tmp_path / 'runs.csv', columns)
    base = auv_sil.Scenario.from_mapping(SHORT).to_mapping()
    records = []
    for i, v in enumerate(values):
        rec = {c: '' for c in columns}
        rec.update(base)
        rec.update(run_id=f'r{i}', case='', condition_id='c', off_run_id='', in_grid=True, roll_var_deg2=v,
                   n_samples=300 + i, status='ok', reason='')
        records.append(rec)
    log.append(records)
    df = auv_sil.read_sweep(tmp_path)
    assert df.index.name == 'run_id' and df.index.tolist() == ['r0', 'r1', 'r2']
    assert df['roll_var_deg2'].tolist() == values  # repr written, float read: the same bits
    assert df['n_samples'].dtype == np.int64 and df['n_samples'].tolist() == [300, 301, 302]
    assert df['in_grid'].dtype == bool and df['in_grid'].all()
    assert df['mode'].tolist() == [base['mode']] * 3 and df['depth_m'].tolist() == [base['depth_m']] * 3
    assert df['T1'].isna().all()  # none: missing
    with open(tmp_path / 'runs.csv', newline='') as fh:
        rows = {r['run_id']: r for r in csv.DictReader(fh)}
    result = SweepResult(total=3, skipped=0, ran=3, failed=0, wall_s=1.0, sim_s=1.2, rows=rows,
                         summary=[{'condition_id': 'c', 'mode': 'off', 'roll_var_mean_deg2': 0.5}])
    pd.testing.assert_frame_equal(result.to_pandas(), df)
    summary = result.to_pandas(summary=True)
    assert summary.index.name == 'condition_id' and summary.loc['c', 'roll_var_mean_deg2'] == 0.5
    with pytest.raises(auv_sil.SilError, match='cannot be read'):
        auv_sil.read_sweep(tmp_path / 'missing')

"""Tests of the report (auv_sil.analysis.report and ``sil report``): numbers against analytic values.

- Bags written with known sinusoids (phi = A sin(w t), theta = B sin(w t), whole periods)
  give the analytic variance A^2/2 (rtol 1e-6), std, significant amplitude and efficiency.
- The 95 % intervals cover the true variance (ratio) of long stationary AR(1)/AR(2)
  records in 95 % +- 2.5 % of 1000 seeded repetitions (3.6 binomial standard errors).
- The series decoded with auv_bag.cdr equal rclpy's deserialisation (the codec's pinned type
  hashes are checked against the installed types in test_cdr.py).
- Each bad bag (missing topic, truncated, cut before its first record, not MCAP, no bag)
  gets one ``ERROR:`` line and exit code 2.
"""
from __future__ import annotations

import json
import math
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest
from scipy.signal import lfilter

from auv_sil import cli
from auv_bag import BagReader, BagWriter, NotABagError
from auv_bag.series import load_run, read_series
from auv_sil.errors import ReportError
from auv_sil.analysis.provenance import CUSTOM_DATA_KEY, bag_scenario
from auv_sil.analysis.report import build_report, write_report_csv
from auv_sil.sim.stats import ratio_ci, variance_ci
from auv_sil.sim.scenario import Scenario

from support.sine_bags import AMPS, DEG, DT, DURATION, TRANSIENT, W, odometry, sine_scenario, write_sine_bag  # noqa: F401



@pytest.fixture(scope='module')
def sine_campaign(tmp_path_factory) -> pathlib.Path:
    """A folder of three sinusoid bags, one per mode, of one condition (scenario in custom_data)."""
    root = tmp_path_factory.mktemp('sines')
    for mode, (ra, pa) in AMPS.items():
        s = sine_scenario(mode)
        write_sine_bag(root / s.label, roll_amp_deg=ra, pitch_amp_deg=pa, scenario=s, extra_topics=True)
    return root


# ---------------------------------------------------------------------- analytic numbers
def test_sinusoid_bag_gives_the_analytic_variance_and_efficiency(sine_campaign):
    rep = build_report([sine_campaign])
    assert rep.errors == [] and rep.truncated == []
    by = {r.scenario.mode.name.lower(): r for r in rep.runs}
    assert set(by) == set(AMPS)
    for mode, (ra, pa) in AMPS.items():
        st = by[mode].stats
        assert st.n_samples == 800  # t = 1.00 .. 8.99 s: 4 whole periods
        assert st.roll_var_deg2 == pytest.approx(ra ** 2 / 2.0, rel=1e-6)
        assert st.pitch_var_deg2 == pytest.approx(pa ** 2 / 2.0, rel=1e-6)
        assert st.roll_std_deg == pytest.approx(ra / math.sqrt(2.0), rel=1e-6)
        assert st.roll_sig_amp_deg == pytest.approx(2.0 * ra / math.sqrt(2.0), rel=1e-6)
        assert st.pitch_sig_amp_deg == pytest.approx(2.0 * pa / math.sqrt(2.0), rel=1e-6)
        assert by[mode].roll_var.value == pytest.approx(ra ** 2 / 2.0, rel=1e-6)
        assert by[mode].baseline is by['off']
    r0, p0 = AMPS['off']
    for mode in ('roll_only', 'integrated'):
        ra, pa = AMPS[mode]
        eff_r, lo_r, hi_r = by[mode].roll_eff
        eff_p, _, _ = by[mode].pitch_eff
        assert eff_r == pytest.approx(100.0 * (1.0 - ra ** 2 / r0 ** 2), rel=1e-6)  # 96 %, 99 %
        assert eff_p == pytest.approx(100.0 * (1.0 - pa ** 2 / p0 ** 2), rel=1e-6)  # 0 %, 93.75 %
        assert lo_r <= eff_r <= hi_r


def test_report_cli_prints_runs_tables_and_writes_csv(sine_campaign, tmp_path, capsys):
    csv_path = tmp_path / 'report.csv'
    rc = cli.main(['report', str(sine_campaign), '--no-plots', '--csv', str(csv_path)])
    out, err = capsys.readouterr()
    assert rc == 0, err
    assert err == ''
    assert 'TABLE II  ROLL STABILIZATION EFFECT' in out and 'TABLE III  PITCH STABILIZATION EFFECT' in out
    assert 'eff 99.00 [' in out  # integrated roll: 1 - 1/100
    import csv
    rows = {r['mode']: r for r in csv.DictReader(csv_path.open())}
    assert float(rows['integrated']['roll_var_deg2']) == pytest.approx(0.5, rel=1e-6)
    assert float(rows['integrated']['pitch_efficiency_pct']) == pytest.approx(93.75, rel=1e-6)
    assert float(rows['off']['roll_var_deg2']) == pytest.approx(50.0, rel=1e-6)


def test_scenario_from_run_sidecar_and_results_csv(tmp_path):
    """Without custom_data the scenario comes from the runner's .run/ parameter files and
    the campaign CSV (transient); efficiency pairs by condition and sea."""
    import yaml

    from auv_sil.analysis.results import ResultRow, write_csv
    from auv_sil.graph.runner import GraphOptions, node_parameters

    rows = []
    for mode, (ra, pa) in (('off', AMPS['off']), ('integrated', AMPS['integrated'])):
        s = sine_scenario(mode, depth_m=10.0, encounter_deg=135.0, seed=7)
        bag = write_sine_bag(tmp_path / s.label, roll_amp_deg=ra, pitch_amp_deg=pa, scenario=None)
        side = tmp_path / f'{s.label}.run'
        side.mkdir()
        for role, values in node_parameters(s, bag_dir=bag, options=GraphOptions()).items():
            (side / f'{role}.yaml').write_text(yaml.safe_dump({'/**': {'ros__parameters': values}}))
        rows.append(ResultRow(scenario=s, stats=None, bag=str(bag)))
    write_csv(tmp_path / 'results.csv', rows)
    info = bag_scenario(tmp_path / rows[1].scenario.label)
    assert info.scenario == rows[1].scenario
    assert info.transient_known
    rep = build_report([tmp_path])
    it = next(r for r in rep.runs if r.mode == 'INTEGRATED')
    assert it.baseline is not None and it.baseline.mode == 'OFF'
    assert it.roll_eff[0] == pytest.approx(99.0, rel=1e-6)


def test_unknown_scenario_reports_statistics_without_efficiency(tmp_path):
    bag = write_sine_bag(tmp_path / 'lone', roll_amp_deg=3.0, pitch_amp_deg=1.0, scenario=None)
    rep = build_report([bag], transient_s=TRANSIENT)
    (r,) = rep.runs
    assert r.scenario is None and r.roll_eff is None
    assert r.stats.roll_var_deg2 == pytest.approx(4.5, rel=1e-6)
    assert any('scenario unknown' in n for n in r.notes)


# ---------------------------------------------------------------------- decoder
def test_fast_decoder_equals_rclpy(sine_campaign):
    bag = next(p for p in sine_campaign.iterdir() if p.name.endswith('integrated_ff_s1'))
    reader = BagReader(bag)
    series = read_series(reader, reader.topics())
    assert set(series) == set(reader.topics())
    for topic, s in series.items():
        msgs = list(reader.messages([topic], decode=True))
        assert len(s) == len(msgs) == 900
        assert np.array_equal(s.t, [m.log_time_ns * 1e-9 for m in msgs])
        m0, ml = msgs[0].data, msgs[-1].data
        if topic == '/auv/odom':
            o = ml.pose.pose.orientation
            assert s.fields['orientation'][-1].tolist() == [o.x, o.y, o.z, o.w]
            assert s.fields['linear'][-1].tolist() == [1.832, 0.0, 0.0]
            assert s.fields['position'][-1].tolist() == [0.0, 0.0, -5.0]
        elif topic == '/auv/fins/state':
            assert s.fields['position'][-1].tolist() == list(ml.position)
            assert s.fields['velocity'][-1].tolist() == list(ml.velocity)
        elif topic == '/auv/fins/cmd':
            assert s.fields['rate'][-1].tolist() == list(ml.rate)
        elif topic == '/controller/state':
            for name in ('sliding_surface_roll', 'sliding_surface_pitch', 'reaching_gain_roll', 'reaching_gain_pitch'):
                assert s.fields[name].tolist() == [getattr(m.data, name) for m in msgs]
            assert s.fields['saturated'].tolist() == [int(m.data.saturated) for m in msgs]
            assert s.fields['fault'].tolist() == [m.data.fault for m in msgs]
            assert s.fields['mode'][0] == m0.mode == 2
        elif topic == '/waves/elevation':
            assert s.fields['elevation'].tolist() == [m.data.elevation for m in msgs]
        elif topic == '/waves/wrench':
            assert s.fields['force'][-1].tolist() == [ml.wrench.force.x, ml.wrench.force.y, ml.wrench.force.z]
            assert s.fields['torque'][-1].tolist() == [ml.wrench.torque.x, ml.wrench.torque.y, ml.wrench.torque.z]


def test_unknown_type_hash_falls_back_to_rclpy(sine_campaign, monkeypatch):
    """A topic recorded with another type hash (a changed .msg) is decoded by rclpy: same arrays."""
    from auv_bag import cdr
    bag = next(p for p in sine_campaign.iterdir() if p.name.endswith('integrated_ff_s1'))
    topics = ['/auv/odom', '/auv/fins/state', '/controller/state']
    fast = read_series(BagReader(bag), topics)
    for t in ('nav_msgs/msg/Odometry', 'sensor_msgs/msg/JointState', 'auv_stab_msgs/msg/ControllerState'):
        monkeypatch.setitem(cdr.TYPE_HASHES, t, 'RIHS01_' + '0' * 64)
    slow = read_series(BagReader(bag), topics)
    for topic in topics:
        np.testing.assert_array_equal(slow[topic].t, fast[topic].t)
        assert set(slow[topic].fields) == set(fast[topic].fields)
        for name, arr in fast[topic].fields.items():
            np.testing.assert_array_equal(slow[topic].fields[name], arr, err_msg=f'{topic} {name}')


# ---------------------------------------------------------------------- confidence intervals
def _ar1(rng: np.random.Generator, a: float, n: int) -> np.ndarray:
    """Stationary AR(1) x_t = a x_{t-1} + e_t, e ~ N(0, 1): variance 1/(1 - a^2)."""
    zi = [a * rng.standard_normal() / math.sqrt(1.0 - a * a)]
    return lfilter([1.0], [1.0, -a], rng.standard_normal(n), zi=zi)[0]


def _ar2(rng: np.random.Generator, r: float, th: float, n: int, burn: int = 5000) -> np.ndarray:
    """Narrow-band AR(2) (poles r e^{+-i th}, a roll-like oscillation), burn-in dropped."""
    return lfilter([1.0], [1.0, -2.0 * r * math.cos(th), r * r], rng.standard_normal(n + burn))[burn:]


def _ar2_variance(r: float, th: float) -> float:
    p1, p2 = 2.0 * r * math.cos(th), -r * r
    return (1.0 - p2) / ((1.0 + p2) * ((1.0 - p2) ** 2 - p1 ** 2))


REPS = 1000
TOL = 0.025  # 3.6 binomial standard errors of a 95 % share over 1000 repetitions


@pytest.mark.parametrize('name, make, true', [
    ('AR(1) a=0.9, n=8000', lambda g: _ar1(g, 0.9, 8000), 1.0 / (1.0 - 0.9 ** 2)),
    ('AR(2) r=0.98 th=0.3, n=8000', lambda g: _ar2(g, 0.98, 0.3, 8000), _ar2_variance(0.98, 0.3)),
])
def test_variance_ci_coverage(name, make, true):
    hits, nus = 0, []
    for i in range(REPS):
        ci = variance_ci(make(np.random.default_rng(10_000 + i)))
        hits += ci.lo <= true <= ci.hi
        nus.append(ci.nu)
        assert ci.reliable
    coverage = hits / REPS
    assert abs(coverage - 0.95) <= TOL, f'{name}: coverage {coverage:.3f}'
    # the effective sample size is what Bartlett's formula gives: n (1 - a^2) / (1 + a^2) for AR(1)
    if name.startswith('AR(1)'):
        assert np.mean(nus) == pytest.approx(8000 * (1 - 0.9 ** 2) / (1 + 0.9 ** 2), rel=0.05)


def test_efficiency_ratio_ci_coverage():
    """The variance ratio's F interval (independent records) covers the true ratio."""
    true = (1.0 / (1.0 - 0.9 ** 2)) / (4.0 * _ar2_variance(0.98, 0.3))
    hits = 0
    reps = 500
    for i in range(reps):
        g = np.random.default_rng(50_000 + i)
        on = variance_ci(_ar1(g, 0.9, 8000))
        off = variance_ci(2.0 * _ar2(g, 0.98, 0.3, 8000))
        _, lo, hi = ratio_ci(on, off)
        hits += lo <= true <= hi
    assert abs(hits / reps - 0.95) <= 0.03  # 3.1 binomial standard errors over 500


def test_white_noise_interval_is_the_classical_one():
    """Uncorrelated samples: nu is about n, the chi^2 interval of textbooks."""
    x = np.random.default_rng(3).standard_normal(50_000)
    ci = variance_ci(x)
    assert ci.nu == pytest.approx(50_000, rel=0.02)
    assert ci.lo < 1.0 < ci.hi and ci.hi - ci.lo == pytest.approx(2 * 1.96 * math.sqrt(2 / 50_000), rel=0.05)


# ---------------------------------------------------------------------- bad bags
def _one_error(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith('ERROR: ') and 'Traceback' not in err
    return lines[0]


def test_missing_topic_is_one_line(tmp_path, capsys):
    bag = tmp_path / 'no_odom'
    with BagWriter(bag) as w:
        w.add_topic('/clock', 'rosgraph_msgs/msg/Clock')
    assert cli.main(['report', str(bag), '--no-plots']) == 2
    line = _one_error(capsys.readouterr().err)
    assert '/auv/odom is missing' in line and str(bag) in line


def test_not_mcap_is_one_line(tmp_path, capsys):
    bad = tmp_path / 'x' / 'x_0.mcap'
    bad.parent.mkdir()
    bad.write_bytes(b'this is not an mcap file, just text\n' * 10)
    assert cli.main(['report', str(bad.parent), '--no-plots']) == 2
    assert 'not an MCAP file' in _one_error(capsys.readouterr().err)
    assert cli.main(['report', str(tmp_path / 'nothing-here'), '--no-plots']) == 2
    assert 'no such file or directory' in _one_error(capsys.readouterr().err)
    empty = tmp_path / 'empty'
    empty.mkdir()
    assert cli.main(['report', str(empty), '--no-plots']) == 2
    assert 'holds no bag' in _one_error(capsys.readouterr().err)


def test_truncated_bag_reports_up_to_the_cut(tmp_path):
    """A cut .mcap: the report covers the complete chunks before the cut, says so in one
    ERROR line and exits 2 (a real process: the exit status and stderr as a user sees them)."""
    s = sine_scenario('integrated')
    bag = write_sine_bag(tmp_path / s.label, roll_amp_deg=1.0, pitch_amp_deg=0.5, scenario=s, chunk_size=16 * 1024)
    mcap = next(bag.glob('*.mcap'))
    data = mcap.read_bytes()
    mcap.write_bytes(data[:int(len(data) * 0.6)])
    reader = BagReader(bag)
    assert reader.truncated
    held = reader.topics()['/auv/odom'].message_count
    assert 100 < held < 900
    run = load_run(bag)
    assert run.truncated and run.t.size == held and run.t_end == pytest.approx((held - 1) * DT)
    proc = subprocess.run([sys.executable, '-m', 'auv_sil.cli', 'report', str(bag), '--no-plots'],
                          capture_output=True, text=True, timeout=60, env=dict(os.environ))
    assert proc.returncode == 2, proc.stderr
    line = _one_error(proc.stderr)
    assert 'truncated' in line and f'0 .. {run.t_end:.3f} s' in line
    assert '[TRUNCATED]' in proc.stdout and 'roll : var' in proc.stdout
    # statistics of what it holds: the window t >= 1 s up to the cut
    rep = build_report([bag])
    mask = run.t >= TRANSIENT
    assert rep.runs[0].stats.roll_var_deg2 == pytest.approx(np.var(np.degrees(run.phi[mask])), rel=1e-12)


def test_cut_before_first_record_and_before_the_window(tmp_path, capsys):
    s = sine_scenario('off')
    bag = write_sine_bag(tmp_path / s.label, roll_amp_deg=1.0, pitch_amp_deg=0.5, scenario=s, chunk_size=16 * 1024)
    mcap = next(bag.glob('*.mcap'))
    whole = mcap.read_bytes()
    mcap.write_bytes(whole[:5])
    assert cli.main(['report', str(bag), '--no-plots']) == 2
    assert 'cut after 5 bytes' in _one_error(capsys.readouterr().err)
    # cut inside the transient: nothing of the statistics window is left
    mcap.write_bytes(whole[:int(len(whole) * 0.08)])
    assert cli.main(['report', str(bag), '--no-plots']) == 2
    line = _one_error(capsys.readouterr().err)
    assert 'before the statistics window' in line or 'holds no message' in line


def test_one_bad_bag_in_a_campaign_leaves_the_others(sine_campaign, tmp_path, capsys):
    import shutil
    root = tmp_path / 'camp'
    shutil.copytree(sine_campaign, root, ignore=shutil.ignore_patterns('*.png'))
    bad = root / 'broken'
    bad.mkdir()
    (bad / 'broken_0.mcap').write_bytes(b'\x00' * 100)
    assert cli.main(['report', str(root), '--no-plots']) == 2
    out, err = capsys.readouterr()
    assert 'broken' in _one_error(err)
    assert out.count('roll : var') == 3


def test_report_error_is_one_line():
    assert '\n' not in str(ReportError('a\nb'))
    with pytest.raises(NotABagError):
        build_report(['/nonexistent/bag'])


def test_write_report_csv_roundtrip(sine_campaign, tmp_path):
    rep = build_report([sine_campaign])
    write_report_csv(tmp_path / 'r.csv', rep)
    import csv
    rows = list(csv.DictReader((tmp_path / 'r.csv').open()))
    assert len(rows) == 3
    assert {r['baseline'] for r in rows} == {next(r.name for r in rep.runs if r.mode == 'OFF')}


def test_scenario_of_a_bag_stored_without_model_terms_or_depth_reference(tmp_path):
    """A run stored before these fields existed ran the cores' defaults (measured, actual),
    not the Scenario's (full, nominal); a run that stores them keeps them."""
    from auv_controller.params import ModelTerms
    from auv_waves.params import DepthReference

    s = Scenario.from_mapping({'duration_s': 1.0, 'transient_s': 0.0})
    old = {k: v for k, v in s.to_mapping().items() if k not in ('model_terms', 'depth_reference')}
    for name, mapping, terms, ref in (('old', old, ModelTerms.MEASURED, DepthReference.ACTUAL),
                                      ('new', s.to_mapping(), ModelTerms.FULL, DepthReference.NOMINAL)):
        with BagWriter(tmp_path / name, custom_data={CUSTOM_DATA_KEY: json.dumps(mapping)}) as w:
            w.add_topic('/clock', 'rosgraph_msgs/msg/Clock')
        info = bag_scenario(tmp_path / name, metadata=BagReader(tmp_path / name).metadata)
        assert (info.scenario.model_terms, info.scenario.depth_reference) == (terms, ref), name

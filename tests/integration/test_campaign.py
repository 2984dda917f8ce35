"""``sil campaign``: the paper's 18 runs through the graph, here two at a time in the composed layout.

Real processes: each run is a graph container on a ROS domain the runner claims; the
campaign's runs go on in threads (``--jobs 2``). Every wait has a deadline.
"""
from __future__ import annotations

import csv
import pathlib
import signal
import subprocess
import sys
import threading

import numpy as np
import pytest
from support.rostest_utils import wait_for

import test_faults as tf
from auv_sil import cli
from auv_sil.sim import engine
from auv_bag import BagReader
from auv_bag.series import read_attitude
from auv_sil.sweeps.experiment import paper_scenarios, run_experiment
from auv_sil.sim.scenario import Disturbance, Scenario
from support.procs import alive, children_of, processes_mentioning


def test_two_runs_at_a_time_give_the_engine_s_runs(tmp_path, capsys):
    """18 runs of 1 s, two at a time: every run ok, every bag whole, each run's attitude the
    engine's (1e-9 rad) and its fin commands the engine's bit for bit, the CSV in grid order,
    its statistics (from the bags) the engine's: the same samples, variances to 1e-9 relative,
    efficiencies to 1e-6 points, as ``--check-engine`` also finds (``make run`` runs it)."""
    out = tmp_path / 'camp'
    rc = cli.main(['campaign', '--layout', 'composed', '--jobs', '2', '--duration', '1', '--transient', '0.5',
                   '--out', str(out), '--check-engine'])
    printed = capsys.readouterr().out
    assert rc == 0, printed
    assert '18 runs (0 failed)' in printed and 'TABLE II' in printed and 'TABLE III' in printed
    assert 'the tables from the bags and the in-process ones are equal' in printed, printed
    scenarios = paper_scenarios(Scenario(duration_s=1.0, transient_s=0.5), [Disturbance.FEEDFORWARD])
    with (out / 'results.csv').open() as fh:
        rows = list(csv.DictReader(fh))
    assert [pathlib.Path(r['bag']).name for r in rows] == [s.label for s in scenarios]
    assert all(r['status'] == 'ok' for r in rows), [r['reason'] for r in rows if r['status'] != 'ok']
    reference, _wall = run_experiment(scenarios, jobs=1)
    for row, ref in zip(rows, reference):
        assert int(row['n_samples']) == ref.stats.n_samples == 500, row['bag']
        for name in ('roll_var_deg2', 'pitch_var_deg2'):
            assert float(row[name]) == pytest.approx(getattr(ref.stats, name), rel=1e-9, abs=0), (row['bag'], name)
        for name in ('roll_efficiency_pct', 'pitch_efficiency_pct'):
            assert float(row[name]) == pytest.approx(getattr(ref, name), rel=0, abs=1e-6, nan_ok=True), name
    for s in scenarios:
        bag = out / s.label
        assert tf._bag_counts_match_metadata(bag) == dict.fromkeys(tf.PLANT_TOPICS + tf.REPLY_TOPICS, 1001)
        att = read_attitude(bag)
        res = engine.run(s, record=True)
        n = s.n_steps
        np.testing.assert_allclose(att.phi[:n], res.record.phi, rtol=0, atol=1e-9, err_msg=s.label)
        np.testing.assert_allclose(att.theta[:n], res.record.theta, rtol=0, atol=1e-9, err_msg=s.label)
        cmd = np.array([list(m.data.rate) for m in BagReader(bag).messages(topics=['/auv/fins/cmd'], decode=True)])
        assert np.array_equal(cmd[:n], res.record.rate_cmd), s.label


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def test_ctrl_c_stops_the_runs_in_flight_closes_their_bags_and_starts_no_more(tmp_path):
    """Started as a background job is (SIGINT ignored from its parent, so Python installs no
    handler of its own), the campaign still takes the SIGINT."""
    out = tmp_path / 'camp'
    cmd = [sys.executable, '-m', 'auv_sil.cli', 'campaign', '--layout', 'composed', '--jobs', '2',
           '--duration', '30', '--transient', '1', '--out', str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL,
                            preexec_fn=_ignore_sigint)
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True)
    reader.start()
    kids: dict[int, str] = {}
    try:
        def both_running() -> bool:
            return {ln.split()[1] for ln in list(lines) if ' sim ' in ln} >= {'1/18', '2/18'} or proc.poll() is not None
        wait_for(both_running, 90.0, what='two runs to report progress')
        assert proc.poll() is None, lines
        kids = children_of(proc.pid)
        assert len(kids) == 2 and all('graph_container' in c for c in kids.values()), kids
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=60.0)
        reader.join(timeout=10.0)
        err = proc.stderr.read()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10.0)
        for pid in kids:
            if alive(pid):
                subprocess.run(['kill', '-9', str(pid)], check=False)
    assert proc.returncode == 130, (lines[-5:], err)
    assert [ln for ln in err.splitlines() if ln.strip()] == ['ERROR: interrupted'], err
    assert not [pid for pid in kids if alive(pid)], 'a graph container outlived the campaign'
    assert not processes_mentioning(str(out)), 'a process of the campaign is still alive'
    started = sorted(p.name for p in out.iterdir() if p.is_dir() and not p.name.endswith('.run'))
    assert len(started) == 2, started  # the two in flight; none started after the signal
    for name in started:
        counts = tf._bag_counts_match_metadata(out / name)
        assert 1000 <= counts['/clock'] < 30001, counts
        tf._assert_nothing_missing(out / name)

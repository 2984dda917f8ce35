"""A run's result comes from its nodes' status channel, never from what they print (issue 24).

Bug 1: with ``sil run --live``, the live view's server logged ``Dropping client ...`` into
the runner's progress stream; the runner's reader died on ``2.533Dropping`` and the run
reported 7 of 10 s simulated, with a wrong wall time and RTF in its CSV row. Here every
node process prints garbage on stdout from its first instant on: a torn ``PROGRESS`` line,
and well-formed ``DONE``, ``READY`` and ``CLOSED`` lines with wrong numbers. The run's
result must be the true one.

Bug 3: ``sil run`` said ``20.00 s simulated in 3.8 s wall (RTF 13.49)``: the RTF of the
lockstep beside the whole run's wall time. The line now gives the lockstep's wall time with
its RTF, and the whole wall time apart.
"""
from __future__ import annotations

import csv
import re
import subprocess
import sys

import pytest

from auv_sil.graph.campaign import graph_row
from auv_sil.graph.runner import GraphOptions, run_graph
from auv_sil.sim.scenario import Scenario

GARBAGE = '''
import os, sys, threading, time
if os.environ.get('AUV_TEST_STDOUT_GARBAGE') == '1':
    def _garbage():
        lines = ['PROGRESS sim_s=2.533Dropping client 127.0.0.1:4242: handshake failed',
                 'READY recorder 99 topics', 'DONE steps=7 sim_s=7.000 wall_s=0.010 rtf=700.000 cpu_s=0.1',
                 'CLOSED recorder messages=3 last_stamp_s=0.001 missing=0 counts=/auv/imu:7']
        t_end = time.monotonic() + 120.0
        while time.monotonic() < t_end:
            for ln in lines:
                sys.stdout.write(ln + '\\n')
                sys.stdout.flush()
            time.sleep(0.05)
    threading.Thread(target=_garbage, daemon=True).start()
'''


@pytest.fixture
def garbage_env(tmp_path, monkeypatch):
    site = tmp_path / 'site'
    site.mkdir()
    (site / 'sitecustomize.py').write_text(GARBAGE)
    monkeypatch.setenv('PYTHONPATH', f'{site}:{__import__("os").environ.get("PYTHONPATH", "")}')
    monkeypatch.setenv('AUV_TEST_STDOUT_GARBAGE', '1')


@pytest.mark.parametrize('layout', ['composed', 'processes'])
def test_garbage_on_a_nodes_stdout_does_not_touch_the_result(garbage_env, tmp_path, layout):
    s = Scenario.from_mapping({'duration_s': 3.0, 'transient_s': 0.5, 'control_rate_hz': 200.0})
    run = run_graph(s, tmp_path / 'bag', GraphOptions(startup_timeout_s=60.0, lockstep_timeout_s=20.0,
                                                      layout=layout))
    log = (tmp_path / 'bag.run' / ('graph.log' if layout == 'composed' else 'plant.log')).read_text()
    assert 'handshake failed' in log, 'the garbage was not printed: the test tests nothing'
    assert run.status == 'ok', run.reason
    assert run.sim_s == pytest.approx(3.0, abs=1e-9)
    assert run.missing == 0
    assert 0.0 < run.lockstep_wall_s < run.wall_s
    # the plant's own RTF against the runner's lockstep wall time, which its lines give to 1 ms
    assert run.rtf == pytest.approx(run.sim_s / run.lockstep_wall_s, rel=2e-3 + 6e-4 / run.lockstep_wall_s, abs=2e-3)
    row = graph_row(run)
    assert row.status == 'ok' and row.extra['rtf'] == run.rtf and row.wall_s == run.wall_s
    assert row.stats is not None and row.stats.n_samples > 0


def test_the_last_line_of_sil_run_gives_the_rtf_of_the_wall_time_it_names(tmp_path):
    out = tmp_path / 'out'
    res = subprocess.run([sys.executable, '-m', 'auv_sil.cli', 'run', '--duration', '3', '--transient', '0.5',
                          '--set', 'control_rate_hz=200', '--layout', 'composed', '--out', str(out), '--name', 'r'],
                         capture_output=True, text=True, timeout=240)
    assert res.returncode == 0, res.stdout + res.stderr
    last = res.stdout.strip().splitlines()[-1]
    m = re.match(r'ok: (\S+) s simulated in (\S+) s of lockstep \(RTF (\S+)\); (\S+) s wall with start-up', last)
    assert m, last
    sim, lockstep, rtf, wall = map(float, m.groups())
    assert sim == 3.0 and lockstep < wall
    # the printed RTF is the printed simulated time over the printed wall time (to the rounding)
    # (the lockstep's wall time is printed to 0.01 s: the RTF lies between sim / (lockstep +- 0.005))
    assert sim / (lockstep + 0.0051) * 0.99 <= rtf <= sim / max(lockstep - 0.0051, 1e-6) * 1.01, last
    with (out / 'r.csv').open() as fh:
        row = next(csv.DictReader(fh))
    assert float(row['wall_s']) == pytest.approx(wall, abs=0.051)


# ---------------------------------------------------------------------- bug 2: sil play --live
def test_sil_play_live_with_its_port_in_use_or_a_missing_bag_is_one_line_and_exit_2(tmp_path):
    """It ended in ``NameError: name '_bag_error_types' is not defined``, exit 1."""
    import socket

    with socket.socket() as busy:
        busy.bind(('127.0.0.1', 0))
        busy.listen()
        port = busy.getsockname()[1]
        bag = tmp_path / 'missing'
        for argv in (['play', str(bag), '--live', '--live-port', str(port)],  # port in use
                     ['play', str(bag), '--live', '--live-port', '0'],  # a port out of range
                     ):
            res = subprocess.run([sys.executable, '-m', 'auv_sil.cli', *argv], capture_output=True, text=True,
                                 timeout=120)
            assert res.returncode == 2, res.stdout + res.stderr
            assert 'Traceback' not in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr
            assert res.stderr.startswith('ERROR: ') and res.stdout == '', res.stdout + res.stderr
    with socket.socket() as probe:  # a free port, a missing bag: the bag is named, no server starts
        probe.bind(('127.0.0.1', 0))
        free = probe.getsockname()[1]
    res = subprocess.run([sys.executable, '-m', 'auv_sil.cli', 'play', str(tmp_path / 'missing'), '--live',
                          '--live-port', str(free)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and res.stdout == '', res.stdout + res.stderr
    assert res.stderr.strip().splitlines() == [f'ERROR: {tmp_path / "missing"}: no such file or directory']

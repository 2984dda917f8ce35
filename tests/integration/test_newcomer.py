"""What a new user hits (issue 24, bug 8): a rerun of the same `sil run`, an interrupted run,
a YAML error, a misspelt field, a silent `sil authority`, and the default layout."""
from __future__ import annotations

import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest

from auv_bag import BagReader

SIL = [sys.executable, '-m', 'auv_sil.cli']
SHORT = ['--duration', '1', '--transient', '0.2', '--set', 'control_rate_hz=200']


def _sil(*args: str, timeout: float = 180) -> subprocess.CompletedProcess:
    return subprocess.run([*SIL, *args], capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL)


def test_a_rerun_is_refused_with_a_free_name_and_force_replaces_it(tmp_path):
    out = tmp_path / 'bags'
    out.mkdir()
    (out / 'r.csv').write_text('old\n')
    (out / 'r').mkdir()
    (out / 'r' / 'stale.mcap').write_bytes(b'x')
    (out / 'r_2.csv').write_text('old\n')  # r_2 is taken too: r_3 is offered
    res = _sil('run', *SHORT, '--out', str(out), '--name', 'r')
    assert res.returncode == 2 and res.stdout == '', res.stdout + res.stderr
    assert res.stderr.strip().splitlines() == [
        f'ERROR: {out / "r"} already exists; a recorded run is never overwritten: --name r_3 is free, or --force '
        f'replaces that run (its bag, logs and CSV)']
    assert (out / 'r' / 'stale.mcap').exists()  # nothing touched
    res = _sil('run', *SHORT, '--out', str(out), '--name', 'r', '--force')  # and the default layout
    assert res.returncode == 0, res.stdout + res.stderr
    assert not (out / 'r' / 'stale.mcap').exists() and BagReader(out / 'r').topics()['/auv/odom'].message_count == 201
    assert (out / 'r.run' / 'graph.log').exists(), 'the default layout is composed: one graph process'
    assert (out / 'r.csv').read_text() != 'old\n' and (out / 'r_2.csv').read_text() == 'old\n'


def test_the_help_says_which_layout_is_the_default_and_why():
    res = _sil('run', '--help', timeout=60)
    text = ' '.join(res.stdout.split())
    assert 'composed (default)' in text and 'RTF 5.2 against 1.75' in text, text


def test_an_interrupted_run_says_where_its_partial_bag_is(tmp_path):
    out = tmp_path / 'bags'
    proc = subprocess.Popen([*SIL, 'run', '--duration', '120', '--out', str(out), '--name', 'cut'],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        line = ''
        while ' sim ' not in line:  # the first progress line: the lockstep runs
            assert proc.poll() is None and time.monotonic() < deadline, proc.communicate(timeout=10)
            line = proc.stdout.readline()
        os.killpg(proc.pid, signal.SIGINT)
        _, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('ERROR: interrupted; the partial bag is ' + str(out / 'cut')), stderr
    assert str(out / 'cut.run') in lines[0]
    n = BagReader(out / 'cut').topics()['/auv/odom'].message_count
    assert 0 < n < 120_001


@pytest.mark.parametrize('kind', ['scenario', 'spec'])
def test_a_yaml_error_names_its_line_and_column(tmp_path, kind):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('duration_s: 10\nmode: roll: only\n')
    res = (_sil('params', '--scenario', str(bad), '--out', str(tmp_path / 'g.yaml'), timeout=60) if kind == 'scenario'
           else _sil('sweep', str(bad), '--out', str(tmp_path / 'o'), '--dry-run', timeout=60))
    assert res.returncode == 2, res.stderr
    assert res.stderr.count('\n') == 1 and '(line 2, column 11)' in res.stderr, res.stderr


def test_a_misspelt_field_or_preset_gets_a_did_you_mean(tmp_path):
    res = _sil('params', '--set', 'duraton_s=10', '--out', str(tmp_path / 'g.yaml'), timeout=60)
    assert res.returncode == 2
    assert res.stderr.strip() == ('ERROR: duraton_s is not a scenario field: did you mean duration_s? (all 39 '
                                  'fields are in auv_sil/config/scenario.yaml)'), res.stderr
    res = _sil('params', '--preset', 'realistc', '--out', str(tmp_path / 'g.yaml'), timeout=60)
    assert res.returncode == 2 and 'did you mean realistic?' in res.stderr, res.stderr


def test_sil_authority_says_how_far_it_is(tmp_path):
    proc = subprocess.Popen([*SIL, 'authority', '--duration', '2', '--transient', '0.5', '--depths', '5',
                             '--encounters', '45,90'], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            stdin=subprocess.DEVNULL)
    try:
        first = proc.stdout.readline()  # before any run: what it is about to do
        assert first.startswith('authority: 2 OFF runs of 2 s'), first
        stdout, stderr = proc.communicate(timeout=180)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0, stderr
    lines = stdout.splitlines()
    assert lines[0].startswith('authority: [1/2] U0 1.832 m/s, depth 5 m, gamma 45 deg')
    assert lines[1].startswith('authority: [2/2] U0 1.832 m/s, depth 5 m, gamma 90 deg')
    assert any(ln.startswith('| 1.832 | 5 | 90 |') for ln in lines)

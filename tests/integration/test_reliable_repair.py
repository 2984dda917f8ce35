"""A sample the transport drops is repaired within a heartbeat period (docs/reference/graph.md,
"Reliable repair").

A reliable reader asks for a lost sample only after the writer's next HEARTBEAT, and holds
back every later sample until the repair. Fast DDS's default period is 3 s, long enough
for a graph stopped in its first second to exit before the repair: its bag then lacked
the tail of one topic. The bench's profile (``auv_plant/fastdds_profiles.xml``) sets
50 ms. Here a reader process is frozen (SIGSTOP, as a descheduled process) while a
writer process publishes 5000 samples, more than the transport buffers for it, so samples
are lost (the control below shows they are); then the reader resumes and the time until it holds all of
them, in order, is measured: with the bench's profile, and (the control that shows the
test can fail) with Fast DDS's defaults.
"""
from __future__ import annotations

import os
import pathlib
import signal
import subprocess
import sys
import threading
import time
import xml.etree.ElementTree as ET

import pytest
from auv_io.dds_profile import DDS_PROFILE, use_bench_dds_profile
from support.rostest_utils import wait_for

PEER = pathlib.Path(__file__).resolve().parents[1] / 'support' / 'repair_peer.py'
N = 5000
#: Repair deadline after the reader resumes. Measured on the 2-core VM: 0.20-0.25 s with
#: the bench's profile, 2.7 s with Fast DDS's 3 s default (which this bound must exclude).
BOUND_S = 1.5

_NS = '{http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles}'


def _repair_time(env: dict[str, str]) -> tuple[float, str]:
    """Freeze a reader, publish N samples to it, resume it; seconds until it holds all N."""
    env = {**env, 'PYTHONUNBUFFERED': '1'}
    reader = subprocess.Popen([sys.executable, str(PEER), 'read'], env=env, stdout=subprocess.PIPE, text=True)
    writer = subprocess.Popen([sys.executable, str(PEER), 'write', str(N)], env=env, stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, text=True)
    last = {'line': '', 't': 0.0}
    writer_lines: list[str] = []

    def follow_reader() -> None:
        for line in reader.stdout:
            last['line'], last['t'] = line.strip(), time.monotonic()
    threading.Thread(target=follow_reader, daemon=True).start()
    threading.Thread(target=lambda: writer_lines.extend(ln.strip() for ln in writer.stdout), daemon=True).start()
    try:
        wait_for(lambda: 'READY' in writer_lines or writer.poll() is not None, 30.0, what='the writer to match')
        assert 'READY' in writer_lines, f'writer ended with {writer.returncode}'
        time.sleep(0.3)  # the reader has matched the writer too
        os.kill(reader.pid, signal.SIGSTOP)
        try:
            writer.stdin.write('go\n')
            writer.stdin.flush()
            wait_for(lambda: 'SENT' in writer_lines, 30.0, what=f'the writer to publish {N} samples')
            time.sleep(0.2)
        finally:
            os.kill(reader.pid, signal.SIGCONT)
        t_resume = time.monotonic()
        wait_for(lambda: last['line'].startswith(f'COUNT {N} '), 10.0, what=f'the reader to hold all {N} samples')
        return last['t'] - t_resume, last['line']
    finally:
        for proc in (writer, reader):
            if proc.poll() is None:
                proc.kill()
            proc.wait(timeout=10)


def test_a_frozen_reader_gets_every_lost_sample_within_the_bench_heartbeat(ros_env, tmp_path):
    assert ros_env['FASTRTPS_DEFAULT_PROFILES_FILE'] == str(DDS_PROFILE)
    took, line = _repair_time(ros_env)
    print(f'\nbench profile: all {N} samples {took:.3f} s after the reader resumed')
    assert line == f'COUNT {N} ORDERED'
    assert took < BOUND_S, f'repair took {took:.2f} s (bench profile: 50 ms heartbeats)'

    # Control: Fast DDS's own defaults (an empty profile file): the same loss is repaired
    # only at the 3 s heartbeat, so the bound above does discriminate.
    empty = tmp_path / 'empty_profile.xml'
    empty.write_text(f'<?xml version="1.0"?>\n<dds xmlns="{_NS[1:-1]}"><profiles/></dds>\n')
    took_default, line = _repair_time({**ros_env, 'FASTRTPS_DEFAULT_PROFILES_FILE': str(empty)})
    print(f'Fast DDS defaults: {took_default:.3f} s')
    assert line == f'COUNT {N} ORDERED'
    assert took_default > BOUND_S, (f'with Fast DDS defaults the repair took only {took_default:.2f} s: '
                                    f'no sample was lost, so this test shows nothing')


def test_the_profile_sets_a_short_writer_heartbeat_and_nothing_ros_qos_sets():
    root = ET.parse(DDS_PROFILE).getroot()
    writers = root.findall(f'{_NS}profiles/{_NS}data_writer')
    assert [w.get('is_default_profile') for w in writers] == ['true']
    period = writers[0].find(f'{_NS}times/{_NS}heartbeatPeriod')
    seconds = int(period.find(f'{_NS}sec').text) + 1e-9 * int(period.find(f'{_NS}nanosec').text)
    assert seconds == pytest.approx(0.05, abs=1e-12)
    # reliability, history and durability stay ROS QoS (rmw applies them over the profile)
    assert writers[0].find(f'{_NS}qos') is None


def test_use_bench_dds_profile_sets_it_once_and_leaves_a_users_file_alone(tmp_path):
    env: dict[str, str] = {}
    assert use_bench_dds_profile(env) == str(DDS_PROFILE) == env['FASTRTPS_DEFAULT_PROFILES_FILE']
    assert DDS_PROFILE.is_file()
    for var in ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE'):
        mine = {var: str(tmp_path / 'mine.xml')}
        assert use_bench_dds_profile(mine) == str(tmp_path / 'mine.xml')
        assert mine == {var: str(tmp_path / 'mine.xml')}


def test_the_runner_gives_its_nodes_the_profile(monkeypatch):
    from auv_sil.graph.runner import graph_env
    monkeypatch.delenv('FASTRTPS_DEFAULT_PROFILES_FILE', raising=False)
    monkeypatch.delenv('FASTDDS_DEFAULT_PROFILES_FILE', raising=False)
    assert graph_env(7, network=False)['FASTRTPS_DEFAULT_PROFILES_FILE'] == str(DDS_PROFILE)

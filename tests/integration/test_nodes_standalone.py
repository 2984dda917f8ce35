"""Each node starts alone from its shipped YAML (what `ros2 run <pkg> <exe> --params-file` does),
declares its parameters, and ends cleanly on SIGINT."""
from __future__ import annotations

import pathlib
import signal
import subprocess
import sys
import time

import pytest

from auv_sil.graph.runner import find_executable

REPO = pathlib.Path(__file__).resolve().parents[2]
NODES = [
    ('auv_plant', 'plant_node', 'auv_plant/config/plant.yaml', []),
    ('auv_waves', 'wave_node', 'auv_waves/config/waves.yaml', []),
    ('auv_controller', 'controller_node', 'auv_controller/config/controller.yaml', []),
    ('auv_recorder', 'recorder_node', 'auv_recorder/config/recorder.yaml', ['-p', 'output:={tmp}/bag']),
]


def _wait_for_node(name: str, proc: subprocess.Popen, timeout: float) -> None:
    """Wait (deadline ``timeout`` s) until a node called ``name`` is in the graph of this test's domain."""
    import rclpy
    from rclpy.node import Node

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    probe = Node('standalone_probe', context=ctx)
    try:
        end = time.monotonic() + timeout
        while name not in probe.get_node_names():
            assert proc.poll() is None, f'{name} exited at start-up'
            assert time.monotonic() < end, f'{name} not in the ROS graph after {timeout} s'
            time.sleep(0.1)
    finally:
        probe.destroy_node()
        rclpy.shutdown(context=ctx)


@pytest.mark.parametrize('pkg,exe,yaml_file,extra', NODES, ids=[n[1] for n in NODES])
def test_node_starts_from_its_yaml_and_stops_on_sigint(pkg, exe, yaml_file, extra, ros_env, tmp_path):
    argv = [sys.executable, str(find_executable(pkg, exe)), '--ros-args', '--params-file', str(REPO / yaml_file),
            *[a.format(tmp=tmp_path) for a in extra]]
    proc = subprocess.Popen(argv, env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        # import (numba loads its compiled kernels), declare parameters, create the graph: the
        # node is up once it shows in the ROS graph; it then waits for peers
        name = {'plant_node': 'plant', 'wave_node': 'waves', 'controller_node': 'controller',
                'recorder_node': 'recorder'}[exe]
        _wait_for_node(name, proc, 60.0)
        assert proc.poll() is None, proc.communicate(timeout=10)[0]
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
    assert proc.returncode == 0, out
    assert 'Traceback' not in out and 'ERROR' not in out, out
    if exe == 'recorder_node':
        assert (tmp_path / 'bag' / 'metadata.yaml').is_file()


def test_a_node_started_alone_says_what_it_waits_for_every_few_seconds(ros_env, tmp_path):
    """Issue 24, bug 7: the controller was silent for 39 s, the plant for 30 s before its
    error. Started alone (each on a ROS domain of its own), each says every WAIT_REPORT_S
    (5 s) what it waits for."""
    import contextlib
    import threading

    from auv_io.spin import WAIT_REPORT_S
    from auv_sil.graph.runner import claim_domain

    expect = {'plant_node': '/auv/fins/cmd has 0 of 1 writers', 'wave_node': 'no input yet on /auv/odom',
              'controller_node': 'no input yet on /auv/imu'}
    procs: dict[str, subprocess.Popen] = {}
    lines: dict[str, list[str]] = {exe: [] for exe in expect}

    def pump(exe: str, proc: subprocess.Popen) -> None:
        for ln in proc.stdout:
            lines[exe].append(ln.rstrip())

    def reports(exe: str) -> list[str]:
        return [ln for ln in list(lines[exe]) if 'waiting for' in ln and expect[exe] in ln]

    with contextlib.ExitStack() as stack:
        try:
            for pkg, exe, yaml_file, _ in NODES[:3]:
                env = dict(ros_env, ROS_DOMAIN_ID=str(stack.enter_context(claim_domain())))
                argv = [sys.executable, str(find_executable(pkg, exe)), '--ros-args', '--params-file',
                        str(REPO / yaml_file), '-p', 'startup_timeout_s:=60.0']
                procs[exe] = subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                              text=True)
                threading.Thread(target=pump, args=(exe, procs[exe]), daemon=True).start()
            deadline = time.monotonic() + 60.0 + 3 * WAIT_REPORT_S  # start-up (numba's cache) + two reports
            while not all(len(reports(exe)) >= 2 for exe in expect):
                assert all(p.poll() is None for p in procs.values()), \
                    {exe: (p.returncode, lines[exe][-3:]) for exe, p in procs.items()}
                assert time.monotonic() < deadline, {exe: lines[exe][-3:] for exe in procs}
                time.sleep(0.1)
            for proc in procs.values():
                proc.send_signal(signal.SIGINT)
            for proc in procs.values():
                proc.wait(timeout=20)
        finally:
            for proc in procs.values():
                if proc.poll() is None:
                    proc.kill()
                    proc.wait(timeout=10)
    for exe in expect:
        first, second = reports(exe)[:2]
        assert 'Traceback' not in '\n'.join(lines[exe]), lines[exe]
        # "waiting for 5 s: ...", "waiting for 10 s: ..."
        t1, t2 = (float(x.split('waiting for ', 1)[1].split(' s', 1)[0]) for x in (first, second))
        assert WAIT_REPORT_S - 1 <= t1 <= WAIT_REPORT_S + 2 and t2 - t1 == pytest.approx(WAIT_REPORT_S, abs=1.5)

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

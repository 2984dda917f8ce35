"""The controller node on a vehicle, installed alone: its declared closure only.

``colcon build --packages-up-to auv_controller`` installs auv_controller, auv_core, auv_io,
auv_bag and auv_stab_msgs (tests/unit/test_layers.py). Here the node runs in an environment
where nothing else of the bench is reachable: the other packages' install prefixes are left
out of PYTHONPATH and AMENT_PREFIX_PATH, and a ``sitecustomize`` refuses to import the
plant, the sea, the simulator, the recorder, dask, distributed, matplotlib and foxglove (as
if they were not installed). Fed by a vehicle "driver" (IMU and fin state only, wall clock),
with only ``-p law:=observer_smc`` (no odometry exists on this vehicle), it commands finite,
non-zero fin rates.
"""
from __future__ import annotations

import math
import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
from rclpy.qos import qos_profile_sensor_data
from support.procs import finish
from support.rostest_utils import wait_for
from support.sample_peer import ImuInjector

from auv_io.contract import FIN_NAMES  # noqa: F401  (the driver's joint names)

NOT_INSTALLED = ('auv_plant', 'auv_waves', 'auv_sil', 'auv_recorder', 'dask', 'distributed', 'matplotlib',
                 'foxglove')
SITECUSTOMIZE = '''
import sys
BLOCKED = {blocked!r}
class _NotInstalled:
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in BLOCKED:
            raise ModuleNotFoundError(f"No module named {{name!r}} (not in the controller's closure)")
        return None
sys.meta_path.insert(0, _NotInstalled())
'''


def closure_env(base: dict[str, str], tmp: pathlib.Path) -> dict[str, str]:
    site = tmp / 'site'
    site.mkdir()
    (site / 'sitecustomize.py').write_text(SITECUSTOMIZE.format(blocked=NOT_INSTALLED))

    def keep(entry: str) -> bool:
        return not any(f'{os.sep}{pkg}{os.sep}' in entry + os.sep or entry.rstrip(os.sep).endswith(os.sep + pkg)
                       for pkg in NOT_INSTALLED[:4])

    env = dict(base)
    env['PYTHONPATH'] = os.pathsep.join([str(site)] + [e for e in base.get('PYTHONPATH', '').split(os.pathsep)
                                                       if e and keep(e)])
    env['AMENT_PREFIX_PATH'] = os.pathsep.join(e for e in base.get('AMENT_PREFIX_PATH', '').split(os.pathsep)
                                               if e and keep(e))
    env['PYTHONUNBUFFERED'] = '1'
    return env


def test_the_environment_holds_only_the_closure(ros_env, tmp_path):
    env = closure_env(ros_env, tmp_path)
    probe = ('import importlib\n'
             'for m in ("auv_controller.controller_node", "auv_core.vehicle", "auv_bag.cdr", "auv_io.spin"):\n'
             '    importlib.import_module(m)\n'
             f'for m in {NOT_INSTALLED!r}:\n'
             '    try:\n        importlib.import_module(m)\n    except ModuleNotFoundError:\n        continue\n'
             '    raise SystemExit(f"{m} importable")\n'
             'print("closure ok")\n')
    res = subprocess.run([sys.executable, '-c', probe], env=env, capture_output=True, text=True, timeout=120,
                         cwd=tmp_path)
    assert res.returncode == 0 and 'closure ok' in res.stdout, res.stdout + res.stderr


def test_the_controller_runs_against_a_vehicle_driver_with_only_its_closure(ros_env, tmp_path):
    env = closure_env(ros_env, tmp_path)
    from auv_sil.graph.runner import find_executable

    argv = [sys.executable, str(find_executable('auv_controller', 'controller_node')), '--ros-args',
            '-p', 'trigger:=timer', '-p', 'use_sim_time:=false', '-p', 'control_rate_hz:=50.0',
            '-p', 'law:=observer_smc', '-p', 'input_timeout_s:=0.25']
    ctrl = subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL,
                            text=True, cwd=tmp_path)
    peer = ImuInjector(sensor_qos=qos_profile_sensor_data)
    try:
        wait_for(lambda: peer.sub_cmd.get_publisher_count() >= 1 or ctrl.poll() is not None, 60.0,
                 spin=peer.spin, what='controller outputs matched')
        assert ctrl.poll() is None, 'controller exited at start-up: ' + ctrl.stderr.read()
        t_end = time.monotonic() + 2.0
        k = 0
        while time.monotonic() < t_end:
            now = peer.now_ns()
            peer.publish_imu(now, phi=0.05, pqr=(0.05 * math.sin(math.pi * k * 0.01), 0.0, 0.0))
            peer.publish_fins(now, [0.0] * 4, [0.0] * 4)
            k += 1
            peer.spin(0.01)
    finally:
        if ctrl.poll() is None:
            ctrl.send_signal(signal.SIGINT)
        res = finish(ctrl, 20.0)
        peer.close()
    assert 'Traceback' not in res.stderr and 'not in the controller' not in res.stderr, res.stderr
    # no odometry asked for, and no model-terms rule applied: the law reads neither (issue 24,
    # bug 6: it faulted on /auv/odom, and was refused at 50 Hz for model_terms = full). An IMU
    # gap before the driver's first sample may still be reported: that is the safe state.
    assert '/auv/odom' not in res.stderr and 'model_terms' not in res.stderr, res.stderr
    cmds = np.array(list(peer.cmds.values()))
    assert len(cmds) >= 40 and np.all(np.isfinite(cmds)) and np.abs(cmds).max() > 0.0

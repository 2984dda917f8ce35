"""The wave-free law on a vehicle's wall clock (issue 15): the controller node with
``law: observer_smc`` and ``trigger: timer``, fed by a "driver" that publishes only what a
vehicle's drivers do (IMU, fin state, DVL), commands finite fin rates within the servo's
limits at its configured rate; stale or NaN input puts it in the safe state."""
from __future__ import annotations

import math
import signal
import time

import numpy as np
from auv_stab_msgs.msg import ControllerState
from geometry_msgs.msg import TwistWithCovarianceStamped
from rclpy.qos import qos_profile_sensor_data
from support.procs import finish, start_node
from support.rostest_utils import wait_for
from support.sample_peer import ImuInjector

from auv_io.spin import ns_to_stamp

RATE_HZ = 50.0
ARGS = ['-p', 'trigger:=timer', '-p', 'use_sim_time:=false', '-p', f'control_rate_hz:={RATE_HZ}',
        '-p', 'law:=observer_smc', '-p', 'disturbance:=none', '-p', 'model_terms:=measured',
        '-p', 'input_timeout_s:=0.25']
ANGLE_MAX = math.radians(20.0)
BAND = 0.1 * math.radians(60.0)  # the servo's linear band T_s rate_max


def _run(ros_env, phases):
    """Start the controller, then run ``phases`` = [(seconds, fault)] of a 100 Hz driver
    (IMU with a roll of 0.05 rad and a rolling rate, fin state at zero, a 5 Hz DVL);
    fault None, 'stale' (nothing published) or 'nan' (NaN orientation)."""
    ctrl = start_node('auv_controller', 'controller_node', ARGS, ros_env)
    peer = ImuInjector(sensor_qos=qos_profile_sensor_data)
    dvl = peer.node.create_publisher(TwistWithCovarianceStamped, '/auv/dvl', qos_profile_sensor_data)
    marks = []
    try:
        wait_for(lambda: (peer.sub_cmd.get_publisher_count() >= 1 and peer.sub_state.get_publisher_count() >= 1)
                 or ctrl.poll() is not None, 30.0, spin=peer.spin, what='controller outputs matched')
        assert ctrl.poll() is None, 'controller exited at start-up'
        peer.spin(0.5)
        for seconds, fault in phases:
            t0 = peer.now_ns()
            n = [0]

            def extra(now: int) -> None:
                n[0] += 1
                if n[0] % 20 == 0:
                    msg = TwistWithCovarianceStamped()
                    ns_to_stamp(now, msg.header.stamp)
                    msg.header.frame_id = 'base_link'
                    msg.twist.twist.linear.x = 1.832
                    dvl.publish(msg)

            end = time.monotonic() + seconds
            if fault == 'stale':
                while time.monotonic() < end:
                    peer.spin(0.01)
            else:
                k = 0
                while time.monotonic() < end:
                    now = peer.now_ns()
                    w = 0.05 * math.sin(2.0 * math.pi * 0.5 * k * 0.01)
                    peer.publish_imu(now, phi=0.05, pqr=(w, 0.0, 0.0),
                                     fault='nan_orientation' if fault == 'nan' else None)
                    peer.publish_fins(now, [0.0] * 4, [0.0] * 4)
                    extra(now)
                    k += 1
                    peer.spin(0.01)
            marks.append((t0, peer.now_ns(), fault))
    finally:
        if ctrl.poll() is None:
            ctrl.send_signal(signal.SIGINT)
        res = finish(ctrl, 15.0)
        peer.close()
    return marks, peer, res


def test_wave_free_law_commands_within_limits_on_wall_clock_and_faults_to_safe(ros_env):
    marks, peer, res = _run(ros_env, [(2.0, None), (1.0, 'stale'), (1.0, None), (1.0, 'nan')])
    assert 'Traceback' not in res.stderr, res.stderr
    (a0, a1, _), (s0, s1, _), (b0, b1, _), (n0, n1, _) = marks
    good = sorted((t, c) for t, c in peer.cmds.items() if a0 + int(0.5e9) <= t < a1)
    # its configured rate: 50 Hz over 1.5 s (a wall clock on a shared machine: +-30 %)
    assert 0.7 * 1.5 * RATE_HZ <= len(good) <= 1.3 * 1.5 * RATE_HZ, len(good)
    cmds = np.array([c for _, c in good])
    assert np.all(np.isfinite(cmds))
    assert np.max(np.abs(cmds)) > 0.0, 'the law must act on a rolling vehicle'
    # the reference the commands build stays within the stops and the servo's band of the
    # (reported, zero) fin angle: each period moves it by at most 2 bands
    assert np.max(np.abs(cmds)) / RATE_HZ <= 2.0 * BAND + 1e-9
    ref = np.cumsum(cmds / RATE_HZ, axis=0)
    assert np.max(np.abs(ref)) <= ANGLE_MAX + 1e-9
    states_good = [s for t, s in peer.states.items() if a0 + int(0.5e9) <= t < a1]
    assert states_good and all(s == (False, ControllerState.FAULT_NONE) for s in states_good)
    # stale input: the safe state within the input timeout (0.25 s)
    stale = [s for t, s in peer.states.items() if s0 + int(0.5e9) <= t < s1]
    assert stale and all(s == (True, ControllerState.FAULT_STALE_IMU) for s in stale), stale[:3]
    # NaN orientation: the safe state
    nan = [s for t, s in peer.states.items() if n0 + int(0.3e9) <= t < n1]
    assert nan and all(s[0] and s[1] != ControllerState.FAULT_NONE for s in nan), nan[:3]
    # good again in between: control resumed
    resumed = [s for t, s in peer.states.items() if b0 + int(0.5e9) <= t < b1]
    assert resumed and all(s == (False, ControllerState.FAULT_NONE) for s in resumed)

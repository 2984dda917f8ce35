"""The controller node's body-velocity input and its stale-input faults (``model_terms`` paper / full, the default).

- Sample trigger: a real controller node fed IMU, fin state and odometry samples with a
  varying sway, heave and yaw rate answers with exactly the commands of the core called
  in-process with v, w and their backward differences (bit-identical), and not with the
  commands of the IMU-only (measured) inversion.
- Timer trigger on wall time: without ``/auv/odom`` the node reports FAULT_STALE_VELOCITY
  and commands the safe state; once odometry arrives it controls again. The same for a
  missing ``/waves/wrench`` in feedforward mode (FAULT_STALE_WAVES).
- FULL terms are refused below 200 Hz (core and node), with one line.

Real node processes on the test's own ROS domain (``ros_env``); every wait has a deadline.
"""
from __future__ import annotations

import math
import signal

from auv_controller.controller import IntegratedController
from auv_controller.params import ControllerParams, ControlMode, Disturbance, ModelTerms
from auv_core.fins import FinParams
from auv_core.frames import euler_ned_to_quaternion_enu, quaternion_enu_to_euler_ned
from auv_core.vehicle import VehicleParams
from auv_stab_msgs.msg import ControllerState
from support.rostest_utils import wait_for

from support.procs import finish, start_node
from support.sample_peer import ImuInjector

TC_NS = 1_000_000


def _inputs(k: int):
    """Attitude, rates, fins and body velocity of sample k (FRD; smooth, non-trivial)."""
    t = k * 1e-3
    phi, theta = 0.05 * math.cos(3.0 * t), -0.03 * math.sin(2.0 * t)
    pqr = (0.02 * math.sin(5.0 * t), 0.01 * math.cos(4.0 * t), 0.005)
    alpha = [0.1 * math.sin(t + i) for i in range(4)]
    omega = [0.2 * math.cos(t + i) for i in range(4)]
    vel = (0.05 * math.sin(40.0 * t), -0.04 * math.cos(30.0 * t), 0.01 * math.sin(20.0 * t))  # v, w, r
    return phi, theta, pqr, alpha, omega, vel


def _expected(n: int, terms: ModelTerms) -> list[list[float]]:
    params = ControllerParams(mode=ControlMode.INTEGRATED, disturbance=Disturbance.NONE, model_terms=terms,
                              T=1e-3).validate()
    core = IntegratedController(params, VehicleParams(U0=1.832), FinParams())
    out, prev = [], None
    for k in range(n):
        phi, theta, (p, q, r_imu), alpha, omega, (v, w, r) = _inputs(k)
        quat = tuple(float(x) for x in euler_ned_to_quaternion_enu(phi, theta, 0.0))
        phi_r, theta_r, _ = quaternion_enu_to_euler_ned(quat)  # what the node reads back
        extra = {}
        if terms is not ModelTerms.MEASURED:
            rates = (0.0, 0.0, 0.0) if prev is None else tuple((a - b) / 1e-3 for a, b in zip((v, w, r), prev))
            extra = {'v': v, 'w': w, 'vdot': rates[0], 'wdot': rates[1], 'rdot': rates[2]}
            prev = (v, w, r)
        res = core.step(k * 1e-3, phi_r, theta_r, p, q, r_imu, alpha, omega, None, **extra)
        out.append([float(x) for x in res.omega_cmd])
    return out


def test_full_terms_use_odometry_velocity_and_its_backward_difference(ros_env):
    n = 60
    ctrl = start_node('auv_controller', 'controller_node',
                      ['-p', 'disturbance:=none', '-p', 'trigger:=sample', '-p', 'model_terms:=full'], ros_env)
    peer = ImuInjector()
    try:
        wait_for(lambda: (peer.matched() and peer.pub_odom.get_subscription_count() >= 1) or ctrl.poll() is not None,
                 30.0, spin=peer.spin, what='controller matched')
        assert ctrl.poll() is None, 'controller exited at start-up'
        for k in range(n):
            phi, theta, pqr, alpha, omega, (v, w, r) = _inputs(k)
            t = k * TC_NS
            # odometry last: the step waits for all three
            peer.publish_imu(t, phi=phi, theta=theta, pqr=pqr)
            peer.publish_fins(t, alpha, omega)
            peer.publish_odom(t, v=v, w=w, r=r)
            wait_for(lambda: t in peer.cmds and t in peer.states, 10.0, spin=peer.spin, what=f'command {k}')
    finally:
        if ctrl.poll() is None:
            ctrl.send_signal(signal.SIGINT)
        res = finish(ctrl, 15.0)
        peer.close()
    got = [peer.cmds[k * TC_NS] for k in range(n)]
    assert got == _expected(n, ModelTerms.FULL)  # bit-identical to the core with the same inputs
    measured = _expected(n, ModelTerms.MEASURED)
    assert max(abs(a - b) for g, m in zip(got, measured) for a, b in zip(g, m)) > 1e-6, \
        'the velocity terms made no difference: the odometry was not used'
    assert all(peer.states[k * TC_NS] == (False, ControllerState.FAULT_NONE) for k in range(n))
    assert 'Traceback' not in res.stderr, res.stderr


def _missing_then_present(ros_env, extra_args, publish_extra, *, matched, fault, log_text):
    """Timer trigger on wall time, 100 Hz IMU and fin samples: 1.5 s without one input, then
    1.5 s with it (``publish_extra(peer, now)``). Asserts the fault and the safe state in the
    first phase, fault-free control in the second, and the log line."""
    timeout = 0.25
    ctrl = start_node('auv_controller', 'controller_node',
                      ['-p', 'trigger:=timer', '-p', 'use_sim_time:=false', '-p', f'input_timeout_s:={timeout}',
                       *extra_args], ros_env)
    peer = ImuInjector()
    starts: list[int] = []
    try:
        wait_for(lambda: matched(peer) or ctrl.poll() is not None, 30.0, spin=peer.spin, what='controller matched')
        assert ctrl.poll() is None, 'controller exited at start-up'
        for present in (False, True):
            starts.append(peer.now_ns())
            peer.stream(1.5, phi=0.05, alpha=[0.2, 0.2, -0.2, -0.2],
                        extra=(lambda now: publish_extra(peer, now)) if present else None)
        starts.append(peer.now_ns())
    finally:
        if ctrl.poll() is None:
            ctrl.send_signal(signal.SIGINT)
        res = finish(ctrl, 15.0)
        peer.close()
    slack = int(0.3e9) + int(timeout * 1e9)
    stale = [s for t, s in peer.states.items() if starts[0] + slack <= t < starts[1]]
    assert stale and all(s == (True, fault) for s in stale), stale[:5]
    cmds = [c for t, c in peer.cmds.items() if starts[0] + slack <= t < starts[1]]
    assert cmds and all(c[0] < 0 and c[2] > 0 and abs(c[0]) <= math.radians(60.0) + 1e-12 for c in cmds), \
        'not commanding the safe state'
    good = [s for t, s in peer.states.items() if starts[1] + slack <= t < starts[2]]
    assert good and all(s == (False, ControllerState.FAULT_NONE) for s in good), good[:5]
    assert log_text in res.stderr, res.stderr
    assert 'Traceback' not in res.stderr, res.stderr


def test_timer_mode_without_odometry_is_a_stale_velocity_fault(ros_env):
    _missing_then_present(
        ros_env, ['-p', 'disturbance:=none', '-p', 'control_rate_hz:=200.0', '-p', 'model_terms:=full'],
        lambda peer, now: peer.publish_odom(now, v=0.01, w=-0.02),
        matched=lambda peer: peer.matched(), fault=ControllerState.FAULT_STALE_VELOCITY,
        log_text='no /auv/odom body velocity within input_timeout_s')


def test_timer_mode_feedforward_without_wave_wrench_is_a_stale_waves_fault(ros_env):
    """Feedforward on wall time: no /waves/wrench is FAULT_STALE_WAVES (safe state); once
    the wrench comes, control resumes."""
    _missing_then_present(
        ros_env, ['-p', 'disturbance:=feedforward', '-p', 'control_rate_hz:=100.0', '-p', 'model_terms:=measured'],
        lambda peer, now: peer.publish_wrench(now, [0.0, 10.0, 0.0, 50.0, 20.0, 0.0]),
        matched=lambda peer: peer.matched() and peer.pub_wrench.get_subscription_count() >= 1,
        fault=ControllerState.FAULT_STALE_WAVES, log_text='no wave wrench within input_timeout_s')


def test_full_terms_are_refused_below_200_hz_with_one_line():
    """FULL diverges at 100 Hz (the roll goes to NaN in-process), so it is refused there."""
    import pytest
    from auv_controller.params import ControllerParamError
    from auv_sil.sim.scenario import Scenario, ScenarioError

    ControllerParams(model_terms=ModelTerms.FULL, T=1.0 / 200.0).validate()
    ControllerParams(model_terms=ModelTerms.PAPER, T=0.01).validate()
    with pytest.raises(ControllerParamError, match=r'^model_terms = full: allowed with T <= 0.005 \(s\), i.e. >= 200 Hz, not T = 0.01 s'):
        ControllerParams(model_terms=ModelTerms.FULL, T=0.01).validate()
    with pytest.raises(ScenarioError) as err:
        Scenario.from_mapping({'control_rate_hz': 100.0})
    assert '\n' not in str(err.value) and 'model_terms paper / measured' in str(err.value)


def test_controller_node_refuses_full_terms_at_100_hz(ros_env):
    res = finish(start_node('auv_controller', 'controller_node',
                            ['-p', 'control_rate_hz:=100.0', '-p', 'model_terms:=full'], ros_env), 30.0)
    assert res.returncode == 2, (res.returncode, res.stderr)
    errors = [ln for ln in res.stderr.splitlines() if ln.startswith('ERROR:')]
    assert len(errors) == 1 and 'model_terms = full' in errors[0] and 'allowed' in errors[0], res.stderr

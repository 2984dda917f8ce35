"""Faults: controller input faults, plant lockstep faults and fin limits, process faults.

Real node processes throughout: a controller fed by an in-test IMU / fin-state injector,
a plant answered (or not) by an in-test command peer, and whole graphs run by the runner
with a node killed or the runner interrupted. Every wait has a deadline; hand-started
processes run on the test's own claimed ROS domain (``ros_env``), and graph runs claim theirs.
"""
from __future__ import annotations

import math
import os
import pathlib
import re
import signal
import subprocess
import sys
import threading
import time

import pytest
import yaml
from auv_stab_msgs.msg import ControllerState
from support.rostest_utils import wait_for

from auv_bag.cdr import stamp_ns as cdr_stamp_ns
from auv_bag import BagReader
from auv_bag.series import read_attitude
from auv_sil.graph.runner import GraphOptions, run_graph
from auv_sil.sim.scenario import Scenario
from support.procs import alive, children_of, finish, processes_mentioning, start_node
from support.sample_peer import CommandPeer, ImuInjector

SAFE_RATE = math.radians(60.0)  # controller safe_rate_deg_s default (rad/s)


def _stop(proc: subprocess.Popen, timeout: float = 15.0):
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    return finish(proc, timeout)


def _finite(values) -> bool:
    return all(math.isfinite(v) for v in values)


def _log_time_ns(line: str) -> int:
    """The wall-clock stamp of an rclpy console log line ``[LEVEL] [sec.nsec] [node]: ...``."""
    m = re.match(r'\[\w+\] \[(\d+)\.(\d+)\]', line)
    assert m, f'not a log line: {line!r}'
    return int(m.group(1)) * 1_000_000_000 + int(m.group(2).ljust(9, '0')[:9])


# ---------------------------------------------------------------------- item 2: controller input faults
def test_nan_imu_and_fins_give_safe_state_fault_flag_one_log_and_recovery(ros_env):
    """Sample trigger: NaN / inf IMU samples, then a NaN fin state, into a real controller node."""
    tc_ns = 1_000_000
    ctrl = start_node('auv_controller', 'controller_node',
                      ['-p', 'disturbance:=none', '-p', 'trigger:=sample', '-p', 'control_rate_hz:=1000.0',
                       '-p', 'model_terms:=measured'],
                      ros_env)
    peer = ImuInjector()
    try:
        wait_for(lambda: peer.matched() or ctrl.poll() is not None, 30.0, spin=peer.spin, what='controller matched')
        assert ctrl.poll() is None, 'controller exited at start-up'
        # k:  0..99 good | 100..149 NaN quaternion | 150..199 p = +inf | 200..249 good |
        #     250..269 NaN fin angle | 270..319 good
        def imu_fault(k):
            return 'nan_orientation' if 100 <= k < 150 else 'inf_rate' if 150 <= k < 200 else None

        def fins_fault(k):
            return 'nan' if 250 <= k < 270 else None

        n = 320
        alpha = [0.2, 0.2, -0.2, -0.2]  # rad: fins deflected, so the safe state has work to do
        omega = [0.0] * 4
        for k in range(n):
            t = k * tc_ns
            peer.publish_imu(t, phi=0.05, theta=-0.03, pqr=(0.01, 0.0, 0.0), fault=imu_fault(k))
            peer.publish_fins(t, alpha, omega, fault=fins_fault(k))
            wait_for(lambda: t in peer.cmds and t in peer.states, 10.0, spin=peer.spin, what=f'command {k}')
            if imu_fault(k) or fins_fault(k):
                # the fins follow the safe command (an ideal actuator), so its return shows
                omega = list(peer.cmds[t])
                alpha = [a + w * 1e-3 for a, w in zip(alpha, omega)]
    finally:
        res = _stop(ctrl)
        peer.close()

    stamps = [k * tc_ns for k in range(n)]
    assert peer.order == stamps, 'one command per sample, in order'
    for k, t in enumerate(stamps):
        cmd = peer.cmds[t]
        assert _finite(cmd), f'non-finite command {cmd} at k = {k}'
        fault_flag, code = peer.states[t]
        if imu_fault(k):
            assert (fault_flag, code) == (True, ControllerState.FAULT_NONFINITE_IMU), k
        elif fins_fault(k):
            assert (fault_flag, code) == (True, ControllerState.FAULT_NONFINITE_FINS), k
        else:
            assert (fault_flag, code) == (False, ControllerState.FAULT_NONE), k
        if imu_fault(k):  # safe state: every fin back towards neutral, within the safe rate limit
            assert all(abs(w) <= SAFE_RATE + 1e-12 for w in cmd), cmd
    # The IMU episode drove the deflected fins back towards 0 monotonically.
    assert any(abs(w) > 1e-6 for w in peer.cmds[stamps[50]]), 'the controller is active before the fault'
    fault_cmds = [peer.cmds[t] for t in stamps[100:200]]
    for i, a0 in enumerate([0.2, 0.2, -0.2, -0.2]):
        assert all(-math.copysign(1.0, a0) * c[i] > 0 for c in fault_cmds), f'fin {i + 1} not returning'
    # NaN fin angle (fin 1): the others return towards neutral; fin 1 gets no more than the
    # safe rate (the node reads its angle as 0, so it only cancels the fin's own rate).
    for c in (peer.cmds[t] for t in stamps[250:270]):
        assert c[1] < 0 and c[2] > 0 and c[3] > 0 and abs(c[0]) <= SAFE_RATE, c
    # Logged once per episode (not per sample), and the recovery is said.
    log = [ln for ln in res.stderr.splitlines() if 'input fault' in ln or 'good again' in ln]
    assert len(log) == 4, res.stderr
    assert 'IMU sample is NaN or infinite' in log[0] and 'ERROR' in log[0]
    assert 'good again' in log[1] and 'IMU' in log[1]
    assert 'fin state is NaN or infinite' in log[2]
    assert 'good again' in log[3] and 'fin state' in log[3]
    assert 'Traceback' not in res.stderr


def test_stale_inputs_in_timer_mode_on_wall_time(ros_env):
    """Timer trigger, use_sim_time false: an IMU that goes silent, then a fin state that does."""
    timeout = 0.25  # input_timeout_s
    ctrl = start_node('auv_controller', 'controller_node',
                      ['-p', 'disturbance:=none', '-p', 'trigger:=timer', '-p', 'use_sim_time:=false',
                       '-p', 'control_rate_hz:=100.0', '-p', f'input_timeout_s:={timeout}',
                       '-p', 'model_terms:=measured'], ros_env)
    peer = ImuInjector()
    phases = [('good', True, True), ('imu silent', False, True), ('good again', True, True),
              ('fins silent', True, False), ('good at last', True, True)]
    phase_s = 1.0
    starts: list[int] = []
    try:
        wait_for(lambda: peer.matched() or ctrl.poll() is not None, 30.0, spin=peer.spin, what='controller matched')
        assert ctrl.poll() is None, 'controller exited at start-up'

        def good_state_after(t0: int) -> bool:  # warm-up: good samples until the controller is out of
            now = peer.now_ns()                 # its start-up fault (its timer may fire before our first sample)
            peer.publish_imu(now, phi=0.05)
            peer.publish_fins(now, [0.2, 0.2, -0.2, -0.2], [0.0] * 4)
            return any(t > t0 and s == (False, ControllerState.FAULT_NONE) for t, s in peer.states.items())

        t_warm = peer.now_ns()
        wait_for(lambda: good_state_after(t_warm), 20.0, spin=lambda dt: peer.spin(0.01), what='a fault-free state')
        for _name, imu_on, fins_on in phases:
            starts.append(peer.now_ns())
            end = time.monotonic() + phase_s
            next_pub = 0.0
            while time.monotonic() < end:
                if time.monotonic() >= next_pub:  # samples at 100 Hz, stamped with the wall clock
                    next_pub = time.monotonic() + 0.01
                    now = peer.now_ns()
                    if imu_on:
                        peer.publish_imu(now, phi=0.05)
                    if fins_on:
                        peer.publish_fins(now, [0.2, 0.2, -0.2, -0.2], [0.0] * 4)
                peer.spin(max(0.0, min(0.01, next_pub - time.monotonic())))
        starts.append(peer.now_ns())
        t_end = starts[-1]
        wait_for(lambda: any(t >= t_end for t in peer.states), 5.0, spin=peer.spin, what='last states')
    finally:
        res = _stop(ctrl)
        peer.close()

    assert all(_finite(c) for c in peer.cmds.values()), 'a non-finite fin command was published'
    expected = {1: ControllerState.FAULT_STALE_IMU, 3: ControllerState.FAULT_STALE_FINS}
    slack = int(0.3e9)  # DDS and scheduling on a busy machine
    for i, (name, _, _) in enumerate(phases):
        t0, t1 = starts[i], starts[i + 1]
        if i in expected:
            # stale once the last sample is older than the timeout, until the phase ends
            window = [s for t, s in peer.states.items() if t0 + int(timeout * 1e9) + slack <= t < t1]
            assert window and all(s == (True, expected[i]) for s in window), (name, window[:5])
            cmds = [c for t, c in peer.cmds.items() if t0 + int(timeout * 1e9) + slack <= t < t1]
            assert all(c[0] < 0 and c[2] > 0 and abs(c[0]) <= SAFE_RATE for c in cmds), 'not back to neutral'
        else:
            window = [s for t, s in peer.states.items() if t0 + slack <= t < t1]
            assert window and all(s == (False, ControllerState.FAULT_NONE) for s in window), (name, window[:5])
    # Log lines after the warm-up (a timer that fires before the first sample opens with a
    # stale-input episode of its own): one per episode and one per recovery, nothing per sample.
    log = [ln for ln in res.stderr.splitlines() if ('input fault' in ln or 'good again' in ln)
           and _log_time_ns(ln) >= starts[0]]
    assert len(log) == 4, res.stderr
    assert 'no IMU sample within input_timeout_s' in log[0]
    assert 'good again' in log[1]
    assert 'no fin state within input_timeout_s' in log[2]
    assert 'good again' in log[3]


# ---------------------------------------------------------------------- item 3: plant faults
def _plant_params(tmp_path: pathlib.Path, **values) -> pathlib.Path:
    base = {'control_rate_hz': 100.0, 'plant_step_s': 0.001, 'duration_s': 1.0, 'lockstep_waves': False,
            'lockstep_controller': True, 'lockstep_timeout_s': 0.5, 'startup_timeout_s': 15.0,
            'actuator.mode': 'ideal', 'required_subscribers': ['/auv/fins/state=1']}
    base.update(values)
    path = tmp_path / 'plant.yaml'
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': base}}))
    return path


def _run_plant(peer: CommandPeer | None, params: pathlib.Path, env: dict[str, str], timeout: float):
    plant = start_node('auv_plant', 'plant_node', ['--params-file', str(params)], env)
    try:
        if peer is not None:
            wait_for(lambda: plant.poll() is not None, timeout, spin=peer.spin, what='plant exit')
        return finish(plant, timeout)
    finally:
        if plant.poll() is None:
            plant.kill()
            plant.wait(timeout=10)


@pytest.mark.parametrize('missing', ['/auv/fins/cmd', '/waves/wrench'])
def test_lockstep_timeout_stops_naming_the_missing_input(ros_env, tmp_path, missing):
    """The peer answers steps 0..9 and then goes silent: the plant stops, one line, non-zero exit."""
    tc_ns = 10_000_000
    if missing == '/auv/fins/cmd':
        peer = CommandPeer(tc_ns, command=lambda k: [0.0] * 4 if k < 10 else None)
        params = _plant_params(tmp_path, lockstep_timeout_s=0.5)
    else:
        peer = CommandPeer(tc_ns, wrench=lambda k: [0.0] * 6 if k < 10 else None)
        params = _plant_params(tmp_path, lockstep_timeout_s=0.5, lockstep_waves=True, lockstep_controller=False)
    try:
        res = _run_plant(peer, params, ros_env, 30.0)
    finally:
        peer.close()
    assert res.returncode != 0
    assert 'Traceback' not in res.stderr, res.stderr
    errors = [ln for ln in res.stderr.splitlines() if 'ERROR' in ln]
    assert len(errors) == 1, res.stderr
    assert missing in errors[0] and 't = 0.100 s' in errors[0] and 'lockstep_timeout_s' in errors[0], errors[0]
    assert 'DONE' not in res.stdout
    assert max(peer.fins) == 10 * tc_ns, 'the plant must not step past the missing input'


def test_plant_without_controller_stops_naming_fins_cmd(ros_env, tmp_path):
    """No writer on /auv/fins/cmd at all: the start-up wait ends with one line naming it."""
    res = _run_plant(None, _plant_params(tmp_path, startup_timeout_s=1.0, required_subscribers=['']), ros_env,
                     30.0)
    assert res.returncode == 2
    assert 'Traceback' not in res.stderr, res.stderr
    errors = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(errors) == 1 and errors[0].startswith('ERROR: ') and '/auv/fins/cmd' in errors[0], res.stderr


def test_lockstep_timeout_hold_keeps_going_on_the_last_command(ros_env, tmp_path):
    """on_timeout hold: the plant warns once and integrates on with the last command held."""
    tc_ns, rate = 10_000_000, 0.1  # rad/s on every fin, ideal actuator
    peer = CommandPeer(tc_ns, command=lambda k: [rate] * 4 if k < 10 else None)
    params = _plant_params(tmp_path, on_timeout='hold', lockstep_timeout_s=0.05, duration_s=0.3)
    try:
        res = _run_plant(peer, params, ros_env, 30.0)
    finally:
        peer.close()
    assert res.returncode == 0, res.stderr
    assert 'DONE steps=30 ' in res.stdout
    assert sum('holding the last input' in ln for ln in res.stderr.splitlines()) == 1, res.stderr
    # ideal actuator: omega ramps 0 -> rate over the first period, then stays; alpha = rate t - rate Tc / 2
    alpha, omega = peer.fins[30 * tc_ns]
    assert alpha == pytest.approx([rate * 0.3 - rate * 0.005] * 4, abs=1e-9)
    assert omega == pytest.approx([rate] * 4, abs=1e-12)


def test_fin_limits_hold_whatever_the_command(ros_env, tmp_path):
    """Huge, infinite and NaN rate commands into a limited actuator: angle, rate, accel stay within limits."""
    tc_ns, tc = 10_000_000, 0.01
    amax, wmax, accmax = 20.0, 60.0, 600.0  # deg, deg/s, deg/s^2

    def command(k):
        if k < 80:
            return [1e6, -1e6, 1e9, -1e300]
        if k < 160:
            return [-1e6, 1e6, -1e9, 1e300]
        return [math.inf, -math.inf, math.nan, 1e6 if k % 2 else -1e6]

    peer = CommandPeer(tc_ns, command=command)
    params = _plant_params(tmp_path, duration_s=2.0, **{'actuator.mode': 'limited', 'actuator.angle_max_deg': amax,
                                                        'actuator.rate_max_deg_s': wmax,
                                                        'actuator.accel_max_deg_s2': accmax})
    try:
        res = _run_plant(peer, params, ros_env, 60.0)
    finally:
        peer.close()
    assert res.returncode == 0, res.stderr
    stamps = sorted(peer.fins)
    assert stamps == [k * tc_ns for k in range(201)]
    a_lim, w_lim, acc_lim = math.radians(amax), math.radians(wmax), math.radians(accmax)
    peak_a = peak_w = 0.0
    prev = None
    for t in stamps:
        alpha, omega = peer.fins[t]
        assert _finite(alpha) and _finite(omega), t
        assert all(abs(a) <= a_lim + 1e-9 for a in alpha), (t, alpha)
        assert all(abs(w) <= w_lim + 1e-9 for w in omega), (t, omega)
        if prev is not None:
            assert all(abs(w - w0) <= acc_lim * tc + 1e-9 for w, w0 in zip(omega, prev)), (t, omega, prev)
        prev = omega
        peak_a, peak_w = max(peak_a, *map(abs, alpha)), max(peak_w, *map(abs, omega))
    # not vacuous: the commands drove the fins onto their stops at full rate
    assert peak_a >= a_lim - 1e-6 and peak_w >= w_lim - 1e-6
    # the NaN command on fin 3 reads as zero rate: fin 3 comes to rest at the end
    assert abs(peer.fins[stamps[-1]][1][2]) < 1e-9


# ---------------------------------------------------------------------- item 4: process faults
def test_killed_controller_fails_the_run_quickly_and_the_bag_reads(tmp_path):
    s = Scenario(duration_s=3.0, transient_s=0.5)
    bag = tmp_path / 'killed'
    state = {'sim': 0.0}
    result: dict[str, object] = {}

    def go():
        try:
            result['run'] = run_graph(s, bag, GraphOptions(progress_interval_s=0.1, startup_timeout_s=60.0),
                                      progress=lambda sim, wall, rtf: state.__setitem__('sim', sim))
        finally:
            result['returned'] = time.monotonic()

    runner = threading.Thread(target=go, daemon=True)
    runner.start()
    wait_for(lambda: state['sim'] >= 0.5 or not runner.is_alive(), 90.0, what='sim time 0.5 s')
    assert runner.is_alive(), result
    kids = {pid: cmd for pid, cmd in children_of(os.getpid()).items() if str(bag) in cmd}  # this run's nodes
    ctrl = [pid for pid, cmd in kids.items() if 'controller_node' in cmd]
    assert len(kids) == 4 and len(ctrl) == 1, kids
    sim_at_kill = state['sim']
    t_kill = time.monotonic()
    os.kill(ctrl[0], signal.SIGKILL)
    runner.join(timeout=60.0)
    assert not runner.is_alive(), 'runner did not return within 60 s of the kill'
    run = result['run']
    noticed, returned = run.noticed_at - t_kill, result['returned'] - t_kill
    print(f'\nkill -> noticed {noticed:.3f} s, kill -> runner returned {returned:.3f} s')
    assert 0.0 <= noticed < 2.0, f'noticed {noticed:.3f} s after the kill'
    # Returning includes the others' clean stop: the plant's bounded drain (5 s budget) may wait
    # for acknowledgements the dead controller's readers never send; the runner's grace is 10 s.
    assert returned < 20.0, f'runner returned {returned:.3f} s after the kill'
    assert run.status == 'failed'
    assert 'controller' in run.reason and 'died' in run.reason and '-9' in run.reason, run.reason
    assert run.exit_codes['controller'] == -9
    assert not [pid for pid in kids if alive(pid)], 'a node outlived the run'
    assert not processes_mentioning(str(bag)), 'a process of the run is still alive'
    # the results row carries the failure; the bag reads up to it
    from auv_sil.graph.campaign import graph_row as _graph_row
    row = _graph_row(run)
    assert row.status == 'failed' and 'controller' in row.reason
    att = read_attitude(bag)
    assert not att.truncated
    assert att.t[0] == 0.0 and all(b > a for a, b in zip(att.t, att.t[1:]))
    assert sim_at_kill - 0.01 <= att.t[-1] < s.duration_s, (sim_at_kill, att.t[-1])
    assert _finite(att.phi) and _finite(att.theta)
    # the plant's and the wave node's streams are whole up to the stop; the dead controller's end early
    assert _assert_nothing_missing(bag, dead=('/auv/fins/cmd', '/controller/state')) >= 500


def _bag_counts_match_metadata(bag: pathlib.Path) -> dict[str, int]:
    reader = BagReader(bag)
    assert not reader.truncated, 'bag not finalised'
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    declared = {t['topic_metadata']['name']: t['message_count'] for t in meta['topics_with_message_count']}
    counted: dict[str, int] = dict.fromkeys(declared, 0)
    for m in reader.messages():
        counted[m.topic] = counted.get(m.topic, 0) + 1
    assert counted == declared
    assert meta['message_count'] == sum(counted.values())
    return counted


PLANT_TOPICS = ('/clock', '/auv/imu', '/auv/odom', '/auv/fins/state')
REPLY_TOPICS = ('/waves/wrench', '/waves/elevation', '/auv/fins/cmd', '/controller/state')


def _assert_nothing_missing(bag: pathlib.Path, tc_ns: int = 1_000_000, *, dead: tuple[str, ...] = ()) -> int:
    """No message of a stopped run is missing from its bag: every topic holds the steps
    t = 0, Tc, 2 Tc, ... without a gap (log time = stamp, in order), the plant's four topics
    the same N steps, and each reply topic N or N - 1 (the last state may be unanswered when
    the stop comes), except the topics of a node in ``dead``, which end early. Returns N."""
    stamps: dict[str, list[int]] = {}
    for m in BagReader(bag).messages():
        assert m.log_time_ns == cdr_stamp_ns(m.data), (m.topic, m.log_time_ns)
        stamps.setdefault(m.topic, []).append(m.log_time_ns)
    for topic, ts in stamps.items():
        gaps = [(a, b) for a, b in zip(ts, ts[1:]) if b - a != tc_ns]
        assert ts[0] == 0 and not gaps, f'{topic}: {len(ts)} messages, first at {ts[0]} ns, gaps {gaps[:3]}'
    n = len(stamps['/clock'])
    assert {t: len(stamps.get(t, [])) for t in PLANT_TOPICS} == dict.fromkeys(PLANT_TOPICS, n)
    for topic in REPLY_TOPICS:
        have = len(stamps.get(topic, []))
        if any(topic.startswith(d) for d in dead):
            assert have <= n, (topic, have, n)
        else:
            assert n - 1 <= have <= n, f'{topic}: {have} messages for {n} plant steps'
    return n


def _start_sil_run(out: pathlib.Path, name: str, duration_s: float, layout: str = 'processes') -> subprocess.Popen:
    """``sil run`` in a process of its own; its stdout lines are collected in ``cli.lines``."""
    cli = subprocess.Popen([sys.executable, '-m', 'auv_sil.cli', 'run', '--duration', f'{duration_s:g}',
                            '--transient', '1', '--out', str(out), '--name', name, '--layout', layout],
                           stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL)
    cli.lines = []  # type: ignore[attr-defined]
    threading.Thread(target=lambda: cli.lines.extend(cli.stdout), daemon=True).start()  # type: ignore[attr-defined]
    return cli


def _wait_running(cli: subprocess.Popen, layout: str = 'processes') -> dict[int, str]:
    """Wait for the first progress line (sim t = 1 s: the graph runs and records); return
    the node processes (four, or the one graph container of ``layout: composed``)."""
    lines = cli.lines  # type: ignore[attr-defined]
    wait_for(lambda: any(' sim ' in ln for ln in lines) or cli.poll() is not None, 90.0, what='progress')
    assert cli.poll() is None, f'sil run ended early: {lines}'
    kids = children_of(cli.pid)
    assert len(kids) == (1 if layout == 'composed' else 4) and all('--params-file' in c for c in kids.values()), kids
    if layout == 'composed':
        assert all('graph_container' in c for c in kids.values()), kids
    return kids


@pytest.mark.parametrize('sig,again,layout', [(signal.SIGINT, None, 'processes'),
                                              (signal.SIGTERM, signal.SIGINT, 'processes'),
                                              (signal.SIGINT, None, 'composed'),
                                              (signal.SIGTERM, signal.SIGINT, 'composed')],
                         ids=['SIGINT', 'SIGTERM-then-SIGINT', 'SIGINT-composed', 'SIGTERM-then-SIGINT-composed'])
def test_signal_to_sil_run_leaves_no_child_and_a_finalised_bag(tmp_path, sig, again, layout):
    """A signal (and an impatient Ctrl-C during the clean-up) stops every node and closes the bag."""
    out = tmp_path / 'bags'
    # composed runs 3-4 times faster: a longer record, so that the signal comes mid-run
    cli = _start_sil_run(out, 'sig', 4.0 if layout == 'processes' else 12.0, layout)
    try:
        kids = _wait_running(cli, layout)
        t_sig = time.monotonic()
        cli.send_signal(sig)
        if again is not None:  # while the runner is stopping its nodes
            wait_for(lambda: any(not alive(pid) for pid in kids) or cli.poll() is not None, 30.0,
                     what='the clean-up to begin')
            cli.send_signal(again)
        _, err = cli.communicate(timeout=60.0)
        print(f'\n{signal.Signals(sig).name}{"+" + signal.Signals(again).name if again else ""} -> sil run '
              f'exited after {time.monotonic() - t_sig:.2f} s')
    finally:
        if cli.poll() is None:
            cli.kill()
            cli.wait(timeout=10)
    assert cli.returncode == 130, err
    assert 'Traceback' not in err, err
    # one line, saying where the partial bag is (issue 24, bug 8)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith(f'ERROR: interrupted; the partial bag is {out / "sig"}'), err
    assert not [pid for pid in kids if alive(pid)], 'a node process outlived the runner'
    assert not processes_mentioning(str(out)), 'a process of the run is still alive'
    counts = _bag_counts_match_metadata(out / 'sig')
    assert 1000 <= counts['/clock'] <= (4001 if layout == 'processes' else 12001), counts
    _assert_nothing_missing(out / 'sig')


@pytest.mark.parametrize('layout', ['processes', 'composed'])
def test_sigkill_of_sil_run_stops_every_node_and_the_bag_reads(tmp_path, layout):
    """A runner killed outright cannot clean up: its nodes get SIGTERM from the kernel
    (PR_SET_PDEATHSIG), stop on their own, and the recorder closes the bag."""
    out = tmp_path / 'bags'
    cli = _start_sil_run(out, 'killed', 30.0 if layout == 'processes' else 100.0, layout)
    kids: dict[int, str] = {}
    try:
        kids = _wait_running(cli, layout)
        cli.kill()
        cli.wait(timeout=10)
        wait_for(lambda: not [pid for pid in kids if alive(pid)], 60.0,
                 what='every node to exit (a stopping node drains for at most a few seconds)')
    finally:
        if cli.poll() is None:
            cli.kill()
            cli.wait(timeout=10)
        for pid in kids:  # a failed test must not leave orphans behind either
            if alive(pid):
                os.kill(pid, signal.SIGKILL)
    assert not processes_mentioning(str(out)), 'a process of the run is still alive'
    counts = _bag_counts_match_metadata(out / 'killed')
    assert counts['/clock'] >= 1000, counts  # at least the first simulated second is in the bag
    _assert_nothing_missing(out / 'killed')


def test_bag_complete_needs_the_plant_done_every_topic_whole_and_nothing_missing():
    from auv_sil.graph.runner import _bag_complete
    whole = {'done': True, 'steps': 100, 'missing': 0, 'counts': {'/clock': 101, '/auv/imu': 101}}
    assert _bag_complete(whole) == 101
    for change in ({'done': False}, {'steps': None}, {'missing': 1}, {'missing': None}, {'counts': None},
                   {'counts': {'/clock': 101, '/auv/imu': 100}}):
        assert _bag_complete({**whole, **change}) is None, change


def test_a_responder_stuck_at_the_stop_of_a_whole_run_is_a_warning_not_a_failure(tmp_path):
    """The wave node hangs once the plant is done (here: SIGSTOP, so it cannot handle the
    runner's SIGINT); the runner kills it after its 10 s grace. The run's data are whole, so
    the run is ok with a warning naming the node, and the bag reads with every step."""
    s = Scenario(duration_s=1.0, transient_s=0.2)
    bag = tmp_path / 'stuck'
    frozen: list[int] = []

    def on_progress(sim, wall, rtf):
        if sim >= s.duration_s and not frozen:  # the plant's DONE line: every reply is in
            for pid, cmd in children_of(os.getpid()).items():
                if str(bag) in cmd and 'wave_node' in cmd:
                    os.kill(pid, signal.SIGSTOP)
                    frozen.append(pid)
    run = run_graph(s, bag, GraphOptions(startup_timeout_s=60.0), progress=on_progress)
    assert frozen, 'the wave node was not found'
    assert run.status == 'ok', run.reason
    assert run.reason.startswith('warning: waves node exited with -9 while stopping'), run.reason
    assert 'the bag is complete: 1001 messages on every topic' in run.reason, run.reason
    assert run.exit_codes['waves'] == -9 and run.missing == 0
    assert _assert_nothing_missing(bag) == 1001

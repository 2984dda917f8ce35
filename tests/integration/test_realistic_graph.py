"""The realistic vehicle through the node graph (issue 14): real processes, one domain each.

- every topic at its rate: the per-step topics at the control rate (100 Hz), the DVL at 5 Hz
  (stamped at the ping, published one tick later), the depth at 10 Hz;
- the IMU's gyro noise in the bag has the configured level (sensed minus true rates);
- graph == engine (same core calls in the same order, sensors included); a same-seed rerun
  gives identical bags;
- the controller of the realistic preset subscribes to no ground truth and no wave topic
  (the live graph, asked with rclpy; the paper preset's controller, for contrast, does).
"""
from __future__ import annotations

import math
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from auv_bag import cdr
from auv_core.frames import quaternion_enu_to_euler_ned
from auv_plant.sensors import DvlParams, ImuParams
from auv_sil.sim import engine
from auv_bag import BagReader
from auv_bag.series import read_attitude
from auv_sil.graph.runner import GraphOptions, find_executable, run_graph
from auv_sil.sim.scenario import Scenario
from support.procs import finish

STEP_TOPICS = ['/clock', '/auv/imu', '/auv/odom', '/auv/fins/state', '/auv/fins/cmd', '/waves/wrench',
               '/controller/state', '/waves/elevation']
TC_NS = 10_000_000  # 100 Hz


def _run(tmp: pathlib.Path, name: str, **fields) -> tuple[Scenario, pathlib.Path]:
    s = Scenario.from_mapping({'preset': 'realistic', 'duration_s': 5.0, 'transient_s': 1.0, **fields})
    run = run_graph(s, tmp / name, GraphOptions(startup_timeout_s=60.0, lockstep_timeout_s=20.0))
    assert run.status == 'ok', run.reason
    assert run.missing == 0
    return s, run.bag


@pytest.fixture(scope='module')
def realistic_run(tmp_path_factory):
    return _run(tmp_path_factory.mktemp('realistic'), 'five')


def _header_stamps(bag: pathlib.Path, topic: str) -> list[int]:
    return [cdr.stamp_ns(bytes(m.data)) for m in BagReader(bag).messages(topics=[topic])]


def test_every_topic_at_its_rate(realistic_run):
    s, bag = realistic_run
    reader = BagReader(bag)
    assert sorted(reader.topics()) == sorted(STEP_TOPICS + ['/auv/dvl', '/auv/depth'])
    n = s.n_steps
    for topic in STEP_TOPICS:
        assert _header_stamps(bag, topic) == [k * TC_NS for k in range(n + 1)], topic
    # DVL pings every 0.2 s, stamped at the ping; the 4 ms latency is one 10 ms tick
    # (tests/unit/test_realistic_vehicle.py), so the ping of t = 5.0 s is after the record
    assert _header_stamps(bag, '/auv/dvl') == [k * 200_000_000 for k in range(25)]
    assert _header_stamps(bag, '/auv/depth') == [k * 100_000_000 for k in range(51)]


def test_gyro_noise_in_the_bag_has_the_configured_level(realistic_run):
    """std(sensed - true rate) = N sqrt(rate) = 0.01 deg/s/sqrt(Hz) x 10 = 0.1 deg/s (the bias,
    ~0.005 deg/s, adds 0.1 % to the variance); 1503 samples: 10 % tolerance (about 5 sigma)."""
    _, bag = realistic_run
    imu = [cdr.decode_imu(bytes(m.data)) for m in BagReader(bag).messages(topics=['/auv/imu'])]
    odom = [cdr.decode_odometry(bytes(m.data)) for m in BagReader(bag).messages(topics=['/auv/odom'])]
    sensed = np.array([m[2] for m in imu])
    true = np.array([m[2][3:6] for m in odom])
    err = sensed - true
    expected = ImuParams().gyro_white_std
    assert np.std(err) == pytest.approx(expected, rel=0.10)
    # the attitude: the sensed roll differs from the true roll (AHRS error), by about its RMS
    roll_s = np.array([quaternion_enu_to_euler_ned(m[1])[0] for m in imu])
    roll_t = np.array([quaternion_enu_to_euler_ned(m[1][3:7])[0] for m in odom])
    assert 0.0 < np.max(np.abs(roll_s - roll_t)) < 5 * ImuParams().roll_pitch_accuracy


def test_dvl_covariance_is_the_configured_noise(realistic_run):
    _, bag = realistic_run
    p = DvlParams()
    for m in BagReader(bag).messages(topics=['/auv/dvl']):
        _, twist, cov = cdr.decode_twist_covariance(bytes(m.data))
        speed2 = twist[0] ** 2 + twist[1] ** 2 + twist[2] ** 2
        # the covariance is of the true speed; the noisy one differs by ~ noise_floor
        assert cov[0] == cov[7] == cov[14]
        assert math.sqrt(cov[0]) == pytest.approx(math.hypot(p.noise_floor, p.noise_fraction * math.sqrt(speed2)),
                                                  rel=0.02)
        assert twist[0] == pytest.approx(1.832, abs=0.2)  # over ground, about the surge speed


def test_graph_equals_engine(realistic_run):
    s, bag = realistic_run
    att = read_attitude(bag)
    res = engine.run(s, record=True)
    n = s.n_steps
    np.testing.assert_allclose(att.phi[:n], res.record.phi, rtol=0, atol=1e-9)
    np.testing.assert_allclose(att.theta[:n], res.record.theta, rtol=0, atol=1e-9)
    cmd = np.array([list(m.data.rate) for m in BagReader(bag).messages(topics=['/auv/fins/cmd'], decode=True)])
    assert np.array_equal(cmd[:n], res.record.rate_cmd)
    assert np.max(np.abs(res.record.rate_cmd)) > 0.0


def test_same_seed_gives_identical_bags(tmp_path):
    payloads = []
    for name in ('a', 'b'):
        _, bag = _run(tmp_path, name, duration_s=1.0, transient_s=0.2, seed=7)
        per_topic: dict[str, list[bytes]] = {}
        for m in BagReader(bag).messages():
            per_topic.setdefault(m.topic, []).append(bytes(m.data))
        payloads.append(per_topic)
    assert sorted(payloads[0]) == sorted(STEP_TOPICS + ['/auv/dvl', '/auv/depth'])
    assert payloads[0] == payloads[1]


def _controller_subscriptions(preset: str, tmp: pathlib.Path, env: dict[str, str]) -> set[str]:
    """Start the controller node of ``preset`` (its parameters from ``sil params``) and ask the
    live graph which topics it subscribes to (deadline 60 s)."""
    import rclpy
    from rclpy.node import Node

    params = tmp / f'{preset}.yaml'
    subprocess.run([sys.executable, '-m', 'auv_sil.cli', 'params', '--preset', preset, '--out', str(params)],
                   env=env, check=True, capture_output=True, timeout=120)
    proc = subprocess.Popen([sys.executable, str(find_executable('auv_controller', 'controller_node')),
                             '--ros-args', '--params-file', str(params)], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    probe = Node('subscription_probe', context=ctx)
    try:
        end = time.monotonic() + 60.0
        while True:
            assert proc.poll() is None, 'the controller exited at start-up'
            if 'controller' in probe.get_node_names():
                subs = {name for name, _ in probe.get_subscriber_names_and_types_by_node('controller', '/')}
                if '/auv/imu' in subs:
                    return subs
            assert time.monotonic() < end, 'controller not in the graph within 60 s'
            time.sleep(0.1)
    finally:
        probe.destroy_node()
        rclpy.shutdown(context=ctx)
        proc.send_signal(signal.SIGINT)
        finish(proc, 30.0)


def test_realistic_controller_subscribes_to_no_ground_truth_and_no_waves(ros_env, tmp_path):
    subs = _controller_subscriptions('realistic', tmp_path, ros_env)
    assert {'/auv/imu', '/auv/fins/state'} <= subs
    assert not subs & {'/auv/odom', '/waves/wrench', '/waves/elevation'}, subs
    # the paper preset's controller reads the oracle: the check can fail
    paper = _controller_subscriptions('paper', tmp_path, ros_env)
    assert {'/auv/odom', '/waves/wrench'} <= paper


def test_wave_free_law_graph_equals_engine(tmp_path):
    """The observer law (law: observer_smc) through the graph: its fin commands equal the
    engine's bit for bit (the same core calls in the same order), on the realistic vehicle."""
    s, bag = _run(tmp_path, 'observer', duration_s=2.0, transient_s=0.5, law='observer_smc')
    res = engine.run(s, record=True)
    n = s.n_steps
    cmd = np.array([list(m.data.rate) for m in BagReader(bag).messages(topics=['/auv/fins/cmd'], decode=True)])
    assert np.array_equal(cmd[:n], res.record.rate_cmd)
    assert np.max(np.abs(res.record.rate_cmd)) > 0.0

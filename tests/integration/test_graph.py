"""The SIL node graph as real processes: topics, rates, stamps, bag, engine equality, determinism.

Every run goes through ``auv_sil.graph.runner.run_graph``: four node processes on a ROS domain the
runner claims for the run, localhost-only discovery, a deadline on every wait (start-up,
lockstep and shutdown timeouts of the runner and nodes).
"""
from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest
import yaml
from mcap_ros2.reader import read_ros2_messages

from auv_sil.sim import engine
from auv_bag import BagReader
from auv_bag.series import read_attitude
from auv_sil.graph.runner import GraphOptions, run_graph
from auv_sil.sim.scenario import Scenario

TOPICS = ['/clock', '/auv/imu', '/auv/odom', '/auv/fins/state', '/auv/fins/cmd', '/waves/wrench',
          '/controller/state', '/waves/elevation']
TC_NS = 1_000_000


def _run(tmp: pathlib.Path, name: str, **fields) -> tuple[Scenario, pathlib.Path]:
    s = Scenario.from_mapping({'duration_s': 10.0, 'transient_s': 1.0, **fields})
    run = run_graph(s, tmp / name, GraphOptions(startup_timeout_s=60.0, lockstep_timeout_s=20.0))
    assert run.status == 'ok', run.reason
    assert run.missing == 0, 'the recorder says published samples are not in the bag'  # its CLOSED line
    return s, run.bag


@pytest.fixture(scope='module')
def ten_second_run(tmp_path_factory):
    return _run(tmp_path_factory.mktemp('graph'), 'ten')


def test_every_topic_at_the_control_rate_with_consistent_stamps(ten_second_run):
    s, bag = ten_second_run
    reader = BagReader(bag)
    topics = reader.topics()
    assert sorted(topics) == sorted(TOPICS)
    n = s.n_steps
    stamps: dict[str, list[int]] = {t: [] for t in TOPICS}
    for m in reader.messages():
        stamps[m.topic].append(m.log_time_ns)
    expected = [k * TC_NS for k in range(n + 1)]  # t_0 .. t_N: the final state is published too
    for topic in TOPICS:
        # 1 kHz on every topic: one message per control step, stamped t_k = k Tc
        assert stamps[topic] == expected, topic
    clock = np.array(stamps['/clock'])
    assert np.all(np.diff(clock) > 0), '/clock must be strictly increasing'


def test_bag_reads_with_mcap_ros2_and_counts_match_metadata(ten_second_run):
    _, bag = ten_second_run
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    declared = {t['topic_metadata']['name']: t['message_count'] for t in meta['topics_with_message_count']}
    counted: dict[str, int] = {}
    mcap_files = list(bag.glob('*.mcap'))
    assert len(mcap_files) == 1
    with mcap_files[0].open('rb') as fh:
        for msg in read_ros2_messages(fh):
            counted[msg.channel.topic] = counted.get(msg.channel.topic, 0) + 1
            if msg.channel.topic == '/auv/fins/cmd':
                assert len(msg.ros_msg.rate) == 4
    assert counted == declared
    assert meta['message_count'] == sum(declared.values())
    assert meta['storage_identifier'] == 'mcap'


def test_graph_equals_engine(ten_second_run):
    """Same scenario and seed: the graph's roll and pitch equal the in-process engine's."""
    s, bag = ten_second_run
    att = read_attitude(bag)
    res = engine.run(s, record=True)
    n = s.n_steps
    assert att.t.size == n + 1
    # The bag's attitude passed through the REP-103 quaternion once; compare at 1e-9 rad.
    np.testing.assert_allclose(att.phi[:n], res.record.phi, rtol=0, atol=1e-9)
    np.testing.assert_allclose(att.theta[:n], res.record.theta, rtol=0, atol=1e-9)
    assert np.max(np.abs(res.record.phi)) > 1e-4, 'the sea must actually move the vehicle'
    # The fin commands are bit-identical: same core calls in the same order.
    cmd = np.array([list(m.data.rate) for m in BagReader(bag).messages(topics=['/auv/fins/cmd'], decode=True)])
    assert np.array_equal(cmd[:n], res.record.rate_cmd)


def test_same_seed_gives_identical_bag_payloads(tmp_path):
    payloads = []
    for name in ('a', 'b'):
        _, bag = _run(tmp_path, name, duration_s=3.0, transient_s=0.5, seed=7)
        per_topic: dict[str, list[bytes]] = {}
        for m in BagReader(bag).messages():
            per_topic.setdefault(m.topic, []).append(bytes(m.data))
        payloads.append(per_topic)
    assert sorted(payloads[0]) == sorted(TOPICS)
    for topic in TOPICS:
        assert payloads[0][topic] == payloads[1][topic], topic


def test_integrated_controller_drives_an_initial_roll_back(tmp_path):
    """Calm sea (H13 = 1 mm, T1 = 3.86 s), 10 deg initial roll: the righting moment opposes the roll, and the
    roll returns along the sliding dynamics the controller imposes.

    With s1 = -p - C phi driven by s1_dot = -k1 s1 (the eps term is ~1e-4 of k1 s1 here), phi
    obeys phi'' + (C + k1) phi' + C k1 phi = 0: from rest, phi(t) = phi0 (k1 e^{-C t} -
    C e^{-k1 t}) / (k1 - C), i.e. 0.648 phi0 at t = 3 s for C = 0.3, k1 = 0.6 (Table I).
    """
    s, bag = _run(tmp_path, 'roll', duration_s=4.0, transient_s=0.0, H13=0.001, T1=3.86, initial_roll_deg=10.0,
                  disturbance='none')
    att = read_attitude(bag)
    states = [m.data for m in BagReader(bag).messages(topics=['/controller/state'], decode=True)]
    phi0 = math.radians(10.0)
    assert att.phi[0] == pytest.approx(phi0, abs=1e-12)
    c, k1 = 0.3, 0.6
    eps1 = states[0].reaching_gain_roll  # after the neuron's first update [30-33]
    assert 0.004 <= eps1 <= 0.4
    s1 = -c * phi0  # [36] at rest
    assert states[0].sliding_surface_roll == pytest.approx(s1, rel=1e-9)
    # [40]: the desired moment replaces the vehicle's own restoring moment zG W sin(phi) by the
    # sliding dynamics, so at t = 0 it is I_roll phi_dd_des + zG W sin(phi0) (here > 0: the
    # passive restoring alone would bring the roll back faster than the sliding law asks).
    i_roll, zgw = 2038.0 + 0.5 * 1025.0 * 5.3 ** 5 * 1.0e-3, 0.061 * 53400.0
    phidd = -eps1 * s1 * s1 + k1 * s1
    assert states[0].righting_moment_roll == pytest.approx(i_roll * phidd + zgw * math.sin(phi0), rel=1e-6)
    # The sway-yaw coupling that the inversion [40] leaves out (v, v_dot, r_dot are not
    # measured) makes the roll drift from the ideal law as sway builds up: 0.3 % at 1 s,
    # 2 % at 2 s (engine, this scenario), hence the widening tolerance.
    for t, rel in ((0.5, 0.005), (1.0, 0.01), (2.0, 0.03)):
        k = int(round(t / s.control_period))
        expected = phi0 * (k1 * math.exp(-c * t) - c * math.exp(-k1 * t)) / (k1 - c)
        assert att.phi[k] == pytest.approx(expected, rel=rel), t
    assert np.all(np.diff(att.phi) <= 1e-12), 'the roll comes back without overshoot'
    assert 0.0 < att.phi[-1] < 0.5 * phi0

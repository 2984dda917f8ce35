"""``qos: adapt``: the recorder takes each topic with its publishers' QoS, as ``ros2 bag
record`` does, so a vehicle's best-effort sensor topics are recorded (a reliable reader, the
SIL graph's ``qos: lockstep``, never matches them)."""
from __future__ import annotations

import contextlib
import math
import os
import signal
import time

import rclpy
import yaml
from auv_bag import cdr
from auv_io.contract import QOS_LOCKSTEP
from auv_io.spin import ns_to_stamp
from rclpy.qos import qos_profile_sensor_data
from support.rostest_utils import wait_for
from geometry_msgs.msg import PoseWithCovarianceStamped, TwistWithCovarianceStamped
from sensor_msgs.msg import Imu, JointState

from auv_bag import BagReader
from support.procs import finish, start_node

N = 40


@contextlib.contextmanager
def _recorder_and_driver(ros_env, bag, mode: str, topics: str):
    """A recorder process (``qos: mode``, ``topics``) and an in-test driver node; on exit the
    driver is gone and the recorder stopped with SIGINT; ``out['res']`` is how it finished."""
    rec = start_node('auv_recorder', 'recorder_node', ['-p', f'output:={bag}', '-p', f'qos:={mode}',
                                                  '-p', 'use_sim_time:=false', '-p', f'topics:={topics}'], ros_env)
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    out: dict = {}
    try:
        node = rclpy.create_node('driver', context=ctx)
        yield rec, node, out
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)
        if rec.poll() is None:
            rec.send_signal(signal.SIGINT)
        out['res'] = finish(rec, 20.0)


def _record(ros_env, tmp_path, mode: str):
    """A best-effort /auv/imu and a reliable /auv/fins/state, N messages each, recorded with
    ``qos: mode``; returns (bag dir, {topic: stamps}, recorder stderr, matched readers)."""
    bag = tmp_path / f'bag_{mode}'
    with _recorder_and_driver(ros_env, bag, mode, '[/auv/imu=sensor_msgs/msg/Imu,'
                              '/auv/fins/state=sensor_msgs/msg/JointState]') as (rec, node, out):
        imu = node.create_publisher(Imu, '/auv/imu', qos_profile_sensor_data)
        fins = node.create_publisher(JointState, '/auv/fins/state', QOS_LOCKSTEP)
        if mode == 'adapt':
            wait_for(lambda: (imu.get_subscription_count() >= 1 and fins.get_subscription_count() >= 1)
                     or rec.poll() is not None, 30.0, what='the recorder to adopt both topics')
        else:
            wait_for(lambda: fins.get_subscription_count() >= 1 or rec.poll() is not None, 30.0,
                     what='the recorder to subscribe')
            time.sleep(1.5)  # it has seen the best-effort writer too (it looks once a second)
        assert rec.poll() is None, 'recorder exited'
        matched = imu.get_subscription_count(), fins.get_subscription_count()
        for k in range(N):
            for pub, msg in ((imu, Imu()), (fins, JointState())):
                ns_to_stamp(1_000_000_000 + k * 10_000_000, msg.header.stamp)
                pub.publish(msg)
            time.sleep(0.01)
        fins.wait_for_all_acked()
        time.sleep(0.3)  # best effort: nothing to wait for but the delivery itself
    res = out['res']
    assert res.returncode == 0, res.stderr
    stamps: dict[str, list[int]] = {}
    for m in BagReader(bag).messages():
        stamps.setdefault(m.topic, []).append(m.log_time_ns)
    return bag, stamps, res.stderr, matched


def test_adapt_records_a_best_effort_and_a_reliable_topic_with_their_offered_qos(ros_env, tmp_path):
    bag, stamps, err, matched = _record(ros_env, tmp_path, 'adapt')
    assert matched == (1, 1)
    expected = [1_000_000_000 + k * 10_000_000 for k in range(N)]
    assert stamps == {'/auv/imu': expected, '/auv/fins/state': expected}  # localhost: nothing dropped
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    offered = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles']
               for t in meta['topics_with_message_count']}
    assert [q['reliability'] for q in offered['/auv/imu']] == ['best_effort']
    assert [q['reliability'] for q in offered['/auv/fins/state']] == ['reliable']
    assert 'recording /auv/imu (best effort' in err and 'recording /auv/fins/state (reliable' in err, err


def test_lockstep_qos_misses_the_best_effort_topic(ros_env, tmp_path):
    """The control: the SIL default records only the reliable topic."""
    _, stamps, err, matched = _record(ros_env, tmp_path, 'lockstep')
    assert matched == (0, 1)
    assert set(stamps) == {'/auv/fins/state'} and len(stamps['/auv/fins/state']) == N
    assert '/auv/imu: a publisher offers best effort' in err and 'qos:=adapt' in err, err


def test_the_recorder_names_samples_it_never_got(ros_env, tmp_path):
    """A best-effort stream to a frozen recorder (SIGSTOP) loses samples for good; the
    recorder counts them from the writer's sequence numbers and names them when it closes."""
    bag = tmp_path / 'lossy'
    sent = 0
    with _recorder_and_driver(ros_env, bag, 'adapt', '[/auv/imu=sensor_msgs/msg/Imu]') as (rec, node, out):
        imu = node.create_publisher(Imu, '/auv/imu', qos_profile_sensor_data)
        wait_for(lambda: imu.get_subscription_count() >= 1 or rec.poll() is not None, 30.0,
                 what='the recorder to adopt /auv/imu')
        msg = Imu()

        def burst(n: int, pause: float) -> None:
            nonlocal sent
            for _ in range(n):
                ns_to_stamp(sent * 1_000_000, msg.header.stamp)
                imu.publish(msg)
                sent += 1
                time.sleep(pause)
        burst(20, 0.005)
        os.kill(rec.pid, signal.SIGSTOP)
        try:
            burst(5000, 0.0)  # far more than a best-effort reader's queues hold
        finally:
            os.kill(rec.pid, signal.SIGCONT)
        time.sleep(0.5)
        burst(20, 0.005)  # the span now covers the loss
        time.sleep(0.5)
    res = out['res']
    assert res.returncode == 0, res.stderr
    got = sum(1 for _ in BagReader(bag).messages())
    closed = [ln for ln in res.stdout.splitlines() if ln.startswith('CLOSED')]
    fields = dict(kv.split('=', 1) for kv in closed[0].split() if '=' in kv) if closed else {}
    assert fields.get('missing') == str(sent - got), (closed, sent, got)
    assert fields.get('counts') == f'/auv/imu:{got}', closed
    # lost: some or all of the frozen burst (how much of it the transport still held at
    # SIGCONT depends on the machine's load), never the samples before or after it
    assert 0 < sent - got <= 5000, (sent, got)
    assert '/auv/imu: published samples not in the bag: ' in res.stderr, res.stderr


def test_lockstep_adds_an_optional_topic_to_the_bag_with_its_first_message(ros_env, tmp_path):
    """``qos: lockstep`` subscribes the contract's optional sensor topics at start but puts
    them in the bag with their first message: /auv/dvl, published, is recorded whole (an
    invalid NaN ping too); /auv/depth, never published, is not in the bag, and its absence
    is no missing sample."""
    bag = tmp_path / 'sensors'
    pings = [(1_000_000_000 + k * 200_000_000, [0.5 + 0.01 * k, -0.02, 0.003, 0.0, 0.0, 0.0], [1e-6] * 36)
             for k in range(N // 4)]
    pings[3] = (pings[3][0], [math.nan] * 6, [-1.0] + [0.0] * 35)
    with _recorder_and_driver(ros_env, bag, 'lockstep',
                              '[/auv/fins/state=sensor_msgs/msg/JointState,'
                              '/auv/dvl=geometry_msgs/msg/TwistWithCovarianceStamped,'
                              '/auv/depth=geometry_msgs/msg/PoseWithCovarianceStamped]') as (rec, node, out):
        fins = node.create_publisher(JointState, '/auv/fins/state', QOS_LOCKSTEP)
        dvl = node.create_publisher(TwistWithCovarianceStamped, '/auv/dvl', QOS_LOCKSTEP)
        depth = node.create_publisher(PoseWithCovarianceStamped, '/auv/depth', QOS_LOCKSTEP)
        wait_for(lambda: min(p.get_subscription_count() for p in (fins, dvl, depth)) >= 1 or rec.poll() is not None,
                 30.0, what='the recorder to subscribe to all three topics')
        assert rec.poll() is None, 'recorder exited'
        time.sleep(0.3)
        assert 'sensors_0.mcap' in {p.name for p in bag.iterdir()}
        meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
        before = [t['topic_metadata']['name'] for t in meta['topics_with_message_count']]
        enc = cdr.twist_covariance_encoder()
        for k in range(N):
            msg = JointState()
            ns_to_stamp(1_000_000_000 + k * 50_000_000, msg.header.stamp)
            fins.publish(msg)
            if k % 4 == 0:
                dvl.publish(enc.encode(*pings[k // 4]))  # serialized, as the plant publishes
            time.sleep(0.005)
        fins.wait_for_all_acked()
        dvl.wait_for_all_acked()
    res = out['res']
    assert res.returncode == 0, res.stderr
    assert before == ['/auv/fins/state'], 'the optional topics are not in the bag before their first message'
    reader = BagReader(bag)
    assert {t: i.message_count for t, i in reader.topics().items()} == {'/auv/fins/state': N, '/auv/dvl': N // 4}
    got = [cdr.decode_twist_covariance(bytes(m.data)) for m in reader.messages(['/auv/dvl'])]
    assert [g[0] for g in got] == [p[0] for p in pings]
    assert repr([(g[1], g[2]) for g in got]) == repr([(tuple(p[1]), tuple(p[2])) for p in pings])  # NaN too
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert [(t['topic_metadata']['name'], t['message_count']) for t in meta['topics_with_message_count']] == [
        ('/auv/fins/state', N), ('/auv/dvl', N // 4)]
    closed = [ln for ln in res.stdout.splitlines() if ln.startswith('CLOSED')]
    assert closed and ' missing=0 ' in closed[0] and f'counts=/auv/fins/state:{N},/auv/dvl:{N // 4}' in closed[0], closed
    assert 'recording /auv/dvl (its first message has arrived)' in res.stderr, res.stderr
    assert 'ERROR' not in res.stderr, res.stderr

"""Tests of replay and playback (auv_sil.graph.replay, wave_replay_node, ``sil replay``, ``sil play``).

Integration tests start real node processes: the graph through the runner (which claims a
ROS domain of its own for each run), the replay node and the player on a domain claimed
the same way. Every wait has a deadline (the runner's start-up and lockstep timeouts, and
``wait_for`` here). The graph runs are 2 s of sim time.

- ``sil run`` records a run; ``sil replay`` of it republishes the recorded /waves/wrench and
  /waves/elevation bytes unchanged, and with nothing changed the controller's /auv/fins/cmd
  (and every other topic) is byte-identical to the original run's.
- The replay node answers an odometry stamp with the recorded bytes of that stamp, and a
  stamp the bag lacks ends it with one ERROR line and exit code 2.
- ``sil replay`` refuses, with one line and exit 2 before any process starts, a bag whose
  scenario is unknown, that is truncated before the run's end, that lacks /waves/wrench,
  that is not MCAP, or an override that would change the sea.
- ``sil play`` publishes a bag's bytes paced by log time at the chosen rate, and does not
  wait for readers of a topic the bag holds without messages.
"""
from __future__ import annotations

import json
import pathlib
import subprocess
import sys

import numpy as np
import pytest
import yaml
from support.rostest_utils import wait_for

from auv_sil import cli
from auv_bag import BagReader, BagWriter
from auv_sil.graph.replay import ELEVATION, WRENCH, cdr_stamp_ns, compare_topic
from auv_sil.analysis.provenance import CUSTOM_DATA_KEY
from auv_sil.graph.runner import find_executable
from auv_sil.sim.scenario import Scenario

DURATION, TRANSIENT = 2.0, 0.5


def _payloads(bag: pathlib.Path, topic: str) -> list[bytes]:
    return [m.data for m in BagReader(bag).messages([topic])]


def _one_error(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.startswith('ERROR')]
    assert len(lines) == 1 and 'Traceback' not in err, err
    return lines[0]


@pytest.fixture(scope='module')
def recorded_and_replayed(tmp_path_factory):
    """``sil run`` (2 s) and ``sil replay`` of its bag with nothing changed."""
    root = tmp_path_factory.mktemp('replay')
    assert cli.main(['run', '--duration', str(DURATION), '--transient', str(TRANSIENT), '--out',
                     str(root / 'orig'), '--name', 'orig']) == 0
    orig = root / 'orig' / 'orig'
    assert cli.main(['replay', str(orig), '--out', str(root / 'rep')]) == 0
    rep = root / 'rep' / 'orig_replay'
    return orig, rep


def test_replayed_wave_loads_are_the_recorded_bytes(recorded_and_replayed):
    orig, rep = recorded_and_replayed
    n = int(round(DURATION * 1000)) + 1
    for topic in (WRENCH, ELEVATION):
        recorded, replayed = _payloads(orig, topic), _payloads(rep, topic)
        assert len(recorded) == n
        assert replayed == recorded  # every message, in order, byte for byte
    side = rep.with_name(rep.name + '.run')
    # the default layout is composed (one graph.yaml keyed by node); processes: one file per node
    waves = (yaml.safe_load((side / 'graph.yaml').read_text())['waves'] if (side / 'graph.yaml').exists()
             else yaml.safe_load((side / 'waves.yaml').read_text())['/**'])['ros__parameters']
    assert waves['bag'] == str(orig)
    assert yaml.safe_load((side / 'scenario.yaml').read_text())['replay_of'] == str(orig)


def test_unchanged_controller_responds_identically(recorded_and_replayed):
    orig, rep = recorded_and_replayed
    cmd_o, cmd_r = _payloads(orig, '/auv/fins/cmd'), _payloads(rep, '/auv/fins/cmd')
    assert len(cmd_o) == int(round(DURATION * 1000)) + 1
    assert cmd_r == cmd_o
    for topic in ('/controller/state', '/auv/odom', '/auv/fins/state', '/auv/imu', '/clock'):
        c = compare_topic(orig, rep, topic)
        assert c.identical, c
    # the fin commands are not trivially zero: the controller worked
    from auv_bag.series import read_series
    rates = read_series(BagReader(orig), ['/auv/fins/cmd'])['/auv/fins/cmd'].fields['rate']
    assert rates.shape == (len(cmd_o), 4) and np.abs(rates).max() > 1e-3


def test_report_of_a_real_bag(recorded_and_replayed, capsys):
    """The report's numbers of a graph bag are the runner's (auv_bag.series + stats), and
    the fast decoder equals rclpy's deserialisation on every topic the recorder writes."""
    from auv_bag.series import read_attitude
    from auv_bag.series import read_series
    from auv_sil.analysis.report import build_report
    from auv_sil.sim.stats import run_stats

    orig, rep = recorded_and_replayed
    att = read_attitude(orig)
    expected = run_stats(att.t, att.phi, att.theta, TRANSIENT)
    report = build_report([orig, rep])
    assert report.errors == []
    r0 = next(r for r in report.runs if r.bag == orig)
    assert r0.stats == expected
    assert r0.scenario.transient_s == TRANSIENT and r0.scenario.duration_s == DURATION
    r1 = next(r for r in report.runs if r.bag == rep)
    assert r1.stats == expected  # the replay repeats the run
    reader = BagReader(orig)
    series = read_series(reader, reader.topics())
    assert len(series) == 8
    for topic, s in series.items():
        msgs = list(reader.messages([topic], decode=True, end_ns=50_000_000))
        assert len(msgs) == 50
        np.testing.assert_array_equal(s.t[:50], [m.log_time_ns * 1e-9 for m in msgs])
        if topic == '/auv/fins/state':
            np.testing.assert_array_equal(s.fields['position'][:50], [list(m.data.position) for m in msgs])
        if topic == '/auv/fins/cmd':
            np.testing.assert_array_equal(s.fields['rate'][:50], [list(m.data.rate) for m in msgs])
        if topic == '/controller/state':
            np.testing.assert_array_equal(s.fields['reaching_gain_roll'][:50],
                                          [m.data.reaching_gain_roll for m in msgs])
        if topic == WRENCH:
            np.testing.assert_array_equal(s.fields['torque'][:50, 0], [m.data.wrench.torque.x for m in msgs])
    assert cli.main(['report', str(orig), '--no-plots']) == 0
    assert 'TABLE II' in capsys.readouterr().out


# ---------------------------------------------------------------------- the node alone
def _wave_bag(path: pathlib.Path, n: int = 10, tc_ns: int = 1_000_000, scenario: Scenario | None = None,
              elevation: bool = True) -> pathlib.Path:
    from auv_stab_msgs.msg import WaveElevation
    from geometry_msgs.msg import WrenchStamped
    from rclpy.serialization import serialize_message

    custom = {CUSTOM_DATA_KEY: json.dumps(scenario.to_mapping())} if scenario is not None else None
    with BagWriter(path, custom_data=custom, chunk_size=2048) as w:
        w.add_topic(WRENCH, 'geometry_msgs/msg/WrenchStamped')
        if elevation:
            w.add_topic(ELEVATION, 'auv_stab_msgs/msg/WaveElevation')
        for k in range(n):
            ns = k * tc_ns
            m = WrenchStamped()
            m.header.stamp.sec, m.header.stamp.nanosec = divmod(ns, 1_000_000_000)
            m.header.frame_id = 'base_link'
            m.wrench.force.y, m.wrench.torque.x = 1000.0 + k * 0.1234567, 17.0 - k / 3.0
            w.write(WRENCH, serialize_message(m), ns)
            if elevation:
                e = WaveElevation()
                e.header.stamp = m.header.stamp
                e.header.frame_id = 'world'
                e.elevation = 0.25 - k * 1e-3
                w.write(ELEVATION, serialize_message(e), ns)
    return path


def _odom_bytes(t_ns: int) -> bytes:
    from nav_msgs.msg import Odometry
    from rclpy.serialization import serialize_message
    m = Odometry()
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(t_ns, 1_000_000_000)
    return serialize_message(m)


def test_replay_node_answers_with_recorded_bytes_and_fails_on_a_missing_stamp(ros_env, tmp_path):
    import rclpy
    from auv_io.contract import QOS_LOCKSTEP
    from auv_stab_msgs.msg import WaveElevation
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor

    bag = _wave_bag(tmp_path / 'waves')
    recorded = {cdr_stamp_ns(m.data): (m.topic, m.data) for m in BagReader(bag).messages([WRENCH])}
    params = tmp_path / 'replay.yaml'
    params.write_text(yaml.safe_dump({'/**': {'ros__parameters': {
        'bag': str(bag), 'use_sim_time': False, 'startup_timeout_s': 20.0,
        'required_subscribers': ['/waves/wrench=1', '/waves/elevation=1']}}}))
    exe = find_executable('auv_sil', 'wave_replay_node')
    proc = subprocess.Popen([sys.executable, str(exe), '--ros-args', '--params-file', str(params)], env=ros_env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        node = rclpy.create_node('replay_probe', context=ctx)
        got: dict[str, list[bytes]] = {WRENCH: [], ELEVATION: []}
        node.create_subscription(WrenchStamped, WRENCH, got[WRENCH].append, QOS_LOCKSTEP, raw=True)
        node.create_subscription(WaveElevation, ELEVATION, got[ELEVATION].append, QOS_LOCKSTEP, raw=True)
        pub = node.create_publisher(Odometry, '/auv/odom', QOS_LOCKSTEP)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        spin = lambda dt: ex.spin_once(timeout_sec=dt)  # noqa: E731
        wait_for(lambda: pub.get_subscription_count() >= 1 or proc.poll() is not None, 30.0, spin=spin,
                 what='replay node subscribed to /auv/odom')
        assert proc.poll() is None, proc.communicate(timeout=10)
        for k in (3, 4):
            pub.publish(_odom_bytes(k * 1_000_000))
        wait_for(lambda: len(got[WRENCH]) >= 2 and len(got[ELEVATION]) >= 2, 20.0, spin=spin,
                 what='two replies')
        assert got[WRENCH] == [recorded[3_000_000][1], recorded[4_000_000][1]]
        elev = {cdr_stamp_ns(m.data): m.data for m in BagReader(bag).messages([ELEVATION])}
        assert got[ELEVATION] == [elev[3_000_000], elev[4_000_000]]
        pub.publish(_odom_bytes(4_500_000))  # not a recorded stamp
        wait_for(lambda: proc.poll() is not None, 20.0, spin=spin, what='replay node exit')
        _, err = proc.communicate(timeout=10)
        assert proc.returncode == 2, err
        line = _one_error(err)
        assert f'{bag}: no recorded /waves/wrench message stamped t = 0.004500 s' in line
        assert 'it holds 10 stamped 0.000 .. 0.009 s' in line
        node.destroy_node()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
        rclpy.try_shutdown(context=ctx)


# ---------------------------------------------------------------------- refusals
def test_replay_refuses_bad_inputs_before_starting(tmp_path, capsys):
    s = Scenario.from_mapping({'duration_s': 0.1, 'transient_s': 0.0})
    good = _wave_bag(tmp_path / 'short', n=50, scenario=s)  # holds 0 .. 49 ms, the run needs 0 .. 100 ms

    def refuse(argv: list[str], text: str) -> None:
        assert cli.main(argv + ['--out', str(tmp_path / 'out')]) == 2
        assert text in _one_error(capsys.readouterr().err)
        assert not (tmp_path / 'out').exists() or not any((tmp_path / 'out').iterdir())

    refuse(['replay', str(good)], 'lacks 51 of the 101 stamps the replay needs')
    refuse(['replay', str(good), '--set', 'seed=3'], '--set seed: the sea of a replay is the recorded one')
    refuse(['replay', str(good), '--set', 'depth_m=-1'], 'depth_m')
    refuse(['replay', str(good), '--param', 'nonsense'], 'is not ROLE.NAME=VALUE')
    refuse(['replay', str(_wave_bag(tmp_path / 'anon', n=5))], 'scenario of this bag is unknown')
    no_wrench = tmp_path / 'no_wrench'
    with BagWriter(no_wrench, custom_data={CUSTOM_DATA_KEY: json.dumps(s.to_mapping())}) as w:
        w.add_topic('/clock', 'rosgraph_msgs/msg/Clock')
    refuse(['replay', str(no_wrench)], 'topic /waves/wrench is missing')
    junk = tmp_path / 'junk'
    junk.mkdir()
    (junk / 'junk_0.mcap').write_bytes(b'PK\x03\x04 not mcap')
    refuse(['replay', str(junk)], 'not an MCAP file')
    # a truncated bag: the complete chunks before the cut are not enough for the run
    full = _wave_bag(tmp_path / 'cut', n=101, scenario=s)
    mcap = next(full.glob('*.mcap'))
    mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])
    assert BagReader(full).truncated
    assert cli.main(['replay', str(full), '--out', str(tmp_path / 'out')]) == 2
    line = _one_error(capsys.readouterr().err)
    assert 'the bag is cut short' in line and 'shorten the run' in line


# ---------------------------------------------------------------------- playback
def test_play_publishes_the_bytes_paced_by_log_time(ros_env, tmp_path):
    import rclpy
    from auv_stab_msgs.msg import WaveElevation
    from geometry_msgs.msg import WrenchStamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    bag = _wave_bag(tmp_path / 'play', n=50, tc_ns=10_000_000)  # 0 .. 490 ms
    recorded = _payloads(bag, ELEVATION)
    rate = 2.0
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    proc = None
    try:
        node = rclpy.create_node('play_probe', context=ctx)
        qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
        got: list[tuple[float, bytes]] = []  # (DDS source timestamp: when the player wrote it (s), bytes)
        wrenches: list[bytes] = []

        def on_elevation(data: bytes, info: dict) -> None:
            got.append((info['source_timestamp'] * 1e-9, data))

        node.create_subscription(WaveElevation, ELEVATION, on_elevation, qos, raw=True)
        node.create_subscription(WrenchStamped, WRENCH, wrenches.append, qos, raw=True)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        proc = subprocess.Popen([sys.executable, '-m', 'auv_sil.cli', 'play', str(bag), '--rate', str(rate),
                                 '--wait-subscribers', '1', '--wait-timeout', '30'], env=ros_env,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        wait_for(lambda: (len(got) >= 50 and len(wrenches) >= 50) or proc.poll() not in (None, 0), 60.0,
                 spin=lambda dt: ex.spin_once(timeout_sec=dt), what='50 played messages per topic')
        out, err = proc.communicate(timeout=30)
        assert proc.returncode == 0, err
        assert 'played 100 messages on 2 topics' in out
        assert [b for _, b in got] == recorded
        assert wrenches == _payloads(bag, WRENCH)
        span = got[-1][0] - got[0][0]  # written over 0.49 s of log time / rate, not dumped at once
        assert 0.49 / rate - 0.01 <= span <= 0.49 / rate + 1.0, span
        gaps = np.diff([t for t, _ in got])
        assert np.median(gaps) == pytest.approx(0.01 / rate, abs=0.004)
        node.destroy_node()
    finally:
        if proc is not None and proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
        rclpy.try_shutdown(context=ctx)


def test_play_does_not_wait_for_a_topic_without_messages(ros_env, tmp_path):
    """A bag holding an optional sensor topic with no message (/auv/dvl): ``--wait-subscribers``
    waits for readers of the topics with messages only, and a note names the empty one."""
    import rclpy
    from geometry_msgs.msg import WrenchStamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    bag = tmp_path / 'empty_dvl'
    _wave_bag(bag, n=20, tc_ns=10_000_000, elevation=False)
    with BagWriter(tmp_path / 'with_dvl', chunk_size=2048) as w:  # the same messages and an empty /auv/dvl
        w.add_topic(WRENCH, 'geometry_msgs/msg/WrenchStamped')
        w.add_topic('/auv/dvl', 'geometry_msgs/msg/TwistWithCovarianceStamped')
        for m in BagReader(bag).messages([WRENCH]):
            w.write(WRENCH, m.data, m.log_time_ns)
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    proc = None
    try:
        node = rclpy.create_node('play_probe', context=ctx)
        wrenches: list[bytes] = []
        node.create_subscription(WrenchStamped, WRENCH, wrenches.append,
                                 QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE),
                                 raw=True)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        proc = subprocess.Popen([sys.executable, '-m', 'auv_sil.cli', 'play', str(tmp_path / 'with_dvl'), '--rate',
                                 '4', '--wait-subscribers', '1', '--wait-timeout', '30'], env=ros_env,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        wait_for(lambda: len(wrenches) >= 20 or proc.poll() not in (None, 0), 60.0,
                 spin=lambda dt: ex.spin_once(timeout_sec=dt), what='20 played wrenches')
        out, err = proc.communicate(timeout=30)
        assert proc.returncode == 0, err
        assert 'played 20 messages on 2 topics' in out
        assert 'note: /auv/dvl: no message in the bag, nothing to play there' in out
        assert wrenches == _payloads(bag, WRENCH)
        node.destroy_node()
    finally:
        if proc is not None and proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
        rclpy.try_shutdown(context=ctx)


def test_play_refuses_bad_rate_and_topics(tmp_path, capsys):
    bag = _wave_bag(tmp_path / 'p', n=3)
    assert cli.main(['play', str(bag), '--rate', '0']) == 2
    assert '--rate 0' in _one_error(capsys.readouterr().err)
    assert cli.main(['play', str(bag), '--topics', '/nope']) == 2
    assert '/nope' in _one_error(capsys.readouterr().err)

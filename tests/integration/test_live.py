"""The live view: a Foxglove WebSocket server for runs, hand-started graphs and bags.

A real WebSocket client (``websockets``, ``tests/support/foxglove_client.py``) speaks the Foxglove
protocol to the server during a short graph run, to the live node and to ``sil play
--live``; what it receives is decoded with the project's codec (``auv_bag.cdr``) and
compared with the bag at the same stamps. The bag of a run with ``--live`` and no client
equals the bag of a run without it. Bad ports get one line and exit 2 before the graph
starts.
"""
from __future__ import annotations

import os
import pathlib
import socket
import subprocess
import sys
import threading
import time

import pytest
import yaml
from support.foxglove_client import FoxgloveClient

from auv_bag.cdr import decode_fin_rate, decode_imu, stamp_ns
from auv_io.contract import CONTRACT, GRAPH_TOPICS, OPTIONAL_TOPICS, TOPIC_TYPES
from auv_bag import BagReader
from auv_recorder.live import LiveError, LiveServer, check_port_free
from auv_bag.msgdefs import full_definition
from auv_sil.graph.runner import GraphOptions, find_executable, run_graph
from auv_sil.sim.scenario import Scenario

CONTRACT_TOPICS = [t.name for t in CONTRACT]  # what the recorder subscribes to and its live view advertises
RUN_TOPICS = list(GRAPH_TOPICS)  # what the default (paper) run publishes: its bag's topics
WATCHED = ['/auv/imu', '/auv/fins/cmd']
DURATION_S = 3.0
SEED = 11


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def _scenario() -> Scenario:
    return Scenario.from_mapping({'duration_s': DURATION_S, 'transient_s': 0.5, 'seed': SEED})


def _run(tmp: pathlib.Path, name: str, **live) -> pathlib.Path:
    run = run_graph(_scenario(), tmp / name, GraphOptions(startup_timeout_s=60.0, lockstep_timeout_s=20.0, **live))
    assert run.status == 'ok', run.reason
    assert run.missing == 0
    return run.bag


def _bag_messages(bag: pathlib.Path) -> dict[str, list[tuple[int, bytes]]]:
    out: dict[str, list[tuple[int, bytes]]] = {}
    for m in BagReader(bag).messages():
        out.setdefault(m.topic, []).append((m.log_time_ns, bytes(m.data)))
    return out


@pytest.fixture(scope='module')
def plain_bag(tmp_path_factory):
    """The reference: the same scenario without the live view."""
    return _run(tmp_path_factory.mktemp('live'), 'plain')


# ---------------------------------------------------------------------- the server alone
def test_server_advertises_schemas_forwards_subscribed_topics_and_decimates():
    with LiveServer(port=0, decimate=3) as server:
        server.add_topics([('/auv/imu', TOPIC_TYPES['/auv/imu']), ('/clock', TOPIC_TYPES['/clock'])])
        client = FoxgloveClient(server.url, subscribe=['/auv/imu']).start()
        try:
            assert client.subscribed.wait(10.0), client.error
            deadline = time.monotonic() + 10.0
            while server.subscribed_topics != {'/auv/imu'}:  # the subscribe op reached the server
                assert time.monotonic() < deadline, 'the server never saw the subscription'
                time.sleep(0.01)
            from auv_bag.cdr import clock_encoder, imu_encoder
            imu, clock = imu_encoder(), clock_encoder()
            sent = []
            for k in range(10):
                t = k * 1_000_000
                data = imu.encode(t, (0.0, 0.0, 0.0, 1.0), (0.01 * k, 0.0, 0.0), (0.0, 0.0, 9.81))
                sent.append((t, data))
                assert server.log('/auv/imu', data, t) == (k % 3 == 0)
                assert not server.log('/clock', clock.encode(t), t)  # nobody subscribes to /clock
            deadline = time.monotonic() + 10.0
            while len(client.messages.get('/auv/imu', [])) < 4:
                assert time.monotonic() < deadline, f'received {client.messages}'
                time.sleep(0.01)
        finally:
            client.stop()
        assert client.error is None
        assert client.server_info['capabilities'] == ['time']
        for topic in ('/auv/imu', '/clock'):
            ch = client.channels[topic]
            assert (ch['encoding'], ch['schemaEncoding'], ch['schemaName']) == ('cdr', 'ros2msg', TOPIC_TYPES[topic])
            assert ch['schema'] == full_definition(TOPIC_TYPES[topic])  # the bag's schema text
        assert client.messages['/auv/imu'] == sent[::3]  # messages 1, 4, 7, 10: bytes and log times
        assert client.times and client.times[-1] == 9_000_000  # the server time follows the log times
        assert server.sent == {'/auv/imu': 4, '/clock': 0}


def test_server_refuses_a_port_in_use_and_bad_options():
    with socket.socket() as taken:
        taken.bind(('127.0.0.1', 0))
        taken.listen(1)
        port = taken.getsockname()[1]
        with pytest.raises(LiveError, match=f'live port {port} on 127.0.0.1 is in use'):
            check_port_free('127.0.0.1', port)
        with pytest.raises(LiveError, match='in use'):
            LiveServer(port=port)
    for bad in (-1, 70000, True, 8765.0):
        with pytest.raises(LiveError, match=r'^live_port = .*: allowed an integer 0 <= live_port <= 65535$'):
            LiveServer(port=bad)
    with pytest.raises(LiveError, match=r'^live_decimate = 0: allowed an integer 1 <= live_decimate <= '):
        LiveServer(port=0, decimate=0)


# ---------------------------------------------------------------------- sil run --live
def test_live_run_serves_every_topic_and_equals_the_bag(tmp_path, plain_bag):
    port = _free_port()
    client = FoxgloveClient(f'ws://127.0.0.1:{port}', subscribe=WATCHED, connect_timeout_s=60.0).start()
    result: dict[str, pathlib.Path] = {}
    runner = threading.Thread(target=lambda: result.setdefault('bag', _run(tmp_path, 'live', live_port=port)))
    runner.start()
    runner.join(180.0)
    assert not runner.is_alive(), 'the run did not end'
    client.join(15.0)  # the recorder closes the server when it closes the bag
    client.stop()
    assert client.error is None, client.error
    assert 'bag' in result, 'the live run failed (see above)'
    assert client.server_info is not None and 'time' in client.server_info['capabilities']
    assert sorted(client.channels) == sorted(CONTRACT_TOPICS)
    for topic, ch in client.channels.items():
        assert ch['encoding'] == 'cdr' and ch['schemaEncoding'] == 'ros2msg'
        assert ch['schemaName'] == TOPIC_TYPES[topic]
        assert ch['schema'] == full_definition(TOPIC_TYPES[topic])
    bag = _bag_messages(result['bag'])
    n = int(round(DURATION_S * 1000)) + 1
    decode = {'/auv/imu': decode_imu, '/auv/fins/cmd': decode_fin_rate}
    for topic in WATCHED:
        got = client.messages.get(topic, [])
        # the client subscribes before the nodes have matched their readers: it sees the whole run
        assert len(got) == n, f'{topic}: {len(got)} of {n} messages'
        by_stamp = {t: data for t, data in bag[topic]}
        for log_time, data in got:
            assert log_time == stamp_ns(data), 'live log time is the sim-time stamp'
            assert decode[topic](data) == decode[topic](by_stamp[log_time]), (topic, log_time)
            assert data == by_stamp[log_time]
    # the live view with a client does not change the run either
    assert bag == _bag_messages(plain_bag)


def test_live_without_a_client_gives_the_identical_bag(tmp_path, plain_bag):
    live = _run(tmp_path, 'live_no_client', live_port=_free_port(), live_decimate=10)
    a, b = _bag_messages(plain_bag), _bag_messages(live)
    assert sorted(a) == sorted(RUN_TOPICS)  # the optional sensor topics: not published, not in the bag
    assert not OPTIONAL_TOPICS & set(BagReader(plain_bag).topics())
    for topic in RUN_TOPICS:
        assert b[topic] == a[topic], topic  # every message: log time and CDR bytes; never decimated
    assert BagReader(live).topics() == BagReader(plain_bag).topics()


@pytest.mark.parametrize('args, says', [
    (['--live-port', '70000'], 'live_port = 70000: allowed an integer 1 <= live_port <= 65535'),
    (['--live-port', '0'], 'live_port = 0: allowed an integer 1 <= live_port <= 65535'),
    (['--live-decimate', '0'], 'live_decimate = 0: allowed an integer 1 <= live_decimate <= '),
    ('in use', 'is in use'),
])
def test_bad_live_port_one_line_exit_2_before_the_graph_starts(tmp_path, args, says):
    with socket.socket() as taken:
        if args == 'in use':
            taken.bind(('127.0.0.1', 0))
            taken.listen(1)
            args = ['--live-port', str(taken.getsockname()[1])]
        t0 = time.monotonic()
        proc = subprocess.run([sys.executable, '-m', 'auv_sil.cli', 'run', '--duration', '1', '--transient', '0.5', '--live', *args,
                               '--out', str(tmp_path), '--name', 'bad'], capture_output=True, text=True,
                              timeout=60, env=dict(os.environ))
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('ERROR: ') and says in lines[0], proc.stderr
    assert not (tmp_path / 'bad').exists() and not (tmp_path / 'bad.run').exists(), 'the graph was started'
    assert time.monotonic() - t0 < 30.0


# ---------------------------------------------------------------------- a hand-started graph
def test_live_node_serves_a_played_bag(ros_env, tmp_path, plain_bag):
    params = tmp_path / 'live.yaml'
    params.write_text(yaml.safe_dump({'/**': {'ros__parameters': {
        'port': 0, 'topics': [f'/auv/imu={TOPIC_TYPES["/auv/imu"]}']}}}))
    exe = find_executable('auv_recorder', 'live_node')
    node = subprocess.Popen([sys.executable, str(exe), '--ros-args', '--params-file', str(params)], env=ros_env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    client = None
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(iter(node.stdout.readline, '')), daemon=True)
    reader.start()
    try:
        deadline = time.monotonic() + 60.0
        while not any(x.startswith('READY live') for x in lines):
            assert time.monotonic() < deadline and node.poll() is None, f'no READY line: {lines}'
            time.sleep(0.05)
        url = next(x for x in lines if x.startswith('READY live')).split('live=', 1)[1].strip()
        client = FoxgloveClient(url, subscribe=['/auv/imu']).start()
        assert client.subscribed.wait(20.0), client.error
        time.sleep(0.3)  # the subscribe op travels to the server
        play = subprocess.run([sys.executable, '-m', 'auv_sil.cli', 'play', str(plain_bag), '--topics', '/auv/imu',
                               '--rate', '1', '--wait-subscribers', '1', '--wait-timeout', '30'],
                              env=ros_env, capture_output=True, text=True, timeout=120)
        assert play.returncode == 0, play.stderr
        n = int(round(DURATION_S * 1000)) + 1
        deadline = time.monotonic() + 20.0
        while len(client.messages.get('/auv/imu', [])) < n and time.monotonic() < deadline:
            time.sleep(0.05)
    finally:
        if client is not None:
            client.stop()
        node.terminate()
        node.wait(timeout=30)
        reader.join(10.0)
    out = ''.join(lines)
    assert node.returncode == 0, out
    got = client.messages.get('/auv/imu', [])
    by_stamp = dict(_bag_messages(plain_bag)['/auv/imu'])
    # best-effort readers may lose a sample under load; what arrives is the bag's, at its stamps
    assert len(got) >= n // 2, f'{len(got)} of {n}'
    for log_time, data in got:
        assert decode_imu(data) == decode_imu(by_stamp[log_time])
    assert 'CLOSED live sent=/auv/imu:' in out


# ---------------------------------------------------------------------- sil play --live
def test_play_live_serves_the_bag_at_its_log_times(tmp_path, plain_bag):
    port = _free_port()
    client = FoxgloveClient(f'ws://127.0.0.1:{port}', subscribe=RUN_TOPICS, connect_timeout_s=60.0).start()
    play = subprocess.Popen([sys.executable, '-m', 'auv_sil.cli', 'play', str(plain_bag), '--live', '--live-port',
                             str(port), '--live-decimate', '10', '--rate', '4', '--wait-subscribers', '1',
                             '--wait-timeout', '60'], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        out, err = play.communicate(timeout=120)
    finally:
        if play.poll() is None:
            play.kill()
    client.join(15.0)
    client.stop()
    assert play.returncode == 0, err
    assert f'live view: ws://127.0.0.1:{port}' in out
    assert client.error is None, client.error
    bag = _bag_messages(plain_bag)
    assert sorted(client.channels) == sorted(RUN_TOPICS)  # the bag's topics
    for topic in RUN_TOPICS:
        assert client.messages.get(topic) == bag[topic][::10], topic  # every 10th: bytes and log times


def test_which_viewers_the_server_accepts_and_what_a_refused_one_sees():
    """docs/reference/live-viewers.md (issue 24, bug 10): foxglove-sdk's server speaks the
    ``foxglove.sdk.v1`` subprotocol only. A viewer that offers it (alone or beside the older
    ``foxglove.websocket.v1``) gets the server's serverInfo; one that offers only
    ``foxglove.websocket.v1``, or no subprotocol, gets HTTP 400 at the handshake and the
    server logs ``Dropping client ...: handshake failed``."""
    import asyncio

    import websockets

    async def offer(url: str, protocols) -> str:
        try:
            async with websockets.connect(url, subprotocols=protocols, open_timeout=5) as ws:
                first = await asyncio.wait_for(ws.recv(), 5)
                return f'{ws.subprotocol} {first[:40]}'
        except websockets.exceptions.InvalidStatus as err:
            return f'refused {err.response.status_code}'

    with LiveServer(host='127.0.0.1', port=0, name='viewers') as server:
        got = {name: asyncio.run(offer(server.url, protocols)) for name, protocols in (
            ('sdk', ['foxglove.sdk.v1']), ('both', ['foxglove.websocket.v1', 'foxglove.sdk.v1']),
            ('old', ['foxglove.websocket.v1']), ('none', None))}
    assert got['sdk'].startswith('foxglove.sdk.v1 {"op":"serverInfo"'), got
    assert got['both'].startswith('foxglove.sdk.v1 {"op":"serverInfo"'), got
    assert got['old'] == got['none'] == 'refused 400', got

"""The topic contract and what iterates it: the rows and their order, the optional sensor
topics, a codec for every type, the topic tables of docs/reference/topics.md and docs/reference/graph.md; bags with and
without the optional topics through ``auv_bag.series.load_run`` and the live view's bag
server (``auv_recorder.live.serve_bag``). No process, no DDS."""
from __future__ import annotations

import math
import pathlib
import re

import numpy as np
import pytest

pytest.importorskip('rclpy.serialization')
from auv_bag import cdr  # noqa: E402
from auv_io.contract import CONTRACT, GRAPH_TOPICS, OPTIONAL_TOPICS, TOPIC_TYPES, TOPICS, topic  # noqa: E402

from auv_bag import series as bagdata  # noqa: E402
from auv_bag import BagReader, BagWriter  # noqa: E402
from auv_recorder.errors import LiveError  # noqa: E402
from auv_sil.graph.replay import serve_bag  # noqa: E402
from auv_bag.msgdefs import message_definition  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[2]
PAPER_TOPICS = ('/clock', '/auv/imu', '/auv/odom', '/auv/fins/state', '/auv/fins/cmd', '/waves/wrench',
                '/waves/elevation', '/controller/state')
TWIST = 'geometry_msgs/msg/TwistWithCovarianceStamped'
POSE = 'geometry_msgs/msg/PoseWithCovarianceStamped'


# ---------------------------------------------------------------------- the contract
def test_rows_in_order_with_the_sensor_topics_after_fins_state():
    assert [t.key for t in CONTRACT] == ['clock', 'imu', 'odom', 'fins_state', 'dvl', 'depth', 'fins_cmd', 'wrench',
                                         'elevation', 'controller_state']
    assert len(set(TOPICS.values())) == len(CONTRACT)
    dvl, depth = topic('/auv/dvl'), topic('/auv/depth')
    assert (dvl.key, dvl.name, dvl.type, dvl.publisher, dvl.subscribers, dvl.qos, dvl.optional) == (
        'dvl', '/auv/dvl', TWIST, 'plant', ('controller', 'recorder'), 'lockstep', True)
    assert (depth.key, depth.name, depth.type, depth.publisher, depth.subscribers, depth.qos, depth.optional) == (
        'depth', '/auv/depth', POSE, 'plant', ('controller', 'recorder'), 'lockstep', True)
    assert 'covariance[0] = -1' in dvl.meaning and 'covariance[14]' in depth.meaning
    assert OPTIONAL_TOPICS == {'/auv/dvl', '/auv/depth'}
    assert GRAPH_TOPICS == PAPER_TOPICS  # what every run publishes, in contract order
    assert not any(t.optional for t in CONTRACT if t.name in GRAPH_TOPICS)


@pytest.mark.parametrize('row', CONTRACT, ids=lambda t: t.key)
def test_every_contract_type_has_the_codec_a_pinned_hash_and_a_definition(row):
    assert row.type in cdr.TYPE_HASHES
    assert row.type in bagdata._CODECS
    assert message_definition(row.type).type_description_hash == cdr.TYPE_HASHES[row.type]


def _table(path: pathlib.Path, heading: str) -> dict[str, str]:
    """topic -> type of the table rows in the section ``heading`` (`` `name` `` cells; an
    ``(optional)`` mark after the name is dropped)."""
    text = path.read_text()
    section = text[text.index(heading + '\n'):]
    end = section.find('\n## ', 1)
    section = section if end < 0 else section[:end]
    rows = re.findall(r'^\| `(/[^`]+)`(?: \(optional\))? \| `([^`]+)`', section, flags=re.M)
    return dict(rows)


@pytest.mark.parametrize('doc, heading', [('docs/reference/topics.md', '# Topics'),
                                          ('docs/reference/graph.md', '## Topics (the contract)')])
def test_the_topic_tables_list_every_contract_topic_with_its_type(doc, heading):
    table = _table(REPO / doc, heading)
    for row in CONTRACT:
        pkg, _, name = row.type.split('/')
        assert table.get(row.name) == f'{pkg}/{name}', (doc, row.name)


# ---------------------------------------------------------------------- bags
N = 200  # steps of 1 ms
DVL_EVERY = 20  # a ping every 20 ms, the 3rd one invalid
COV_DVL = [0.0] * 36
for _i, _v in ((0, 4e-6), (7, 4e-6), (14, 9e-6), (1, -1e-7), (6, -1e-7), (21, 1e6), (28, 1e6), (35, 1e6)):
    COV_DVL[_i] = _v
INVALID = [-1.0] + [0.0] * 35


def _pings():
    """(t_ns, twist, covariance) of the DVL pings of the test bag."""
    out = []
    for j, k in enumerate(range(0, N + 1, DVL_EVERY)):
        if j == 2:
            out.append((k * 1_000_000, [math.nan] * 6, INVALID))
        else:
            out.append((k * 1_000_000, [1.0 + 1e-3 * k, -0.01 * j, 0.002, 0.0, 0.0, 0.0], COV_DVL))
    return out


def _bag(tmp_path: pathlib.Path, *, dvl: bool, depth_topic: bool) -> pathlib.Path:
    """/auv/odom at every step; /auv/dvl pings if ``dvl``; /auv/depth in the bag without any
    message if ``depth_topic`` (an adapt recorder that saw its publisher, a cut bag)."""
    path = tmp_path / 'bag'
    odom = cdr.odometry_encoder()
    twist = cdr.twist_covariance_encoder()
    with BagWriter(path) as w:
        w.add_topic('/auv/odom', TOPIC_TYPES['/auv/odom'])
        if depth_topic:
            w.add_topic('/auv/depth', POSE)
        pings = {t: (v, c) for t, v, c in _pings()} if dvl else {}
        for k in range(N + 1):
            t = k * 1_000_000
            w.write('/auv/odom', odom.encode(t, [0.0, 0.0, -5.0, 0.0, 0.0, 0.0, 1.0], [1.0, 0, 0, 0, 0, 0]), t)
            if t in pings:
                w.add_topic('/auv/dvl', TWIST)  # the recorder's way: with the first message (then a no-op)
                w.write('/auv/dvl', twist.encode(t, *pings[t]), t)
    return path


@pytest.mark.parametrize('codec', [True, False], ids=['cdr', 'rclpy'])
def test_load_run_reads_the_sensor_topics_and_an_empty_one(tmp_path, monkeypatch, codec):
    if not codec:  # another recorded hash: the rclpy fallback gives the same arrays
        for t in (TWIST, POSE):
            monkeypatch.setitem(cdr.TYPE_HASHES, t, 'RIHS01_' + '0' * 64)
    bag = _bag(tmp_path, dvl=True, depth_topic=True)
    run = bagdata.load_run(bag, optional=['/auv/dvl', '/auv/depth', '/controller/state'])
    assert set(run.series) == {'/auv/odom', '/auv/dvl', '/auv/depth'}  # not in the bag: left out
    dvl = run.series['/auv/dvl']
    pings = _pings()
    assert len(dvl) == len(pings) and dvl.type_name == TWIST
    np.testing.assert_array_equal(dvl.t, [p[0] * 1e-9 for p in pings])
    np.testing.assert_array_equal(dvl.fields['linear'], [p[1][:3] for p in pings])  # NaN rows equal NaN
    np.testing.assert_array_equal(dvl.fields['angular'], [p[1][3:] for p in pings])
    np.testing.assert_array_equal(dvl.fields['covariance'], [p[2] for p in pings])
    assert np.isnan(dvl.fields['linear'][2]).all() and dvl.fields['covariance'][2, 0] == -1.0
    depth = run.series['/auv/depth']
    assert len(depth) == 0 and depth.t.shape == (0,)
    assert {k: v.shape for k, v in depth.fields.items()} == {'position': (0, 3), 'orientation': (0, 4),
                                                             'covariance': (0, 36)}
    assert run.t.size == N + 1


def test_load_run_of_a_paper_bag_without_the_sensor_topics(tmp_path):
    run = bagdata.load_run(_bag(tmp_path, dvl=False, depth_topic=False), optional=sorted(OPTIONAL_TOPICS))
    assert set(run.series) == {'/auv/odom'} and set(run.topics) == {'/auv/odom'}


def test_empty_series_have_every_field_for_every_codec(tmp_path):
    """Any bench type with no message: every named field, (0,) or (0, k)."""
    path = tmp_path / 'empty'
    with BagWriter(path) as w:
        for row in CONTRACT:
            w.add_topic(row.name, row.type)
    series = bagdata.read_series(BagReader(path), TOPIC_TYPES)
    assert set(series) == set(TOPIC_TYPES)
    for name, s in series.items():
        assert len(s) == 0
        assert [f for f, *_ in bagdata._CODECS[s.type_name][2]] == list(s.fields), name
        assert all(a.shape[0] == 0 for a in s.fields.values()), name
    assert series['/auv/imu'].fields['orientation'].shape == (0, 4)
    assert series['/controller/state'].fields['mode'].dtype == np.uint8


class _FakeServer:
    """What serve_bag uses of a LiveServer, with fixed subscription counts."""

    def __init__(self, counts):
        self.counts, self.advertised, self.sent = counts, [], {}

    def add_topics(self, topics):
        self.advertised.extend(topics)

    def subscription_counts(self):
        return dict(self.counts)

    def log(self, topic, data, t):
        self.sent[topic] = self.sent.get(topic, 0) + 1


def test_serve_bag_advertises_an_empty_topic_and_does_not_wait_for_it(tmp_path):
    bag = _bag(tmp_path, dvl=True, depth_topic=True)
    server = _FakeServer({'/auv/odom': 1, '/auv/dvl': 1})  # nobody subscribes to /auv/depth
    res = serve_bag(bag, server, rate=1e6, wait_subscribers=1, wait_timeout_s=5.0)
    assert sorted(t for t, _ in server.advertised) == ['/auv/depth', '/auv/dvl', '/auv/odom']
    assert server.sent == {'/auv/odom': N + 1, '/auv/dvl': len(_pings())}
    assert res.messages == N + 1 + len(_pings())
    with pytest.raises(LiveError, match=r'^/auv/dvl has 0 of 1 live subscriptions'):  # one with messages: waited for
        serve_bag(bag, _FakeServer({'/auv/odom': 1}), rate=1e6, wait_subscribers=1, wait_timeout_s=0.2)

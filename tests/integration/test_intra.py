"""``auv_io.intra``: which subscriptions are wired, what a wired publisher delivers, in which
order, with which message info. In-process rclpy nodes on the test's own ROS domain
(``ros_env``); the composed graph itself is tested in ``test_container.py``."""
from __future__ import annotations

import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Float64, String

from auv_io.contract import QOS_LOCKSTEP
from auv_io.intra import local_readers, local_writers, wire
from auv_io.spin import LeanSpinner


@pytest.fixture
def context(ros_env):
    import rclpy
    from rclpy.context import Context

    ctx = Context()
    rclpy.init(context=ctx)
    nodes = []

    def node(name):
        n = rclpy.create_node(name, context=ctx)
        nodes.append(n)
        return n

    yield node
    for n in nodes:
        n.destroy_node()
    rclpy.shutdown(context=ctx)


def test_a_wired_publisher_delivers_raw_and_typed_messages_in_order(context):
    a, b = context('talker'), context('listener')
    pub = a.create_publisher(Float64, '/x', QOS_LOCKSTEP)
    plain: list[bytes] = []
    infos: list[dict] = []
    b.create_subscription(Float64, '/x', plain.append, QOS_LOCKSTEP, raw=True)
    c = context('recorder')
    c.create_subscription(Float64, '/x', lambda data, info: infos.append((data, info)), QOS_LOCKSTEP, raw=True)
    bus = wire([(a, False), (b, False), (c, True)])
    assert bus.topics == {'/x': 2}
    assert list(b.subscriptions) == [] and list(c.subscriptions) == []  # no DDS reader left to deliver twice
    assert local_readers(pub) == 2 and local_writers(b, '/x') == 1 and local_writers(c, '/x') == 1
    pub.publish(Float64(data=1.5))  # a typed message: delivered as its CDR bytes
    pub.publish(serialize_message(Float64(data=2.5)))
    assert bus.pending() == 4 and plain == []  # nothing runs inside publish()
    spinner = LeanSpinner(a, intra=bus)
    assert spinner.spin_once(0.0) == 4 and bus.pending() == 0
    assert [deserialize_message(x, Float64).data for x in plain] == [1.5, 2.5]
    assert plain[0] == serialize_message(Float64(data=1.5))
    assert [i['publication_sequence_number'] for _, i in infos] == [1, 2]
    assert [d for d, _ in infos] == plain
    with pytest.raises(TypeError):
        pub.publish(String(data='wrong type'))  # rclpy's own refusal, as without wiring


def test_callbacks_that_publish_are_dispatched_in_the_same_call(context):
    a, b = context('plant'), context('waves')
    odom = a.create_publisher(Float64, '/odom', QOS_LOCKSTEP)
    wrench = b.create_publisher(Float64, '/wrench', QOS_LOCKSTEP)
    got: list[float] = []
    b.create_subscription(Float64, '/odom', lambda d: wrench.publish(
        serialize_message(Float64(data=2.0 * deserialize_message(d, Float64).data))), QOS_LOCKSTEP, raw=True)
    a.create_subscription(Float64, '/wrench', lambda d: got.append(deserialize_message(d, Float64).data),
                          QOS_LOCKSTEP, raw=True)
    bus = wire([(a, False), (b, False)])
    odom.publish(serialize_message(Float64(data=3.0)))
    assert bus.dispatch() == 2 and got == [6.0]


def test_only_matching_subscriptions_are_wired(context):
    """A reliable reader of a best-effort writer, a typed (not raw) subscription and one
    without a publisher in the process stay on DDS. (A reader of another type on the same
    topic cannot be created in one participant at all: Fast DDS refuses the topic.)"""
    a, b = context('a'), context('b')
    best_effort = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
    a.create_publisher(Float64, '/be', best_effort)  # a reliable reader cannot match it (DDS)
    a.create_publisher(Float64, '/typed', QOS_LOCKSTEP)
    b.create_subscription(Float64, '/be', lambda d: None, QOS_LOCKSTEP, raw=True)
    b.create_subscription(Float64, '/typed', lambda m: None, QOS_LOCKSTEP)  # not raw: its callback wants messages
    b.create_subscription(Float64, '/no_publisher', lambda d: None, QOS_LOCKSTEP, raw=True)
    bus = wire([(a, False), (b, False)])
    assert bus.topics == {}
    assert sorted(s.topic_name for s in b.subscriptions) == ['/be', '/no_publisher', '/typed']

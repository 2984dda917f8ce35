"""Live node: serves a running graph's topics to Foxglove, for a graph started by hand.

``tools/ros2run auv_recorder live_node`` (``ros2 run auv_recorder live_node`` on a full install)
subscribes to every contract topic (parameter ``topics``, as the recorder's) and serves
them on ``ws://host:port`` through :class:`auv_recorder.live.LiveServer`: the CDR bytes as they
arrive, with their ``ros2msg`` schemas and the header stamp (``/clock``: its value) as log
time, so the view's time axis is sim time, as in the bag. It records nothing.

Its readers are best effort, newest ``depth``: they match the graph's reliable writers and
a vehicle driver's best-effort ones, and they never hold a lockstep writer back (a
reliable keep-all reader would be waited for, as the recorder is). Under load a viewer can
miss samples; the bag (the recorder) cannot. A ``sil run --live`` needs no live node: its
recorder serves the same view (parameter ``live_port``).

Parameters: ``port`` (8765; 0: any free port, named in the READY line), ``host``
(127.0.0.1), ``decimate`` (1: every message), ``depth`` (100), ``topics``.
"""

from __future__ import annotations

import sys

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from auv_bag import BagError
from auv_bag.cdr import CdrError, stamp_ns
from auv_io.contract import TOPIC_TYPES
from auv_io.errors import ParamError
from auv_io.lifecycle import run_node, stop_requested
from auv_io.params import declare, parse_topic_types
from auv_io.spin import LeanSpinner
from auv_recorder.live import DEFAULT_HOST, DEFAULT_PORT, MAX_DECIMATE, LiveError, LiveServer
from auv_recorder.recorder_node import message_class

__all__ = ['LiveNode', 'main']


class LiveNode:
    """Subscribes raw, best effort, to each topic and hands the bytes to a LiveServer."""

    def __init__(self) -> None:
        node = Node('live')
        self.node = node
        port = declare(
            node,
            'port',
            DEFAULT_PORT,
            'WebSocket port of the live view (0: any free port)',
            low=1,
            high=65535,
            optional_zero=True,
        )
        host = declare(node, 'host', DEFAULT_HOST, 'address the live view listens on (loopback by default)')
        decimate = declare(node, 'decimate', 1, 'serve every N-th message of each topic', low=1, high=MAX_DECIMATE)
        depth = declare(node, 'depth', 100, 'reader history (best effort, newest N)', low=1, high=100000)
        entries = declare(node, 'topics', [f'{k}={v}' for k, v in TOPIC_TYPES.items()], 'TOPIC=pkg/msg/Type to serve')
        self.topics: dict[str, str] = parse_topic_types(entries)
        classes = {t: message_class(ty) for t, ty in self.topics.items()}
        try:
            self.server = LiveServer(host=host, port=port, decimate=decimate, name='auv_recorder live_node')
        except LiveError as err:
            raise ParamError(f'parameter port = {port}: {err}') from err
        try:
            self.server.add_topics(self.topics.items())
        except BagError as err:
            self.server.close()
            raise ParamError(f'parameter topics: {err}') from err
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_LAST,
            depth=depth,
            reliability=ReliabilityPolicy.BEST_EFFORT,
            durability=DurabilityPolicy.VOLATILE,
        )
        for topic in self.topics:
            node.create_subscription(classes[topic], topic, self._make_cb(topic), qos, raw=True)
        self.spinner = LeanSpinner(node)
        self.bad: dict[str, int] = {}  # topic -> messages without a readable stamp (not served)

    def _make_cb(self, topic: str):
        log = self.server.log

        def cb(data: bytes) -> None:
            try:
                t = stamp_ns(data)
            except CdrError:
                self.bad[topic] = self.bad.get(topic, 0) + 1
                return
            log(topic, data, t)

        return cb

    def run(self) -> int:
        print(f'READY live {len(self.topics)} topics live={self.server.url}', flush=True)
        spin = self.spinner.spin_once
        try:
            while not stop_requested():
                spin(0.1)
        finally:
            self.server.close()
        sent = ','.join(f'{t}:{n}' for t, n in self.server.sent.items())
        print(f'CLOSED live sent={sent}' + (f' unstamped={sum(self.bad.values())}' if self.bad else ''), flush=True)
        return 0


def main(args: list[str] | None = None) -> int:
    """Entry point (``ros2 run auv_recorder live_node``)."""
    return run_node(LiveNode, args)


if __name__ == '__main__':
    sys.exit(main())

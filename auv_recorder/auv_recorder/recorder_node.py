"""Recorder node: writes the graph's topics to a rosbag2 MCAP bag, as ``ros2 bag record -s mcap``.

Every message is stored as the raw CDR bytes it arrived as, with its sim-time stamp as
log_time: the header stamp (``/clock``: its value), so the bag's time axis is the
simulation's and two runs of the same seed give identical bags.

Parameter ``qos``:

- ``lockstep`` (default, the SIL graph): every topic is subscribed at start, reliable and
  keep-all: a recorder that falls behind slows the lockstep down rather than losing data.
  A topic enters the bag at start, except the contract's optional topics
  (``auv_io.contract.OPTIONAL_TOPICS``: the realistic sensors' ``/auv/dvl``, ``/auv/depth``),
  which enter it with their first message: a run that does not publish them (the
  ``paper`` configuration) leaves a bag without them, as ``ros2 bag record`` leaves out a
  topic nobody publishes, and its bag is the same as before they existed.
- ``adapt`` (a vehicle): a topic is subscribed once its first publisher appears, with the
  reliability and durability that publisher offers, as ``ros2 bag record`` does, so a
  driver's best-effort sensor topics (which a reliable reader never matches) are recorded
  too; ``offered_qos_profiles`` in the bag are the publishers' own. Best-effort topics are
  kept newest-1000 and can lose samples under load, as with ``ros2 bag record``.

SIGINT / SIGTERM: stop taking new work, drain what DDS already delivered, close the bag
(summary, footer, metadata.yaml), and say in the ``CLOSED`` line (``missing=N``, with one
``ERROR`` line per topic) how many samples its writers published that are not in the bag,
from their publication sequence numbers (``auv_recorder.seq_ledger``). A killed recorder leaves a
bag readable up to its last complete chunk (``auv_bag``). Run alone:
``tools/ros2run auv_recorder recorder_node --ros-args -p output:=bags/manual``.
"""

from __future__ import annotations

import importlib
import math
import pathlib
import sys
import time

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from auv_bag import BagError, BagWriter, QosProfile
from auv_bag.cdr import stamp_ns as cdr_stamp_ns
from auv_bag.msgdefs import message_definition
from auv_io.contract import OPTIONAL_TOPICS, QOS_LOCKSTEP, TOPIC_TYPES
from auv_io.errors import ParamError
from auv_io.lifecycle import run_node, stop_requested
from auv_io.params import declare, declare_clock_source, parse_topic_types
from auv_io.spin import LeanSpinner, StampClock, spin_until_quiet
from auv_io.status import status
from auv_recorder.live import DEFAULT_HOST, MAX_DECIMATE, LiveError, LiveServer
from auv_recorder.seq_ledger import SequenceLedger

__all__ = ['RecorderNode', 'message_class', 'cdr_stamp_ns', 'main']


def message_class(type_name: str):
    """``pkg/msg/Type`` -> the Python message class (ParamError if unknown)."""
    parts = type_name.split('/')
    if len(parts) != 3 or parts[1] != 'msg':
        raise ParamError(f'topic type {type_name!r} is not of the form pkg/msg/Type')
    try:
        return getattr(importlib.import_module(f'{parts[0]}.msg'), parts[2])
    except (ImportError, AttributeError) as err:
        raise ParamError(f'topic type {type_name!r} is not installed ({err})') from err


class RecorderNode:
    """Subscribes raw to each topic and hands the bytes to the BagWriter."""

    def __init__(self) -> None:
        node = Node('recorder')
        self.node = node
        out = declare(node, 'output', '', 'bag directory to create (must not exist)')
        entries = declare(node, 'topics', [f'{k}={v}' for k, v in TOPIC_TYPES.items()], 'TOPIC=pkg/msg/Type to record')
        self.drain_s = declare(
            node, 'drain_s', 0.3, 'after a stop signal, quiet time that ends the drain', unit='s', low=0.0, high=60.0
        )
        self.batch_s = 1e-3 * declare(
            node,
            'batch_ms',
            5.0,
            'after a wake-up, wait this long and then take everything ready '
            '(one wake-up per batch instead of one per message; 0: take at once)',
            unit='ms',
            low=0.0,
            high=1000.0,
        )
        self.qos_mode = declare(
            node,
            'qos',
            'lockstep',
            'lockstep: subscribe every topic at start, reliable '
            'keep-all (the SIL graph); adapt: subscribe each topic when its first publisher '
            'appears, with its reliability and durability (a vehicle, as ros2 bag record)',
            choices=['lockstep', 'adapt'],
        )
        self.clock = StampClock(node, declare_clock_source(node))
        live_port = declare(
            node,
            'live_port',
            0,
            'serve the recorded topics to Foxglove on this WebSocket port (0: no live view)',
            low=1,
            high=65535,
            optional_zero=True,
        )
        live_host = declare(node, 'live_host', DEFAULT_HOST, 'address the live view listens on (loopback by default)')
        live_decimate = declare(
            node,
            'live_decimate',
            1,
            'live view: serve every N-th message of each topic (the bag keeps all)',
            low=1,
            high=MAX_DECIMATE,
        )
        if not out:
            raise ParamError('parameter output is empty; allowed: a path for the new bag directory')
        self.topics: dict[str, str] = parse_topic_types(entries)
        classes = {t: message_class(ty) for t, ty in self.topics.items()}
        for topic in OPTIONAL_TOPICS.intersection(self.topics):  # their bag schema is written mid-run
            try:
                message_definition(self.topics[topic])  # so a missing .msg fails now
            except BagError as err:
                raise ParamError(f'parameter topics: {topic}: {err}') from err
        self.live: LiveServer | None = None  # before the bag: a port in use leaves no empty bag behind
        if live_port:
            try:
                self.live = LiveServer(host=live_host, port=live_port, decimate=live_decimate, name='auv_sil recorder')
                self.live.add_topics(self.topics.items())
            except (LiveError, BagError) as err:
                self.close_live()
                raise ParamError(f'parameter live_port = {live_port}: {err}') from err
        try:
            self.writer = BagWriter(pathlib.Path(out))
        except BagError as err:
            self.close_live()
            raise ParamError(f'parameter output = {out!r}: {err}') from err
        self.classes = classes
        self.ledger = SequenceLedger()  # publication sequence numbers taken, per topic
        self.waiting = dict(self.topics) if self.qos_mode == 'adapt' else {}  # topics without a publisher yet
        self._reported: set[str] = set()  # topics already named in an ERROR line (wrong type, unmatched QoS)
        # lockstep: optional topics subscribed but not yet in the bag (added with their first message)
        self.unrecorded: dict[str, str] = {}
        if self.qos_mode == 'lockstep':
            qos = QosProfile.from_rclpy(QOS_LOCKSTEP)
            self._lockstep_qos = [qos]
            for topic, type_name in self.topics.items():
                if topic in OPTIONAL_TOPICS:
                    self.unrecorded[topic] = type_name
                else:
                    self.writer.add_topic(topic, type_name, [qos])
                node.create_subscription(classes[topic], topic, self._make_cb(topic), QOS_LOCKSTEP, raw=True)
        self.spinner = LeanSpinner(node, with_info=True)
        self.last_ns = 0
        self._next_look = 0.0

    def _check_unmatched(self) -> None:
        """``qos: lockstep``: name (once per topic) a best-effort publisher, which the reliable
        reader cannot match, so that its topic is not silently missing from the bag."""
        for topic in self.topics:
            if topic in self._reported:
                continue
            infos = self.node.get_publishers_info_by_topic(topic)
            if any(i.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT for i in infos):
                self._reported.add(topic)
                self.node.get_logger().error(
                    f'{topic}: a publisher offers best effort, which this reliable reader (qos lockstep) '
                    f'cannot match: its messages are not recorded; record a vehicle with qos:=adapt'
                )

    def _adopt(self) -> None:
        """``qos: adapt``: subscribe each waiting topic whose publishers have appeared, reliable
        (keep-all) only if every one of them is reliable, transient-local only if every one is."""
        added = False
        for topic, type_name in list(self.waiting.items()):
            infos = self.node.get_publishers_info_by_topic(topic)
            if not infos:
                continue
            types = {i.topic_type for i in infos}
            if types != {type_name}:
                if topic not in self._reported:
                    self._reported.add(topic)
                    self.node.get_logger().error(
                        f'{topic} is published as {", ".join(sorted(types))}, not '
                        f'{type_name}: not recorded (parameter topics)'
                    )
                continue
            offered = [i.qos_profile for i in infos]
            reliable = all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered)
            latched = all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered)
            qos = QoSProfile(
                history=HistoryPolicy.KEEP_ALL if reliable else HistoryPolicy.KEEP_LAST,
                depth=1000,
                reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
            )
            self.writer.add_topic(topic, type_name, [QosProfile.from_rclpy(q) for q in offered])
            self.node.create_subscription(self.classes[topic], topic, self._make_cb(topic), qos, raw=True)
            del self.waiting[topic]
            added = True
            self.node.get_logger().info(
                f'recording {topic} ({"reliable" if reliable else "best effort"}, '
                f'as its {len(infos)} publisher(s) offer)'
            )
        if added:
            self.spinner.refresh()

    def _make_cb(self, topic: str):
        write = self.writer.write
        set_clock = self.clock.set if topic == '/clock' else None  # clock_source stamps: /clock's own data
        note = self.ledger.add
        live = self.live.log if self.live is not None else None

        def cb(data: bytes, info: dict) -> None:
            t = cdr_stamp_ns(data)
            write(topic, data, t, t)
            note(topic, info.get('publication_sequence_number'))
            if live is not None:
                live(topic, data, t)
            if t > self.last_ns:
                self.last_ns = t
            if set_clock is not None:
                set_clock(t)

        if topic not in self.unrecorded:
            return cb

        def first_cb(data: bytes, info: dict) -> None:
            # an optional topic enters the bag with its first message (then one dict test a message)
            type_name = self.unrecorded.pop(topic, None)
            if type_name is not None:
                self.writer.add_topic(topic, type_name, self._lockstep_qos)
                self.node.get_logger().info(f'recording {topic} (its first message has arrived)')
            cb(data, info)

        return first_cb

    def housekeeping(self) -> None:
        """Between waits: ``adapt`` looks for new publishers every 0.1 s until every topic has
        one; ``lockstep`` looks for unmatchable publishers once a second."""
        if time.monotonic() < self._next_look:
            return
        if self.qos_mode == 'adapt':
            if self.waiting:
                self._next_look = time.monotonic() + 0.1
                self._adopt()
            else:
                self._next_look = math.inf
        else:
            self._next_look = time.monotonic() + 1.0
            self._check_unmatched()

    def announce(self) -> None:
        """The ``READY`` line: every subscription exists (the runner starts the others on it)."""
        live = f' live={self.live.url}' if self.live is not None else ''
        status(f'READY recorder {len(self.topics)} topics{live}')

    def run(self) -> int:
        self.announce()
        spin = self.spinner.spin_once
        try:
            batch = self.batch_s
            while not stop_requested():
                self.housekeeping()
                if spin(0.1) and batch > 0.0:
                    # Keep-all histories hold what arrives meanwhile; one wake-up takes it all.
                    time.sleep(batch)
                    while spin(0.0):
                        pass
            spin_until_quiet(spin, self.drain_s, poll_s=0.05)
        finally:
            self.writer.close()
            self.close_live()
        self.report()
        return 0

    def close_live(self) -> None:
        """Stop the live view's server (its clients are disconnected)."""
        if self.live is not None:
            self.live.close()

    def finish(self) -> None:
        """Composed in one process (``auv_sil.graph.container``): the container's spinner has
        taken everything; close the bag and report."""
        self.writer.close()
        self.close_live()
        self.report()

    def report(self) -> None:
        """The ``CLOSED`` line, and one ``ERROR`` line per topic with missing samples."""
        written = self.writer.topic_counts()
        total = sum(written.values())
        # lockstep: every writer waited for this reader before its first sample, so the
        # samples before the first one taken count too; adapt: a late subscription misses
        # the first ones by design (volatile), only the gaps count
        before = self.qos_mode == 'lockstep'
        missing = self.ledger.missing(count_before_first=before)
        for topic in missing:
            self.node.get_logger().error(self.ledger.describe(topic, count_before_first=before))
        counts = ','.join(f'{t}:{n}' for t, n in written.items())
        status(f'CLOSED recorder messages={total} last_stamp_s={self.last_ns * 1e-9:.3f} '
               f'missing={sum(missing.values())} counts={counts}')


def main(args: list[str] | None = None) -> int:
    """Entry point (``ros2 run auv_recorder recorder_node``)."""
    return run_node(RecorderNode, args)


if __name__ == '__main__':
    sys.exit(main())

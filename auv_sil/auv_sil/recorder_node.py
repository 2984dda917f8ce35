"""Recorder node: writes the graph's topics to a rosbag2 MCAP bag, as ``ros2 bag record -s mcap``.

Every message is stored as the raw CDR bytes it arrived as, with its sim-time stamp as
log_time: the header stamp (``/clock``: its value), so the bag's time axis is the
simulation's and two runs of the same seed give identical bags. Subscriptions are reliable
and keep-all: a recorder that falls behind slows the lockstep down rather than losing data.

SIGINT / SIGTERM: stop taking new work, drain what DDS already delivered, close the bag
(summary, footer, metadata.yaml). A killed recorder leaves a bag readable up to its last
complete chunk (``auv_sil.bag``). Run alone:
``tools/ros2run auv_sil recorder_node --ros-args -p output:=bags/manual``.
"""
from __future__ import annotations

import importlib
import pathlib
import sys
import time

from auv_plant.cdr import stamp_ns as cdr_stamp_ns
from auv_plant.rosio import (QOS_LOCKSTEP, TOPIC_TYPES, LeanSpinner, ParamError, StampClock, declare,
                             declare_clock_source, run_node, stop_requested)
from rclpy.node import Node

from auv_sil.bag import BagError, BagWriter, QosProfile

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
        entries = declare(node, 'topics', [f'{k}={v}' for k, v in TOPIC_TYPES.items()],
                          'TOPIC=pkg/msg/Type to record')
        self.drain_s = declare(node, 'drain_s', 0.3, 'after a stop signal, quiet time that ends the drain',
                               unit='s', low=0.0, high=60.0)
        self.batch_s = 1e-3 * declare(
            node, 'batch_ms', 5.0, 'after a wake-up, wait this long and then take everything ready '
            '(one wake-up per batch instead of one per message; 0: take at once)', unit='ms',
            low=0.0, high=1000.0)
        self.clock = StampClock(node, declare_clock_source(node))
        if not out:
            raise ParamError('parameter output is empty; allowed: a path for the new bag directory')
        self.topics: dict[str, str] = {}
        for entry in entries:
            name, sep, type_name = entry.partition('=')
            if not sep or not name.startswith('/'):
                raise ParamError(f'parameter topics: entry {entry!r} is not /TOPIC=pkg/msg/Type')
            self.topics[name] = type_name
        classes = {t: message_class(ty) for t, ty in self.topics.items()}
        try:
            self.writer = BagWriter(pathlib.Path(out))
        except BagError as err:
            raise ParamError(f'parameter output = {out!r}: {err}') from err
        qos = QosProfile.from_rclpy(QOS_LOCKSTEP)
        self.counts = dict.fromkeys(self.topics, 0)
        for topic, type_name in self.topics.items():
            self.writer.add_topic(topic, type_name, [qos])
            node.create_subscription(classes[topic], topic, self._make_cb(topic), QOS_LOCKSTEP, raw=True)
        self.spinner = LeanSpinner(node)
        self.last_ns = 0

    def _make_cb(self, topic: str):
        write = self.writer.write
        counts = self.counts
        set_clock = self.clock.set if topic == '/clock' else None  # clock_source stamps: /clock's own data

        def cb(data: bytes) -> None:
            t = cdr_stamp_ns(data)
            write(topic, data, t, t)
            counts[topic] += 1
            if t > self.last_ns:
                self.last_ns = t
            if set_clock is not None:
                set_clock(t)
        return cb

    def run(self) -> int:
        print(f'READY recorder {len(self.topics)} topics', flush=True)
        spin = self.spinner.spin_once
        try:
            batch = self.batch_s
            while not stop_requested():
                if spin(0.1) and batch > 0.0:
                    # Keep-all histories hold what arrives meanwhile; one wake-up takes it all.
                    time.sleep(batch)
                    while spin(0.0):
                        pass
            quiet_until = time.monotonic() + self.drain_s
            while time.monotonic() < quiet_until:
                if spin(0.05):
                    quiet_until = time.monotonic() + self.drain_s
        finally:
            self.writer.close()
        total = sum(self.counts.values())
        print(f'CLOSED recorder messages={total} last_stamp_s={self.last_ns * 1e-9:.3f}', flush=True)
        return 0


def main(args: list[str] | None = None) -> int:
    """Entry point (``ros2 run auv_sil recorder_node``)."""
    return run_node(RecorderNode, args)


if __name__ == '__main__':
    sys.exit(main())

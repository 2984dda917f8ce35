"""Serving a node's subscriptions in a lockstep loop, start-up matching, and sim time from stamps.

:class:`LeanSpinner` is the executor of the lockstep nodes; :func:`wait_for_matches` holds
a node's first publication until its readers are matched; :class:`StampClock` follows the
lockstep stamps instead of reading ``/clock``.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable
from typing import Any

from rclpy.clock import ClockType
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import ReliabilityPolicy
from rclpy.time import Time
from rclpy.time_source import TimeSource

from auv_io.errors import StartupError
from auv_io.intra import IntraProcess, local_readers, local_writers
from auv_io.lifecycle import STOP

__all__ = ['LeanSpinner', 'StampClock', 'spin_until_quiet', 'wait_for_matches', 'stamp_to_ns', 'ns_to_stamp',
           'WaitReporter', 'inputs_waited_for', 'WAIT_REPORT_S']

#: Seconds between the lines of a node that waits for its peers (issue 24: a node started
#: alone was silent for 30-40 s before its error).
WAIT_REPORT_S = 5.0


class WaitReporter:
    """One log line every ``every_s`` while a node waits, saying what it waits for."""

    def __init__(self, node: Node, every_s: float = WAIT_REPORT_S) -> None:
        self.node = node
        self.every_s = every_s
        self.t0 = time.monotonic()
        self.next = self.t0 + every_s

    def __call__(self, what: Callable[[], str]) -> None:
        now = time.monotonic()
        if now >= self.next:
            self.next = now + self.every_s
            self.node.get_logger().info(f'waiting for {now - self.t0:.0f} s: {what()}')


def inputs_waited_for(node: Node) -> str:
    """``no sample yet on /auv/imu (0 writers), ...``: the node's own subscriptions."""
    parts = [f'{sub.topic_name} ({sub.get_publisher_count()} writers)' for sub in node.subscriptions
             if sub.topic_name not in ('/clock', '/parameter_events')]
    return 'no input yet on ' + (', '.join(parts) or 'its subscriptions')


def stamp_to_ns(stamp: Any) -> int:
    """builtin_interfaces/Time -> integer nanoseconds."""
    ns: int = stamp.sec * 1_000_000_000 + stamp.nanosec
    return ns


def ns_to_stamp(ns: int, stamp: Any) -> Any:
    """Write integer nanoseconds into a builtin_interfaces/Time in place; return it."""
    stamp.sec, stamp.nanosec = divmod(int(ns), 1_000_000_000)
    return stamp




class StampClock:
    """``use_sim_time`` without a ``/clock`` subscription: the node's ROS clock is set from
    the sim-time stamps the node is handling.

    In the lockstep every message a node takes is stamped with the step time t_k that the
    plant also publishes on ``/clock``, so a second ``/clock`` reader per node only repeats
    what the stamps already say. Each such reader costs a DDS delivery and a take per step
    (docs/explanation/performance.md: 9-14 % of the graph's CPU). With ``clock_source: stamps`` the node
    drops rclpy's ``/clock`` subscription and sets its clock (``node.get_clock()``, log
    stamps) to every new stamp, exactly as rclpy's ``TimeSource.clock_callback`` does with a
    ``/clock`` message. With ``use_sim_time: false`` or ``clock_source: topic`` nothing is
    changed. rclpy has no public hook for this; it uses the node's TimeSource as rclpy itself
    does.
    """

    def __init__(self, node: Node, source: str) -> None:
        ts: Any = getattr(node, '_time_source', None)  # rclpy's TimeSource (private attributes)
        self.active = source == 'stamps' and ts is not None and ts.ros_time_is_active
        self._ts: Any = ts
        self._last = -1
        if self.active:
            sub = getattr(ts, '_clock_sub', None)
            if sub is not None:
                node.destroy_subscription(sub)
                ts._clock_sub = None

    # The Time of the latest stamp, shared by the StampClocks of one process (nodes composed
    # in one process set their clocks to the same stamp in every step).
    _shared: list[Any] = [-1, None]

    def set(self, t_ns: int) -> None:
        """Move the node's sim clock to ``t_ns`` (ignored unless newer than the last)."""
        if self.active and t_ns > self._last:
            self._last = t_ns
            shared = StampClock._shared
            if shared[0] == t_ns:
                now = shared[1]
            else:
                now = Time(nanoseconds=t_ns, clock_type=ClockType.ROS_TIME)
                shared[0], shared[1] = t_ns, now
            ts = self._ts
            ts._last_time_set = now
            for clock in ts._associated_clocks:
                clock.set_ros_time_override(now)


class LeanSpinner:
    """A lean executor for lockstep loops: one wait set over the subscriptions of one node
    (or of several nodes in one process, :meth:`add`), every ready message taken and handed
    to its callback.

    rclpy's executors cost 150-200 us per idle ``spin_once`` on these machines; this costs a
    few microseconds plus the DDS wait. Timers, services and guard conditions are not
    served (lockstep nodes need none); use a normal executor where they are. Housekeeping
    that a node does between waits (and paces itself) can be hooked in with :meth:`between_waits`.
    """

    def __init__(self, node: Node, *, with_info: bool = False, poll_first: bool = False,
                 intra: IntraProcess | None = None) -> None:
        """``with_info``: callbacks get ``(message, info)``, ``info`` being rmw's message info
        (``source_timestamp``, ``publication_sequence_number``, ...), instead of the message.

        ``poll_first``: try a take on every subscription before waiting, and wait only if
        nothing was there. Where the messages are usually there already (nodes composed in
        one process: the publisher's call delivered them), this skips the rcl wait, which
        costs about 50 us with 15 subscriptions even when it returns at once; an empty take
        costs about 1 us.

        ``intra``: the process's intra-process queue (:func:`auv_io.intra.wire`), dispatched
        before DDS at every call."""
        self._nodes: list[tuple[Node, bool]] = [(node, with_info)]
        self._poll_first = poll_first
        self._intra = intra
        self._hooks: list[Callable[[], Any]] = []
        self._rebuild()

    def add(self, node: Node, *, with_info: bool = False) -> LeanSpinner:
        """Serve ``node``'s subscriptions too (nodes composed in one process share a spinner)."""
        self._nodes.append((node, with_info))
        self._rebuild()
        return self

    def between_waits(self, fn: Callable[[], Any]) -> None:
        """Call ``fn()`` at the start of every :meth:`spin_once` (``fn`` decides whether
        anything is due, as ``RecorderNode.housekeeping`` does)."""
        self._hooks.append(fn)

    def _rebuild(self) -> None:
        # rclpy's own /clock reader (a sim-time node's TimeSource, clock_source: topic) takes
        # the message alone, whatever the node's own callbacks take
        self._subs = [(s, info and not isinstance(getattr(s.callback, '__self__', None), TimeSource))
                      for node, info in self._nodes for s in node.subscriptions]
        self._ws = _rclpy.WaitSet(len(self._subs), 0, 0, 0, 0, 0, self._nodes[0][0].context.handle)
        self._by_ptr = {s.handle.pointer: (s.handle, s.msg_type, s.raw, s.callback, info) for s, info in self._subs}
        self._all = list(self._by_ptr.values())

    def refresh(self) -> None:
        """Call after creating or destroying subscriptions."""
        self._rebuild()

    def spin_once(self, timeout_sec: float) -> int:
        """Wait up to ``timeout_sec`` for messages; dispatch all that are ready; return how many."""
        for fn in self._hooks:
            fn()
        n = self._intra.dispatch() if self._intra is not None else 0
        if not self._subs:  # nothing to wait on (rcl refuses an empty wait set)
            if not n:
                time.sleep(max(timeout_sec, 0.0))
            return n
        if self._poll_first:
            n += self._take(self._all)
            if n or timeout_sec == 0:
                return n
        elif n:
            return n
        ws = self._ws
        ws.clear_entities()
        for s, _info in self._subs:
            ws.add_subscription(s.handle)
        ws.wait(int(timeout_sec * 1e9) if timeout_sec >= 0 else -1)
        by_ptr = self._by_ptr
        return self._take([by_ptr[ptr] for ptr in ws.get_ready_entities('subscription')])

    @staticmethod
    def _take(entries: Iterable[tuple[Any, ...]]) -> int:
        """Take every message ready on ``entries`` and hand each to its callback."""
        n = 0
        for handle, msg_type, raw, cb, with_info in entries:
            while True:
                taken = handle.take_message(msg_type, raw)
                if taken is None:
                    break
                if with_info:
                    cb(taken[0], taken[1])
                else:
                    cb(taken[0])
                n += 1
        return n


def spin_until_quiet(spin_once: Callable[[float], int], quiet_s: float, *, poll_s: float,
                     max_s: float = math.inf) -> None:
    """Spin until nothing has arrived for ``quiet_s`` (or ``max_s`` has passed): the drain
    before a bag is closed."""
    now = time.monotonic()
    quiet_until, end = now + quiet_s, now + max_s
    while time.monotonic() < min(quiet_until, end):
        if spin_once(poll_s):
            quiet_until = time.monotonic() + quiet_s


def wait_for_matches(node: Node, publishers: dict[str, Any], required_subs: dict[str, int],
                     subscriptions: dict[str, Any], required_pubs: dict[str, int], timeout: float,
                     spin: Callable[[float], Any] | None = None) -> None:
    """Block until each named publisher has >= N matched readers and each named subscription
    >= N matched writers; raise StartupError naming what is missing after ``timeout`` s."""
    end = time.monotonic() + timeout
    report = WaitReporter(node)
    while True:
        missing = []
        for topic, n in required_subs.items():
            pub = publishers.get(topic)
            have = _lockstep_readers(node, topic, pub)
            if have < n:
                missing.append(f'{topic} has {have} of {n} readers')
        for topic, n in required_pubs.items():
            sub = subscriptions.get(topic)
            have = local_writers(node, topic)  # wired inside this process (its DDS reader is gone)
            if not have:
                have = sub.get_publisher_count() if sub is not None else node.count_publishers(topic)
            if have < n:
                missing.append(f'{topic} has {have} of {n} writers')
        if not missing:
            return
        if STOP.is_set():
            raise KeyboardInterrupt
        if time.monotonic() > end:
            raise StartupError(f'{node.get_name()}: graph not ready after {timeout:g} s: ' + '; '.join(missing))
        report(lambda: f'peers (start-up timeout {timeout:g} s): ' + '; '.join(missing))
        if spin is not None:
            spin(0.01)
        else:
            time.sleep(0.01)


def _lockstep_readers(node: Node, topic: str, pub: Any) -> int:
    """Readers of ``topic`` that count for the start-up: the RELIABLE ones (the lockstep QoS),
    and only once this publisher has matched every reader discovered on the topic.

    A sim-time node's own /clock subscription (rclpy's TimeSource: best effort) exists for a
    moment at start-up before ``StampClock`` removes it; counting it as the recorder would
    let the plant start publishing /clock before the recorder's reader is matched, and those
    samples would be lost to the bag.
    """
    infos = node.get_subscriptions_info_by_topic(topic)
    reliable = sum(1 for i in infos if i.qos_profile.reliability == ReliabilityPolicy.RELIABLE)
    matched = pub.get_subscription_count() if pub is not None else node.count_subscribers(topic)
    remote = reliable if matched >= len(infos) else min(reliable, matched - (len(infos) - reliable))
    return remote + (local_readers(pub) if pub is not None else 0)  # + readers wired in this process

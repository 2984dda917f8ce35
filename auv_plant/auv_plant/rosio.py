"""The vehicle's ROS interface, shared by every node of the bench: the topic contract, QoS,
stamps, parameter declaration with descriptors, start-up matching, and a lean spinner.

This module is the only place that knows topic names and QoS. It imports rclpy; the pure
cores never import it.
"""
from __future__ import annotations

import faulthandler
import math
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import InvalidParameterValueException, ParameterException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.clock import ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time

from auv_plant.dds_profile import use_bench_dds_profile

__all__ = ['TOPICS', 'QOS_LOCKSTEP', 'QOS_VEHICLE_IN', 'QOS_VEHICLE_OUT', 'FIN_NAMES', 'ParamError', 'StartupError', 'declare', 'stamp_to_ns',
           'ns_to_stamp', 'set_stamp', 'LeanSpinner', 'StampClock', 'declare_clock_source', 'parse_counts', 'wait_for_matches', 'run_node', 'run_profiled', 'spin_until_quiet', 'init_process', 'install_stop_handlers', 'STOP', 'stop_requested', 'drain_publishers']

#: The topic contract (README, "Topics"). Values are the default names; every node lets
#: them be remapped with the usual ``--ros-args -r old:=new``.
TOPICS = {
    'clock': '/clock',                    # rosgraph_msgs/Clock, plant
    'imu': '/auv/imu',                    # sensor_msgs/Imu, plant or a vehicle driver
    'odom': '/auv/odom',                  # nav_msgs/Odometry (ground truth), plant
    'fins_state': '/auv/fins/state',      # sensor_msgs/JointState fin1..fin4, plant or a driver
    'fins_cmd': '/auv/fins/cmd',          # auv_stab_msgs/FinRateCommand, controller
    'wrench': '/waves/wrench',            # geometry_msgs/WrenchStamped (body FLU), wave node
    'elevation': '/waves/elevation',      # auv_stab_msgs/WaveElevation, wave node
    'controller_state': '/controller/state',  # auv_stab_msgs/ControllerState, controller
}

#: Types of the contract topics, as rosbag2 names them.
TOPIC_TYPES = {
    '/clock': 'rosgraph_msgs/msg/Clock',
    '/auv/imu': 'sensor_msgs/msg/Imu',
    '/auv/odom': 'nav_msgs/msg/Odometry',
    '/auv/fins/state': 'sensor_msgs/msg/JointState',
    '/auv/fins/cmd': 'auv_stab_msgs/msg/FinRateCommand',
    '/waves/wrench': 'geometry_msgs/msg/WrenchStamped',
    '/waves/elevation': 'auv_stab_msgs/msg/WaveElevation',
    '/controller/state': 'auv_stab_msgs/msg/ControllerState',
}

FIN_NAMES = ('fin1', 'fin2', 'fin3', 'fin4')

#: Every stream of the graph: reliable and keep-all, so that a slow reader (the recorder)
#: back-pressures the simulation instead of losing samples. Volatile: a late joiner gets
#: nothing old (the nodes wait for their readers before they publish, see wait_for_matches).
QOS_LOCKSTEP = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)

#: A node on a real vehicle (the controller with ``trigger: timer``) reads sensors best
#: effort, the newest 10: a best-effort reader matches both a driver's best-effort
#: (``SensorDataQoS``) and reliable writers, and a lost sample is simply skipped instead of
#: holding the later ones back until a reliable repair. A reliable reader would not match a
#: best-effort driver at all.
QOS_VEHICLE_IN = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.BEST_EFFORT,
                            durability=DurabilityPolicy.VOLATILE)
#: ... and publishes commands reliable, the newest 10 (rclpy's default profile): any reader
#: matches, and a reader that stops acknowledging never blocks the control loop.
QOS_VEHICLE_OUT = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.VOLATILE)


class ParamError(ValueError):
    """A node parameter is out of range or not an allowed value (one-line message)."""


class StartupError(RuntimeError):
    """The graph did not come together (a reader or writer missing) within the deadline."""


def declare(node: Node, name: str, default: Any, description: str, *, unit: str = '',
            low: float | None = None, high: float | None = None,
            choices: Sequence[str] | None = None) -> Any:
    """Declare parameter ``name`` with a descriptor (range, unit) and return its value.

    Ranges go into the descriptor (``ros2 param describe`` shows them) and are also checked
    here, so a bad value from YAML or ``-p`` raises :class:`ParamError` with one line naming
    the parameter, the value and the allowed range.
    """
    text = description + (f' [{unit}]' if unit else '')
    desc = ParameterDescriptor(name=name, description=text)
    if choices:
        desc.additional_constraints = 'one of: ' + ', '.join(choices)
    if low is not None and high is not None:
        if isinstance(default, bool):
            pass
        elif isinstance(default, int):
            desc.integer_range = [IntegerRange(from_value=int(low), to_value=int(high), step=0)]
        elif isinstance(default, float):
            desc.floating_point_range = [FloatingPointRange(from_value=float(low), to_value=float(high),
                                                            step=0.0)]
    try:
        value = node.declare_parameter(name, default, desc).value
    except InvalidParameterValueException as err:
        raise ParamError(f'parameter {name}: value out of range; allowed: {_allowed(low, high, unit, choices)}'
                         f' ({str(err).splitlines()[0]})') from err
    except ParameterException as err:
        raise ParamError(f'parameter {name}: {str(err).splitlines()[0]}; allowed: '
                         f'{_allowed(low, high, unit, choices)}') from err
    if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if type(value) is not type(default) and not (isinstance(default, list)):
        raise ParamError(f'parameter {name} = {value!r} has the wrong type; allowed: '
                         f'{type(default).__name__} {_allowed(low, high, unit, choices)}')
    if choices is not None and value not in choices:
        raise ParamError(f'parameter {name} = {value!r} is not allowed; allowed: {", ".join(choices)}')
    if isinstance(value, float) and not math.isfinite(value):
        raise ParamError(f'parameter {name} = {value!r} is not finite; allowed: {_allowed(low, high, unit, choices)}')
    if low is not None and isinstance(value, (int, float)) and not isinstance(value, bool):
        if not low <= value <= high:
            raise ParamError(f'parameter {name} = {value:g} {unit} is out of range; allowed: '
                             f'{_allowed(low, high, unit, choices)}'.replace('  ', ' '))
    return value


def _allowed(low, high, unit, choices) -> str:
    if choices:
        return ', '.join(choices)
    if low is not None:
        return f'{low:g} .. {high:g} {unit}'.strip()
    return 'see the node\'s parameter descriptors'


def stamp_to_ns(stamp: Any) -> int:
    """builtin_interfaces/Time -> integer nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def ns_to_stamp(ns: int, stamp: Any) -> Any:
    """Write integer nanoseconds into a builtin_interfaces/Time in place; return it."""
    stamp.sec, stamp.nanosec = divmod(int(ns), 1_000_000_000)
    return stamp


set_stamp = ns_to_stamp


class StampClock:
    """``use_sim_time`` without a ``/clock`` subscription: the node's ROS clock is set from
    the sim-time stamps the node is handling.

    In the lockstep every message a node takes is stamped with the step time t_k that the
    plant also publishes on ``/clock``, so a second ``/clock`` reader per node only repeats
    what the stamps already say. Each such reader costs a DDS delivery and a take per step
    (docs/performance.md: 9-14 % of the graph's CPU). With ``clock_source: stamps`` the node
    drops rclpy's ``/clock`` subscription and sets its clock (``node.get_clock()``, log
    stamps) to every new stamp, exactly as rclpy's ``TimeSource.clock_callback`` does with a
    ``/clock`` message. With ``use_sim_time: false`` or ``clock_source: topic`` nothing is
    changed. rclpy has no public hook for this; it uses the node's TimeSource as rclpy itself
    does.
    """

    def __init__(self, node: Node, source: str) -> None:
        ts = getattr(node, '_time_source', None)
        self.active = source == 'stamps' and ts is not None and ts.ros_time_is_active
        self._ts = ts
        self._last = -1
        if self.active:
            sub = getattr(ts, '_clock_sub', None)
            if sub is not None:
                node.destroy_subscription(sub)
                ts._clock_sub = None

    def set(self, t_ns: int) -> None:
        """Move the node's sim clock to ``t_ns`` (ignored unless newer than the last)."""
        if self.active and t_ns > self._last:
            self._last = t_ns
            now = Time(nanoseconds=t_ns, clock_type=ClockType.ROS_TIME)
            ts = self._ts
            ts._last_time_set = now
            for clock in ts._associated_clocks:
                clock.set_ros_time_override(now)


def declare_clock_source(node: Node) -> str:
    """The ``clock_source`` parameter of the lockstep nodes (see :class:`StampClock`)."""
    return declare(node, 'clock_source', 'topic',
                   'with use_sim_time: topic = subscribe /clock (rclpy default); stamps = follow the '
                   'stamps of the lockstep messages (no /clock reader, used by the SIL runner)',
                   choices=['topic', 'stamps'])


def parse_counts(entries: Iterable[str], what: str) -> dict[str, int]:
    """Parse ``["/topic=2", ...]`` into ``{"/topic": 2}``; ParamError on a bad entry."""
    out: dict[str, int] = {}
    for entry in entries:
        if not entry:
            continue
        topic, sep, count = entry.partition('=')
        try:
            n = int(count) if sep else 1
        except ValueError:
            n = -1
        if not topic.startswith('/') or n < 0:
            raise ParamError(f'parameter {what}: entry {entry!r} is not TOPIC=COUNT with an absolute '
                             f'topic and a count >= 0')
        out[topic] = n
    return out


class LeanSpinner:
    """A lean executor for lockstep loops: one wait set over the subscriptions of one node
    (or of several nodes in one process, :meth:`add`), every ready message taken and handed
    to its callback.

    rclpy's executors cost 150-200 us per idle ``spin_once`` on these machines; this costs a
    few microseconds plus the DDS wait. Timers, services and guard conditions are not
    served (lockstep nodes need none); use a normal executor where they are. Housekeeping
    that a node does between waits (and paces itself) can be hooked in with :meth:`between_waits`.
    """

    def __init__(self, node: Node, *, with_info: bool = False, poll_first: bool = False) -> None:
        """``with_info``: callbacks get ``(message, info)``, ``info`` being rmw's message info
        (``source_timestamp``, ``publication_sequence_number``, ...), instead of the message.

        ``poll_first``: try a take on every subscription before waiting, and wait only if
        nothing was there. Where the messages are usually there already (nodes composed in
        one process: the publisher's call delivered them), this skips the rcl wait, which
        costs about 50 us with 15 subscriptions even when it returns at once; an empty take
        costs about 1 us."""
        self._nodes: list[tuple[Node, bool]] = [(node, with_info)]
        self._poll_first = poll_first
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
        self._subs = [(s, info) for node, info in self._nodes for s in node.subscriptions]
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
        if not self._subs:  # nothing to wait on (rcl refuses an empty wait set)
            time.sleep(max(timeout_sec, 0.0))
            return 0
        if self._poll_first:
            n = self._take(self._all)
            if n or timeout_sec == 0:
                return n
        ws = self._ws
        ws.clear_entities()
        for s, _info in self._subs:
            ws.add_subscription(s.handle)
        ws.wait(int(timeout_sec * 1e9) if timeout_sec >= 0 else -1)
        by_ptr = self._by_ptr
        return self._take([by_ptr[ptr] for ptr in ws.get_ready_entities('subscription')])

    @staticmethod
    def _take(entries) -> int:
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
    while True:
        missing = []
        for topic, n in required_subs.items():
            pub = publishers.get(topic)
            have = _lockstep_readers(node, topic, pub)
            if have < n:
                missing.append(f'{topic} has {have} of {n} readers')
        for topic, n in required_pubs.items():
            sub = subscriptions.get(topic)
            have = sub.get_publisher_count() if sub is not None else node.count_publishers(topic)
            if have < n:
                missing.append(f'{topic} has {have} of {n} writers')
        if not missing:
            return
        if STOP.is_set():
            raise KeyboardInterrupt
        if time.monotonic() > end:
            raise StartupError(f'{node.get_name()}: graph not ready after {timeout:g} s: ' + '; '.join(missing))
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
    return reliable if matched >= len(infos) else min(reliable, matched - (len(infos) - reliable))


@dataclass
class NodeExit:
    """Exit status a node's main() returns."""

    code: int
    message: str = ''


#: Set by SIGINT / SIGTERM in a node started by :func:`run_node`; the nodes' loops end on it.
STOP = threading.Event()

#: A node that has not exited this long after its stop signal prints every thread's stack
#: to stderr (``faulthandler``; the runner's grace before SIGKILL is 10 s).
STUCK_AFTER_STOP_S = 6.0


def stop_requested() -> bool:
    """True once SIGINT or SIGTERM arrived (the node should finish its step and drain)."""
    return STOP.is_set()


def drain_publishers(node: Node, timeout_s: float) -> None:
    """Wait (bounded) until every reader acknowledged what this node published.

    A node that exits with unacknowledged samples loses them for slow readers (the recorder),
    so every node drains before it exits.
    """
    from rclpy.duration import Duration
    end = time.monotonic() + timeout_s
    for pub in list(node.publishers):
        left = end - time.monotonic()
        if left <= 0.0:
            break
        try:
            pub.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9)))
        except Exception:  # noqa: BLE001 - context already shut down
            pass


def init_process(args: Sequence[str] | None) -> bool:
    """Start rclpy in a node process: the bench's DDS profile, rclpy's signal handlers
    replaced by :func:`install_stop_handlers`. False (after one ``ERROR:`` line) on
    malformed ``--ros-args``."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    use_bench_dds_profile()
    try:
        rclpy.init(args=list(args) if args is not None else None, signal_handler_options=SignalHandlerOptions.NO)
    except _rclpy.RCLError as err:  # malformed --ros-args (rcl has logged its own line too)
        print(f'ERROR: bad --ros-args: {str(err).splitlines()[0]}; allowed: -p NAME:=VALUE, --params-file FILE',
              file=sys.stderr, flush=True)
        return False
    install_stop_handlers()
    return True


def install_stop_handlers() -> None:
    """SIGINT / SIGTERM set :data:`STOP` (the loops end on it, the node drains and exits)."""
    def on_stop(*_args) -> None:
        if not STOP.is_set():
            # A node still alive this long after the stop signal (drain <= 2 s) is stuck: its
            # log gets every thread's stack before the runner's 10 s grace ends in SIGKILL.
            faulthandler.dump_traceback_later(STUCK_AFTER_STOP_S, exit=False)
        STOP.set()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, on_stop)


def run_profiled(fn: Callable[[], Any], name: str) -> int:
    """``int(fn())``; with ``AUV_SIL_PROFILE`` set (the benchmarks), under cProfile, whose
    statistics go to ``$AUV_SIL_PROFILE/<name>.prof``."""
    profile_dir = os.environ.get('AUV_SIL_PROFILE')
    if not profile_dir:
        return int(fn())
    import cProfile
    prof = cProfile.Profile()
    try:
        return int(prof.runcall(fn))
    finally:
        prof.dump_stats(os.path.join(profile_dir, f'{name}.prof'))


def run_node(factory: Callable[[], Any], args: Sequence[str] | None = None, *,
             drain_s: float = 5.0) -> int:
    """The ``main()`` of the bench's nodes: init, build, run, drain, clean up.

    ``factory()`` builds the node object (it must expose ``node`` and ``run() -> int``;
    ``run`` returns when :func:`stop_requested`). rclpy's own signal handlers are replaced by
    one that sets :data:`STOP`: the node finishes its current step, then every publisher
    waits (at most ``drain_s``) for its readers' acknowledgements, so a stop signal never
    loses the last messages. Bad parameters and start-up failures print one ``ERROR:`` line
    and exit 2; a stop signal ends the run with exit 0 unless the node says otherwise.
    """
    if not init_process(args):
        return 2
    import rclpy
    app = None
    try:
        app = factory()
        code = run_profiled(app.run, app.node.get_name())
        # After a stop signal a reader may be dead and never acknowledge: drain briefly.
        drain_publishers(app.node, min(drain_s, 2.0) if stop_requested() else drain_s)
        return code
    except (ParamError, StartupError) as err:
        print(f'ERROR: {err}', file=sys.stderr, flush=True)
        return 2
    except KeyboardInterrupt:
        return 0
    finally:
        if app is not None:
            try:
                app.node.destroy_node()
            except Exception:  # noqa: BLE001 - best effort on the way out
                pass
        rclpy.try_shutdown()

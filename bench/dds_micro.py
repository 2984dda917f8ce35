"""DDS reference measurements for the bench: one process per role, started by run_bench.py.

Everything here uses the graph's own QoS (``auv_io.QOS_LOCKSTEP``: reliable,
keep-all, volatile) and the graph's own spinner (``auv_io.LeanSpinner``), so the
figures are what the node graph pays per message, without its cores.

Roles (``python bench/dds_micro.py ROLE [options]``; each prints one JSON line on exit):

``echo``      replies to every ``/bench/ping`` (std_msgs/Float64) on ``/bench/pong``, and
              takes (and drops) every message of the ``/bench/r*/...`` sink topics.
``ping``      the round-trip and publish-cost measurements (needs one ``echo`` with
              ``--sinks r1,r2`` and one with ``--sinks r2``).
``sk_plant``, ``sk_waves``, ``sk_ctrl``, ``sk_rec``
              the graph's lockstep with its real message types, topics, fan-out and reply
              pattern, but no cores: what transport alone allows (the RTF ceiling).
              ``--variant``: ``graph`` (as the graph: 4 + 2 + 2 messages, recorder on all 8,
              sim-time ``/clock`` readers in the wave node, controller and recorder),
              ``norec`` (no recorder), ``noclock`` (no sim-time /clock readers in the nodes),
              ``min`` (one message each way per responder, no recorder, no /clock),
              ``now`` (the graph as it is now: raw CDR takes, no sim-time /clock readers,
              the controller also reads odometry, the recorder on all 8 topics woken once
              per 5 ms batch).

Responders stop on SIGINT/SIGTERM and then print their CPU figures.

Prototype switches, off by default and used by bench/prototypes/ to measure the proposals
in docs/explanation/performance.md: ``BENCH_RAW=1`` makes the skeleton take raw CDR and read only the
stamp with ``struct``; ``BENCH_REC_BATCH_MS=5`` makes the recorder stand-in sleep 5 ms and
then take all that is ready; ``BENCH_QOS=best_effort`` swaps in best-effort, keep-last-1000.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import signal
import statistics
import struct as _struct
import sys
import time

import rclpy
from auv_io.dds_profile import use_bench_dds_profile
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from auv_io.contract import QOS_LOCKSTEP
from auv_io.spin import LeanSpinner, ns_to_stamp, stamp_to_ns

if os.environ.get('BENCH_QOS') == 'best_effort':
    QOS_LOCKSTEP = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT,
                              durability=DurabilityPolicy.VOLATILE)

_stop = [False]


def _on_signal(*_a) -> None:
    _stop[0] = True


def cpu_s() -> float:
    """This process's user + system CPU time (s)."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def proc_cpu_s(pid: int) -> float:
    """utime + stime of another process from /proc/<pid>/stat (s)."""
    with open(f'/proc/{pid}/stat') as fh:
        fields = fh.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def pct(values: list[float], q: float) -> float:
    v = sorted(values)
    return v[min(len(v) - 1, max(0, int(round(q * (len(v) - 1)))))]


def summary_us(samples_ns: list[int]) -> dict[str, float]:
    us = [s / 1e3 for s in samples_ns]
    return {'median_us': statistics.median(us), 'p10_us': pct(us, 0.1), 'p90_us': pct(us, 0.9),
            'mean_us': statistics.fmean(us), 'n': len(us)}


def message_types() -> dict[str, type]:
    from auv_stab_msgs.msg import ControllerState, FinRateCommand, WaveElevation
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, JointState
    from std_msgs.msg import Float64
    return {'Float64': Float64, 'Clock': Clock, 'Imu': Imu, 'Odometry': Odometry, 'JointState': JointState,
            'WrenchStamped': WrenchStamped, 'FinRateCommand': FinRateCommand,
            'ControllerState': ControllerState, 'WaveElevation': WaveElevation}


def filled(name: str, cls: type):
    """A message of type ``name`` filled as the graph fills it (frame ids, 4 fins)."""
    m = cls()
    if name == 'JointState':
        m.name = ['fin1', 'fin2', 'fin3', 'fin4']
        m.position = [0.1, 0.2, 0.3, 0.4]
        m.velocity = [0.1, 0.2, 0.3, 0.4]
        m.effort = [0.0] * 4
    if name == 'FinRateCommand':
        m.rate = [0.1, 0.2, 0.3, 0.4]
    if hasattr(m, 'header'):
        m.header.frame_id = 'base_link'
    if name == 'Odometry':
        m.child_frame_id = 'base_link'
    return m


def wait_matched(node: Node, pubs, subs, spinner: LeanSpinner | None, timeout: float = 30.0) -> None:
    """Until each (publisher, n) has n readers and each (subscription, n) n writers."""
    end = time.monotonic() + timeout
    while True:
        if all(p.get_subscription_count() >= n for p, n in pubs) and \
                all(s.get_publisher_count() >= n for s, n in subs):
            return
        if time.monotonic() > end or _stop[0]:
            raise SystemExit(f'{node.get_name()}: peers not matched within {timeout:g} s')
        if spinner is not None:
            spinner.spin_once(0.01)
        else:
            time.sleep(0.01)


# ---------------------------------------------------------------------- ping / echo
def role_echo(args) -> dict:
    from std_msgs.msg import Float64
    node = Node(f'bench_echo_{os.getpid()}')
    pong = node.create_publisher(Float64, '/bench/pong', QOS_LOCKSTEP)
    out = Float64()
    counts = {'ping': 0, 'sink': 0}

    def on_ping(msg) -> None:
        out.data = msg.data
        pong.publish(out)
        counts['ping'] += 1

    def on_sink(_msg) -> None:
        counts['sink'] += 1

    if 'r1' in args.sinks:
        node.create_subscription(Float64, '/bench/ping', on_ping, QOS_LOCKSTEP)
    for group in args.sinks.split(','):
        for name, cls in message_types().items():
            node.create_subscription(cls, f'/bench/{group}/{name}', on_sink, QOS_LOCKSTEP)
    spinner = LeanSpinner(node)
    print('READY', flush=True)
    c0 = cpu_s()
    while not _stop[0]:
        spinner.spin_once(0.1)
    return {'role': 'echo', 'sinks': args.sinks, 'cpu_s': cpu_s() - c0, **counts}


def role_ping(args) -> dict:
    from std_msgs.msg import Float64
    node = Node('bench_ping')
    got: list[float] = []
    ping = node.create_publisher(Float64, '/bench/ping', QOS_LOCKSTEP)
    sub = node.create_subscription(Float64, '/bench/pong', lambda m: got.append(m.data), QOS_LOCKSTEP)
    types = message_types()
    pubs = {(g, name): node.create_publisher(cls, f'/bench/{g}/{name}', QOS_LOCKSTEP)
            for g in ('r0', 'r1', 'r2') for name, cls in types.items()}
    spinner = LeanSpinner(node)
    need = [(ping, 1)] + [(p, {'r0': 0, 'r1': 1, 'r2': 2}[g]) for (g, _), p in pubs.items()]
    wait_matched(node, need, [(sub, 1)], spinner)
    time.sleep(0.5)  # let discovery settle (reader-side matching of the replies)
    peers = [int(p) for p in args.peers.split(',') if p]
    result: dict = {'role': 'ping'}

    # --- 1. bare round trip: publish one Float64, wait for the echo's reply
    msg = Float64()
    n_warm, n = max(200, args.n // 10), args.n
    rtt: list[int] = []
    pub_ns: list[int] = []
    take_wait_ns: list[int] = []
    c_self, c_peer, t_wall = 0.0, 0.0, 0.0
    for i in range(n_warm + n):
        if i == n_warm:
            c_self, c_peer, t_wall = cpu_s(), proc_cpu_s(peers[0]), time.perf_counter()
        msg.data = float(i)
        got.clear()
        t0 = time.perf_counter_ns()
        ping.publish(msg)
        t1 = time.perf_counter_ns()
        while not got:
            spinner.spin_once(1.0)
            if _stop[0]:
                raise SystemExit('ping: stopped')
        t2 = time.perf_counter_ns()
        if i >= n_warm:
            rtt.append(t2 - t0)
            pub_ns.append(t1 - t0)
            take_wait_ns.append(t2 - t1)
    t_wall = time.perf_counter() - t_wall
    result['round_trip'] = {
        **summary_us(rtt), 'publish': summary_us(pub_ns), 'wait_and_take': summary_us(take_wait_ns),
        'cpu_us_per_trip_ping': 1e6 * (cpu_s() - c_self) / n,
        'cpu_us_per_trip_echo': 1e6 * (proc_cpu_s(peers[0]) - c_peer) / n,
        'wall_us_per_trip': 1e6 * t_wall / n,
        'rtf_ceiling_1khz_one_trip': 1e-3 / (t_wall / n),
    }

    # --- 2. publish cost per message type: readers 0 / 1 / 2 (other processes), hot vs paced
    k = args.k
    costs: dict = {}
    for name, cls in types.items():
        m = filled(name, cls)
        row: dict = {}
        # construction of a fresh message (what a node pays if it does not reuse one)
        ns = []
        for _ in range(k):
            t0 = time.perf_counter_ns()
            filled(name, cls)
            ns.append(time.perf_counter_ns() - t0)
        row['build_us'] = statistics.median(ns) / 1e3
        for g in ('r0', 'r1', 'r2'):
            pub = pubs[(g, name)]
            t0 = time.perf_counter_ns()
            pub.publish(m)  # the first publish of this writer
            row[f'{g}_first_us'] = (time.perf_counter_ns() - t0) / 1e3
            # hot: back to back
            ns = []
            for _ in range(k):
                t0 = time.perf_counter_ns()
                pub.publish(m)
                ns.append(time.perf_counter_ns() - t0)
            row[f'{g}_hot_us'] = statistics.median(ns) / 1e3
            # paced: one publish per 1 ms, the others idle in between (as in the lockstep)
            ns = []
            for _ in range(max(50, k // 10)):
                time.sleep(0.001)
                t0 = time.perf_counter_ns()
                pub.publish(m)
                ns.append(time.perf_counter_ns() - t0)
            row[f'{g}_paced_us'] = statistics.median(ns) / 1e3
            row[f'{g}_paced_p90_us'] = pct([x / 1e3 for x in ns], 0.9)
            time.sleep(0.05)
        costs[name] = row
    result['publish'] = costs
    # --- 3. an idle take (nothing ready) and an idle wait set pass (what a spin costs with no data)
    ns = []
    for _ in range(k):
        t0 = time.perf_counter_ns()
        spinner.spin_once(0.0)
        ns.append(time.perf_counter_ns() - t0)
    result['idle_spin_once_us'] = statistics.median(ns) / 1e3
    ns = []
    for _ in range(k):
        t0 = time.perf_counter_ns()
        sub.handle.take_message(sub.msg_type, sub.raw)
        ns.append(time.perf_counter_ns() - t0)
    result['empty_take_us'] = statistics.median(ns) / 1e3
    # --- 4. what a take costs beyond the transport: CDR -> Python message, vs raw bytes + struct
    import struct
    from rclpy.serialization import deserialize_message, serialize_message
    des: dict = {}
    for name, cls in types.items():
        data = serialize_message(filled(name, cls))
        ns = []
        for _ in range(k):
            t0 = time.perf_counter_ns()
            deserialize_message(data, cls)
            ns.append(time.perf_counter_ns() - t0)
        ns2 = []
        for _ in range(k):
            t0 = time.perf_counter_ns()
            struct.unpack_from('<iI', data, 4)
            ns2.append(time.perf_counter_ns() - t0)
        des[name] = {'cdr_bytes': len(data), 'deserialize_us': statistics.median(ns) / 1e3,
                     'struct_unpack_stamp_us': statistics.median(ns2) / 1e3}
    result['deserialize'] = des
    return result


# ---------------------------------------------------------------------- skeleton lockstep
TOPIC = {'clock': ('/clock', 'Clock'), 'imu': ('/auv/imu', 'Imu'), 'odom': ('/auv/odom', 'Odometry'),
         'fins_state': ('/auv/fins/state', 'JointState'), 'fins_cmd': ('/auv/fins/cmd', 'FinRateCommand'),
         'wrench': ('/waves/wrench', 'WrenchStamped'), 'elevation': ('/waves/elevation', 'WaveElevation'),
         'controller_state': ('/controller/state', 'ControllerState')}


VARIANTS = ('graph', 'norec', 'noclock', 'min', 'now')


def variant_topics(variant: str) -> dict:
    """Who publishes and who reads what, per skeleton variant (the graph: runner.node_parameters)."""
    if variant == 'min':  # one state message out, one reply from each responder
        return {'plant': ['odom'], 'waves': ['wrench'], 'ctrl': ['fins_cmd'], 'ctrl_in': ['odom'],
                'waves_in': ['odom'], 'rec': [], 'sim_time': False}
    if variant == 'now':  # runner.node_parameters today (FULL terms: the controller reads odometry)
        return {'plant': ['odom', 'imu', 'fins_state', 'clock'], 'waves': ['wrench', 'elevation'],
                'ctrl': ['fins_cmd', 'controller_state'], 'ctrl_in': ['imu', 'fins_state', 'odom', 'wrench'],
                'waves_in': ['odom'], 'rec': list(TOPIC), 'sim_time': False}
    return {'plant': ['odom', 'imu', 'fins_state', 'clock'], 'waves': ['wrench', 'elevation'],
            'ctrl': ['fins_cmd', 'controller_state'], 'ctrl_in': ['imu', 'fins_state', 'wrench'],
            'waves_in': ['odom'], 'rec': [] if variant == 'norec' else list(TOPIC),
            'sim_time': variant != 'noclock'}


def readers_of(v: dict, key: str) -> int:
    n = (key in v['waves_in']) + (key in v['ctrl_in']) + (key in v['rec'])
    if key == 'clock' and v['sim_time']:
        # the sim-time clocks of the wave node, the controller and the recorder, as in the graph
        # (the plant, the clock's source, sets its own sim clock without a subscription)
        n += 2 + bool(v['rec'])
    return n


def make_node(name: str, v: dict) -> Node:
    if v['sim_time']:
        from rclpy.parameter import Parameter
        return Node(name, parameter_overrides=[Parameter('use_sim_time', Parameter.Type.BOOL, True)])
    return Node(name)


RAW = os.environ.get('BENCH_RAW') == '1'
REC_BATCH_S = float(os.environ.get('BENCH_REC_BATCH_MS', '0')) / 1e3


RAW_PUB = False  # variant ``now``: publish serialized bytes with the stamp patched in (as the nodes do)


def _maybe_raw(msg):
    """The message, or (RAW_PUB) its CDR bytes as a bytearray to patch the stamp into."""
    if not RAW_PUB:
        return msg
    from rclpy.serialization import serialize_message
    return bytearray(serialize_message(msg))


def _publish(pub, key: str, m, t_ns: int) -> None:
    """Publish ``m`` stamped ``t_ns``: typed, or (RAW_PUB) its bytes with the stamp patched in;
    every skeleton type starts with its stamp (header.stamp, or Clock.clock), after the
    4-byte encapsulation header when serialized."""
    if RAW_PUB:
        _struct.pack_into('<iI', m, 4, *divmod(t_ns, 1_000_000_000))
        pub.publish(bytes(m))
    else:
        ns_to_stamp(t_ns, m.clock if key == 'clock' else m.header.stamp)
        pub.publish(m)


def _stamp(m) -> int:
    if RAW:
        sec, nsec = _struct.unpack_from('<iI', m, 4)
        return sec * 1_000_000_000 + nsec
    return stamp_to_ns(m.header.stamp)


def _pubs(node: Node, keys: list[str]):
    types = message_types()
    return {k: node.create_publisher(types[TOPIC[k][1]], TOPIC[k][0], QOS_LOCKSTEP) for k in keys}


def role_sk_plant(args) -> dict:
    v = variant_topics(args.variant)
    types = message_types()
    node = Node('sk_plant')  # the clock's source: no /clock subscription of its own (as the plant node)
    pubs = _pubs(node, v['plant'])
    msgs = {k: _maybe_raw(filled(TOPIC[k][1], types[TOPIC[k][1]])) for k in v['plant']}
    held: dict[str, set[int]] = {'fins_cmd': set(), 'wrench': set()}

    def box(key):
        return lambda m: held[key].add(_stamp(m))
    subs = [node.create_subscription(types[TOPIC[k][1]], TOPIC[k][0], box(k), QOS_LOCKSTEP, raw=RAW)
            for k in ('fins_cmd', 'wrench')]
    spinner = LeanSpinner(node)
    wait_matched(node, [(pubs[k], readers_of(v, k)) for k in v['plant']], [(s, 1) for s in subs], spinner)
    time.sleep(0.5)
    n = args.steps
    tc_ns = 1_000_000
    step_ns: list[int] = []
    c0, w0 = cpu_s(), time.perf_counter()
    for k in range(n):
        t_ns = k * tc_ns
        t0 = time.perf_counter_ns()
        for key in v['plant']:
            _publish(pubs[key], key, msgs[key], t_ns)
        while t_ns not in held['fins_cmd'] or t_ns not in held['wrench']:
            spinner.spin_once(1.0)
            if _stop[0]:
                raise SystemExit('sk_plant: stopped')
        held['fins_cmd'].discard(t_ns)
        held['wrench'].discard(t_ns)
        step_ns.append(time.perf_counter_ns() - t0)
    wall = time.perf_counter() - w0
    cpu = cpu_s() - c0
    for p in pubs.values():
        try:
            from rclpy.duration import Duration
            p.wait_for_all_acked(Duration(seconds=2.0))
        except Exception:  # noqa: BLE001
            pass
    return {'role': 'sk_plant', 'variant': args.variant, 'steps': n, 'wall_s': wall,
            'rtf_at_1ms': n * 1e-3 / wall, 'step': summary_us(step_ns), 'cpu_us_per_step': 1e6 * cpu / n}


def role_sk_responder(args, who: str) -> dict:
    """The wave or controller stand-in: reply (no core) once its inputs of t_k are held."""
    v = variant_topics(args.variant)
    types = message_types()
    node = make_node(f'sk_{who}', v)
    outs = v['waves' if who == 'waves' else 'ctrl']
    ins = v['waves_in' if who == 'waves' else 'ctrl_in']
    pubs = _pubs(node, outs)
    msgs = {k: _maybe_raw(filled(TOPIC[k][1], types[TOPIC[k][1]])) for k in outs}
    trigger = [k for k in ins if k != 'wrench']  # the controller's feedforward wrench is t_{k-1}
    held: dict[str, set[int]] = {k: set() for k in ins}
    count = [0]

    def reply(t_ns: int) -> None:
        if all(t_ns in held[k] for k in trigger):
            for k in trigger:
                held[k].discard(t_ns)
            for key in outs:
                _publish(pubs[key], key, msgs[key], t_ns)
            count[0] += 1

    def cb(key):
        def f(m) -> None:
            t_ns = _stamp(m)
            if key == 'wrench':
                return
            held[key].add(t_ns)
            reply(t_ns)
        return f
    for k in ins:
        node.create_subscription(types[TOPIC[k][1]], TOPIC[k][0], cb(k), QOS_LOCKSTEP, raw=RAW)
    spinner = LeanSpinner(node)
    print('READY', flush=True)
    c0 = None
    while not _stop[0]:
        spinner.spin_once(0.1)
        if c0 is None and count[0]:
            c0 = cpu_s()
    cpu = cpu_s() - (c0 or cpu_s())
    return {'role': f'sk_{who}', 'replies': count[0], 'cpu_us_per_step': 1e6 * cpu / max(count[0], 1)}


def role_sk_rec(args) -> dict:
    """The recorder stand-in: takes every message raw (bytes), stores nothing."""
    v = variant_topics(args.variant)
    types = message_types()
    node = make_node('sk_rec', v)
    count = [0]

    def cb(_data) -> None:
        count[0] += 1
    for k in v['rec']:
        node.create_subscription(types[TOPIC[k][1]], TOPIC[k][0], cb, QOS_LOCKSTEP, raw=True)
    spinner = LeanSpinner(node)
    print('READY', flush=True)
    c0 = None
    while not _stop[0]:
        if REC_BATCH_S and count[0]:
            time.sleep(REC_BATCH_S)  # let the keep-all histories fill; one wake-up per batch
            while spinner.spin_once(0.0):
                pass
        else:
            spinner.spin_once(0.1)
        if c0 is None and count[0]:
            c0 = cpu_s()
    cpu = cpu_s() - (c0 or cpu_s())
    steps = count[0] / max(len(v['rec']), 1)
    return {'role': 'sk_rec', 'messages': count[0], 'cpu_us_per_step': 1e6 * cpu / max(steps, 1)}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument('role', choices=['echo', 'ping', 'sk_plant', 'sk_waves', 'sk_ctrl', 'sk_rec'])
    ap.add_argument('--sinks', default='r1')
    ap.add_argument('--peers', default='')
    ap.add_argument('--n', type=int, default=5000, help='round trips')
    ap.add_argument('--k', type=int, default=2000, help='publishes per type and reader count')
    ap.add_argument('--steps', type=int, default=10000)
    ap.add_argument('--variant', default='graph', choices=list(VARIANTS))
    args = ap.parse_args()
    if args.variant == 'now':  # the nodes' raw takes and the recorder's 5 ms batches
        global RAW, RAW_PUB, REC_BATCH_S
        RAW, RAW_PUB, REC_BATCH_S = True, True, 0.005
    use_bench_dds_profile()  # the nodes' DDS profile (auv_io.dds_profile)
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, _on_signal)
    signal.signal(signal.SIGTERM, _on_signal)
    try:
        fn = {'echo': role_echo, 'ping': role_ping, 'sk_plant': role_sk_plant,
              'sk_waves': lambda a: role_sk_responder(a, 'waves'), 'sk_ctrl': lambda a: role_sk_responder(a, 'ctrl'),
              'sk_rec': role_sk_rec}[args.role]
        out = fn(args)
    finally:
        rclpy.try_shutdown()
    print('RESULT ' + json.dumps(out), flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())

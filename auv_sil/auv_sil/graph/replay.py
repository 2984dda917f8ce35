"""Replay of recorded bags: the recorded sea against a (changed) controller, and playback.

**Replay** (:func:`run_replay`): the node graph runs again (:func:`auv_sil.graph.runner.run_graph`)
with the wave node replaced by ``wave_replay_node`` (``GraphOptions(wave_source=
'replay:<bag>')``). That node answers each ``/auv/odom`` stamped t_k with the recorded
``/waves/wrench`` and ``/waves/elevation`` of stamp t_k, republishing the recorded CDR bytes
unchanged, so the plant and the controller's feedforward see exactly the recorded loads.
With nothing changed the run repeats the original bit for bit (tested). With a changed
controller the loads are still the recorded ones: the wave wrench includes the
relative-motion terms of the original motion (drag and inertia on the relative velocity and
acceleration, ``docs/explanation/model.md`` section 3), which the replay does not recompute; that is the
price of an identical sea (``docs/explanation/analysis.md``).

**Playback** (:func:`play`): a bag's messages onto live topics (the caller's ROS domain),
paced by their log times at a chosen rate, for inspection in other tools.

:class:`RecordedWaves` is the pure lookup the replay node uses (no rclpy).
"""
from __future__ import annotations

import typing

import dataclasses
import math
import os
import pathlib
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import yaml
from auv_bag.cdr import stamp_ns as cdr_stamp_ns  # re-exported: the bag tools' stamp key

from auv_bag import BagError, BagReader, MissingTopicError
from auv_recorder.errors import LiveError

if typing.TYPE_CHECKING:
    import auv_recorder.live
from auv_sil.errors import ReplayError
from auv_sil.analysis.provenance import bag_root, bag_scenario
from auv_sil.sim.scenario import Scenario, ScenarioError

__all__ = ['ReplayError', 'RecordedWaves', 'SEA_FIELDS', 'cdr_stamp_ns', 'recorded_stamps', 'check_coverage',
           'replay_scenario', 'ReplayResult', 'run_replay', 'TopicComparison', 'compare_topic', 'PlayResult',
           'play', 'parse_node_params', 'WRENCH', 'ELEVATION', 'ServeResult', 'serve_bag']

WRENCH = '/waves/wrench'
ELEVATION = '/waves/elevation'
#: Scenario fields that define the sea: in a replay the sea is the bag's, so they cannot change.
SEA_FIELDS = ('H13', 'T1', 'n_components', 'seed', 'encounter_deg', 'moment_arms', 'depth_reference')


class RecordedWaves:
    """The recorded wave messages of a bag, looked up by header stamp, read as needed.

    The bag is streamed in log-time order; a request for stamp t reads ahead until a
    message stamped at or after t + ``lookahead_ns`` has been seen (or the bag ends), so
    stamps may be out of log-time order by up to that much. Memory stays bounded by the
    look-ahead. Raises :class:`ReplayError` (one line) for a stamp the bag does not hold.
    """

    def __init__(self, bag: pathlib.Path | str, *, topics: Sequence[str] = (WRENCH, ELEVATION),
                 lookahead_ns: int = 50_000_000) -> None:
        self.bag = pathlib.Path(bag)
        self._reader = BagReader(self.bag)
        have = self._reader.topics()
        if WRENCH not in have:
            raise MissingTopicError(f'{self.bag}: topic {WRENCH} is missing; the replay needs it (the bag has '
                                    f'{", ".join(sorted(have)) or "no topics"})')
        self.topics = [t for t in topics if t in have]
        self.skipped = [t for t in topics if t not in have]
        self.truncated = bool(self._reader.truncated)
        self._it: Iterator[Any] | None = self._reader.messages(self.topics)
        self._pending: dict[str, dict[int, bytes]] = {t: {} for t in self.topics}
        self._horizon = -1
        self._lookahead = int(lookahead_ns)
        self.served = 0

    def _pull_until(self, t_ns: int) -> None:
        it = self._it
        pending = self._pending
        while it is not None and self._horizon < t_ns + self._lookahead:
            try:
                m = next(it)
            except StopIteration:
                self._it = it = None
                break
            stamp = cdr_stamp_ns(m.data)
            pending[m.topic][stamp] = m.data
            if stamp > self._horizon:
                self._horizon = stamp

    def get(self, t_ns: int) -> dict[str, bytes]:
        """The recorded CDR bytes of each replayed topic stamped ``t_ns`` (exactly)."""
        self._pull_until(t_ns)
        out: dict[str, bytes] = {}
        for topic in self.topics:
            box = self._pending[topic]
            data = box.pop(t_ns, None)
            if data is None:
                raise ReplayError(self._missing(topic, t_ns))
            out[topic] = data
            if len(box) > 4096:  # stamps never asked for (another rate): drop the old ones
                for key in [k for k in box if k < t_ns]:
                    del box[key]
        self.served += 1
        return out

    def _missing(self, topic: str, t_ns: int) -> str:
        try:
            stamps = recorded_stamps(self.bag, topic)
            span = (f'it holds {len(stamps)} stamped {stamps[0] * 1e-9:.3f} .. {stamps[-1] * 1e-9:.3f} s'
                    if len(stamps) else 'it holds none')
        except BagError:
            span = 'it cannot be read'
        cut = ', cut short' if self.truncated else ''
        return (f'{self.bag}: no recorded {topic} message stamped t = {t_ns * 1e-9:.6f} s ({span}{cut}); '
                f'the plant asked for it')


def recorded_stamps(bag: pathlib.Path | str, topic: str) -> list[int]:
    """Header stamps (ns) of ``topic``'s messages in the bag, sorted."""
    reader = BagReader(pathlib.Path(bag))
    return sorted(cdr_stamp_ns(m.data) for m in reader.messages([topic]))


def check_coverage(bag: pathlib.Path | str, scenario: Scenario) -> None:
    """Raise ReplayError unless the bag holds /waves/wrench (and /waves/elevation, if it has
    that topic) for every stamp t_k = k Tc, k = 0 .. N, the plant of ``scenario`` publishes."""
    reader = BagReader(pathlib.Path(bag))
    have = reader.topics()
    if WRENCH not in have:
        raise MissingTopicError(f'{bag}: topic {WRENCH} is missing; the replay needs it (the bag has '
                                f'{", ".join(sorted(have)) or "no topics"})')
    tc_ns = int(round(1e9 / scenario.control_rate_hz))
    need = [k * tc_ns for k in range(scenario.n_steps + 1)]
    replayed = [t for t in (WRENCH, ELEVATION) if t in have]
    held: dict[str, set[int]] = {t: set() for t in replayed}
    for m in reader.messages(replayed):  # one pass over the bag
        held[m.topic].add(cdr_stamp_ns(m.data))
    for topic in replayed:
        stamps = held[topic]
        missing = [t for t in need if t not in stamps]
        if missing:
            first = missing[0] * 1e-9
            held = sorted(stamps)
            span = f'{held[0] * 1e-9:.3f} .. {held[-1] * 1e-9:.3f} s' if held else 'nothing'
            cut = ' (the bag is cut short)' if reader.truncated else ''
            raise ReplayError(f'{bag}: {topic} lacks {len(missing)} of the {len(need)} stamps the replay needs '
                              f'(t = 0 .. {scenario.duration_s:g} s every {tc_ns * 1e-6:g} ms), '
                              f'first t = {first:.3f} s; '
                              f'it holds {span}{cut}; shorten the run (--set duration_s=...) or match its '
                              f'control_rate_hz')


def replay_scenario(bag: pathlib.Path | str, overrides: Mapping[str, str]) -> tuple[Scenario, Scenario, list[str]]:
    """(recorded scenario, scenario of the replay, sources) for ``bag`` with ``overrides``.

    Raises ReplayError if the bag's scenario is unknown or an override changes the sea.
    """
    reader = BagReader(pathlib.Path(bag))
    info = bag_scenario(bag, metadata=reader.metadata)
    if info.scenario is None:
        raise ReplayError(f'{bag}: the scenario of this bag is unknown (no .run/ parameters, results CSV or '
                          f'metadata custom_data); the replay cannot set up the plant')
    sea = [k for k in overrides if k in SEA_FIELDS]
    if sea:
        raise ReplayError(f'--set {sea[0]}: the sea of a replay is the recorded one; allowed: any scenario field '
                          f'except {", ".join(SEA_FIELDS)}')
    try:
        new = info.scenario.replace(**dict(overrides))
    except ScenarioError as err:
        raise ReplayError(str(err)) from err
    return info.scenario, new, info.sources


@dataclass
class TopicComparison:
    """Payload comparison of one topic in two bags (by header stamp)."""

    topic: str
    n_a: int
    n_b: int
    n_common: int
    n_equal: int
    first_difference_s: float | None

    @property
    def identical(self) -> bool:
        return self.n_a == self.n_b == self.n_common == self.n_equal


def compare_topic(bag_a: pathlib.Path | str, bag_b: pathlib.Path | str, topic: str) -> TopicComparison:
    """Compare the CDR payloads of ``topic`` in two bags, message by message (matched by stamp)."""
    def load(bag: pathlib.Path | str) -> dict[int, bytes]:
        return {cdr_stamp_ns(m.data): m.data for m in BagReader(pathlib.Path(bag)).messages([topic])}

    a, b = load(bag_a), load(bag_b)
    common = sorted(set(a) & set(b))
    diffs = [t for t in common if a[t] != b[t]]
    return TopicComparison(topic, len(a), len(b), len(common), len(common) - len(diffs),
                           diffs[0] * 1e-9 if diffs else None)


@dataclass
class ReplayResult:
    """What a replay produced."""

    source: pathlib.Path
    recorded: Scenario
    scenario: Scenario
    run: Any  # auv_sil.graph.runner.GraphRun
    wrench: TopicComparison | None = None


def run_replay(bag: pathlib.Path | str, out_bag: pathlib.Path | str, *, overrides: Mapping[str, str] | None = None,
               node_params: Mapping[str, Mapping[str, object]] | None = None, options: Any = None,
               progress: Callable[[float, float, float], None] | None = None) -> ReplayResult:
    """Run the graph of the bag's scenario (with ``overrides``) against the recorded sea.

    ``node_params``: role (``controller``, ``plant``) -> extra ROS parameters, e.g.
    ``{'controller': {'gains.k1': 2.0}}``. ``options``: :class:`auv_sil.graph.runner.GraphOptions`
    (its ``wave_source`` is set here). Writes the new bag ``out_bag`` and, in its sidecar
    ``.run/scenario.yaml``, the scenario and the source bag. Raises ReplayError, BagError,
    RunFailed (before any process starts).
    """
    from auv_sil.graph.runner import GraphOptions, run_graph

    source = bag_root(pathlib.Path(bag)).absolute()
    recorded, scenario, _ = replay_scenario(source, overrides or {})
    check_coverage(source, scenario)
    opts = dataclasses.replace(options) if options is not None else GraphOptions()
    opts.wave_source = f'replay:{source}'
    extra = {role: dict(values) for role, values in (opts.extra_params or {}).items()}
    for role, values in (node_params or {}).items():
        if role == 'waves':
            raise ReplayError('--param waves.*: the wave node of a replay takes no parameters but the bag')
        extra.setdefault(role, {}).update(values)
    opts.extra_params = extra
    out_bag = pathlib.Path(out_bag).absolute()
    run = run_graph(scenario, out_bag, opts, progress=progress)
    side = out_bag.with_name(out_bag.name + '.run')
    if side.is_dir():
        doc = {'scenario': scenario.to_mapping(), 'replay_of': str(source),
               'node_params': {r: dict(v) for r, v in extra.items()}}
        (side / 'scenario.yaml').write_text(yaml.safe_dump(doc, sort_keys=False))
    result = ReplayResult(source=source, recorded=recorded, scenario=scenario, run=run)
    try:
        result.wrench = compare_topic(source, out_bag, WRENCH)
    except BagError:
        result.wrench = None
    return result


def parse_node_params(pairs: Iterable[str]) -> dict[str, dict[str, object]]:
    """``ROLE.NAME=VALUE`` (e.g. ``controller.gains.k1=2.0``) -> {role: {name: value}}; values
    are read as YAML scalars (numbers, booleans, strings). ReplayError on a bad entry."""
    out: dict[str, dict[str, object]] = {}
    for pair in pairs:
        key, sep, value = pair.partition('=')
        role, dot, name = key.strip().partition('.')
        if not sep or not dot or not name or role not in ('controller', 'plant', 'recorder', 'waves'):
            raise ReplayError(f'--param {pair!r} is not ROLE.NAME=VALUE with ROLE one of controller, plant, recorder')
        try:
            parsed = yaml.safe_load(value)
        except yaml.YAMLError:
            parsed = value
        out.setdefault(role, {})[name.strip()] = parsed
    return out


# ---------------------------------------------------------------------- playback
@dataclass
class PlayResult:
    """What a playback published."""

    messages: int
    topics: dict[str, int]
    wall_s: float
    bag_span_s: float
    truncated: bool
    notes: list[str] = field(default_factory=list)


def _qos_from_profile(profile: Mapping[str, Any] | None, depth: int):
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    profile = profile or {}
    rel = ReliabilityPolicy.BEST_EFFORT if profile.get('reliability') == 'best_effort' else ReliabilityPolicy.RELIABLE
    dur = DurabilityPolicy.TRANSIENT_LOCAL if profile.get('durability') == 'transient_local' \
        else DurabilityPolicy.VOLATILE
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=rel, durability=dur)


def check_playback(rate: object, delay_s: float, error: type[Exception]) -> None:
    """The checks of a playback's ``--rate`` (0 < rate <= 1e6) and ``--delay`` (>= 0 s), for
    ``sil play`` onto DDS and onto the live view alike; ``error`` with one line."""
    if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not (math.isfinite(rate) and 0.0 < rate <= 1.0e6):
        raise error(f'--rate {rate!r} is out of range; allowed: 0 < rate <= 1e6')
    if not (math.isfinite(delay_s) and delay_s >= 0.0):
        raise error(f'--delay {delay_s!r} is out of range; allowed: >= 0 s')


def playback_topics(path: pathlib.Path, available: Mapping[str, object], topics: Sequence[str] | None) -> list[str]:
    """The topics a playback serves: ``topics`` (default: every topic of the bag);
    MissingTopicError naming those the bag lacks."""
    chosen = list(available) if not topics else list(topics)
    missing = [t for t in chosen if t not in available]
    if missing:
        raise MissingTopicError(f'{path}: topic(s) {", ".join(missing)} not in the bag (it has '
                                f'{", ".join(sorted(available)) or "no topics"})')
    return chosen


def play(bag: pathlib.Path | str, *, rate: float = 1.0, topics: Sequence[str] | None = None, delay_s: float = 0.0,
         wait_subscribers: int = 0, wait_timeout_s: float = 10.0, depth: int = 100,
         node_name: str = 'bag_player', progress: Callable[[int, float], None] | None = None) -> PlayResult:
    """Publish a bag's messages (raw CDR) on their topics, paced by log time / ``rate``.

    Runs in the caller's ROS domain and environment, in its own rclpy context. QoS per
    topic: the recorded offer's reliability and durability, history keep-last ``depth``.
    ``wait_subscribers``: before the first message, wait until every publisher of a topic
    with messages has that many readers (ReplayError after ``wait_timeout_s``); then
    ``delay_s`` more. A topic the bag holds without messages (an optional contract topic
    the run did not publish) is advertised and not waited for; a note names it. Returns
    after the last message has been published and acknowledged (bounded, 5 s).
    """
    check_playback(rate, delay_s, ReplayError)
    import rclpy
    from rclpy.duration import Duration
    from rclpy.node import Node

    from auv_bag.metadata import parse_offered_qos_yaml
    from auv_bag.reader import message_class

    path = pathlib.Path(bag)
    reader = BagReader(path)
    details = reader.topic_details()
    chosen = playback_topics(path, details, topics)
    classes = {t: message_class(details[t]['type'], path) for t in chosen}
    ctx = rclpy.Context()
    rclpy.init(args=[], context=ctx)
    counts = dict.fromkeys(chosen, 0)
    notes: list[str] = []
    t_start = time.monotonic()
    first_log = last_log = None
    try:
        node = Node(node_name, context=ctx)
        pubs = {}
        for t in chosen:
            try:
                offers = parse_offered_qos_yaml(details[t]['offered_qos_profiles'] or '')
            except ValueError:
                offers = []
            pubs[t] = node.create_publisher(classes[t], t, _qos_from_profile(offers[0] if offers else None, depth))
        if wait_subscribers > 0:
            end = time.monotonic() + wait_timeout_s
            while True:
                short = [t for t, p in pubs.items()
                         if details[t]['message_count'] and p.get_subscription_count() < wait_subscribers]
                if not short:
                    break
                if time.monotonic() > end:
                    raise ReplayError(f'{short[0]} has {pubs[short[0]].get_subscription_count()} of '
                                      f'{wait_subscribers} subscribers after {wait_timeout_s:g} s (--wait-subscribers)')
                time.sleep(0.01)
        if delay_s > 0:
            time.sleep(delay_s)
        wall0 = time.monotonic()
        n = 0
        for m in reader.messages(chosen):
            if first_log is None:
                first_log = m.log_time_ns
            last_log = m.log_time_ns
            target = wall0 + (m.log_time_ns - first_log) * 1e-9 / rate
            wait = target - time.monotonic()
            if wait > 0:
                time.sleep(wait)  # bounded: the message's own due time
            pubs[m.topic].publish(m.data)
            counts[m.topic] += 1
            n += 1
            if progress is not None and n % 1000 == 0:
                progress(n, (m.log_time_ns - first_log) * 1e-9)
        for p in pubs.values():
            try:
                p.wait_for_all_acked(Duration(seconds=5.0))
            except Exception:  # noqa: BLE001 - best effort on the way out
                pass
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)
    if reader.truncated:
        notes.append(f'bag truncated ({reader.lost_bytes} B lost at the cut): played what it holds')
    empty = [t for t in chosen if not details[t]['message_count']]
    if empty:
        notes.append(f'{", ".join(empty)}: no message in the bag, nothing to play there')
    span = (last_log - first_log) * 1e-9 if first_log is not None else 0.0
    return PlayResult(messages=sum(counts.values()), topics=counts, wall_s=time.monotonic() - t_start,
                      bag_span_s=span, truncated=bool(reader.truncated), notes=notes)


# ---------------------------------------------------------------------- a bag to the live view
@dataclass
class ServeResult:
    """What :func:`serve_bag` served."""

    messages: int  # messages offered to the server (before decimation)
    sent: dict[str, int]  # topic -> messages handed to the server for a subscriber
    bag_span_s: float  # last minus first log time served, s
    wall_s: float


def serve_bag(bag: str | os.PathLike[str], server: auv_recorder.live.LiveServer, *, rate: float = 1.0,
              topics: Sequence[str] | None = None, delay_s: float = 0.0, wait_subscribers: int = 0,
              wait_timeout_s: float = 10.0) -> ServeResult:
    """Serve a bag's messages through ``server``, paced by log time / ``rate``, with their
    recorded log times (the live view of a recorded run; ``sil play BAG --live``).

    ``wait_subscribers``: before the first message, wait until every served topic with
    messages has that many client subscriptions (LiveError after ``wait_timeout_s``); then
    ``delay_s`` more. A topic the bag holds without messages is advertised, not waited for.
    Bag errors are the bag library's (``auv_bag.BagError``).
    """
    check_playback(rate, delay_s, LiveError)
    path = pathlib.Path(bag)
    reader = BagReader(path)
    available = reader.topics()
    chosen = playback_topics(path, available, topics)
    server.add_topics((t, available[t].type_name) for t in chosen)
    if wait_subscribers > 0:
        end = time.monotonic() + wait_timeout_s
        while True:
            counts = server.subscription_counts()
            short = [t for t in chosen if available[t].message_count and counts.get(t, 0) < wait_subscribers]
            if not short:
                break
            if time.monotonic() > end:
                raise LiveError(f'{short[0]} has {counts.get(short[0], 0)} of {wait_subscribers} live subscriptions '
                                f'after {wait_timeout_s:g} s (--wait-subscribers)')
            time.sleep(0.01)
    if delay_s > 0:
        time.sleep(delay_s)
    wall0 = time.monotonic()
    first = last = None
    n = 0
    for m in reader.messages(chosen):
        if first is None:
            first = m.log_time_ns
        last = m.log_time_ns
        wait = wall0 + (m.log_time_ns - first) * 1e-9 / rate - time.monotonic()
        if wait > 0:
            time.sleep(wait)  # bounded: the message's own due time
        server.log(m.topic, bytes(m.data), m.log_time_ns)
        n += 1
    span = 0.0 if first is None else (last - first) * 1e-9
    return ServeResult(messages=n, sent=dict(server.sent), bag_span_s=span, wall_s=time.monotonic() - wall0)

"""Intra-process delivery between nodes composed in one process (rclcpp's counterpart:
``use_intra_process_comms`` in a component container).

In the composed layout (``auv_sil.graph.container``) the bench's nodes share one process and one
spinner. Without this module every message still makes the round trip through DDS inside
that process: a serialized publish that Fast DDS copies into each local reader's history,
then one ``take`` per reader and an empty ``take`` per idle subscription at every poll.
With :func:`wire` a publisher hands its serialized bytes straight to the subscriptions of
the same process, as rclcpp's intra-process manager does:

- A subscription is wired when a publisher of the same process has the same topic, the same
  message type, raw (serialized) callbacks and a QoS that DDS would match (a reliable
  reader needs a reliable writer; a transient-local reader a transient-local writer). Its DDS
  subscription is destroyed, so a message is never delivered twice. Subscriptions without a
  local publisher (a vehicle driver's topics, a best-effort writer) stay on DDS.
- A wired publisher's ``publish(bytes)`` queues ``(callback, bytes, info)`` for each local
  reader and publishes on DDS only while a reader in another process is matched (rclcpp:
  inter-process publication only if ``get_subscription_count() >
  get_intra_process_subscription_count()``). So a viewer, a second recorder or ``sil play``'s
  peers see the same topics, and the DDS graph still lists every publisher.
- The spinner (:class:`auv_io.spin.LeanSpinner`, ``intra=``) dispatches the queue in
  publication order before it looks at DDS; callbacks that publish extend the same queue.
- ``info`` for a reader that asks for it (the recorder's sequence ledger) has rmw's keys:
  ``publication_sequence_number`` counts from 1 per publisher, as Fast DDS does,
  ``source_timestamp`` and ``received_timestamp`` are the wall clock at the publish.
- Start-up matching (:func:`auv_io.spin.wait_for_matches`) counts the local readers and
  writers of a wired endpoint with the DDS ones (:func:`local_readers`, :func:`local_writers`).

The bytes a reader gets are the publisher's own buffer (an immutable ``bytes``): the same
CDR the DDS path delivers, except that Fast DDS pads a payload to a multiple of 4 bytes
between processes (``/controller/state``: 79 or 80 B), which a CDR decoder ignores.
``tests/integration/test_container.py`` compares the bags of both paths message by message.
"""
from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable, Iterable
from typing import Any

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
from rclpy.serialization import serialize_message

__all__ = ['IntraProcess', 'wire', 'local_readers', 'local_writers']

# id(publisher) / id(subscription topic key) -> counts, for the start-up matching
_READERS: dict[int, int] = {}
_WRITERS: dict[tuple[int, str], int] = {}


def local_readers(pub: Any) -> int:
    """Readers of ``pub`` in this process that get its messages without DDS (0 if not wired)."""
    return _READERS.get(id(pub), 0)


def local_writers(node: Node, topic: str) -> int:
    """Publishers in this process that feed ``node``'s wired subscription of ``topic`` (0 if
    the subscription is not wired)."""
    return _WRITERS.get((id(node), topic), 0)


def _compatible(pub_qos: Any, sub_qos: Any) -> bool:
    """DDS's request-offered rule for the two policies the bench sets."""
    if sub_qos.reliability == ReliabilityPolicy.RELIABLE and pub_qos.reliability != ReliabilityPolicy.RELIABLE:
        return False
    if (sub_qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
            and pub_qos.durability != DurabilityPolicy.TRANSIENT_LOCAL):
        return False
    return True


class IntraProcess:
    """The queue of one process's intra-process deliveries (see the module docstring)."""

    def __init__(self) -> None:
        self._queue: deque[tuple[Callable[..., Any], bytes, dict[str, Any] | None]] = deque()
        self.topics: dict[str, int] = {}  # wired topic -> local readers
        self.delivered = 0

    def pending(self) -> int:
        """Messages queued and not yet dispatched."""
        return len(self._queue)

    def dispatch(self) -> int:
        """Hand every queued message to its callback, in publication order, including those
        that the callbacks publish meanwhile; return how many."""
        q = self._queue
        pop = q.popleft
        n = 0
        while q:
            cb, data, info = pop()
            if info is None:
                cb(data)
            else:
                cb(data, info)
            n += 1
        self.delivered += n
        return n

    def _publisher(self, pub: Any, readers: list[tuple[Callable[..., Any], bool]]) -> Callable[[Any], None]:
        """The replacement of ``pub.publish``: queue for the local readers, DDS for remote ones."""
        dds_publish = pub.publish
        impl = pub.handle  # rclpy's own calls, without its per-call checks (one thread here)
        count, publish_raw = impl.get_subscription_count, impl.publish_raw
        append = self._queue.append
        seq = [0]
        plain = [cb for cb, with_info in readers if not with_info]
        with_info = [cb for cb, wi in readers if wi]

        def publish(msg: Any) -> None:
            if not isinstance(msg, bytes):  # a typed message: its CDR bytes, as DDS would deliver them
                if not isinstance(msg, pub.msg_type):
                    dds_publish(msg)  # rclpy's own TypeError
                    return
                msg = serialize_message(msg)
            for cb in plain:
                append((cb, msg, None))
            if with_info:
                seq[0] += 1
                now = time.time_ns()
                info = {'source_timestamp': now, 'received_timestamp': now,
                        'publication_sequence_number': seq[0], 'reception_sequence_number': seq[0]}
                for cb in with_info:
                    append((cb, msg, info))
            if count():  # readers in other processes (the local ones were destroyed)
                publish_raw(msg)

        return publish


def wire(nodes: Iterable[tuple[Node, bool]]) -> IntraProcess:
    """Wire the publishers and subscriptions of ``nodes`` (``(node, with_info)``: whether the
    node's callbacks take rmw's message info, as for ``LeanSpinner``) that can be delivered
    inside this process; return the queue to give to the spinner. Call before anything is
    published and before the spinner is built (it serves the remaining DDS subscriptions)."""
    nodes = list(nodes)
    bus = IntraProcess()
    pubs: dict[str, list[tuple[Any, str]]] = {}
    for node, _ in nodes:
        for pub in node.publishers:
            pubs.setdefault(pub.topic_name, []).append((pub, _type_name(pub.msg_type)))
    readers: dict[int, list[tuple[Callable[..., Any], bool]]] = {}
    for node, with_info in nodes:
        for sub in list(node.subscriptions):
            if not sub.raw:
                continue
            sources = [pub for pub, tname in pubs.get(sub.topic_name, ())
                       if tname == _type_name(sub.msg_type) and _compatible(pub.qos_profile, sub.qos_profile)]
            if not sources:
                continue
            for pub in sources:
                readers.setdefault(id(pub), []).append((sub.callback, with_info))
            _WRITERS[(id(node), sub.topic_name)] = len(sources)
            bus.topics[sub.topic_name] = bus.topics.get(sub.topic_name, 0) + 1
            node.destroy_subscription(sub)
    for topic_pubs in pubs.values():
        for pub, _ in topic_pubs:
            local = readers.get(id(pub))
            if local:
                _READERS[id(pub)] = len(local)
                pub.publish = bus._publisher(pub, local)
    return bus


def _type_name(msg_type: Any) -> str:
    return f'{msg_type.__module__}.{msg_type.__name__}'

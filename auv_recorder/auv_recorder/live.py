"""Live view: a Foxglove WebSocket server for the bench's topics (``foxglove-sdk``).

:class:`LiveServer` serves topics to Foxglove (or any client of the Foxglove WebSocket
protocol that offers the subprotocol ``foxglove.sdk.v1``: foxglove-sdk's server refuses a
client that offers only the older name ``foxglove.websocket.v1``, with HTTP 400;
``docs/reference/live-viewers.md`` lists the viewers) exactly as the bag stores them: one channel per topic
with message encoding ``cdr`` and the topic type's ``ros2msg`` schema (the concatenated
definition of :mod:`auv_bag.msgdefs`, the bag's Schema record), and each message as the CDR
bytes it arrived as, with the caller's log time (the bench passes sim time, as the
recorder does for the bag). The server also advertises the ``time`` capability and sends
the newest log time as the server time, so a client's clock follows the simulation.

It knows nothing of rclpy: the callers are the recorder node (``live_port``), the live node
(``auv_recorder live_node``) and ``sil play --live``.

Cost: a message that no client subscribes to is only counted (a dictionary look-up; the
subscriptions are tracked through the server's listener), so a server without a client
costs the run next to nothing. ``decimate = N`` forwards every N-th message of each topic
(the 1st, the (N+1)-th, ...; all bench topics have one message per step, so the same steps
on every topic). The server queues at most ``backlog`` messages per client and drops the
oldest when a client falls behind: a slow viewer never slows the caller down.

Binds to ``127.0.0.1`` unless another host is asked for. Errors are :class:`LiveError`
(one line, naming the value and what is allowed).
"""

from __future__ import annotations

import contextlib
import errno
import socket
import threading
import time
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING, Any, cast

from auv_core.spec import Spec, check_value
from auv_recorder.errors import LiveError

if TYPE_CHECKING:
    from foxglove.websocket import ServerListener

__all__ = ['DEFAULT_HOST', 'DEFAULT_PORT', 'LiveError', 'LiveServer', 'check_live_options', 'check_port_free']

DEFAULT_HOST = '127.0.0.1'  # loopback only unless asked otherwise
DEFAULT_PORT = 8765  # Foxglove's default WebSocket port
SCHEMA_ENCODING = 'ros2msg'
MESSAGE_ENCODING = 'cdr'
MAX_DECIMATE = 1_000_000


def check_live_options(port: object, decimate: object = 1, *, allow_any_port: bool = False) -> None:
    """Check a port (1..65535; 0, any free port, only with ``allow_any_port``) and a
    decimation factor (1..1e6); LiveError naming the value otherwise."""
    low = 0 if allow_any_port else 1
    check_value('live_port', port, Spec(low=low, high=65535), int, error=LiveError)
    check_value('live_decimate', decimate, Spec(low=1, high=MAX_DECIMATE), int, error=LiveError)


def check_port_free(host: str, port: int) -> None:
    """LiveError if ``host:port`` cannot be bound for listening now (in use, or not an
    address of this machine). For a check before anything is started; the server itself
    reports the same if the port is taken in between."""
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except socket.gaierror as err:
        raise LiveError(
            f'live host = {host!r} does not resolve ({err.strerror}); allowed: an address of '
            f'this machine, e.g. 127.0.0.1'
        ) from err
    family, kind, proto, _, addr = infos[0]
    with contextlib.closing(socket.socket(family, kind, proto)) as sock:
        # as the server's listener does: a port left in TIME_WAIT is free, a listening one is not
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind(addr)
            sock.listen(1)
        except OSError as err:
            raise LiveError(_bind_text(host, port, err)) from err


def _bind_text(host: str, port: int, err: OSError) -> str:
    if err.errno == errno.EADDRINUSE:
        return (
            f'live port {port} on {host} is in use; allowed: a free port (choose another --live-port, '
            f'or stop what listens there)'
        )
    if err.errno == errno.EADDRNOTAVAIL:
        return f'live host = {host!r} is not an address of this machine; allowed: e.g. 127.0.0.1'
    return f'cannot listen on {host}:{port} for the live view ({err.strerror or err})'


class _Subscriptions:
    """The server's listener: which topics at least one client subscribes to (called from
    the server's threads)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._counts: dict[str, int] = {}
        self.active: frozenset[str] = frozenset()  # replaced whole: read without the lock

    def on_subscribe(self, client, channel) -> None:
        with self._lock:
            self._counts[channel.topic] = self._counts.get(channel.topic, 0) + 1
            self.active = frozenset(t for t, n in self._counts.items() if n > 0)

    def on_unsubscribe(self, client, channel) -> None:
        with self._lock:
            self._counts[channel.topic] = max(0, self._counts.get(channel.topic, 0) - 1)
            self.active = frozenset(t for t, n in self._counts.items() if n > 0)

    def counts(self) -> dict[str, int]:
        with self._lock:
            return dict(self._counts)


class LiveServer:
    """A Foxglove WebSocket server on ``host:port`` that serves CDR messages with their
    ``ros2msg`` schemas.

    ``port`` 0 picks a free port (:attr:`port` says which). ``decimate``: forward every
    N-th message of each topic. ``backlog``: messages queued per client before the oldest
    is dropped. Use as a context manager, or call :meth:`close`. For one thread (the
    caller's); the server's own threads only serve clients.
    """

    def __init__(
        self,
        *,
        host: str = DEFAULT_HOST,
        port: int = DEFAULT_PORT,
        decimate: int = 1,
        name: str = 'auv_sil',
        backlog: int = 4096,
    ) -> None:
        check_live_options(port, decimate, allow_any_port=True)
        if not isinstance(host, str) or not host:
            raise LiveError(f'live host = {host!r} is empty; allowed: an address of this machine, e.g. 127.0.0.1')
        import foxglove
        from foxglove.websocket import Capability

        self.host = host
        self.decimate = decimate
        self._foxglove = foxglove
        self._context = foxglove.Context()  # own channels: never the SDK's global context
        self._subs = _Subscriptions()
        try:
            self._server = foxglove.start_server(
                name=name,
                host=host,
                port=port,
                context=self._context,
                capabilities=[Capability.Time],
                # the SDK calls on_subscribe / on_unsubscribe only
                server_listener=cast('ServerListener', self._subs),
                message_backlog_size=backlog,
            )
        except RuntimeError as err:  # FoxgloveError: Failed to bind port: ... (os error N)
            text = str(err)
            code = errno.EADDRINUSE if 'os error 98' in text else errno.EADDRNOTAVAIL if 'os error 99' in text else None
            raise LiveError(
                _bind_text(host, port, OSError(code, text))
                if code
                else f'cannot start the live view on {host}:{port}: {text}'
            ) from err
        self.port = self._server.port
        self._channels: dict[str, Any] = {}  # topic -> the SDK's channel
        self._log: dict[str, Callable[..., Any]] = {}  # topic -> its bound log function
        self._seen: dict[str, int] = {}  # topic -> messages offered (decimation counter)
        self.sent: dict[str, int] = {}  # topic -> messages handed to the server for a subscriber
        self._time_ns = -1
        self._closed = False

    @property
    def url(self) -> str:
        """``ws://host:port``, what a Foxglove user opens."""
        return f'ws://{self.host}:{self.port}'

    @property
    def subscribed_topics(self) -> frozenset[str]:
        """Topics at least one client subscribes to now."""
        return self._subs.active

    def subscription_counts(self) -> dict[str, int]:
        """topic -> client subscriptions now."""
        return self._subs.counts()

    def add_topic(self, topic: str, type_name: str, definition: str | bytes) -> None:
        """Advertise ``topic`` of type ``type_name`` (``pkg/msg/Type``) with its full
        ``ros2msg`` definition (:func:`auv_bag.msgdefs.full_definition`). Once per topic."""
        if topic in self._channels:
            raise LiveError(f'live topic {topic} is already advertised')
        data = definition.encode() if isinstance(definition, str) else bytes(definition)
        schema = self._foxglove.Schema(name=type_name, encoding=SCHEMA_ENCODING, data=data)
        channel = self._foxglove.Channel(topic, schema=schema, message_encoding=MESSAGE_ENCODING, context=self._context)
        self._channels[topic] = channel
        # the SDK channel's own log() costs ~3 us more per message in Python wrapping (type
        # checks); the bytes path is this one call (measured on the 2-core machine)
        self._log[topic] = channel.base.log
        self._seen[topic] = 0
        self.sent[topic] = 0

    def add_topics(self, topics: Iterable[tuple[str, str]]) -> None:
        """Advertise several (topic, type) pairs, each with the bag's definition text."""
        from auv_bag.msgdefs import full_definition

        for topic, type_name in topics:
            self.add_topic(topic, type_name, full_definition(type_name))

    def log(self, topic: str, data: bytes, log_time_ns: int) -> bool:
        """Offer one message (CDR bytes, encapsulation header included). It is forwarded if
        it is a decimation step and a client subscribes to ``topic``; True if forwarded.
        The server time advances to ``log_time_ns`` (never backwards)."""
        n = self._seen[topic]
        self._seen[topic] = n + 1
        if n % self.decimate:
            return False
        if log_time_ns > self._time_ns:
            self._time_ns = log_time_ns
            if self._subs.active:
                self._server.broadcast_time(log_time_ns)
        if topic not in self._subs.active:
            return False
        self._log[topic](data, log_time_ns, None)
        self.sent[topic] += 1
        return True

    def close(self, linger_s: float = 0.25) -> None:
        """Stop the server (clients are disconnected) and close the channels. Idempotent.

        With a client subscribed, wait ``linger_s`` first: the server sends from its own
        queues, and stopping it at once would drop the last messages on their way."""
        if self._closed:
            return
        self._closed = True
        if self._subs.active and linger_s > 0:
            time.sleep(linger_s)  # bounded
        for channel in self._channels.values():
            channel.close()
        self._server.stop()

    def __enter__(self) -> LiveServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

"""A minimal Foxglove WebSocket protocol client for the tests (``websockets``), in a thread.

It connects (retrying until a deadline: the server may not listen yet), records the server
info and the channel advertisements, subscribes to the topics asked for as soon as they are
advertised, and collects every message data frame (opcode 1: subscription id, log time,
payload) and server time frame (opcode 2) until the server closes the connection or
:meth:`FoxgloveClient.stop` is called. Every wait has a deadline.
"""
from __future__ import annotations

import asyncio
import json
import struct
import threading
import time
from collections.abc import Sequence

import websockets

SUBPROTOCOL = 'foxglove.sdk.v1'  # what foxglove-sdk 0.30 accepts (Foxglove's app offers it)
_MESSAGE = struct.Struct('<BIQ')  # opcode 1, subscription id, log time (ns)
_TIME = struct.Struct('<BQ')  # opcode 2, server time (ns)


class FoxgloveClient:
    """Collects what a server sends; ``subscribe``: topics to subscribe to once advertised."""

    def __init__(self, url: str, subscribe: Sequence[str] = (), *, connect_timeout_s: float = 30.0) -> None:
        self.url = url
        self.want = list(subscribe)
        self.connect_timeout_s = connect_timeout_s
        self.server_info: dict | None = None
        self.channels: dict[str, dict] = {}  # topic -> advertised channel
        self.messages: dict[str, list[tuple[int, bytes]]] = {}  # topic -> [(log time ns, payload)]
        self.times: list[int] = []
        self.subscribed = threading.Event()
        self.error: BaseException | None = None
        self._sub_topic: dict[int, str] = {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._main, daemon=True)

    def start(self) -> FoxgloveClient:
        self._thread.start()
        return self

    def stop(self, timeout_s: float = 10.0) -> None:
        self._stop.set()
        self._thread.join(timeout_s)
        assert not self._thread.is_alive(), 'the test client did not stop'

    def join(self, timeout_s: float) -> None:
        """Wait until the server closed the connection (or ``timeout_s``)."""
        self._thread.join(timeout_s)

    def _main(self) -> None:
        try:
            asyncio.run(self._run())
        except BaseException as err:  # noqa: BLE001 - reported to the test through .error
            self.error = err

    async def _connect(self):
        end = time.monotonic() + self.connect_timeout_s
        while True:
            try:
                return await websockets.connect(self.url, subprotocols=[SUBPROTOCOL], open_timeout=5,
                                                max_size=None)
            except (TimeoutError, OSError, websockets.InvalidHandshake):
                if time.monotonic() > end or self._stop.is_set():
                    raise
                await asyncio.sleep(0.05)

    async def _run(self) -> None:
        ws = await self._connect()
        next_id = 1
        async with ws:
            while not self._stop.is_set():
                try:
                    frame = await asyncio.wait_for(ws.recv(), 0.2)
                except TimeoutError:
                    continue
                except websockets.ConnectionClosed:
                    return
                if isinstance(frame, str):
                    msg = json.loads(frame)
                    if msg.get('op') == 'serverInfo':
                        self.server_info = msg
                    elif msg.get('op') == 'advertise':
                        subs = []
                        for ch in msg['channels']:
                            self.channels[ch['topic']] = ch
                            if ch['topic'] in self.want:
                                self._sub_topic[next_id] = ch['topic']
                                subs.append({'id': next_id, 'channelId': ch['id']})
                                next_id += 1
                        if subs:
                            await ws.send(json.dumps({'op': 'subscribe', 'subscriptions': subs}))
                        if set(self.want) <= set(self._sub_topic.values()):
                            self.subscribed.set()
                elif frame[0] == 1:
                    _, sub, log_time = _MESSAGE.unpack_from(frame)
                    self.messages.setdefault(self._sub_topic[sub], []).append((log_time, bytes(frame[_MESSAGE.size:])))
                elif frame[0] == 2:
                    self.times.append(_TIME.unpack_from(frame)[1])

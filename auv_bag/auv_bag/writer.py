"""Write rosbag2 (Jazzy) compatible MCAP bags, robust to a recorder that is killed.

A bag is a directory ``<dir>/`` holding ``<dirname>_0.mcap`` and ``metadata.yaml``, as
``ros2 bag record -s mcap`` writes it on Jazzy (rosbag2 0.26):

* MCAP profile ``ros2``; one Schema per type, encoding ``ros2msg``, data = the full
  concatenated definition (:mod:`auv_bag.msgdefs`); one Channel per topic, message
  encoding ``cdr``, channel metadata ``offered_qos_profiles`` (the YAML string of
  ``rosbag2_storage::serialize_rclcpp_qos_vector``) and ``topic_type_hash`` (RIHS01);
* messages in chunks compressed with zstd, each followed by its MessageIndex records;
  a ``rosbag2`` Metadata record (``serialized_metadata``) at close, then DataEnd, the
  summary (schemas, channels, statistics, chunk and metadata indexes, summary offsets)
  and the footer;
* ``metadata.yaml``: ``rosbag2_bagfile_information`` version 9 (the model, the QoS
  profiles and the YAML text are :mod:`auv_bag.metadata`'s; the MCAP record layouts
  :mod:`auv_bag.records`'s).

Robustness: Schema and Channel records are written to the file (outside chunks) as soon
as a topic is added. Each chunk is written with its message indexes in one write and
flushed to the OS as soon as it closes, which happens when it holds ``chunk_size``
bytes or its first message is ``chunk_max_age_s`` of wall time old. ``metadata.yaml``
is rewritten atomically (temp file + ``os.replace``) at open, when a topic is added,
after a chunk closes if ``metadata_interval_s`` of wall time has passed, and at close.
Its counts only ever include chunks already handed to the OS, so a killed recorder
leaves a ``metadata.yaml`` that never claims more than the ``.mcap`` holds, and loses at
most the chunk in progress. :func:`auv_bag.recovery.recover` rebuilds it exactly.

Not thread-safe: call one writer from one thread. Never imports rclpy.
"""

from __future__ import annotations

import os
import signal
import struct
import time
import zlib
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from enum import Enum
from pathlib import Path
from typing import IO, Any, NoReturn, cast

from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    ChunkIndex,
    Header,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
)

from .errors import BagError, BagExistsError, BagWriteError
from .metadata import (
    SERIALIZATION_FORMAT,
    QosProfile,
    TopicSummary,
    bagfile_information,
    default_ros_distro,
    offered_qos_yaml,
    parse_offered_qos_yaml,
    render_metadata_yaml,
    write_metadata_yaml,
)
from .msgdefs import MessageDefinition, message_definition
from .records import (
    LIBRARY,
    MCAP_MAGIC,
    MCAP_PROFILE,
    MESSAGE_RECORD_HEAD,
    message_index_record,
    record_bytes,
    write_summary,
)

__all__ = ['BagWriter', 'Compression']

_DEFAULT_CHUNK_SIZE = 512 * 1024  # uncompressed bytes per chunk (B)
_DEFAULT_CHUNK_MAX_AGE_S = 1.0  # wall time a chunk may stay open (s)
_DEFAULT_METADATA_INTERVAL_S = 1.0  # wall time between metadata.yaml rewrites (s)

_MESSAGE_FIXED = 2 + 4 + 8 + 8  # Message body bytes before the data
_U64_MAX = 2**64 - 1


class Compression(Enum):
    """MCAP chunk compression. Foxglove, rosbag2 and mcap readers read all three."""

    NONE = ''
    ZSTD = 'zstd'
    LZ4 = 'lz4'


_DEFERRED_SIGNALS = frozenset({signal.SIGINT, signal.SIGTERM})


@contextmanager
def _signals_deferred() -> Iterator[None]:
    """Hold SIGINT/SIGTERM while a chunk or the summary is written, so that a Ctrl-C can
    neither leave a chunk half-committed nor make ``close()`` write it twice. Python runs
    the handler (KeyboardInterrupt) right after the block."""
    if not hasattr(signal, 'pthread_sigmask'):  # pragma: no cover - Windows
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, _DEFERRED_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


# --------------------------------------------------------------------------------------
# The writer
# --------------------------------------------------------------------------------------


class _Channel:
    """Per-topic state of a :class:`BagWriter` (hot path: plain slots)."""

    __slots__ = (
        'id',
        'topic',
        'type_name',
        'qos_yaml',
        'qos_profiles',
        'type_hash',
        'sequence',
        'index',
        'committed',
    )

    def __init__(
        self,
        channel_id: int,
        topic: str,
        type_name: str,
        qos_yaml: str,
        qos_profiles: list[dict[str, Any]],
        type_hash: str,
    ) -> None:
        self.id = channel_id
        self.topic = topic
        self.type_name = type_name
        self.qos_yaml = qos_yaml
        self.qos_profiles = qos_profiles
        self.type_hash = type_hash
        self.sequence = 0
        self.index: list[int] = []  # [log_time, offset, log_time, offset, ...] in the open chunk
        self.committed = 0  # messages in chunks already handed to the OS


def _make_compressor(compression: Compression, level: int | None) -> Callable[[bytes | bytearray], bytes]:
    if compression is Compression.ZSTD:
        import zstandard

        compressor = zstandard.ZstdCompressor(level=1 if level is None else level)
        return cast(Callable[[bytes | bytearray], bytes], compressor.compress)
    if compression is Compression.LZ4:
        import lz4.frame

        lz4_level = 0 if level is None else level

        def compress_lz4(data: bytes | bytearray) -> bytes:
            return bytes(lz4.frame.compress(bytes(data), compression_level=lz4_level))

        return compress_lz4

    def identity(data: bytes | bytearray) -> bytes:
        return bytes(data)

    return identity


class BagWriter:
    """Write a rosbag2-compatible MCAP bag directory.

    Usage::

        with BagWriter("bags/run1") as writer:
            writer.add_topic("/clock", "rosgraph_msgs/msg/Clock")
            writer.write("/clock", serialize_message(msg), log_time_ns=t_ns)

    Args:
        bag_dir: the bag directory to create; it must not exist or be empty. The MCAP
            file is ``<bag_dir>/<bag_dir name>_0.mcap``.
        compression: chunk compression (default zstd, level 1).
        compression_level: codec level (zstd: 1..22, lz4: 0..16); None for the default.
        chunk_size: close a chunk once it holds this many uncompressed bytes (B).
        chunk_max_age_s: close a chunk at the next write once its first message is this
            old in wall time (s). Bounds the data a kill can lose at a low message rate.
        metadata_interval_s: rewrite metadata.yaml after a chunk closes once this much wall
            time has passed since the last rewrite (s); 0 rewrites after every chunk.
        fsync: fsync the MCAP after each chunk and metadata.yaml before each replace
            (survives power loss, not only a killed process; costs a few ms per chunk).
        ros_distro: ``ros_distro`` field; default ``$ROS_DISTRO`` or ``jazzy``.
        custom_data: ``custom_data`` mapping of metadata.yaml (str -> str).

    Raises:
        BagExistsError: ``bag_dir`` exists and is not an empty directory.
        BagWriteError: the directory or file cannot be created.
    """

    def __init__(
        self,
        bag_dir: str | os.PathLike[str],
        *,
        compression: Compression = Compression.ZSTD,
        compression_level: int | None = None,
        chunk_size: int = _DEFAULT_CHUNK_SIZE,
        chunk_max_age_s: float = _DEFAULT_CHUNK_MAX_AGE_S,
        metadata_interval_s: float = _DEFAULT_METADATA_INTERVAL_S,
        fsync: bool = False,
        ros_distro: str | None = None,
        custom_data: Mapping[str, str] | None = None,
    ) -> None:
        if not isinstance(compression, Compression):
            raise BagWriteError(f'{bag_dir}: compression must be a Compression, got {compression!r}')
        if chunk_size < 1:
            raise BagWriteError(f'{bag_dir}: chunk_size={chunk_size} must be >= 1 byte')
        if chunk_max_age_s <= 0 or metadata_interval_s < 0:
            raise BagWriteError(
                f'{bag_dir}: chunk_max_age_s={chunk_max_age_s} must be > 0 and '
                f'metadata_interval_s={metadata_interval_s} >= 0'
            )
        self._dir = Path(bag_dir)
        if self._dir.exists() and (not self._dir.is_dir() or any(self._dir.iterdir())):
            raise BagExistsError(f'{self._dir}: output bag directory already exists and is not empty')
        self._relative_path = f'{self._dir.name}_0.mcap'
        self._mcap_path = self._dir / self._relative_path
        self._compression = compression
        self._compress = _make_compressor(compression, compression_level)
        self._chunk_size = int(chunk_size)
        self._chunk_max_age_s = float(chunk_max_age_s)
        self._metadata_interval_s = float(metadata_interval_s)
        self._fsync = bool(fsync)
        self._ros_distro = ros_distro or default_ros_distro()
        self._custom_data = dict(custom_data) if custom_data else None

        self._by_topic: dict[str, _Channel] = {}
        self._channels: list[_Channel] = []
        self._schemas: dict[str, Schema] = {}
        self._channel_records: list[Channel] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._buf = bytearray()
        self._chunk_start = _U64_MAX
        self._chunk_end = 0
        self._chunk_opened = 0.0
        self._committed_start = _U64_MAX
        self._committed_end = 0
        self._closed = False
        self._last_metadata = 0.0
        try:
            self._dir.mkdir(parents=True, exist_ok=True)
            self._file: IO[bytes] = open(self._mcap_path, 'wb')
        except OSError as err:
            raise BagWriteError(f'{self._mcap_path}: cannot create bag file: {err.strerror}') from err
        header = MCAP_MAGIC + record_bytes(Header(MCAP_PROFILE, LIBRARY))
        self._position = 0
        self._write_raw(header)
        self._write_metadata()

    # -- properties ---------------------------------------------------------------------

    @property
    def path(self) -> Path:
        """The bag directory."""
        return self._dir

    @property
    def mcap_path(self) -> Path:
        """The MCAP file inside the bag directory."""
        return self._mcap_path

    @property
    def closed(self) -> bool:
        """True once :meth:`close` has run."""
        return self._closed

    @property
    def message_count(self) -> int:
        """Messages written so far (including the chunk still in memory)."""
        return sum(c.committed + len(c.index) // 2 for c in self._channels)

    def topic_counts(self) -> dict[str, int]:
        """Topic -> messages written so far (including the chunk still in memory)."""
        return {c.topic: c.committed + len(c.index) // 2 for c in self._channels}

    # -- topics ---------------------------------------------------------------------------

    def add_topic(
        self,
        name: str,
        type_name: str,
        qos_profile_yaml: str | QosProfile | Sequence[QosProfile] | None = None,
        *,
        type_description_hash: str | None = None,
    ) -> int:
        """Register a topic: writes its Schema (once per type) and Channel records now.

        Args:
            name: topic name, e.g. ``/auv/imu``.
            type_name: ``pkg/msg/Type``; its ``.msg`` files must be on a prefix
                (see :mod:`auv_bag.msgdefs`).
            qos_profile_yaml: the publishers' offered QoS: a YAML string as rosbag2 writes
                it (see :func:`offered_qos_yaml`), a :class:`QosProfile`, a sequence of
                them, or None for one default :class:`QosProfile`.
            type_description_hash: RIHS01 hash; None reads it from the type's ``.json``.

        Returns:
            The MCAP channel id. Adding the same topic with the same type again returns the
            existing id.

        Raises:
            BagWriteError: closed writer, empty name, the topic exists with another type,
                a bad QoS string, or a type whose definition cannot be found.
        """
        if self._closed:
            raise BagWriteError(f'{self._mcap_path}: add_topic({name!r}) on a closed writer')
        if not isinstance(name, str) or not name:
            raise BagWriteError(f'{self._mcap_path}: topic name must be a non-empty string, got {name!r}')
        existing = self._by_topic.get(name)
        if existing is not None:
            if existing.type_name != type_name:
                raise BagWriteError(
                    f'{self._mcap_path}: topic {name} already added with type {existing.type_name}, not {type_name}'
                )
            return existing.id
        try:
            definition: MessageDefinition = message_definition(type_name)
        except BagError as err:
            raise BagWriteError(f'{self._mcap_path}: topic {name}: {err}') from err
        qos_yaml, qos_profiles = self._qos(name, qos_profile_yaml)
        type_hash = definition.type_description_hash if type_description_hash is None else type_description_hash

        records = bytearray()
        schema = self._schemas.get(type_name)
        if schema is None:
            schema = Schema(
                id=len(self._schemas) + 1,
                name=definition.schema_name,
                encoding=definition.encoding,
                data=definition.text.encode('utf-8'),
            )
            self._schemas[type_name] = schema
            records += record_bytes(schema)
        channel_id = len(self._channels) + 1
        if channel_id > 0xFFFF:
            raise BagWriteError(f'{self._mcap_path}: more than 65535 topics')
        channel_record = Channel(
            id=channel_id,
            topic=name,
            message_encoding=SERIALIZATION_FORMAT,
            schema_id=schema.id,
            metadata={'offered_qos_profiles': qos_yaml, 'topic_type_hash': type_hash},
        )
        records += record_bytes(channel_record)
        # Outside any chunk, before any message of the channel: a stream reader of a
        # cut-short file knows every topic.
        self._write_raw(bytes(records))
        channel = _Channel(channel_id, name, type_name, qos_yaml, qos_profiles, type_hash)
        self._channels.append(channel)
        self._channel_records.append(channel_record)
        self._by_topic[name] = channel
        self._write_metadata()
        return channel_id

    def _qos(self, topic: str, qos: str | QosProfile | Sequence[QosProfile] | None) -> tuple[str, list[dict[str, Any]]]:
        if qos is None:
            profiles: list[dict[str, Any]] = [QosProfile().as_dict()]
            return offered_qos_yaml(profiles), profiles
        if isinstance(qos, QosProfile):
            profiles = [qos.as_dict()]
            return offered_qos_yaml(profiles), profiles
        if isinstance(qos, str):
            try:
                profiles = parse_offered_qos_yaml(qos)
            except ValueError as err:
                raise BagWriteError(f'{self._mcap_path}: topic {topic}: {err}') from err
            return qos.rstrip('\n') if qos.strip() else '[]', profiles
        if all(isinstance(p, QosProfile) for p in qos):
            profiles = [p.as_dict() for p in qos]
            return offered_qos_yaml(profiles), profiles
        raise BagWriteError(
            f'{self._mcap_path}: topic {topic}: qos_profile_yaml must be a YAML string, '
            f'a QosProfile or a list of them, got {type(qos).__name__}'
        )

    # -- messages -------------------------------------------------------------------------

    def write(
        self,
        topic: str,
        data: bytes | bytearray | memoryview,
        log_time_ns: int,
        publish_time_ns: int | None = None,
    ) -> None:
        """Append one serialised (CDR) message.

        Args:
            topic: a topic added with :meth:`add_topic`.
            data: the CDR bytes, e.g. from ``rclpy.serialization.serialize_message``.
            log_time_ns: receive/record time (ns), e.g. sim time; 0 <= t < 2**64.
            publish_time_ns: publish time (ns); None uses ``log_time_ns``.

        The message gets the next per-topic sequence number (1, 2, ...; 32-bit wrap).

        Raises:
            BagWriteError: unknown topic, closed writer, bad timestamp or data, I/O error.
        """
        channel = self._by_topic.get(topic)
        if channel is None:
            self._refuse_topic(topic)
        if publish_time_ns is None:
            publish_time_ns = log_time_ns
        buf = self._buf
        offset = len(buf)
        sequence = (channel.sequence + 1) & 0xFFFFFFFF
        try:
            # One append, so a signal (KeyboardInterrupt) can never leave half a record.
            buf += (
                MESSAGE_RECORD_HEAD.pack(
                    5, _MESSAGE_FIXED + len(data), channel.id, sequence, log_time_ns, publish_time_ns
                )
                + data
            )
        except (struct.error, TypeError) as err:
            raise BagWriteError(
                f'{self._mcap_path}: topic {topic}: bad message (data must be bytes, times '
                f'integers in [0, 2**64) ns; got log_time_ns={log_time_ns!r}, '
                f'publish_time_ns={publish_time_ns!r}, data {type(data).__name__})'
            ) from err
        channel.sequence = sequence
        index = channel.index
        index.append(log_time_ns)
        index.append(offset)
        if log_time_ns < self._chunk_start:
            self._chunk_start = log_time_ns
        if log_time_ns > self._chunk_end:
            self._chunk_end = log_time_ns
        now = time.monotonic()
        if offset == 0:
            self._chunk_opened = now
        if len(buf) >= self._chunk_size or now - self._chunk_opened >= self._chunk_max_age_s:
            self._finish_chunk()

    def _refuse_topic(self, topic: str) -> NoReturn:
        if self._closed:
            raise BagWriteError(f'{self._mcap_path}: write({topic!r}) on a closed writer')
        raise BagWriteError(f'{self._mcap_path}: write to topic {topic!r} that was never added')

    def flush(self) -> None:
        """Close the open chunk (if any), hand it to the OS and rewrite metadata.yaml.

        A recorder that may pause (sim paused, no messages) should call this from a wall
        timer so a kill during the pause loses nothing.
        """
        if self._closed:
            return
        if self._buf:
            self._finish_chunk(force_metadata=True)
        else:
            self._write_metadata()

    def _write_raw(self, data: bytes) -> None:
        try:
            self._file.write(data)
            self._file.flush()
        except OSError as err:
            raise BagWriteError(f'{self._mcap_path}: write failed: {err.strerror}') from err
        self._position += len(data)

    def _finish_chunk(self, *, force_metadata: bool = False) -> None:
        if not self._buf:
            return
        with _signals_deferred():
            self._commit_chunk()
        if force_metadata or time.monotonic() - self._last_metadata >= self._metadata_interval_s:
            self._write_metadata()

    def _commit_chunk(self) -> None:
        """Compress and write the open chunk and its message indexes, then count it."""
        buf = self._buf
        uncompressed_size = len(buf)
        crc = zlib.crc32(buf)
        compressed = self._compress(buf)
        compression = self._compression.value.encode()
        body_length = 8 + 8 + 8 + 4 + 4 + len(compression) + 8 + len(compressed)
        chunk_start_offset = self._position
        parts: list[bytes] = [
            struct.pack(
                '<BQQQQII',
                Opcode.CHUNK,
                body_length,
                self._chunk_start,
                self._chunk_end,
                uncompressed_size,
                crc,
                len(compression),
            ),
            compression,
            struct.pack('<Q', len(compressed)),
            compressed,
        ]
        chunk_length = 9 + body_length
        index_offsets: dict[int, int] = {}
        index_position = chunk_start_offset + chunk_length
        counts: list[tuple[_Channel, int]] = []
        for channel in self._channels:
            index = channel.index
            if not index:
                continue
            n = len(index) // 2
            record = message_index_record(channel.id, index)
            index_offsets[channel.id] = index_position
            index_position += len(record)
            parts.append(record)
            counts.append((channel, n))
        blob = b''.join(parts)
        try:
            self._file.write(blob)
            self._file.flush()
            if self._fsync:
                os.fsync(self._file.fileno())
        except OSError as err:
            raise BagWriteError(f'{self._mcap_path}: write failed: {err.strerror}') from err
        self._position += len(blob)
        self._chunk_indexes.append(
            ChunkIndex(
                message_start_time=self._chunk_start,
                message_end_time=self._chunk_end,
                chunk_start_offset=chunk_start_offset,
                chunk_length=chunk_length,
                message_index_offsets=index_offsets,
                message_index_length=index_position - chunk_start_offset - chunk_length,
                compression=self._compression.value,
                compressed_size=len(compressed),
                uncompressed_size=uncompressed_size,
            )
        )
        # The chunk is with the OS: only now may metadata.yaml count it.
        for channel, n in counts:
            channel.committed += n
            channel.index = []
        self._committed_start = min(self._committed_start, self._chunk_start)
        self._committed_end = max(self._committed_end, self._chunk_end)
        buf.clear()
        self._chunk_start = _U64_MAX
        self._chunk_end = 0

    # -- metadata -------------------------------------------------------------------------

    def _information(self) -> dict[str, Any]:
        topics = [
            TopicSummary(
                name=c.topic,
                type_name=c.type_name,
                offered_qos_profiles=c.qos_profiles,
                type_description_hash=c.type_hash,
                message_count=c.committed,
            )
            for c in self._channels
        ]
        if self._committed_start == _U64_MAX:
            start, duration = 0, 0
        else:
            start, duration = self._committed_start, self._committed_end - self._committed_start
        return bagfile_information(
            relative_path=self._relative_path,
            topics=topics,
            starting_time_ns=start,
            duration_ns=duration,
            ros_distro=self._ros_distro,
            custom_data=self._custom_data,
        )

    def _write_metadata(self) -> None:
        try:
            write_metadata_yaml(self._dir, render_metadata_yaml(self._information()), fsync=self._fsync)
        except OSError as err:
            raise BagWriteError(f'{self._dir / "metadata.yaml"}: write failed: {err.strerror}') from err
        self._last_metadata = time.monotonic()

    # -- closing --------------------------------------------------------------------------

    def close(self) -> None:
        """Finish the bag: last chunk, rosbag2 metadata record, summary, footer, metadata.yaml.

        Idempotent. After it, :meth:`write` and :meth:`add_topic` raise BagWriteError.
        """
        if self._closed:
            return
        with _signals_deferred():
            self._close_file()
        self._write_metadata()

    def _close_file(self) -> None:
        try:
            if self._buf:
                self._commit_chunk()
            information = self._information()
            metadata = Metadata(
                name='rosbag2',
                metadata={'serialized_metadata': render_metadata_yaml(information, wrapped=False)},
            )
            metadata_bytes = record_bytes(metadata)
            metadata_index = MetadataIndex(offset=self._position, length=len(metadata_bytes), name='rosbag2')
            self._write_raw(metadata_bytes)
            total = sum(c.committed for c in self._channels)
            statistics = Statistics(
                message_count=total,
                schema_count=len(self._schemas),
                channel_count=len(self._channels),
                attachment_count=0,
                metadata_count=1,
                chunk_count=len(self._chunk_indexes),
                message_start_time=0 if total == 0 else self._committed_start,
                message_end_time=0 if total == 0 else self._committed_end,
                channel_message_counts={c.id: c.committed for c in self._channels if c.committed},
            )
            self._position = write_summary(
                self._file,
                position=self._position,
                schemas=list(self._schemas.values()),
                channels=self._channel_records,
                statistics=statistics,
                chunk_indexes=self._chunk_indexes,
                metadata_indexes=[metadata_index],
            )
            self._file.flush()
            if self._fsync:
                os.fsync(self._file.fileno())
            self._file.close()
        except OSError as err:
            raise BagWriteError(f'{self._mcap_path}: closing failed: {err.strerror}') from err
        finally:
            self._closed = True
            self._by_topic = {}
            if not self._file.closed:
                self._file.close()

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

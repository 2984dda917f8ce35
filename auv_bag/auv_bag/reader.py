"""Read rosbag2 MCAP bags, complete or cut short.

The reader never needs the summary or footer. It walks the file's top-level records
linearly, as mcap's non-seeking StreamReader does (each record is ``opcode u8,
length u64, body``), and stops at the first record that the file does not hold
completely: that is where a killed recorder's file ends. Header, Schema, Channel,
Statistics, Metadata and Chunk records are parsed with mcap's own record classes
(``mcap.records``), chunks are decompressed and CRC-checked with
``mcap.stream_reader.get_chunk_data_stream``; only the Message records inside a chunk are
unpacked here, with ``struct``, for speed. So a truncated file yields exactly the
messages of its complete chunks, a prefix of what was written, and
:attr:`BagReader.truncated` says so.

Messages come out in log-time order (ties in file order): chunks are visited in file
order and a message is released once no chunk still to come can start before it.

rclpy is imported only by ``messages(decode=True)``. Recovery of a cut-short bag, which
builds on this scan, is :mod:`auv_bag.recovery`.
"""

from __future__ import annotations

import heapq
import importlib
import io
import operator
import os
import struct
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Header,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
)

from .errors import (
    BagCorruptError,
    BagTruncatedError,
    MissingTopicError,
    NotABagError,
    TypeResolutionError,
)
from .records import CHUNK_HEAD, MCAP_MAGIC, MESSAGE_HEAD, RECORD_HEAD, chunk_data

__all__ = [
    'BagMessage',
    'BagReader',
    'Block',
    'FileScan',
    'McapFileReport',
    'TopicInfo',
    'message_class',
    'read_bag',
]

_INF = float('inf')
_CHANNEL_ID = struct.Struct('<H')  # a Message record's first field
# (log time, file order, channel id, sequence, publish time, data)
_Row = tuple[int, int, int, int, int, bytes]
_PARSED_OPCODES = frozenset(
    {Opcode.HEADER, Opcode.SCHEMA, Opcode.CHANNEL, Opcode.STATISTICS, Opcode.METADATA, Opcode.FOOTER}
)


class BagMessage(NamedTuple):
    """One message of a bag.

    Attributes:
        topic: topic name.
        type_name: ``pkg/msg/Type`` (the channel's schema name).
        log_time_ns: MCAP log time (ns); rosbag2's receive time.
        data: the raw CDR bytes, or the ROS message object with ``decode=True``.
        publish_time_ns: MCAP publish time (ns).
        sequence: MCAP per-channel sequence number.
    """

    topic: str
    type_name: str
    log_time_ns: int
    data: Any
    publish_time_ns: int
    sequence: int


class TopicInfo(NamedTuple):
    """``topics()`` value: the topic's type and its number of readable messages."""

    type_name: str
    message_count: int


@dataclass
class McapFileReport:
    """What a linear scan found in one MCAP file.

    Attributes:
        path: the file.
        file_size: its size (B).
        valid_bytes: bytes up to the end of the last complete record (B).
        truncated: the file has no footer (a recorder stopped before close) or ends in an
            incomplete record.
        complete: the footer and closing magic are present (the writer closed it).
        profile, library: from the MCAP Header record.
        chunk_count: complete chunks.
    """

    path: Path
    file_size: int
    valid_bytes: int
    truncated: bool
    complete: bool
    profile: str
    library: str
    chunk_count: int

    @property
    def lost_bytes(self) -> int:
        """Bytes after the last complete record: what the cut destroyed (B)."""
        return self.file_size - self.valid_bytes


@dataclass
class Block:
    """A run of messages: one chunk, or consecutive top-level messages (unchunked files)."""

    offset: int
    end: int
    start_time: int
    end_time: int
    is_chunk: bool
    compression: str = ''
    compressed_size: int = 0
    uncompressed_size: int = 0
    message_index_offsets: dict[int, int] = field(default_factory=dict)
    message_index_length: int = 0
    index_end: int = 0  # end of the last MessageIndex record that follows the chunk
    messages: list[tuple[int, int]] = field(default_factory=list)  # (offset, length)


@dataclass
class FileScan:
    """What :func:`scan_file` found in one MCAP file: its records up to the last complete one
    (schemas and channels by id, message blocks in file order, the summary's Statistics and
    metadata indexes if present, the DataEnd offset of a closed file)."""

    report: McapFileReport
    schemas: dict[int, Schema]
    channels: dict[int, Channel]
    blocks: list[Block]
    statistics: Statistics | None
    metadata_indexes: list[MetadataIndex]
    data_end_offset: int | None


def scan_file(path: Path) -> FileScan:
    """Walk the top-level records of ``path`` up to the last complete one."""
    try:
        size = path.stat().st_size
        handle = open(path, 'rb')
    except OSError as err:
        raise NotABagError(f'{path}: cannot open: {err.strerror}') from err
    with handle:
        magic = handle.read(len(MCAP_MAGIC))
        if magic != MCAP_MAGIC:
            if len(magic) < len(MCAP_MAGIC) and MCAP_MAGIC.startswith(magic):
                raise BagTruncatedError(
                    f'{path}: MCAP file cut after {len(magic)} bytes, before its first record; nothing to read'
                )
            raise NotABagError(f'{path}: not an MCAP file (no MCAP magic at the start)')
        position = len(MCAP_MAGIC)
        schemas: dict[int, Schema] = {}
        channels: dict[int, Channel] = {}
        blocks: list[Block] = []
        statistics: Statistics | None = None
        metadata_indexes: list[MetadataIndex] = []
        header: Header | None = None
        complete = False
        data_end_offset: int | None = None
        last_chunk: Block | None = None
        message_run: Block | None = None
        records = 0
        while True:
            head = handle.read(9)
            if len(head) < 9:
                break
            opcode, length = RECORD_HEAD.unpack(head)
            end = position + 9 + length
            if opcode == 0 or end > size:
                break  # cut inside this record (or zero-filled garbage): stop before it
            if records == 0 and opcode != Opcode.HEADER:
                raise BagCorruptError(f'{path}: MCAP file does not start with a Header record')
            records += 1
            if opcode != Opcode.MESSAGE:
                message_run = None
            if opcode not in (Opcode.CHUNK, Opcode.MESSAGE_INDEX):
                last_chunk = None
            try:
                if opcode == Opcode.CHUNK:
                    start, stop, usize, _crc, clen = CHUNK_HEAD.unpack(handle.read(CHUNK_HEAD.size))
                    compression = handle.read(clen).decode('utf-8')
                    (csize,) = struct.unpack('<Q', handle.read(8))
                    last_chunk = Block(
                        offset=position,
                        end=end,
                        start_time=start,
                        end_time=stop,
                        is_chunk=True,
                        compression=compression,
                        compressed_size=csize,
                        uncompressed_size=usize,
                    )
                    blocks.append(last_chunk)
                elif opcode == Opcode.MESSAGE:
                    _cid, _seq, log_time, _pub = MESSAGE_HEAD.unpack(handle.read(MESSAGE_HEAD.size))
                    if message_run is None:
                        message_run = Block(
                            offset=position,
                            end=end,
                            start_time=log_time,
                            end_time=log_time,
                            is_chunk=False,
                        )
                        blocks.append(message_run)
                    message_run.messages.append((position + 9, length))
                    message_run.start_time = min(message_run.start_time, log_time)
                    message_run.end_time = max(message_run.end_time, log_time)
                    message_run.end = end
                elif opcode == Opcode.MESSAGE_INDEX:
                    if last_chunk is not None:
                        (channel_id,) = struct.unpack('<H', handle.read(2))
                        last_chunk.message_index_offsets[channel_id] = position
                        last_chunk.message_index_length += 9 + length
                        last_chunk.index_end = end
                elif opcode == Opcode.DATA_END:
                    data_end_offset = position
                elif opcode in _PARSED_OPCODES:
                    stream = ReadDataStream(io.BytesIO(handle.read(length)))
                    if opcode == Opcode.HEADER:
                        header = Header.read(stream)
                    elif opcode == Opcode.SCHEMA:
                        schema = Schema.read(stream)
                        schemas[schema.id] = schema
                    elif opcode == Opcode.CHANNEL:
                        channel = Channel.read(stream)
                        channels[channel.id] = channel
                    elif opcode == Opcode.STATISTICS:
                        statistics = Statistics.read(stream)
                    elif opcode == Opcode.METADATA:
                        if data_end_offset is None:
                            record = Metadata.read(stream)
                            metadata_indexes.append(MetadataIndex(position, 9 + length, record.name))
                    elif opcode == Opcode.FOOTER:
                        handle.seek(end)
                        if handle.read(len(MCAP_MAGIC)) == MCAP_MAGIC:
                            complete = True
                            position = end + len(MCAP_MAGIC)
                            break
                # other records (summary indexes, attachments, unknown opcodes) are skipped
            except (McapError, struct.error, UnicodeDecodeError, ValueError) as err:
                raise BagCorruptError(
                    f'{path}: record at byte {position} (opcode 0x{opcode:02x}) is malformed: {err}'
                ) from err
            position = end
            handle.seek(position)
        if header is None:
            raise BagTruncatedError(
                f'{path}: MCAP file of {size} bytes cut before its header record completed; nothing to read'
            )
    report = McapFileReport(
        path=path,
        file_size=size,
        valid_bytes=position,
        truncated=not complete,
        complete=complete,
        profile=header.profile,
        library=header.library,
        chunk_count=sum(1 for b in blocks if b.is_chunk),
    )
    return FileScan(report, schemas, channels, blocks, statistics, metadata_indexes, data_end_offset)


def _bag_files(path: Path) -> tuple[list[Path], dict[str, Any] | None]:
    """The MCAP files of a bag directory (or the file itself) and its parsed metadata.yaml."""
    if not path.exists():
        raise NotABagError(f'{path}: no such file or directory')
    if path.is_file():
        return [path], None
    if not path.is_dir():
        raise NotABagError(f'{path}: neither a file nor a directory')
    metadata: dict[str, Any] | None = None
    metadata_path = path / 'metadata.yaml'
    files: list[Path] = []
    if metadata_path.is_file():
        import yaml  # PyYAML, only to read metadata.yaml

        try:
            with open(metadata_path, encoding='utf-8') as handle:
                document = yaml.safe_load(handle)
            metadata = document['rosbag2_bagfile_information']
            relative = [str(p) for p in metadata.get('relative_file_paths') or []]
        except (OSError, yaml.YAMLError, KeyError, TypeError, AttributeError):
            metadata, relative = None, []
        files = [path / r for r in relative if (path / r).is_file() and r.endswith('.mcap')]
    if not files:
        files = sorted(path.glob('*.mcap'))
    if not files:
        raise NotABagError(f'{path}: directory holds no .mcap file (not a rosbag2 MCAP bag)')
    return files, metadata


_CLASS_CACHE: dict[str, type] = {}


def message_class(type_name: str, source: Path) -> type:
    """The ROS message class of ``pkg/msg/Type`` (or ``pkg/Type``), imported from ``pkg.msg``.

    Raises:
        TypeResolutionError: not a type name, or it does not import (``source`` names the bag).
    """
    cached = _CLASS_CACHE.get(type_name)
    if cached is not None:
        return cached
    parts = type_name.split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or not all(parts):
        raise TypeResolutionError(f"{source}: type name {type_name!r} is not 'pkg/msg/Type'")
    module_name, class_name = f'{parts[0]}.{parts[1]}', parts[2]
    try:
        cls: type = getattr(importlib.import_module(module_name), class_name)
    except (ImportError, AttributeError) as err:
        raise TypeResolutionError(
            f'{source}: cannot import {class_name} from {module_name} to decode {type_name} '
            f'(is the package built and on PYTHONPATH?)'
        ) from err
    _CLASS_CACHE[type_name] = cls
    return cls


class BagReader:
    """Read a rosbag2 MCAP bag: a bag directory or a bare ``.mcap`` file.

    Opening scans the file(s); nothing is decompressed until messages or counts are
    asked for. Split bags (several files) are read file after file.

    Args:
        path: bag directory (with ``metadata.yaml`` or just ``*.mcap`` files) or ``.mcap``.

    Attributes:
        path: the path given.
        files: one :class:`McapFileReport` per MCAP file.
        metadata: the parsed ``rosbag2_bagfile_information`` of metadata.yaml, or None.

    Raises:
        NotABagError: missing path, not MCAP, or a directory without a bag.
        BagTruncatedError: an MCAP file cut before its first record.
        BagCorruptError: a complete record cannot be parsed.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        mcap_files, self.metadata = _bag_files(self.path)
        self._scans = [scan_file(p) for p in mcap_files]
        self.files = [s.report for s in self._scans]
        self._topics: dict[str, TopicInfo] | None = None
        self._details: dict[str, dict[str, Any]] | None = None

    # -- state ---------------------------------------------------------------------------

    @property
    def truncated(self) -> bool:
        """True if any file lacks its footer (the recorder did not close it)."""
        return any(r.truncated for r in self.files)

    @property
    def valid_bytes(self) -> int:
        """Bytes read up to the last complete record, over all files (B)."""
        return sum(r.valid_bytes for r in self.files)

    @property
    def lost_bytes(self) -> int:
        """Bytes after the last complete record, over all files (B)."""
        return sum(r.lost_bytes for r in self.files)

    # -- topics --------------------------------------------------------------------------

    def topics(self) -> dict[str, TopicInfo]:
        """Topic name -> :class:`TopicInfo` (type, count of readable messages).

        Counts come from the MCAP Statistics of a complete file, otherwise from reading
        every complete chunk.
        """
        if self._topics is None:
            self._collect_topics()
        assert self._topics is not None
        return dict(self._topics)

    def topic_details(self) -> dict[str, dict[str, Any]]:
        """Topic -> ``type``, ``message_count``, ``offered_qos_profiles`` (YAML string),
        ``type_description_hash``, ``serialization_format``, ``first_log_time_ns``,
        ``last_log_time_ns`` (None without messages). Reads every complete chunk."""
        if self._details is None:
            self._collect_details()
        assert self._details is not None
        return {k: dict(v) for k, v in self._details.items()}

    @property
    def scans(self) -> list[FileScan]:
        """One :class:`FileScan` per MCAP file (what recovery rebuilds a file from)."""
        return list(self._scans)

    def channel_topics(self) -> dict[str, tuple[str, Channel]]:
        """Topic -> (type name, Channel record) from the Channel records outside chunks,
        without reading any chunk (a channel defined inside a chunk is missing here)."""
        out: dict[str, tuple[str, Channel]] = {}
        for scan in self._scans:
            for channel in scan.channels.values():
                schema = scan.schemas.get(channel.schema_id)
                out.setdefault(channel.topic, (schema.name if schema else '', channel))
        return out

    def _collect_topics(self) -> None:
        if all(s.report.complete and s.statistics is not None for s in self._scans):
            counts: dict[str, int] = {}
            types: dict[str, str] = {}
            for scan in self._scans:
                assert scan.statistics is not None
                for channel in scan.channels.values():
                    schema = scan.schemas.get(channel.schema_id)
                    types.setdefault(channel.topic, schema.name if schema else '')
                    counts[channel.topic] = counts.get(channel.topic, 0) + int(
                        scan.statistics.channel_message_counts.get(channel.id, 0)
                    )
            self._topics = {t: TopicInfo(types[t], counts[t]) for t in types}
        else:
            self._collect_details()

    def _collect_details(self) -> None:
        details: dict[str, dict[str, Any]] = {}
        for scan in self._scans:
            for channel_id in sorted(scan.channels):
                self._detail_entry(details, scan, scan.channels[channel_id])
            for channel, _schema, row in self._iter_file(scan, None):
                entry = self._detail_entry(details, scan, channel)
                entry['message_count'] += 1
                log_time = row[0]
                if entry['first_log_time_ns'] is None or log_time < entry['first_log_time_ns']:
                    entry['first_log_time_ns'] = log_time
                if entry['last_log_time_ns'] is None or log_time > entry['last_log_time_ns']:
                    entry['last_log_time_ns'] = log_time
            for channel_id in sorted(scan.channels):
                self._detail_entry(details, scan, scan.channels[channel_id])
        self._details = details
        self._topics = {t: TopicInfo(d['type'], d['message_count']) for t, d in details.items()}

    @staticmethod
    def _detail_entry(details: dict[str, dict[str, Any]], scan: FileScan, channel: Channel) -> dict[str, Any]:
        entry = details.get(channel.topic)
        if entry is None:
            schema = scan.schemas.get(channel.schema_id)
            entry = {
                'type': schema.name if schema else '',
                'message_count': 0,
                'offered_qos_profiles': channel.metadata.get('offered_qos_profiles', ''),
                'type_description_hash': channel.metadata.get('topic_type_hash', ''),
                'serialization_format': channel.message_encoding,
                'first_log_time_ns': None,
                'last_log_time_ns': None,
            }
            details[channel.topic] = entry
        return entry

    # -- messages ------------------------------------------------------------------------

    def messages(
        self,
        topics: Iterable[str] | None = None,
        *,
        decode: bool = False,
        start_ns: int | None = None,
        end_ns: int | None = None,
    ) -> Iterator[BagMessage]:
        """Yield :class:`BagMessage` in log-time order (ties in file order).

        Args:
            topics: topic names to keep; None keeps all.
            decode: deserialise each message into its ROS class with
                ``rclpy.serialization.deserialize_message`` (class from ``pkg.msg``).
            start_ns: keep messages with ``log_time_ns >= start_ns``.
            end_ns: keep messages with ``log_time_ns < end_ns``.

        Raises:
            MissingTopicError: a requested topic is not in the bag.
            TypeResolutionError: ``decode`` and a type that does not import.
            BagCorruptError: a complete chunk does not decompress or fails its CRC.
        """
        wanted: set[str] | None = None
        if topics is not None:
            wanted = {topics} if isinstance(topics, str) else set(topics)
            known = set(self.channel_topics())
            if not wanted <= known:
                known = set(self.topics())  # channels defined inside chunks
            missing = sorted(wanted - known)
            if missing:
                raise MissingTopicError(
                    f'{self.path}: topic(s) {", ".join(missing)} not in the bag '
                    f'(it has {", ".join(sorted(known)) or "no topics"})'
                )
        deserialize = None
        if decode:
            from rclpy.serialization import deserialize_message  # optional dependency (decode=True)

            deserialize = deserialize_message
        for scan in self._scans:
            source = scan.report.path
            for channel, schema, (log_time, _, _, sequence, publish_time, raw) in self._iter_file(scan, wanted):
                if start_ns is not None and log_time < start_ns:
                    continue
                if end_ns is not None and log_time >= end_ns:
                    continue
                type_name = schema.name if schema is not None else ''
                data: Any = raw
                if deserialize is not None:
                    cls = message_class(type_name, source)
                    try:
                        data = deserialize(data, cls)
                    except Exception as err:  # rclpy raises bare RuntimeError/ValueError
                        raise BagCorruptError(
                            f'{source}: message on {channel.topic} at log time '
                            f'{log_time} does not deserialise as {type_name}: {err}'
                        ) from err
                yield BagMessage(channel.topic, type_name, log_time, data, publish_time, sequence)

    def __iter__(self) -> Iterator[BagMessage]:
        return self.messages()

    def _iter_file(
        self,
        scan: FileScan,
        wanted: set[str] | None,
    ) -> Iterator[tuple[Channel, Schema | None, _Row]]:
        """Messages of one file in log-time order (ties in file order), with channel and schema."""
        blocks = scan.blocks
        # suffix minimum of the block start times: nothing after block i starts earlier
        bound = [_INF] * (len(blocks) + 1)
        for i in range(len(blocks) - 1, -1, -1):
            bound[i] = min(bound[i + 1], blocks[i].start_time)
        schemas = scan.schemas
        channels = scan.channels
        heap: list[_Row] = []
        path = scan.report.path
        by_time = operator.itemgetter(0)
        try:
            handle = open(path, 'rb')
        except OSError as err:
            raise NotABagError(f'{path}: cannot open: {err.strerror}') from err
        with handle:
            counter = 0
            for i, block in enumerate(blocks):
                rows = self._block_rows(handle, scan, block, counter, wanted)
                counter += len(rows)
                if wanted is not None:
                    rows = [r for r in rows if channels[r[2]].topic in wanted]
                rows.sort(key=by_time)  # stable: ties stay in file order
                limit = bound[i + 1]
                if not heap and (not rows or rows[-1][0] <= limit):
                    ready: Iterable[_Row] = rows  # the usual case: chunks in time order
                else:
                    for row in rows:
                        heapq.heappush(heap, row)
                    ready = self._pop_until(heap, limit)
                for row in ready:
                    channel = channels[row[2]]
                    yield channel, schemas.get(channel.schema_id), row

    @staticmethod
    def _pop_until(heap: list[_Row], limit: float) -> list[_Row]:
        out: list[_Row] = []
        while heap and heap[0][0] <= limit:
            out.append(heapq.heappop(heap))
        return out

    @staticmethod
    def _block_rows(
        handle: Any, scan: FileScan, block: Block, counter: int, wanted: set[str] | None = None
    ) -> list[_Row]:
        """The messages of one block as rows; registers Schema/Channel records it holds.

        ``wanted``: topics to keep. A message of a known channel of another topic is skipped
        after reading its channel id (a campaign's statistics read 1 of 8 topics); one whose
        channel is not defined yet is kept, so the check below still names it."""
        path = scan.report.path
        channels = scan.channels
        rows: list[_Row] = []
        unpack = MESSAGE_HEAD.unpack_from
        channel_of = _CHANNEL_ID.unpack_from
        skip: set[int] = set()
        if wanted is not None:
            skip = {cid for cid, ch in channels.items() if ch.topic not in wanted}
        if not block.is_chunk:
            for offset, length in block.messages:
                handle.seek(offset)
                body = handle.read(length)
                channel_id, sequence, log_time, publish_time = unpack(body, 0)
                if channel_id in skip:
                    continue
                rows.append((log_time, counter, channel_id, sequence, publish_time, body[22:]))
                counter += 1
        else:
            handle.seek(block.offset + 9)
            data = chunk_data(path, block.offset, handle.read(block.end - block.offset - 9), block.compression)
            head = RECORD_HEAD.unpack_from
            position = 0
            size = len(data)
            while position + 9 <= size:
                opcode, record_length = head(data, position)
                start = position + 9
                position = start + record_length
                if position > size:
                    raise BagCorruptError(f'{path}: chunk at byte {block.offset} holds a cut record')
                if opcode == Opcode.MESSAGE:
                    if skip and channel_of(data, start)[0] in skip:
                        continue
                    channel_id, sequence, log_time, publish_time = unpack(data, start)
                    rows.append((log_time, counter, channel_id, sequence, publish_time, data[start + 22 : position]))
                    counter += 1
                elif opcode in (Opcode.CHANNEL, Opcode.SCHEMA):
                    stream = ReadDataStream(io.BytesIO(data[start:position]))
                    if opcode == Opcode.CHANNEL:
                        channel = Channel.read(stream)
                        channels.setdefault(channel.id, channel)
                        if wanted is not None and channels[channel.id].topic not in wanted:
                            skip.add(channel.id)
                    else:
                        schema = Schema.read(stream)
                        scan.schemas.setdefault(schema.id, schema)
        for row in rows:
            if row[2] not in channels:
                raise BagCorruptError(
                    f'{path}: message at log time {row[0]} uses channel {row[2]} that no Channel record defines'
                )
        return rows


def read_bag(
    path: str | os.PathLike[str],
    *,
    topics: Iterable[str] | None = None,
    decode: bool = False,
) -> Iterator[tuple[str, str, int, Any]]:
    """Yield ``(topic, type_name, log_time_ns, data)`` of a bag in log-time order.

    ``data`` is the raw CDR bytes, or the ROS message with ``decode=True``. Works on
    complete and cut-short bags alike; use :class:`BagReader` to learn whether it was cut.

    Raises:
        BagError subclasses as :class:`BagReader` and :meth:`BagReader.messages`.
    """
    reader = BagReader(path)
    for message in reader.messages(topics, decode=decode):
        yield message.topic, message.type_name, message.log_time_ns, message.data

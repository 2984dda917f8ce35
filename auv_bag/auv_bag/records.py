"""The MCAP record layer of the bag library, shared by the writer, the reader and recovery.

What all three must agree on, and nothing else: the file magic and Header fields, the
byte layouts of the records they pack or unpack with :mod:`struct` for speed (record
head, Message, Chunk head, MessageIndex), building a record with mcap's own classes,
decompressing a chunk, and the closing sequence of a file (DataEnd, summary section,
summary offsets, footer, magic). The record classes themselves are mcap's
(``mcap.records``). Never imports rclpy.
"""

from __future__ import annotations

import io
import struct
import zlib
from collections.abc import Sequence
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import IO, Any

from mcap.data_stream import ReadDataStream, RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)
from mcap.stream_reader import CRCValidationError, get_chunk_data_stream

from .errors import BagCorruptError

__all__ = [
    'CHUNK_HEAD',
    'LIBRARY',
    'MCAP_MAGIC',
    'MCAP_PROFILE',
    'MESSAGE_HEAD',
    'MESSAGE_RECORD_HEAD',
    'RECORD_HEAD',
    'chunk_data',
    'message_index_record',
    'record_bytes',
    'write_summary',
]

MCAP_MAGIC = b'\x89MCAP0\r\n'
#: MCAP profile rosbag2 writes.
MCAP_PROFILE = 'ros2'
try:
    _MCAP_VERSION = version('mcap')
except PackageNotFoundError:  # pragma: no cover - mcap is a hard dependency
    _MCAP_VERSION = 'unknown'
#: MCAP Header ``library`` field.
LIBRARY = f'auv_bag/1 (mcap-python {_MCAP_VERSION} records)'

#: Every record: opcode u8, body length u64.
RECORD_HEAD = struct.Struct('<BQ')
#: Message body head: channel id, sequence, log time, publish time (then the data).
MESSAGE_HEAD = struct.Struct('<HIQQ')
#: A whole Message record head (opcode, length, then :data:`MESSAGE_HEAD`), for the writer.
MESSAGE_RECORD_HEAD = struct.Struct('<BQHIQQ')
#: Chunk body head: start time, end time, uncompressed size, CRC, compression name length.
CHUNK_HEAD = struct.Struct('<QQQII')


def record_bytes(record: Any) -> bytes:
    """The bytes of one ``mcap.records`` record (opcode, length, body)."""
    builder = RecordBuilder()
    record.write(builder)
    return bytes(builder.end())


def message_index_record(channel_id: int, entries: Sequence[int]) -> bytes:
    """A MessageIndex record of one channel; ``entries`` is flat ``[log_time, offset, ...]``
    (offsets into the chunk's uncompressed records)."""
    n = len(entries) // 2
    return struct.pack(f'<BQHI{2 * n}Q', Opcode.MESSAGE_INDEX, 6 + 16 * n, channel_id, 16 * n, *entries)


def chunk_data(path: Path, offset: int, body: bytes, compression: str) -> bytes:
    """The uncompressed, CRC-checked records of the Chunk record at ``offset`` of ``path``;
    ``body`` is the record without its 9-byte head, ``compression`` its compression name
    (for the message).

    Raises:
        BagCorruptError: the chunk fails its CRC or does not decompress.
    """
    try:
        chunk = Chunk.read(ReadDataStream(io.BytesIO(body)))
        stream, length = get_chunk_data_stream(chunk, validate_crc=True)
        return bytes(stream.read(length))
    except CRCValidationError as err:
        raise BagCorruptError(f'{path}: chunk at byte {offset} fails its CRC ({err})') from err
    except Exception as err:  # zstd/lz4 raise their own error types
        raise BagCorruptError(
            f'{path}: chunk at byte {offset} ({compression or "uncompressed"}) cannot be decoded: '
            f'{type(err).__name__}: {err}'
        ) from err


def write_summary(
    stream: IO[bytes],
    *,
    position: int,
    schemas: Sequence[Schema],
    channels: Sequence[Channel],
    statistics: Statistics,
    chunk_indexes: Sequence[ChunkIndex],
    metadata_indexes: Sequence[MetadataIndex],
) -> int:
    """Write DataEnd, the summary section, the footer and the closing magic at ``position``.

    Returns the file size after the closing magic.
    """
    data_end = record_bytes(DataEnd(0))
    summary_start = position + len(data_end)
    builder = RecordBuilder()
    offsets: list[SummaryOffset] = []

    def group(opcode: int, records: Sequence[Any]) -> None:
        if not records:
            return
        start = builder.count
        for record in records:
            record.write(builder)
        offsets.append(SummaryOffset(opcode, summary_start + start, builder.count - start))

    group(Opcode.SCHEMA, schemas)
    group(Opcode.CHANNEL, channels)
    group(Opcode.STATISTICS, [statistics])
    group(Opcode.CHUNK_INDEX, chunk_indexes)
    group(Opcode.METADATA_INDEX, metadata_indexes)
    summary_offset_start = summary_start + builder.count
    for offset in offsets:
        offset.write(builder)
    summary = builder.end()
    footer_head = struct.pack('<BQQQ', Opcode.FOOTER, 20, summary_start, summary_offset_start)
    summary_crc = zlib.crc32(footer_head, zlib.crc32(summary))
    footer = record_bytes(Footer(summary_start, summary_offset_start, summary_crc))
    tail = data_end + summary + footer + MCAP_MAGIC
    stream.write(tail)
    return position + len(tail)

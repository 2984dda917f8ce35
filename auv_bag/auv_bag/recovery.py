"""Recover a rosbag2 MCAP bag whose recorder was killed (like ``ros2 bag reindex``).

:func:`recover` rebuilds ``metadata.yaml`` from what the ``.mcap`` holds (counts, times, QoS
and type hashes from its complete records, read with :class:`auv_bag.reader.BagReader`);
with ``repair_mcap=True`` it also closes the file: drops the incomplete tail, rewrites the
message indexes of the last chunk if the cut fell in them, and appends the ``rosbag2``
metadata record, DataEnd, summary and footer (:mod:`auv_bag.records`), so that indexed
readers open it too. ``docs/reference/bags.md`` ("A bag cut short") describes what a cut loses.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mcap.opcode import Opcode
from mcap.records import ChunkIndex, Metadata, MetadataIndex, Statistics

from .errors import BagError, NotABagError
from .metadata import (
    TopicSummary,
    bagfile_information,
    default_ros_distro,
    parse_offered_qos_yaml,
    render_metadata_yaml,
    write_metadata_yaml,
)
from .reader import BagReader, Block, FileScan
from .records import MESSAGE_HEAD, RECORD_HEAD, chunk_data, message_index_record, record_bytes, write_summary

__all__ = ['RecoveryReport', 'recover']


@dataclass
class RecoveryReport:
    """What :func:`recover` found and did.

    Attributes:
        bag_dir: the bag directory.
        mcap_path: its MCAP file.
        file_size: file size before any repair (B).
        valid_bytes: bytes up to the end of the last complete record (B).
        lost_bytes: bytes after it, destroyed by the cut (B).
        truncated: the file had no footer.
        message_count: messages recovered.
        topic_counts: topic -> messages recovered.
        previous_message_count: ``message_count`` of the metadata.yaml found, or None.
        metadata_path: the metadata.yaml written.
        repaired: the MCAP file was given a summary and footer.
    """

    bag_dir: Path
    mcap_path: Path
    file_size: int
    valid_bytes: int
    lost_bytes: int
    truncated: bool
    message_count: int
    topic_counts: dict[str, int]
    previous_message_count: int | None
    metadata_path: Path
    repaired: bool


def recover(
    bag_dir: str | os.PathLike[str],
    *,
    repair_mcap: bool = False,
    ros_distro: str | None = None,
) -> RecoveryReport:
    """Rebuild ``metadata.yaml`` of a one-file bag from what its MCAP file holds.

    Like ``ros2 bag reindex``: counts, times, QoS and type hashes come from the complete
    records of the ``.mcap`` (channel metadata and messages), not from the old
    metadata.yaml. The new metadata.yaml is written atomically.

    Args:
        bag_dir: the bag directory.
        repair_mcap: also make a cut-short ``.mcap`` a complete MCAP file: drop the
            incomplete tail (the ``lost_bytes``, which no reader can use) and append a
            ``rosbag2`` metadata record, DataEnd, summary and footer, so that indexed
            readers (``ros2 bag play``, ``mcap_ros2``, rosbags) open it.
        ros_distro: ``ros_distro`` for metadata.yaml; default the old metadata.yaml's,
            else ``$ROS_DISTRO`` or ``jazzy``.

    Raises:
        NotABagError: not a bag directory, or a bag of several files.
        BagTruncatedError, BagCorruptError: as :class:`BagReader`.
    """
    directory = Path(bag_dir)
    if not directory.is_dir():
        raise NotABagError(f'{directory}: not a bag directory')
    reader = BagReader(directory)
    if len(reader.files) != 1:
        raise NotABagError(f'{directory}: recover() handles one-file bags; found {len(reader.files)} .mcap files')
    scan = reader.scans[0]
    report = scan.report
    details = reader.topic_details()
    previous = reader.metadata
    previous_count: int | None = None
    custom_data = None
    distro = ros_distro
    if previous is not None:
        try:
            previous_count = int(previous['message_count'])
        except (KeyError, TypeError, ValueError):
            previous_count = None
        custom_data = previous.get('custom_data') or None
        distro = distro or previous.get('ros_distro') or None
    distro = distro or default_ros_distro()

    # Topics in channel-id order, as the writer created them.
    ordered: list[str] = []
    for channel_id in sorted(scan.channels):
        topic = scan.channels[channel_id].topic
        if topic not in ordered:
            ordered.append(topic)
    topics: list[TopicSummary] = []
    for topic in ordered:
        entry = details[topic]
        try:
            profiles = parse_offered_qos_yaml(entry['offered_qos_profiles'] or '')
        except ValueError:
            profiles = []
        topics.append(
            TopicSummary(
                name=topic,
                type_name=entry['type'],
                offered_qos_profiles=profiles,
                type_description_hash=entry['type_description_hash'] or '',
                message_count=entry['message_count'],
                serialization_format=entry['serialization_format'] or 'cdr',
            )
        )
    firsts = [d['first_log_time_ns'] for d in details.values() if d['first_log_time_ns'] is not None]
    lasts = [d['last_log_time_ns'] for d in details.values() if d['last_log_time_ns'] is not None]
    start = min(firsts) if firsts else 0
    duration = (max(lasts) - start) if lasts else 0
    relative = os.path.relpath(report.path, directory)
    information = bagfile_information(
        relative_path=relative,
        topics=topics,
        starting_time_ns=start,
        duration_ns=duration,
        ros_distro=distro,
        custom_data={str(k): str(v) for k, v in custom_data.items()} if isinstance(custom_data, dict) else None,
    )
    repaired = False
    if repair_mcap and report.truncated:
        _repair_mcap(scan, details, information, start, max(lasts) if lasts else 0)
        repaired = True
    metadata_path = write_metadata_yaml(directory, render_metadata_yaml(information))
    return RecoveryReport(
        bag_dir=directory,
        mcap_path=report.path,
        file_size=report.file_size,
        valid_bytes=report.valid_bytes,
        lost_bytes=report.lost_bytes,
        truncated=report.truncated,
        message_count=sum(t.message_count for t in topics),
        topic_counts={t.name: t.message_count for t in topics},
        previous_message_count=previous_count,
        metadata_path=metadata_path,
        repaired=repaired,
    )


def _repair_mcap(
    scan: FileScan,
    details: dict[str, dict[str, Any]],
    information: dict[str, Any],
    start: int,
    end: int,
) -> None:
    """Cut the incomplete tail of ``scan``'s file and append a summary and footer."""
    path = scan.report.path
    cut = scan.data_end_offset if scan.data_end_offset is not None else scan.report.valid_bytes
    chunks = [b for b in scan.blocks if b.is_chunk and b.end <= cut]
    rebuilt_indexes = b''
    if scan.data_end_offset is None and chunks and max(chunks[-1].end, chunks[-1].index_end) == cut:
        # The cut fell in (or right after) the message indexes of the last chunk: some
        # readers (rosbags) find messages only through them, so write them anew.
        last = chunks[-1]
        cut = last.end
        rebuilt_indexes, last.message_index_offsets = _message_indexes(path, last)
        last.message_index_length = len(rebuilt_indexes)
    metadata_indexes = [m for m in scan.metadata_indexes if m.offset < cut]
    channel_counts: dict[int, int] = {}
    total = 0
    topic_ids: dict[str, list[int]] = {}
    for channel in scan.channels.values():
        topic_ids.setdefault(channel.topic, []).append(channel.id)
    for topic, ids in topic_ids.items():
        count = details.get(topic, {}).get('message_count', 0)
        if count:
            channel_counts[ids[0]] = count
            total += count
    chunk_indexes = [
        ChunkIndex(
            message_start_time=b.start_time,
            message_end_time=b.end_time,
            chunk_start_offset=b.offset,
            chunk_length=b.end - b.offset,
            message_index_offsets=dict(b.message_index_offsets),
            message_index_length=b.message_index_length,
            compression=b.compression,
            compressed_size=b.compressed_size,
            uncompressed_size=b.uncompressed_size,
        )
        for b in chunks
    ]
    try:
        with open(path, 'r+b') as handle:
            handle.truncate(cut)
            handle.seek(cut)
            handle.write(rebuilt_indexes)
            position = cut + len(rebuilt_indexes)
            if not any(m.name == 'rosbag2' for m in metadata_indexes):
                record = Metadata(
                    name='rosbag2',
                    metadata={'serialized_metadata': render_metadata_yaml(information, wrapped=False)},
                )
                blob = record_bytes(record)
                metadata_indexes.append(MetadataIndex(position, len(blob), 'rosbag2'))
                handle.write(blob)
                position += len(blob)
            statistics = Statistics(
                message_count=total,
                schema_count=len(scan.schemas),
                channel_count=len(scan.channels),
                attachment_count=0,
                metadata_count=len(metadata_indexes),
                chunk_count=len(chunk_indexes),
                message_start_time=start if total else 0,
                message_end_time=end if total else 0,
                channel_message_counts=channel_counts,
            )
            write_summary(
                handle,
                position=position,
                schemas=[scan.schemas[k] for k in sorted(scan.schemas)],
                channels=[scan.channels[k] for k in sorted(scan.channels)],
                statistics=statistics,
                chunk_indexes=chunk_indexes,
                metadata_indexes=metadata_indexes,
            )
            handle.flush()
            os.fsync(handle.fileno())
    except OSError as err:
        raise BagError(f'{path}: cannot repair: {err.strerror}') from err


def _message_indexes(path: Path, block: Block) -> tuple[bytes, dict[int, int]]:
    """MessageIndex records for the chunk ``block``, to be written right after it."""
    with open(path, 'rb') as handle:
        handle.seek(block.offset + 9)
        data = chunk_data(path, block.offset, handle.read(block.end - block.offset - 9), block.compression)
    entries: dict[int, list[int]] = {}
    offset = 0
    while offset + 9 <= len(data):
        opcode, length = RECORD_HEAD.unpack_from(data, offset)
        if opcode == Opcode.MESSAGE:
            channel_id, _sequence, log_time, _publish = MESSAGE_HEAD.unpack_from(data, offset + 9)
            entries.setdefault(channel_id, []).extend((log_time, offset))
        offset += 9 + length
    parts: list[bytes] = []
    offsets: dict[int, int] = {}
    position = block.end
    for channel_id in sorted(entries):
        flat = entries[channel_id]
        record = message_index_record(channel_id, flat)
        offsets[channel_id] = position
        position += len(record)
        parts.append(record)
    return b''.join(parts), offsets

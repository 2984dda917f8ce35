"""Tests of the rosbag2-compatible MCAP bag library (auv_bag).

Every roundtrip writes real ROS messages (rclpy classes, rclpy serialisation), reads them
back with auv_sil's reader and with mcap_ros2, and compares every field, topic, log time,
publish time and sequence. Truncation tests cut real files and check that exactly the
complete chunks before the cut come back; one test SIGKILLs a real recording process.
"""

from __future__ import annotations

import array
import math
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
import warnings
from pathlib import Path
from typing import Any

import pytest
import yaml
from mcap.data_stream import ReadDataStream
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import breakup_chunk

with warnings.catch_warnings():
    # mcap_ros2.reader warns on import that it is deprecated; it is the reader asked for.
    warnings.simplefilter("ignore", DeprecationWarning)
    from mcap_ros2.reader import read_ros2_messages

from auv_bag import (
    BagError,
    BagExistsError,
    BagReader,
    BagTruncatedError,
    BagWriteError,
    BagWriter,
    Compression,
    DefinitionNotFoundError,
    MissingTopicError,
    NotABagError,
    QosProfile,
    read_bag,
    recover,
)
from auv_bag.metadata import (
    BAGFILE_INFORMATION_VERSION,
    Durability,
    History,
    Reliability,
    offered_qos_yaml,
    parse_offered_qos_yaml,
)
from auv_bag.msgdefs import full_definition, message_definition

from auv_bag import msgdefs

rclpy_serialization = pytest.importorskip("rclpy.serialization")
from builtin_interfaces.msg import Time  # noqa: E402
from geometry_msgs.msg import WrenchStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402

serialize_message = rclpy_serialization.serialize_message

SHARE = Path(sys.prefix) / "share"
SEP = "=" * 80

TOPICS = {
    "/clock": "rosgraph_msgs/msg/Clock",
    "/auv/imu": "sensor_msgs/msg/Imu",
    "/auv/wave_wrench": "geometry_msgs/msg/WrenchStamped",
    "/auv/fins/state": "sensor_msgs/msg/JointState",
    "/auv/odom": "nav_msgs/msg/Odometry",
}


# --------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------


def stamp(t_ns: int) -> Time:
    return Time(sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)


def make_messages(step: int, t_ns: int) -> list[tuple[str, Any]]:
    """One 1 kHz step of the SIL graph, with numbers that change every step."""
    t = t_ns * 1e-9
    clock = Clock(clock=stamp(t_ns))
    imu = Imu()
    imu.header.stamp = stamp(t_ns)
    imu.header.frame_id = "base_link"
    roll = 0.1 * math.sin(2 * math.pi * 0.125 * t)
    imu.orientation.x = math.sin(roll / 2)
    imu.orientation.w = math.cos(roll / 2)
    imu.angular_velocity.x = 0.1 * 2 * math.pi * 0.125 * math.cos(2 * math.pi * 0.125 * t)
    imu.linear_acceleration.z = 9.80665 + 1e-3 * step
    imu.orientation_covariance = [1e-4 * (i + 1) for i in range(9)]
    imu.angular_velocity_covariance[4] = 2.5e-5
    imu.linear_acceleration_covariance[8] = -1.0
    wrench = WrenchStamped()
    wrench.header.stamp = stamp(t_ns)
    wrench.header.frame_id = "base_link"
    wrench.wrench.force.y = 120.0 * math.sin(0.7 * t)
    wrench.wrench.torque.x = -35.5 * math.cos(0.7 * t) - step
    fins = JointState()
    fins.header.stamp = stamp(t_ns)
    fins.name = ["fin1", "fin2", "fin3", "fin4"]
    fins.position = [0.01 * step, -0.02, 0.03 * math.sin(t), -0.04]
    fins.velocity = [1.5, -1.5, 0.25 * step, 0.0]
    fins.effort = []
    odom = Odometry()
    odom.header.stamp = stamp(t_ns)
    odom.header.frame_id = "odom"
    odom.child_frame_id = "base_link"
    odom.pose.pose.position.x = 0.5 * t
    odom.pose.pose.position.z = -12.25
    odom.pose.pose.orientation.w = 1.0
    odom.pose.covariance = [float(i) for i in range(36)]
    odom.twist.twist.linear.x = 0.5
    odom.twist.twist.angular.z = 1e-3 * step
    return [
        ("/clock", clock),
        ("/auv/imu", imu),
        ("/auv/wave_wrench", wrench),
        ("/auv/fins/state", fins),
        ("/auv/odom", odom),
    ]


def assert_same_fields(expected: Any, actual: Any, path: str = "msg") -> None:
    """Compare a ROS message field by field with another object (ROS class or mcap_ros2)."""
    if hasattr(expected, "get_fields_and_field_types"):
        for name in expected.get_fields_and_field_types():
            assert_same_fields(getattr(expected, name), getattr(actual, name), f"{path}.{name}")
    elif isinstance(expected, (list, tuple, array.array)) or type(expected).__name__ == "ndarray":
        expected_list, actual_list = list(expected), list(actual)
        assert len(expected_list) == len(actual_list), path
        for i, (e, a) in enumerate(zip(expected_list, actual_list)):
            assert_same_fields(e, a, f"{path}[{i}]")
    elif isinstance(expected, float):
        assert float(actual) == expected, f"{path}: {actual!r} != {expected!r}"
    else:
        assert actual == expected, f"{path}: {actual!r} != {expected!r}"


def write_sample_bag(
    bag_dir: Path, *, steps: int = 300, chunk_size: int = 16 * 1024,
    compression: Compression = Compression.ZSTD,
) -> list[tuple[str, int, int, int, bytes, Any]]:
    """Write ``steps`` 1 kHz steps; returns (topic, log, publish, sequence, raw, msg)."""
    written: list[tuple[str, int, int, int, bytes, Any]] = []
    sequences = dict.fromkeys(TOPICS, 0)
    t0 = 1_000_000_000  # sim time 1 s
    with BagWriter(bag_dir, chunk_size=chunk_size, compression=compression) as writer:
        for topic, type_name in TOPICS.items():
            writer.add_topic(topic, type_name)
        for step in range(steps):
            t_ns = t0 + step * 1_000_000
            for k, (topic, msg) in enumerate(make_messages(step, t_ns)):
                raw = serialize_message(msg)
                publish = t_ns - 1000 * (k + 1)
                writer.write(topic, raw, t_ns, publish)
                sequences[topic] += 1
                written.append((topic, t_ns, publish, sequences[topic], raw, msg))
    return written


def load_metadata(bag_dir: Path) -> dict[str, Any]:
    with open(bag_dir / "metadata.yaml", encoding="utf-8") as handle:
        return yaml.safe_load(handle)["rosbag2_bagfile_information"]


def one_line(err: BaseException) -> str:
    text = str(err)
    assert "\n" not in text
    return text


# --------------------------------------------------------------------------------------
# message definitions
# --------------------------------------------------------------------------------------


def test_imu_definition_has_each_dependency_once() -> None:
    definition = message_definition("sensor_msgs/msg/Imu")
    text = definition.text
    imu_msg = (SHARE / "sensor_msgs/msg/Imu.msg").read_text(encoding="utf-8")
    assert text.startswith(imu_msg)
    for name in ("std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/Quaternion", "geometry_msgs/Vector3"):
        assert text.count(f"\n{SEP}\nMSG: {name}\n") == 1, name
    assert text.count("MSG: ") == 4
    # rosbag2 visits a file's dependencies in std::set (sorted) order, depth first.
    assert definition.dependencies == (
        "geometry_msgs/Quaternion", "geometry_msgs/Vector3", "std_msgs/Header", "builtin_interfaces/Time",
    )
    header_msg = (SHARE / "std_msgs/msg/Header.msg").read_text(encoding="utf-8")
    time_msg = (SHARE / "builtin_interfaces/msg/Time.msg").read_text(encoding="utf-8")
    assert text.endswith(
        f"\n{SEP}\nMSG: std_msgs/Header\n{header_msg}\n{SEP}\nMSG: builtin_interfaces/Time\n{time_msg}"
    )
    assert definition.encoding == "ros2msg"
    assert definition.type_description_hash.startswith("RIHS01_")


def test_clock_definition_is_exact_concatenation() -> None:
    clock_msg = (SHARE / "rosgraph_msgs/msg/Clock.msg").read_text(encoding="utf-8")
    time_msg = (SHARE / "builtin_interfaces/msg/Time.msg").read_text(encoding="utf-8")
    assert full_definition("rosgraph_msgs/msg/Clock") == f"{clock_msg}\n{SEP}\nMSG: builtin_interfaces/Time\n{time_msg}"


def test_odometry_definition_lists_nested_types_once() -> None:
    text = full_definition("nav_msgs/msg/Odometry")
    for name in (
        "geometry_msgs/PoseWithCovariance", "geometry_msgs/Pose", "geometry_msgs/Point",
        "geometry_msgs/Quaternion", "geometry_msgs/TwistWithCovariance", "geometry_msgs/Twist",
        "geometry_msgs/Vector3", "std_msgs/Header", "builtin_interfaces/Time",
    ):
        assert text.count(f"MSG: {name}\n") == 1, name


def test_definition_resolves_relative_builtin_array_and_bounded_names(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    msg_dir = tmp_path / "share" / "tpkg" / "msg"
    msg_dir.mkdir(parents=True)
    (msg_dir / "Outer.msg").write_text(
        textwrap.dedent(
            """\
            # Outer: a test message. Inner is not a field in this comment line.
            uint8 MODE_A=1  # constant
            string NAME="x y"
            Inner inner
            Inner[] many
            Inner[<=3] bounded
            Leaf[2] leaves
            string<=8 short_name
            wstring wide
            time t
            duration d
            std_msgs/Header header
            """
        ),
        encoding="utf-8",
    )
    (msg_dir / "Inner.msg").write_text("Leaf leaf\nfloat64[] values\n", encoding="utf-8")
    (msg_dir / "Leaf.msg").write_text("int32 x  # m\n", encoding="utf-8")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path))
    msgdefs.clear_caches()
    try:
        definition = message_definition("tpkg/msg/Outer")
        text = definition.text
        assert definition.dependencies == (
            "builtin_interfaces/Duration", "builtin_interfaces/Time", "std_msgs/Header",
            "tpkg/Inner", "tpkg/Leaf",
        )
        for name in definition.dependencies:
            assert text.count(f"\n{SEP}\nMSG: {name}\n") == 1, name
        # Leaf is reached first through Inner (depth first), so it sits right after it.
        assert f"MSG: tpkg/Inner\nLeaf leaf\nfloat64[] values\n\n{SEP}\nMSG: tpkg/Leaf\nint32 x  # m\n" in text
        with pytest.raises(DefinitionNotFoundError) as err:
            message_definition("tpkg/msg/Missing")
        assert "tpkg/msg/Missing" in one_line(err.value)
    finally:
        msgdefs.clear_caches()


# --------------------------------------------------------------------------------------
# roundtrip
# --------------------------------------------------------------------------------------


def test_roundtrip_with_own_reader_and_mcap_ros2(tmp_path: Path) -> None:
    bag_dir = tmp_path / "run1"
    written = write_sample_bag(bag_dir)
    mcap_path = bag_dir / "run1_0.mcap"
    assert sorted(p.name for p in bag_dir.iterdir()) == ["metadata.yaml", "run1_0.mcap"]

    # own reader, raw and decoded
    reader = BagReader(bag_dir)
    assert not reader.truncated and reader.lost_bytes == 0
    assert reader.files[0].profile == "ros2" and reader.files[0].chunk_count > 5
    raw_messages = list(reader.messages())
    assert len(raw_messages) == len(written)
    for got, (topic, log, publish, sequence, raw, _msg) in zip(raw_messages, written):
        assert (got.topic, got.type_name, got.log_time_ns, got.publish_time_ns, got.sequence, got.data) == (
            topic, TOPICS[topic], log, publish, sequence, raw,
        )
    decoded = list(reader.messages(decode=True))
    for got, (_topic, _log, _publish, _sequence, _raw, msg) in zip(decoded, written):
        assert type(got.data) is type(msg)
        assert_same_fields(msg, got.data)
        assert got.data == msg
    assert reader.topics() == {t: (TOPICS[t], 300) for t in TOPICS}
    assert [m[:3] for m in read_bag(bag_dir)] == [(t, TOPICS[t], log) for t, log, *_ in written]

    # mcap_ros2, an independent reader (indexed, via the summary)
    independent = list(read_ros2_messages(str(mcap_path)))
    assert len(independent) == len(written)
    for got, (topic, log, publish, sequence, _raw, msg) in zip(independent, written):
        assert got.channel.topic == topic
        assert got.schema.name == TOPICS[topic]
        assert got.schema.encoding == "ros2msg"
        assert got.schema.data.decode() == full_definition(TOPICS[topic])
        assert got.channel.message_encoding == "cdr"
        assert (got.log_time_ns, got.publish_time_ns, got.sequence_count) == (log, publish, sequence)
        assert_same_fields(msg, got.ros_msg)

    # MCAP structure as rosbag2 writes it
    with open(mcap_path, "rb") as handle:
        mcap_reader = make_reader(handle)
        header = mcap_reader.get_header()
        summary = mcap_reader.get_summary()
        metadata_records = list(mcap_reader.iter_metadata())
    assert header.profile == "ros2"
    assert summary is not None and summary.statistics is not None
    assert summary.statistics.message_count == len(written)
    for channel in summary.channels.values():
        profiles = parse_offered_qos_yaml(channel.metadata["offered_qos_profiles"])
        assert profiles == [QosProfile().as_dict()]
        assert channel.metadata["topic_type_hash"] == message_definition(TOPICS[channel.topic]).type_description_hash
    assert all(c.compression == "zstd" for c in summary.chunk_indexes)
    assert [m.name for m in metadata_records] == ["rosbag2"]
    serialized = yaml.safe_load(metadata_records[0].metadata["serialized_metadata"])
    assert serialized["message_count"] == len(written)

    # metadata.yaml: rosbag2_bagfile_information v9, counts exact
    info = load_metadata(bag_dir)
    assert info["version"] == BAGFILE_INFORMATION_VERSION == 9
    assert info["storage_identifier"] == "mcap"
    assert info["message_count"] == len(written) == 1500
    assert info["starting_time"]["nanoseconds_since_epoch"] == written[0][1]
    assert info["duration"]["nanoseconds"] == written[-1][1] - written[0][1]
    assert info["relative_file_paths"] == ["run1_0.mcap"]
    assert info["files"] == [
        {
            "path": "run1_0.mcap",
            "starting_time": {"nanoseconds_since_epoch": written[0][1]},
            "duration": {"nanoseconds": written[-1][1] - written[0][1]},
            "message_count": 1500,
        }
    ]
    assert info["compression_format"] == "" and info["compression_mode"] == ""
    assert info["custom_data"] is None and info["ros_distro"] == (os.environ.get("ROS_DISTRO") or "jazzy")
    by_topic = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    assert set(by_topic) == set(TOPICS)
    for topic, entry in by_topic.items():
        meta = entry["topic_metadata"]
        assert entry["message_count"] == sum(1 for w in written if w[0] == topic) == 300
        assert meta["type"] == TOPICS[topic]
        assert meta["serialization_format"] == "cdr"
        assert meta["type_description_hash"].startswith("RIHS01_")
        assert meta["offered_qos_profiles"] == [QosProfile().as_dict()]


def test_bare_mcap_file_and_topic_filter(tmp_path: Path) -> None:
    written = write_sample_bag(tmp_path / "b", steps=20)
    reader = BagReader(tmp_path / "b" / "b_0.mcap")
    assert reader.metadata is None
    odom = list(reader.messages(["/auv/odom"], decode=True))
    expected = [w for w in written if w[0] == "/auv/odom"]
    assert len(odom) == 20
    for got, w in zip(odom, expected):
        assert got.log_time_ns == w[1]
        assert_same_fields(w[5], got.data)
    window = list(reader.messages("/clock", start_ns=written[25][1], end_ns=written[50][1]))
    assert [m.log_time_ns for m in window] == [
        w[1] for w in written if w[0] == "/clock" and written[25][1] <= w[1] < written[50][1]
    ]


@pytest.mark.parametrize("compression", [Compression.LZ4, Compression.NONE])
def test_other_compressions_roundtrip(tmp_path: Path, compression: Compression) -> None:
    written = write_sample_bag(tmp_path / "c", steps=40, chunk_size=4096, compression=compression)
    independent = list(read_ros2_messages(str(tmp_path / "c" / "c_0.mcap")))
    assert [(m.channel.topic, m.log_time_ns) for m in independent] == [(w[0], w[1]) for w in written]
    assert [m.data for m in BagReader(tmp_path / "c").messages()] == [w[4] for w in written]


def test_qos_profiles_in_channel_metadata_and_metadata_yaml(tmp_path: Path) -> None:
    profile = QosProfile(
        history=History.KEEP_LAST, depth=1, reliability=Reliability.BEST_EFFORT,
        durability=Durability.TRANSIENT_LOCAL, deadline=(0, 5_000_000),
    )
    as_text = offered_qos_yaml([profile])
    assert as_text.splitlines()[:4] == [
        "- history: keep_last", "  depth: 1", "  reliability: best_effort", "  durability: transient_local",
    ]
    assert "  deadline:\n    sec: 0\n    nsec: 5000000\n" in as_text
    with BagWriter(tmp_path / "q") as writer:
        writer.add_topic("/a", "rosgraph_msgs/msg/Clock", profile)
        writer.add_topic("/b", "rosgraph_msgs/msg/Clock", as_text)
        writer.add_topic("/c", "rosgraph_msgs/msg/Clock", [profile, QosProfile()])
        writer.add_topic("/d", "rosgraph_msgs/msg/Clock", "")
        assert writer.add_topic("/a", "rosgraph_msgs/msg/Clock") == 1
        with pytest.raises(BagWriteError):
            writer.add_topic("/a", "sensor_msgs/msg/Imu")
        with pytest.raises(BagWriteError):
            writer.add_topic("/e", "rosgraph_msgs/msg/Clock", "{not: [a list")
    details = BagReader(tmp_path / "q").topic_details()
    assert details["/a"]["offered_qos_profiles"] == as_text == details["/b"]["offered_qos_profiles"]
    assert details["/d"]["offered_qos_profiles"] == "[]"
    entries = load_metadata(tmp_path / "q")["topics_with_message_count"]
    by_topic = {t["topic_metadata"]["name"]: t["topic_metadata"] for t in entries}
    assert by_topic["/a"]["offered_qos_profiles"] == [profile.as_dict()]
    assert by_topic["/c"]["offered_qos_profiles"] == [profile.as_dict(), QosProfile().as_dict()]
    assert by_topic["/d"]["offered_qos_profiles"] == []


def test_qos_from_rclpy_profile() -> None:
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    converted = QosProfile.from_rclpy(QoSProfile(depth=7, reliability=ReliabilityPolicy.BEST_EFFORT))
    assert converted.history is History.KEEP_LAST and converted.depth == 7
    assert converted.reliability is Reliability.BEST_EFFORT and converted.durability is Durability.VOLATILE
    assert converted.deadline == (9223372036, 854775807)


# --------------------------------------------------------------------------------------
# truncation and recovery
# --------------------------------------------------------------------------------------


def complete_chunk_message_count(mcap_path: Path, cut: int) -> int:
    """Messages in the chunks that lie wholly before byte ``cut`` (from the intact file)."""
    count = 0
    with open(mcap_path, "rb") as handle:
        summary = make_reader(handle).get_summary()
        assert summary is not None
        for index in summary.chunk_indexes:
            if index.chunk_start_offset + index.chunk_length <= cut:
                handle.seek(index.chunk_start_offset + 9)
                chunk = Chunk.read(ReadDataStream(handle))
                count += sum(isinstance(r, Message) for r in breakup_chunk(chunk))
    return count


def test_truncated_bag_reads_complete_chunks_and_recovers(tmp_path: Path) -> None:
    original = tmp_path / "full"
    written = write_sample_bag(original, steps=400, chunk_size=8 * 1024)
    data = (original / "full_0.mcap").read_bytes()
    with open(original / "full_0.mcap", "rb") as handle:
        chunk_indexes = make_reader(handle).get_summary().chunk_indexes
    boundary = chunk_indexes[3].chunk_start_offset  # exactly between two chunks' records
    first_chunk_cut = chunk_indexes[0].chunk_start_offset + 1  # inside the first chunk: no message
    cuts = [int(0.3 * len(data)), int(0.7 * len(data)), len(data) - 5, boundary, first_chunk_cut]
    for cut in cuts:
        bag = tmp_path / f"cut{cut}"
        shutil.copytree(original, bag)
        (bag / f"cut{cut}_0.mcap").write_bytes(data[:cut])
        (bag / "full_0.mcap").unlink()
        # the copied metadata.yaml still names full_0.mcap: the reader falls back to *.mcap
        reader = BagReader(bag)
        assert reader.truncated
        assert reader.files[0].file_size == cut
        assert reader.valid_bytes + reader.lost_bytes == cut
        expected = complete_chunk_message_count(original / "full_0.mcap", cut)
        got = list(reader.messages())
        assert len(got) == expected
        assert [(m.topic, m.log_time_ns, m.publish_time_ns, m.sequence, m.data) for m in got] == [
            (w[0], w[1], w[2], w[3], w[4]) for w in written[:expected]
        ]
        assert sum(c for _, c in reader.topics().values()) == expected

        report = recover(bag)
        assert report.truncated and report.lost_bytes == cut - report.valid_bytes
        assert report.message_count == expected and report.previous_message_count == len(written)
        info = load_metadata(bag)
        assert info["message_count"] == expected
        assert info["relative_file_paths"] == [f"cut{cut}_0.mcap"]
        counts = {t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]}
        assert counts == {t: sum(1 for w in written[:expected] if w[0] == t) for t in TOPICS}
        if expected:
            assert info["starting_time"]["nanoseconds_since_epoch"] == written[0][1]
            assert info["duration"]["nanoseconds"] == written[expected - 1][1] - written[0][1]

        # repairing gives a complete MCAP that an indexed reader (mcap_ros2) opens
        repaired = recover(bag, repair_mcap=True)
        assert repaired.repaired and repaired.message_count == expected
        again = BagReader(bag)
        assert not again.truncated
        assert [m.data for m in again.messages()] == [w[4] for w in written[:expected]]
        independent = list(read_ros2_messages(str(bag / f"cut{cut}_0.mcap")))
        assert [(m.channel.topic, m.log_time_ns, m.sequence_count) for m in independent] == [
            (w[0], w[1], w[3]) for w in written[:expected]
        ]


def test_killed_recorder_leaves_consistent_bag(tmp_path: Path) -> None:
    """SIGKILL a process that is recording; metadata.yaml never claims more than the file."""
    bag = tmp_path / "killed"
    script = textwrap.dedent(
        f"""
        import itertools
        from auv_bag import BagWriter
        writer = BagWriter({str(bag)!r}, chunk_size=4096, metadata_interval_s=0.0)
        writer.add_topic("/clock", "rosgraph_msgs/msg/Clock")
        writer.add_topic("/auv/imu", "sensor_msgs/msg/Imu")
        clock = bytes(range(16))
        imu = bytes(range(256)) + bytes(68)
        for step in itertools.count():
            t = step * 1_000_000
            writer.write("/clock", clock, t)
            writer.write("/auv/imu", imu, t)
        """
    )
    env = dict(os.environ)
    package_root = str(Path(__file__).resolve().parents[2] / "auv_sil")
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [package_root, env.get("PYTHONPATH")]))
    process = subprocess.Popen([sys.executable, "-c", script], env=env)
    try:
        deadline = time.monotonic() + 60.0
        count = 0
        while time.monotonic() < deadline:
            try:
                count = load_metadata(bag)["message_count"]
            except (OSError, TypeError, KeyError, yaml.YAMLError):
                count = 0
            if count >= 20000:
                break
            assert process.poll() is None, "recorder died on its own"
            time.sleep(0.05)
        assert count >= 20000, "recorder did not get going before the deadline"
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=30)
    info = load_metadata(bag)
    reader = BagReader(bag)
    assert reader.truncated
    topics = reader.topics()
    for entry in info["topics_with_message_count"]:
        assert entry["message_count"] <= topics[entry["topic_metadata"]["name"]].message_count
    # what was read is a gap-free prefix: sequences 1..n per topic, log times in order
    last: dict[str, int] = {}
    previous_time = -1
    for message in reader.messages():
        assert message.sequence == last.get(message.topic, 0) + 1
        last[message.topic] = message.sequence
        assert message.log_time_ns >= previous_time
        previous_time = message.log_time_ns
    assert abs(last["/clock"] - last["/auv/imu"]) <= 1
    report = recover(bag)
    assert report.topic_counts == {t: i.message_count for t, i in topics.items()}
    assert load_metadata(bag)["message_count"] == sum(last.values())


def test_metadata_is_rewritten_while_recording(tmp_path: Path) -> None:
    bag = tmp_path / "live"
    with BagWriter(bag, chunk_size=2048, metadata_interval_s=0.0) as writer:
        writer.add_topic("/clock", "rosgraph_msgs/msg/Clock")
        assert load_metadata(bag)["message_count"] == 0
        for step in range(500):
            writer.write("/clock", serialize_message(Clock(clock=stamp(step * 1_000_000))), step * 1_000_000)
            on_disk = load_metadata(bag)["message_count"]
            assert on_disk <= step + 1
            if step % 100 == 0:  # metadata.yaml counts exactly the chunks in the file
                assert on_disk == sum(c for _, c in BagReader(bag).topics().values())
        assert load_metadata(bag)["message_count"] > 400  # several chunks already committed
        writer.flush()
        assert load_metadata(bag)["message_count"] == 500
    assert load_metadata(bag)["message_count"] == 500


# --------------------------------------------------------------------------------------
# errors
# --------------------------------------------------------------------------------------


def test_errors_are_one_line_and_name_the_file(tmp_path: Path) -> None:
    not_mcap = tmp_path / "notes.mcap"
    not_mcap.write_text("this is not an MCAP file\n", encoding="utf-8")
    with pytest.raises(NotABagError) as err:
        BagReader(not_mcap)
    assert str(not_mcap) in one_line(err.value) and "not an MCAP file" in str(err.value)

    missing = tmp_path / "no_such_bag"
    with pytest.raises(NotABagError) as err:
        BagReader(missing)
    assert str(missing) in one_line(err.value)

    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(NotABagError) as err:
        list(read_bag(empty))
    assert str(empty) in one_line(err.value)

    write_sample_bag(tmp_path / "ok", steps=5)
    data = (tmp_path / "ok" / "ok_0.mcap").read_bytes()
    for size in (0, 5, 12):
        stub = tmp_path / f"stub{size}.mcap"
        stub.write_bytes(data[:size])
        with pytest.raises(BagTruncatedError) as err:
            BagReader(stub)
        assert str(stub) in one_line(err.value)

    with pytest.raises(MissingTopicError) as err:
        list(BagReader(tmp_path / "ok").messages(["/nope"]))
    assert "/nope" in one_line(err.value) and str(tmp_path / "ok") in str(err.value)
    assert issubclass(MissingTopicError, BagError) and issubclass(NotABagError, BagError)


def test_writer_refuses_bad_input(tmp_path: Path) -> None:
    (tmp_path / "used").mkdir()
    (tmp_path / "used" / "x").write_text("x", encoding="utf-8")
    with pytest.raises(BagExistsError) as err:
        BagWriter(tmp_path / "used")
    assert str(tmp_path / "used") in one_line(err.value)
    writer = BagWriter(tmp_path / "w")
    writer.add_topic("/clock", "rosgraph_msgs/msg/Clock")
    with pytest.raises(BagWriteError):
        writer.add_topic("/x", "no_such_pkg/msg/Thing")
    with pytest.raises(BagWriteError) as err:
        writer.write("/unknown", b"\x00\x01\x00\x00", 0)
    assert "/unknown" in one_line(err.value)
    with pytest.raises(BagWriteError):
        writer.write("/clock", b"\x00\x01\x00\x00", -1)
    with pytest.raises(BagWriteError):
        writer.write("/clock", "not bytes", 0)  # type: ignore[arg-type]
    writer.write("/clock", serialize_message(Clock()), 7)
    writer.close()
    writer.close()
    with pytest.raises(BagWriteError) as err:
        writer.write("/clock", b"", 8)
    assert "closed" in one_line(err.value)
    messages = list(BagReader(tmp_path / "w").messages())
    assert [(m.log_time_ns, m.sequence) for m in messages] == [(7, 1)]


# --------------------------------------------------------------------------------------
# speed and an independent reader
# --------------------------------------------------------------------------------------


def test_write_costs_a_few_microseconds(tmp_path: Path) -> None:
    payloads = [serialize_message(m) for _, m in make_messages(3, 1_000_000)]
    topics = list(TOPICS)
    n_steps = 4000
    with BagWriter(tmp_path / "speed") as writer:
        for topic, type_name in TOPICS.items():
            writer.add_topic(topic, type_name)
        start = time.perf_counter()
        for step in range(n_steps):
            t_ns = step * 1_000_000
            for topic, raw in zip(topics, payloads):
                writer.write(topic, raw, t_ns)
        elapsed = time.perf_counter() - start
    per_write_us = elapsed / (n_steps * len(topics)) * 1e6
    # ~1.5 us on the 2-core dev machine (compression included); generous bound for CI noise
    assert per_write_us < 25.0, f"{per_write_us:.1f} us per write"


ROSBAGS_SCRIPT = textwrap.dedent(
    """
    import json, sys
    from pathlib import Path
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore, get_types_from_msg

    store = get_typestore(Stores.EMPTY)  # decode with the definitions stored in the bag
    out = []
    with Reader(Path(sys.argv[1])) as reader:
        for connection in reader.connections:
            store.register(get_types_from_msg(connection.msgdef.data, connection.msgtype))
        counts = {c.topic: c.msgcount for c in reader.connections}
        for connection, log_time, raw in reader.messages():
            try:
                msg = store.deserialize_cdr(raw, connection.msgtype)
                value = msg.header.stamp.nanosec if hasattr(msg, "header") else msg.clock.nanosec
                accel = msg.linear_acceleration.z if connection.topic == "/auv/imu" else None
                out.append([connection.topic, log_time, value, accel, None])
            except Exception as err:  # rosbags' SerdeError
                out.append([connection.topic, log_time, None, None, str(err)])
    print(json.dumps({"counts": counts, "messages": out}))
    """
)


def test_rosbags_reads_the_bag(tmp_path: Path) -> None:
    """rosbags (an independent reader) opens the bag and decodes it with its own definitions.

    rosbags is a pinned test dependency (tools/requirements.txt); the check runs it in a
    child interpreter ($ROSBAGS_PYTHON if set, else this one).
    rosbags rejects Fast-CDR's 4 trailing padding bytes after an empty float64 sequence at
    the end of a message (JointState with effort=[]): "CDR message size mismatch". rclpy,
    mcap_ros2 and rosbag2 accept those bytes; it is rosbags' strictness, not the bag.
    """
    import json

    written = write_sample_bag(tmp_path / "rb", steps=30)
    interpreter = os.environ.get("ROSBAGS_PYTHON") or sys.executable
    result = subprocess.run(
        [interpreter, "-c", ROSBAGS_SCRIPT, str(tmp_path / "rb")],
        capture_output=True, text=True, timeout=120, check=True,
    )
    report = json.loads(result.stdout)
    assert report["counts"] == {t: 30 for t in TOPICS}
    got = report["messages"]
    assert [(g[0], g[1]) for g in got] == [(w[0], w[1]) for w in written]
    for (topic, log_time, nanosec, accel, error), w in zip(got, written):
        if topic == "/auv/fins/state":
            assert error is None or "size mismatch" in error
            continue
        assert error is None, error
        assert nanosec == log_time % 1_000_000_000
        if topic == "/auv/imu":
            assert accel == w[5].linear_acceleration.z


@pytest.mark.parametrize("use_chunking", [True, False])
def test_foreign_mcap_out_of_order_and_channels_in_chunks(tmp_path: Path, use_chunking: bool) -> None:
    """A file from mcap's own writer: channels inside chunks, chunks overlapping in time."""
    from mcap.writer import CompressionType, Writer

    path = tmp_path / "foreign.mcap"
    definition = full_definition("rosgraph_msgs/msg/Clock").encode()
    expected: list[tuple[str, int, bytes]] = []
    with open(path, "wb") as handle:
        writer = Writer(handle, chunk_size=600, compression=CompressionType.LZ4, use_chunking=use_chunking)
        writer.start(profile="ros2", library="test")
        schema = writer.register_schema("rosgraph_msgs/msg/Clock", "ros2msg", definition)
        early = writer.register_channel("/early", "cdr", schema)
        late = writer.register_channel("/late", "cdr", schema)
        for k in range(60):  # /late first in the file but later in time, then /early
            t = 10_000 + 7 * k
            raw = serialize_message(Clock(clock=stamp(t)))
            writer.add_message(late, t, raw, t, sequence=k)
            expected.append(("/late", t, raw))
        for k in range(60):
            t = 10_003 + 5 * k
            raw = serialize_message(Clock(clock=stamp(t)))
            writer.add_message(early, t, raw, t, sequence=k)
            expected.append(("/early", t, raw))
        writer.finish()
    expected.sort(key=lambda e: e[1])
    got = [(m.topic, m.log_time_ns, m.data) for m in BagReader(path).messages()]
    assert got == expected
    # the same file cut short: a prefix in file order, still sorted by time
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(len(data) * 0.6)])
    reader = BagReader(cut)
    partial = [(m.topic, m.log_time_ns) for m in reader.messages()]
    assert reader.truncated and partial == sorted(partial, key=lambda e: e[1])
    assert set(partial) <= {(e[0], e[1]) for e in expected}
    assert sum(c for _, c in reader.topics().values()) == len(partial)


def test_interrupt_inside_with_block_leaves_a_complete_bag(tmp_path: Path) -> None:
    with pytest.raises(KeyboardInterrupt):
        with BagWriter(tmp_path / "ctrl_c") as writer:
            writer.add_topic("/clock", "rosgraph_msgs/msg/Clock")
            for step in range(100):
                writer.write("/clock", serialize_message(Clock(clock=stamp(step))), step)
            raise KeyboardInterrupt
    reader = BagReader(tmp_path / "ctrl_c")
    assert not reader.truncated
    assert [m.sequence for m in reader.messages()] == list(range(1, 101))
    assert load_metadata(tmp_path / "ctrl_c")["message_count"] == 100

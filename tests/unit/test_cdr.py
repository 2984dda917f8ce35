"""auv_bag.cdr against rclpy's own serialization: every encoder read back by rclpy equal
to the typed message (and of the same size), every decoder bit for bit, on random values (a second implementation of the same layout)."""
from __future__ import annotations

import random

import pytest

rclpy_ser = pytest.importorskip('rclpy.serialization')
from auv_bag import cdr  # noqa: E402
from auv_stab_msgs.msg import ControllerState, FinRateCommand, WaveElevation  # noqa: E402
from geometry_msgs.msg import PoseWithCovarianceStamped, TwistWithCovarianceStamped, WrenchStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402

ser, deser = rclpy_ser.serialize_message, rclpy_ser.deserialize_message
RNG = random.Random(7)
STAMPS = [0, 1, 999_999_999, 1_000_000_000, 123_456_789_012, 2 ** 31 * 1_000_000_000 - 1]


def _r(n):
    return [RNG.uniform(-1e3, 1e3) for _ in range(n)]


def _same(data, msg):
    """Our bytes are the message: same size, and rclpy reads them back equal to ``msg``.
    (Padding bytes are not compared: rclpy leaves them uninitialised.)"""
    assert isinstance(data, bytes)
    assert len(data) == len(ser(msg))
    assert deser(data, type(msg)) == msg


def _stamp(msg_stamp, t_ns):
    msg_stamp.sec, msg_stamp.nanosec = divmod(t_ns, 1_000_000_000)


def _same_bytes(data, msg):
    """Our bytes are ``serialize_message(msg)`` byte for byte (NaN bit patterns too), but
    for the alignment padding after ``header.frame_id``, which rclpy leaves uninitialised:
    both buffers get it zeroed before the comparison."""
    ref = bytearray(ser(msg))
    ours = bytearray(data)
    assert len(ours) == len(ref)
    end = 16 + int.from_bytes(ref[12:16], 'little')  # stamp, frame_id length, frame_id + NUL
    start = 4 + ((end - 4 + 7) // 8) * 8  # the float64 fields that follow
    ref[end:start] = ours[end:start] = bytes(start - end)
    assert ours == ref


def _header(frame_id):
    from std_msgs.msg import Header
    return Header(frame_id=frame_id)


def _twist_covariance_msg(t_ns, frame_id, twist, cov):
    m = TwistWithCovarianceStamped()
    _stamp(m.header.stamp, t_ns)
    m.header.frame_id = frame_id
    lin, ang = m.twist.twist.linear, m.twist.twist.angular
    lin.x, lin.y, lin.z, ang.x, ang.y, ang.z = twist
    m.twist.covariance = cov
    return m


def _pose_covariance_msg(t_ns, frame_id, pose, cov):
    m = PoseWithCovarianceStamped()
    _stamp(m.header.stamp, t_ns)
    m.header.frame_id = frame_id
    p, o = m.pose.pose.position, m.pose.pose.orientation
    p.x, p.y, p.z, o.x, o.y, o.z, o.w = pose
    m.pose.covariance = cov
    return m


@pytest.mark.parametrize('t_ns', STAMPS)
def test_odometry_encoder_and_decoder(t_ns):
    enc = cdr.odometry_encoder('world', 'base_link')
    pose, twist = _r(7), _r(6)
    m = Odometry()
    _stamp(m.header.stamp, t_ns)
    m.header.frame_id, m.child_frame_id = 'world', 'base_link'
    p, o = m.pose.pose.position, m.pose.pose.orientation
    p.x, p.y, p.z, o.x, o.y, o.z, o.w = pose
    lin, ang = m.twist.twist.linear, m.twist.twist.angular
    lin.x, lin.y, lin.z, ang.x, ang.y, ang.z = twist
    data = enc.encode(t_ns, pose, twist)
    _same(data, m)
    # decode a message that also has non-zero covariances and other frame names
    m.header.frame_id, m.child_frame_id = 'odom_ned_x', 'b'
    m.pose.covariance = _r(36)
    m.twist.covariance = _r(36)
    t, pose2, twist2 = cdr.decode_odometry(ser(m))
    assert (t, list(pose2), list(twist2)) == (t_ns, pose, twist)


@pytest.mark.parametrize('t_ns', STAMPS)
def test_imu_encoder_and_decoder(t_ns):
    enc = cdr.imu_encoder('base_link')
    q, w, a = _r(4), _r(3), _r(3)
    m = Imu()
    _stamp(m.header.stamp, t_ns)
    m.header.frame_id = 'base_link'
    m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w = q
    m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = w
    m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = a
    _same(enc.encode(t_ns, q, w, a), m)
    m.header.frame_id = 'imu_link_long_name'
    m.orientation_covariance = _r(9)
    m.angular_velocity_covariance = _r(9)
    t, q2, w2, a2 = cdr.decode_imu(ser(m))
    assert (t, list(q2), list(w2), list(a2)) == (t_ns, q, w, a)


@pytest.mark.parametrize('names', [('fin1', 'fin2', 'fin3', 'fin4'), ('a', 'bb', 'ccc'), ()])
def test_joint_state_encoder_and_decoder(names):
    n = len(names)
    enc = cdr.joint_state_encoder(names, 'base_link')
    pos, vel = _r(n), _r(n)
    m = JointState()
    _stamp(m.header.stamp, 5_000_000)
    m.header.frame_id = 'base_link'
    m.name, m.position, m.velocity, m.effort = list(names), pos, vel, [0.0] * n
    _same(enc.encode(5_000_000, pos, vel), m)
    m.effort = []  # a driver that sends no effort
    t, names2, pos2, vel2 = cdr.decode_joint_state(ser(m))
    assert (t, names2, list(pos2), list(vel2)) == (5_000_000, names, pos, vel)
    m.velocity = []  # a driver that sends positions only
    assert cdr.decode_joint_state(ser(m))[3] == ()


def test_wrench_fin_rate_elevation_clock_state():
    t_ns = 42_001_000_000
    w = _r(6)
    m = WrenchStamped()
    _stamp(m.header.stamp, t_ns)
    m.header.frame_id = 'base_link'
    f, tq = m.wrench.force, m.wrench.torque
    f.x, f.y, f.z, tq.x, tq.y, tq.z = w
    _same(cdr.wrench_encoder().encode(t_ns, w), m)
    assert cdr.decode_wrench(ser(m)) == (t_ns, tuple(w))

    rate = _r(4)
    c = FinRateCommand()
    _stamp(c.header.stamp, t_ns)
    c.header.frame_id = 'base_link'
    c.rate = rate
    _same(cdr.fin_rate_encoder().encode(t_ns, rate), c)
    assert cdr.decode_fin_rate(ser(c)) == (t_ns, tuple(rate))

    e = WaveElevation()
    _stamp(e.header.stamp, t_ns)
    e.header.frame_id = 'world'
    e.elevation = 0.25
    _same(cdr.elevation_encoder().encode(t_ns, [0.25]), e)

    k = Clock()
    _stamp(k.clock, t_ns)
    _same(cdr.clock_encoder().encode(t_ns), k)
    assert cdr.decode_clock(ser(k)) == t_ns == cdr.stamp_ns(ser(m))

    s = ControllerState()
    _stamp(s.header.stamp, t_ns)
    s.header.frame_id = 'base_link'
    vals = _r(6)
    s.mode, s.disturbance, s.fault = 2, 1, 5
    (s.sliding_surface_roll, s.sliding_surface_pitch, s.reaching_gain_roll, s.reaching_gain_pitch,
     s.righting_moment_roll, s.righting_moment_pitch) = vals
    s.saturated, s.input_fault = True, False
    enc = cdr.controller_state_encoder()
    for name, value in (('mode', 2), ('disturbance', 1), ('fault', 5), ('saturated', 1), ('input_fault', 0)):
        enc.set_byte(name, value)
    _same(enc.encode(t_ns, vals), s)


@pytest.mark.parametrize('frame_id', ['', 'w', 'base_link', 'a_frame_name_of_odd_len'])
def test_elevation_and_controller_state_decoders(frame_id):
    """The decoders the report reads /waves/elevation and /controller/state with, against
    rclpy, for frame names that shift every later field's alignment."""
    t_ns = 3_000_000_007
    e = WaveElevation()
    _stamp(e.header.stamp, t_ns)
    e.header.frame_id = frame_id
    e.elevation = RNG.uniform(-3.0, 3.0)
    assert cdr.decode_elevation(ser(e)) == (t_ns, e.elevation)

    s = ControllerState()
    _stamp(s.header.stamp, t_ns)
    s.header.frame_id = frame_id
    vals = _r(6)
    (s.sliding_surface_roll, s.sliding_surface_pitch, s.reaching_gain_roll, s.reaching_gain_pitch,
     s.righting_moment_roll, s.righting_moment_pitch) = vals
    s.mode, s.disturbance, s.fault = 1, 2, 200
    s.saturated, s.input_fault = False, True
    t, values, flags = cdr.decode_controller_state(ser(s))
    assert (t, list(values), flags) == (t_ns, vals, (1, 2, 0, 1, 200))


@pytest.mark.parametrize('names', [('fin1', 'fin2', 'fin3', 'fin4'), ('a', 'bb', 'ccc'), ()])
def test_joint_state_effort_decoder(names):
    n = len(names)
    m = JointState()
    _stamp(m.header.stamp, 9_000_000)
    m.header.frame_id = 'base_link'
    m.name, m.position, m.velocity, m.effort = list(names), _r(n), _r(n), _r(n)
    t, names2, pos, vel, effort = cdr.decode_joint_state_effort(ser(m))
    assert (t, names2, list(pos), list(vel), list(effort)) == (9_000_000, names, list(m.position),
                                                                list(m.velocity), list(m.effort))
    m.effort = []
    assert cdr.decode_joint_state_effort(ser(m))[4] == ()
    assert cdr.decode_joint_state_effort(ser(m))[:4] == cdr.decode_joint_state(ser(m))


@pytest.mark.parametrize('frame_id', ['', 'b', 'ab', 'abc', 'base_link'])
@pytest.mark.parametrize('names', [(), ('a',), ('ab',), ('abc',), ('a', 'bb', 'ccc')])
def test_joint_state_decoders_with_empty_sequences_at_every_alignment(frame_id, names):
    """An empty float64[] has no alignment padding (Fast CDR aligns elements, not the
    count), so the sequences after it start right after its count, wherever that falls."""
    n = max(len(names), 1)
    for pos, vel, eff in (([], [], _r(n)), ([], _r(n), []), (_r(n), [], _r(n)), ([], [], [])):
        m = JointState()
        m.header.frame_id, m.name = frame_id, list(names)
        m.position, m.velocity, m.effort = pos, vel, eff
        data = ser(m)
        assert cdr.decode_joint_state_effort(data)[1:] == (names, tuple(pos), tuple(vel), tuple(eff))
        assert cdr.decode_joint_state(data)[1:] == (names, tuple(pos), tuple(vel))


NAN = float('nan')
INVALID_PING_COV = [-1.0] + [0.0] * 35  # a DVL ping without bottom lock: covariance[0] = -1


@pytest.mark.parametrize('t_ns', STAMPS)
def test_twist_covariance_encoder_and_decoder(t_ns):
    enc = cdr.twist_covariance_encoder('base_link')
    twist, cov = _r(6), _r(36)
    m = _twist_covariance_msg(t_ns, 'base_link', twist, cov)
    data = enc.encode(t_ns, twist, cov)
    _same(data, m)
    _same_bytes(data, m)
    assert cdr.decode_twist_covariance(data) == (t_ns, tuple(twist), tuple(cov))
    # rclpy's bytes, with other frame names (every alignment of the float64 fields)
    for frame_id in ('', 'b', 'dvl_link', 'a_frame_name_of_odd_len'):
        m.header.frame_id = frame_id
        assert cdr.decode_twist_covariance(ser(m)) == (t_ns, tuple(twist), tuple(cov))


def test_twist_covariance_invalid_ping_nan_bit_for_bit():
    """An invalid ping (NaN twist, covariance[0] = -1) round-trips bit for bit."""
    t_ns = 12_345_000_000
    twist = [NAN] * 6
    data = cdr.twist_covariance_encoder().encode(t_ns, twist, INVALID_PING_COV)
    _same_bytes(data, _twist_covariance_msg(t_ns, 'base_link', twist, INVALID_PING_COV))
    t, twist2, cov2 = cdr.decode_twist_covariance(data)
    assert t == t_ns and all(v != v for v in twist2) and cov2 == tuple(INVALID_PING_COV)


@pytest.mark.parametrize('t_ns', STAMPS)
def test_pose_covariance_encoder_and_decoder(t_ns):
    enc = cdr.pose_covariance_encoder('world')
    pose, cov = _r(7), _r(36)
    m = _pose_covariance_msg(t_ns, 'world', pose, cov)
    data = enc.encode(t_ns, pose, cov)
    _same(data, m)
    _same_bytes(data, m)
    assert cdr.decode_pose_covariance(data) == (t_ns, tuple(pose), tuple(cov))
    for frame_id in ('', 'b', 'odom', 'a_frame_name_of_odd_len'):
        m.header.frame_id = frame_id
        assert cdr.decode_pose_covariance(ser(m)) == (t_ns, tuple(pose), tuple(cov))


def test_pose_covariance_depth_convention_bit_for_bit():
    """The /auv/depth message: z = -depth, covariance[14] its variance, the unmeasured
    variables' variances -1; NaN where a sensor has no value, bit for bit."""
    t_ns = 7_250_000_000
    cov = [0.0] * 36
    for i in (0, 7, 21, 28, 35):
        cov[i] = -1.0
    cov[14] = 0.01 ** 2
    for pose in ([0.0, 0.0, -12.5, 0.0, 0.0, 0.0, 1.0], [0.0, 0.0, NAN, 0.0, 0.0, 0.0, 1.0]):
        data = cdr.pose_covariance_encoder().encode(t_ns, pose, cov)
        _same_bytes(data, _pose_covariance_msg(t_ns, 'world', pose, cov))
        t, pose2, cov2 = cdr.decode_pose_covariance(data)
        assert (t, cov2) == (t_ns, tuple(cov)) and repr(pose2) == repr(tuple(pose))


def test_covariance_encoder_templates_start_as_a_default_message():
    """Before any group is set: the default-constructed message (identity orientation)."""
    _same_bytes(cdr.pose_covariance_encoder().encode(0), PoseWithCovarianceStamped(header=_header('world')))
    _same_bytes(cdr.twist_covariance_encoder('dvl_link').encode(0), TwistWithCovarianceStamped(header=_header('dvl_link')))


def test_type_hashes_are_the_installed_types():
    """The layouts are those of these type versions; if a .msg changes, its hash does, and
    the report decodes that topic with rclpy instead (auv_bag.series)."""
    from auv_bag.msgdefs import type_description_hash
    assert len(cdr.TYPE_HASHES) == 10
    for type_name, pinned in cdr.TYPE_HASHES.items():
        assert type_description_hash(type_name) == pinned, type_name


def test_little_endian_check():
    assert cdr.is_little_endian(cdr.clock_encoder().encode(1))
    assert not cdr.is_little_endian(b'\x00\x00\x00\x00' + b'\x00' * 8)  # CDR_BE
    assert not cdr.is_little_endian(b'\x00')


def test_encoder_reuse_does_not_leak_between_messages():
    enc = cdr.wrench_encoder()
    a = enc.encode(1, [1.0] * 6)
    b = enc.encode(2, [2.0] * 6)
    assert cdr.decode_wrench(a) == (1, (1.0,) * 6) and cdr.decode_wrench(b) == (2, (2.0,) * 6)


@pytest.mark.parametrize('decoder', [cdr.decode_odometry, cdr.decode_imu, cdr.decode_joint_state,
                                     cdr.decode_wrench, cdr.decode_fin_rate, cdr.decode_joint_state_effort,
                                     cdr.decode_elevation, cdr.decode_controller_state,
                                     cdr.decode_twist_covariance, cdr.decode_pose_covariance])
def test_truncated_bytes_give_one_line_error(decoder):
    with pytest.raises(cdr.CdrError, match='are not a serialized'):
        decoder(b'\x00\x01\x00\x00' + b'\x00' * 10)


@pytest.mark.parametrize('decoder, encoder, n', [(cdr.decode_twist_covariance, cdr.twist_covariance_encoder, 6),
                                                 (cdr.decode_pose_covariance, cdr.pose_covariance_encoder, 7)])
def test_covariance_decoders_refuse_a_message_cut_anywhere(decoder, encoder, n):
    """One byte short of a whole message, or cut in the covariance: the one-line CdrError
    naming the type."""
    data = encoder().encode(1_000_000, [1.0] * n, [2.0] * 36)
    for cut in (len(data) - 1, len(data) - 8 * 18, 20):
        with pytest.raises(cdr.CdrError, match=r'^geometry_msgs/\w+: \d+ bytes are not a serialized ') as err:
            decoder(data[:cut])
        assert '\n' not in str(err.value)


def test_stamp_reads_either_byte_order_and_refuses_short_bytes():
    t_ns = 7_000_000_123
    le = cdr.clock_encoder().encode(t_ns)
    be = b'\x00\x00\x00\x00' + (7).to_bytes(4, 'big') + (123).to_bytes(4, 'big')  # CDR_BE encapsulation
    assert cdr.stamp_ns(le) == cdr.stamp_ns(be) == t_ns
    with pytest.raises(cdr.CdrError, match='shorter than a CDR time stamp'):
        cdr.stamp_ns(le[:11])


def test_odometry_columns_equal_the_per_message_decoder():
    """``odometry_columns`` (the bag statistics' array read) gives the stamps and orientations
    of ``decode_odometry`` bit for bit, and None for messages of different layouts."""
    enc = cdr.odometry_encoder('world', 'base_link')
    raws = [enc.encode(t_ns, _r(7), _r(6)) for t_ns in [*STAMPS, *range(0, 5_000_000, 1_000_000)]]
    stamps, quat = cdr.odometry_columns(raws)
    for k, raw in enumerate(raws):
        t, pose, _ = cdr.decode_odometry(raw)
        assert int(stamps[k]) == t
        assert tuple(quat[k]) == tuple(pose[3:7])
    other = cdr.odometry_encoder('odom', 'base_link').encode(7, _r(7), _r(6))  # another frame id
    assert cdr.odometry_columns([*raws, other]) is None
    assert cdr.odometry_columns([]) is None
    assert cdr.odometry_columns([raws[0][:10]]) is None

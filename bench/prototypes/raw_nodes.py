"""Prototype for docs/performance.md (not used by the bench or the nodes): the real nodes, with their typed subscriptions swapped for raw ones
decoded with struct into light objects (the callbacks are the nodes' own, unchanged)."""
import struct
import sys
from types import SimpleNamespace as NS

from builtin_interfaces.msg import Time

_u32 = struct.Struct('<I').unpack_from
_stamp = struct.Struct('<iI').unpack_from


def _al(off, n):  # CDR alignment, relative to the 4-byte encapsulation header
    return 4 + ((off - 4 + n - 1) // n) * n


def _header(data):
    sec, nsec = _stamp(data, 4)
    off = _al(12, 4)
    n = _u32(data, off)[0]
    return Time(sec=sec, nanosec=nsec), off + 4 + n


def _skip_string(data, off):
    off = _al(off, 4)
    return off + 4 + _u32(data, off)[0]


def odom(data):
    stamp, off = _header(data)
    off = _skip_string(data, off)  # child_frame_id
    off = _al(off, 8)
    px, py, pz, ox, oy, oz, ow = struct.unpack_from('<7d', data, off)
    off += 56 + 36 * 8
    lx, ly, lz, ax, ay, az = struct.unpack_from('<6d', data, off)
    return NS(header=NS(stamp=stamp), pose=NS(pose=NS(position=NS(x=px, y=py, z=pz),
                                                     orientation=NS(x=ox, y=oy, z=oz, w=ow))),
              twist=NS(twist=NS(linear=NS(x=lx, y=ly, z=lz), angular=NS(x=ax, y=ay, z=az))))


def imu(data):
    stamp, off = _header(data)
    off = _al(off, 8)
    ox, oy, oz, ow = struct.unpack_from('<4d', data, off)
    off += 32 + 72
    wx, wy, wz = struct.unpack_from('<3d', data, off)
    return NS(header=NS(stamp=stamp), orientation=NS(x=ox, y=oy, z=oz, w=ow), angular_velocity=NS(x=wx, y=wy, z=wz))


def _f64seq(data, off):
    off = _al(off, 4)
    n = _u32(data, off)[0]
    off += 4
    if n:
        off = _al(off, 8)
    return list(struct.unpack_from(f'<{n}d', data, off)), off + 8 * n


def joints(data):
    stamp, off = _header(data)
    off = _al(off, 4)
    count = _u32(data, off)[0]
    off += 4
    for _ in range(count):
        off = _skip_string(data, off)
    pos, off = _f64seq(data, off)
    vel, off = _f64seq(data, off)
    return NS(header=NS(stamp=stamp), position=pos, velocity=vel)


def wrench(data):
    stamp, off = _header(data)
    off = _al(off, 8)
    fx, fy, fz, tx, ty, tz = struct.unpack_from('<6d', data, off)
    return NS(header=NS(stamp=stamp), wrench=NS(force=NS(x=fx, y=fy, z=fz), torque=NS(x=tx, y=ty, z=tz)))


class _Rate(list):
    def tolist(self):
        return list(self)


def fin_cmd(data):
    stamp, off = _header(data)
    off = _al(off, 8)
    return NS(header=NS(stamp=stamp), rate=_Rate(struct.unpack_from('<4d', data, off)))


def rawify(app):
    from auv_plant.rosio import QOS_LOCKSTEP
    from auv_stab_msgs.msg import FinRateCommand
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Imu, JointState
    dec = {Odometry: odom, Imu: imu, JointState: joints, WrenchStamped: wrench, FinRateCommand: fin_cmd}
    node = app.node
    for sub in list(node.subscriptions):
        d = dec.get(sub.msg_type)
        if d is None:
            continue
        cb, topic, mt = sub.callback, sub.topic_name, sub.msg_type
        node.destroy_subscription(sub)
        new = node.create_subscription(mt, topic, lambda data, cb=cb, d=d: cb(d(data)), QOS_LOCKSTEP, raw=True)
        for attr in ('sub_cmd', 'sub_wrench', 'sub_odom'):
            if getattr(app, attr, None) is sub:
                setattr(app, attr, new)
    app.spinner.refresh()
    return app


def main(role):
    from auv_plant.rosio import run_node
    if role == 'waves':
        from auv_waves.wave_node import WaveNode as C
    elif role == 'controller':
        from auv_controller.controller_node import ControllerNode as C
    else:
        from auv_plant.plant_node import PlantNode as C
    return run_node(lambda: rawify(C()), None)

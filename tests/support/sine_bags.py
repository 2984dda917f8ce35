"""Synthetic bags with known sinusoids (phi = A sin(w t), theta = B sin(w t), whole periods):
the analytic cases of the report and plot tests."""
from __future__ import annotations

import json
import math
import pathlib

from auv_bag import BagWriter
from auv_sil.analysis.provenance import CUSTOM_DATA_KEY
from auv_sil.sim.scenario import Scenario

DEG = 180.0 / math.pi
DT = 0.01  # s, sample period of the synthetic bags
W = math.pi  # rad/s, period 2 s
TRANSIENT = 1.0  # s
DURATION = 8.99  # s: the window 1.00 .. 8.99 s is exactly 4 periods (800 samples)

# ---------------------------------------------------------------------- synthetic bags
def odometry(t: float, phi: float, theta: float):
    """nav_msgs/Odometry at sim time t with the NED/FRD attitude (phi, theta, psi = 0)."""
    from auv_core.frames import euler_ned_to_quaternion_enu
    from nav_msgs.msg import Odometry

    m = Odometry()
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(int(round(t * 1e9)), 1_000_000_000)
    m.header.frame_id = 'world'
    m.child_frame_id = 'base_link'
    q = euler_ned_to_quaternion_enu(phi, theta, 0.0)
    o = m.pose.pose.orientation
    o.x, o.y, o.z, o.w = (float(v) for v in q)
    m.pose.pose.position.z = -5.0
    m.twist.twist.linear.x = 1.832
    return m

def write_sine_bag(bag: pathlib.Path, *, roll_amp_deg: float, pitch_amp_deg: float, scenario: Scenario | None,
                   duration: float = DURATION, dt: float = DT, extra_topics: bool = False,
                   chunk_size: int = 512 * 1024, topics: tuple[str, ...] = ('/auv/odom',)) -> pathlib.Path:
    """A bag with /auv/odom (and optionally the other bench topics) of phi = A sin(W t),
    theta = B sin(W t); the scenario (if given) in custom_data, as the recorder would store it."""
    from rclpy.serialization import serialize_message

    custom = {CUSTOM_DATA_KEY: json.dumps(scenario.to_mapping())} if scenario is not None else None
    n = int(round(duration / dt)) + 1
    a, b = math.radians(roll_amp_deg), math.radians(pitch_amp_deg)
    with BagWriter(bag, custom_data=custom, chunk_size=chunk_size) as w:
        for topic, type_name in (('/auv/odom', 'nav_msgs/msg/Odometry'),):
            if topic in topics:
                w.add_topic(topic, type_name)
        if extra_topics:
            from auv_stab_msgs.msg import ControllerState, FinRateCommand, WaveElevation
            from geometry_msgs.msg import WrenchStamped
            from sensor_msgs.msg import JointState
            for topic, type_name in (('/auv/fins/state', 'sensor_msgs/msg/JointState'),
                                     ('/auv/fins/cmd', 'auv_stab_msgs/msg/FinRateCommand'),
                                     ('/controller/state', 'auv_stab_msgs/msg/ControllerState'),
                                     ('/waves/elevation', 'auv_stab_msgs/msg/WaveElevation'),
                                     ('/waves/wrench', 'geometry_msgs/msg/WrenchStamped')):
                w.add_topic(topic, type_name)
        for k in range(n):
            t = k * dt
            ns = int(round(t * 1e9))
            if '/auv/odom' in topics:
                w.write('/auv/odom', serialize_message(odometry(t, a * math.sin(W * t), b * math.sin(W * t))), ns)
            if extra_topics:
                js = JointState()
                js.header.stamp.sec, js.header.stamp.nanosec = divmod(ns, 1_000_000_000)
                js.name = ['fin1', 'fin2', 'fin3', 'fin4']
                js.position = [0.1 * math.sin(W * t) * (i + 1) for i in range(4)]
                js.velocity = [0.1 * W * math.cos(W * t) * (i + 1) for i in range(4)]
                js.effort = [0.0] * 4
                w.write('/auv/fins/state', serialize_message(js), ns)
                fc = FinRateCommand()
                fc.header.stamp = js.header.stamp
                fc.rate = [0.1 * W * math.cos(W * t) * (i + 1) for i in range(4)]
                w.write('/auv/fins/cmd', serialize_message(fc), ns)
                cs = ControllerState()
                cs.header.stamp = js.header.stamp
                cs.mode = 2
                cs.sliding_surface_roll, cs.sliding_surface_pitch = math.sin(W * t), -math.sin(W * t)
                cs.reaching_gain_roll, cs.reaching_gain_pitch = 0.04 + 0.001 * t, 0.01 + 0.002 * t
                cs.saturated = k % 2 == 0
                cs.fault = k % 3
                w.write('/controller/state', serialize_message(cs), ns)
                el = WaveElevation()
                el.header.stamp = js.header.stamp
                el.elevation = 0.5 * math.cos(1.3 * t)
                w.write('/waves/elevation', serialize_message(el), ns)
                wr = WrenchStamped()
                wr.header.stamp = js.header.stamp
                wr.wrench.force.y, wr.wrench.torque.x = 100.0 * math.sin(t), 10.0 * math.cos(t)
                w.write('/waves/wrench', serialize_message(wr), ns)
    return bag

def sine_scenario(mode: str, **kw) -> Scenario:
    return Scenario.from_mapping({'mode': mode, 'duration_s': DURATION, 'transient_s': TRANSIENT, **kw})

AMPS = {'off': (10.0, 2.0), 'roll_only': (2.0, 2.0), 'integrated': (1.0, 0.5)}  # (roll, pitch) amplitude, deg

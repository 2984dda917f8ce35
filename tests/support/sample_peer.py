"""Test peers that stand in for the plant or the controller on the contract topics.

- :class:`ImuInjector` plays the plant for a real controller node: it publishes
  ``/auv/imu`` and ``/auv/fins/state`` samples with matching stamps (the controller's
  ``sample`` trigger needs both; with ``model_terms`` paper/full also ``/auv/odom``), optionally NaN / infinite ones, and records every
  ``/auv/fins/cmd`` and ``/controller/state`` it gets back.
- :class:`CommandPeer` plays the controller (and the wave node) for a real plant node: it
  answers each ``/auv/fins/state`` stamped t_k with a ``/auv/fins/cmd`` and/or a
  ``/waves/wrench`` stamped t_k from a policy, or stays silent to provoke a lockstep timeout.

Both run in the test process on a context of their own; ``spin(dt)`` drives them.
QoS and topic names are the bench's own (``auv_io``). Frames: ROS topics are
REP-103 (ENU world, FLU body); the helpers take the controller's FRD angles and convert.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence

import rclpy
from auv_core.frames import euler_ned_to_quaternion_enu
from auv_io.contract import FIN_NAMES, QOS_LOCKSTEP, TOPICS
from auv_io.spin import ns_to_stamp, stamp_to_ns
from auv_stab_msgs.msg import ControllerState, FinRateCommand
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile
from sensor_msgs.msg import Imu, JointState

__all__ = ['ImuInjector', 'CommandPeer']


class _Peer:
    def __init__(self, name: str) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin(self, dt: float) -> None:
        """Serve callbacks for up to ``dt`` s."""
        self.executor.spin_once(timeout_sec=dt)

    def now_ns(self) -> int:
        """The peer's node clock (system time: use_sim_time is false), ns."""
        return self.node.get_clock().now().nanoseconds

    def close(self) -> None:
        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


class ImuInjector(_Peer):
    """Publishes IMU and fin-state samples; records the controller's commands and state.

    ``cmds[t_ns]`` is the (4,) fin rate command (rad/s) stamped t_ns; ``states[t_ns]`` the
    ``(input_fault, fault)`` of the ControllerState stamped t_ns; ``order`` the stamps of
    the commands in arrival order.
    """

    def __init__(self, sensor_qos: QoSProfile = QOS_LOCKSTEP) -> None:
        """``sensor_qos``: of the samples it publishes (a driver's sensor QoS, e.g. best effort)."""
        super().__init__('imu_injector')
        node = self.node
        self.pub_imu = node.create_publisher(Imu, TOPICS['imu'], sensor_qos)
        self.pub_fins = node.create_publisher(JointState, TOPICS['fins_state'], sensor_qos)
        self.pub_odom = node.create_publisher(Odometry, TOPICS['odom'], sensor_qos)
        self.pub_wrench = node.create_publisher(WrenchStamped, TOPICS['wrench'], sensor_qos)
        self.cmds: dict[int, list[float]] = {}
        self.states: dict[int, tuple[bool, int]] = {}
        self.order: list[int] = []
        self.sub_cmd = node.create_subscription(FinRateCommand, TOPICS['fins_cmd'], self._on_cmd, QOS_LOCKSTEP)
        self.sub_state = node.create_subscription(ControllerState, TOPICS['controller_state'], self._on_state,
                                                  QOS_LOCKSTEP)

    def _on_cmd(self, msg: FinRateCommand) -> None:
        t = stamp_to_ns(msg.header.stamp)
        self.cmds[t] = [float(r) for r in msg.rate]
        self.order.append(t)

    def _on_state(self, msg: ControllerState) -> None:
        self.states[stamp_to_ns(msg.header.stamp)] = (bool(msg.input_fault), int(msg.fault))

    def matched(self, *, fins: bool = True) -> bool:
        """The controller reads our samples and we read its outputs."""
        return (self.pub_imu.get_subscription_count() >= 1
                and (not fins or self.pub_fins.get_subscription_count() >= 1)
                and self.sub_cmd.get_publisher_count() >= 1 and self.sub_state.get_publisher_count() >= 1)

    def publish_imu(self, t_ns: int, *, phi: float = 0.0, theta: float = 0.0,
                    pqr: Sequence[float] = (0.0, 0.0, 0.0), fault: str | None = None) -> None:
        """One IMU sample: roll ``phi``, pitch ``theta`` (rad, FRD), body rates ``pqr`` (rad/s, FRD).

        ``fault``: None, ``'nan_orientation'`` (quaternion all NaN) or ``'inf_rate'`` (p = +inf).
        """
        msg = Imu()
        ns_to_stamp(t_ns, msg.header.stamp)
        msg.header.frame_id = 'base_link'
        qx, qy, qz, qw = (float(v) for v in euler_ned_to_quaternion_enu(phi, theta, 0.0))
        if fault == 'nan_orientation':
            qx = qy = qz = qw = math.nan
        o = msg.orientation
        o.x, o.y, o.z, o.w = qx, qy, qz, qw
        p, q, r = pqr
        if fault == 'inf_rate':
            p = math.inf
        msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = p, -q, -r  # FRD -> FLU
        self.pub_imu.publish(msg)

    def publish_odom(self, t_ns: int, *, v: float = 0.0, w: float = 0.0, r: float = 0.0) -> None:
        """One odometry sample with body sway v, heave w (m/s) and yaw rate r (rad/s), FRD."""
        msg = Odometry()
        ns_to_stamp(t_ns, msg.header.stamp)
        msg.header.frame_id, msg.child_frame_id = 'world', 'base_link'
        msg.pose.pose.orientation.w = 1.0
        lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
        lin.x, lin.y, lin.z = 1.832, -v, -w  # FRD -> FLU
        ang.z = -r
        self.pub_odom.publish(msg)

    def publish_wrench(self, t_ns: int, wrench: Sequence[float]) -> None:
        """One wave wrench [X Y Z K M N] (N, N m), FRD."""
        msg = WrenchStamped()
        ns_to_stamp(t_ns, msg.header.stamp)
        msg.header.frame_id = 'base_link'
        f, m = msg.wrench.force, msg.wrench.torque
        x, y, z, k, mm, n = (float(v) for v in wrench)
        f.x, f.y, f.z, m.x, m.y, m.z = x, -y, -z, k, -mm, -n  # FRD -> FLU
        self.pub_wrench.publish(msg)

    def stream(self, seconds: float, *, phi: float, alpha: Sequence[float],
               extra: Callable[[int], None] | None = None, period_s: float = 0.01) -> None:
        """A driver on wall time: an IMU sample (roll ``phi``) and a fin state (angles
        ``alpha``, rates 0) every ``period_s`` for ``seconds``, stamped with the node clock,
        plus ``extra(now_ns)`` each time; callbacks are served in between."""
        end = time.monotonic() + seconds
        next_pub = 0.0
        while time.monotonic() < end:
            if time.monotonic() >= next_pub:
                next_pub = time.monotonic() + period_s
                now = self.now_ns()
                self.publish_imu(now, phi=phi)
                self.publish_fins(now, alpha, [0.0] * 4)
                if extra is not None:
                    extra(now)
            self.spin(max(0.0, min(period_s, next_pub - time.monotonic())))

    def publish_fins(self, t_ns: int, alpha: Sequence[float], omega: Sequence[float], *,
                     fault: str | None = None) -> None:
        """One fin state (rad, rad/s, fins 1..4); ``fault='nan'`` makes fin 1's angle NaN."""
        msg = JointState()
        ns_to_stamp(t_ns, msg.header.stamp)
        msg.header.frame_id = 'base_link'
        msg.name = list(FIN_NAMES)
        pos = [float(a) for a in alpha]
        if fault == 'nan':
            pos[0] = math.nan
        msg.position = pos
        msg.velocity = [float(w) for w in omega]
        msg.effort = [0.0] * 4
        self.pub_fins.publish(msg)


class CommandPeer(_Peer):
    """Answers the plant's fin state of t_k with ``command(k)`` and ``wrench(k)`` (None: stay silent).

    ``fins[t_ns] = (alpha (4,), omega (4,))`` records every fin state the plant published.
    """

    def __init__(self, tc_ns: int, *, command: Callable[[int], Sequence[float] | None] | None = None,
                 wrench: Callable[[int], Sequence[float] | None] | None = None) -> None:
        super().__init__('command_peer')
        node = self.node
        self.tc_ns = tc_ns
        self.command, self.wrench = command, wrench
        self.pub_cmd = node.create_publisher(FinRateCommand, TOPICS['fins_cmd'], QOS_LOCKSTEP) \
            if command is not None else None
        self.pub_wrench = node.create_publisher(WrenchStamped, TOPICS['wrench'], QOS_LOCKSTEP) \
            if wrench is not None else None
        self.fins: dict[int, tuple[list[float], list[float]]] = {}
        self.sub_fins = node.create_subscription(JointState, TOPICS['fins_state'], self._on_fins, QOS_LOCKSTEP)
        self.last_reply_ns: int | None = None

    def _on_fins(self, msg: JointState) -> None:
        t = stamp_to_ns(msg.header.stamp)
        self.fins[t] = ([float(a) for a in msg.position], [float(w) for w in msg.velocity])
        k = t // self.tc_ns
        replied = False
        if self.pub_cmd is not None:
            rate = self.command(k)
            if rate is not None:
                cmd = FinRateCommand()
                ns_to_stamp(t, cmd.header.stamp)
                cmd.header.frame_id = 'base_link'
                cmd.rate = [float(r) for r in rate]
                self.pub_cmd.publish(cmd)
                replied = True
        if self.pub_wrench is not None:
            w = self.wrench(k)
            if w is not None:
                m = WrenchStamped()
                ns_to_stamp(t, m.header.stamp)
                m.header.frame_id = 'base_link'
                f, tq = m.wrench.force, m.wrench.torque
                f.x, f.y, f.z, tq.x, tq.y, tq.z = (float(v) for v in w)
                self.pub_wrench.publish(m)
                replied = True
        if replied:
            self.last_reply_ns = t

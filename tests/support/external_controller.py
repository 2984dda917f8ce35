"""A controller node that uses none of the bench's controller code: rclpy and the message
types only, as a user's own node (in any language) would be. It speaks the controller's side
of the lockstep contract (docs/reference/graph.md, "An external controller"):

- subscribe to /auv/imu (sensor_msgs/Imu) and /auv/fins/state (sensor_msgs/JointState),
  reliable;
- for every sample time t_k, once both have arrived, publish one auv_stab_msgs/FinRateCommand
  stamped t_k on /auv/fins/cmd (reliable).

Its law: fin rates against the roll rate, w_i = -K p for all four fins (the roll pattern of
docs/reference/conventions.md); REP-103 FLU angular velocity x = FRD roll rate p. Exit on SIGINT/SIGTERM.

Usage: python external_controller.py [GAIN]
"""
from __future__ import annotations

import signal
import sys

import rclpy
from auv_stab_msgs.msg import FinRateCommand
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState


class External(Node):
    def __init__(self, gain: float) -> None:
        super().__init__('my_stabiliser')
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        self.gain = gain
        self.imu: dict[tuple[int, int], float] = {}
        self.fins: set[tuple[int, int]] = set()
        self.pub = self.create_publisher(FinRateCommand, '/auv/fins/cmd', qos)
        self.create_subscription(Imu, '/auv/imu', self.on_imu, qos)
        self.create_subscription(JointState, '/auv/fins/state', self.on_fins, qos)
        self.sent = 0

    def on_imu(self, msg: Imu) -> None:
        key = (msg.header.stamp.sec, msg.header.stamp.nanosec)
        self.imu[key] = msg.angular_velocity.x  # FLU roll rate = FRD p
        self.maybe_step(key, msg.header.stamp)

    def on_fins(self, msg: JointState) -> None:
        key = (msg.header.stamp.sec, msg.header.stamp.nanosec)
        self.fins.add(key)
        self.maybe_step(key, msg.header.stamp)

    def maybe_step(self, key: tuple[int, int], stamp) -> None:
        if key in self.imu and key in self.fins:
            p = self.imu.pop(key)
            self.fins.discard(key)
            u = -self.gain * p
            cmd = FinRateCommand()
            cmd.header.stamp = stamp
            cmd.header.frame_id = 'base_link'
            cmd.rate = [u, u, u, u]
            self.pub.publish(cmd)
            self.sent += 1


def main() -> int:
    gain = float(sys.argv[1]) if len(sys.argv) > 1 else 2.0
    rclpy.init()
    node = External(gain)
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    print('READY external controller', flush=True)
    try:
        while not stop:
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        print(f'SENT {node.sent}', flush=True)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())

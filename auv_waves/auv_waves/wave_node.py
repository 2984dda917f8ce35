"""Wave node: the ITTC long-crested sea and its wrench on the hull, one reply per plant state.

On every ``/auv/odom`` (stamped t_k) it computes the wave wrench W_k from t_k, the
vehicle's position and body velocity and the backward-difference acceleration
(``auv_waves.motion``), exactly as the in-process engine does, and publishes
``/waves/wrench`` (body FLU, REP-103) and ``/waves/elevation`` stamped t_k.
Run alone: ``tools/ros2run auv_waves wave_node --ros-args --params-file auv_waves/config/waves.yaml``.
"""
from __future__ import annotations

from collections.abc import Mapping

import sys

from auv_core.frames import frd_flu6, ned_enu3, quaternion_enu_to_euler_ned
from auv_bag import cdr
from auv_io.contract import QOS_LOCKSTEP, TOPICS
from auv_io.errors import ParamError
from auv_io.lifecycle import run_node, stop_requested
from auv_io.params import declare, declare_clock_source, declare_field, parse_counts
from auv_core.timing import Lockstep
from auv_io.spin import LeanSpinner, StampClock, WaitReporter, inputs_waited_for, wait_for_matches
from auv_stab_msgs.msg import WaveElevation
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import QoSProfile

from auv_waves.loads import HullWaveLoads
from auv_waves.motion import BackwardDifference
from auv_waves.params import WaveError, WaveParams

__all__ = ['WaveNode', 'declare_wave_params', 'main']


#: ROS parameter name -> WaveParams field, for the fields the wave node exposes (defaults,
#: units, ranges and sources are the fields' own, auv_core.spec).
WAVE_PARAMETERS = {
    'H13': 'H13', 'T1': 'T1', 'n_components': 'n_components', 'seed': 'seed',
    'encounter_deg': 'encounter_deg', 'speed': 'speed', 'heading_deg': 'heading_deg',
    'moment_arms': 'moment_arms', 'phase_reference': 'phase_reference',
    'depth_reference': 'depth_reference', 'nominal_depth_m': 'nominal_depth',
    'relative_velocity': 'relative_velocity', 'relative_acceleration': 'relative_acceleration',
    'C_D': 'C_D', 'C_M': 'C_M', 'hull_radius': 'R', 'hull_length': 'L',
}


def declare_wave_params(node: Node) -> dict[str, object]:
    """Declare the wave parameters (descriptors from ``WaveParams``' specs) and return them as
    a WaveParams mapping (``T1 = 0`` on the ROS side is None: 3.86 sqrt(H13))."""
    return {field: declare_field(node, WaveParams, field, name=name) for name, field in WAVE_PARAMETERS.items()}


class WaveNode:
    """Thin adapter: odometry (ENU/FLU) -> core (NED/FRD) -> wrench (FLU) and elevation."""

    def __init__(self, *, node_name: str = 'waves', topics: Mapping[str, str] = TOPICS,
                 lockstep_qos: QoSProfile = QOS_LOCKSTEP) -> None:
        """``topics``: contract key -> topic name (default: the contract's; ``--ros-args -r``
        remaps on top); ``lockstep_qos``: the QoS of its topics in the SIL lockstep."""
        node = Node(node_name)
        self.topics = dict(TOPICS) | dict(topics)
        self.node = node
        values = declare_wave_params(node)
        rate = declare_field(node, Lockstep, 'control_rate_hz', description='lockstep rate 1/Tc (must match '
                             'the plant)')
        self.startup_timeout = declare(node, 'startup_timeout_s', 30.0, 'wait for readers before the first reply',
                                       unit='s', low=0.0, high=3600.0)
        self.required = parse_counts(declare(node, 'required_subscribers', [''],
                                             'TOPIC=COUNT readers to wait for before the first reply'),
                                     'required_subscribers')
        try:
            self.params = WaveParams.from_mapping(values)
        except WaveError as err:
            raise ParamError(str(err)) from err
        self.tc = 1.0 / rate
        self.tc_ns = int(round(1e9 / rate))
        self.loads = HullWaveLoads(self.params, self.tc)
        self.motion = BackwardDifference(self.tc)
        self.pub_wrench = node.create_publisher(WrenchStamped, self.topics['wrench'], lockstep_qos)
        self.pub_elev = node.create_publisher(WaveElevation, self.topics['elevation'], lockstep_qos)
        # Taken as serialized bytes and decoded with struct (auv_bag.cdr); replies encoded
        # into templates. Same numbers as the typed path, a fraction of its cost.
        self.sub_odom = node.create_subscription(Odometry, self.topics['odom'], self._on_odom, lockstep_qos, raw=True)
        self.clock = StampClock(node, declare_clock_source(node))
        self.spinner = LeanSpinner(node)
        self.enc_wrench = cdr.wrench_encoder('base_link')
        self.enc_elev = cdr.elevation_encoder('world')
        self._matched = not self.required
        self.replies = 0

    def _on_odom(self, data: bytes) -> None:
        if not self._matched:
            wait_for_matches(self.node, {self.topics['wrench']: self.pub_wrench, self.topics['elevation']: self.pub_elev},
                             self.required, {}, {}, self.startup_timeout)
            self._matched = True
        t_ns, (px, py, pz, qx, qy, qz, qw), twist = cdr.decode_odometry(data)
        self.clock.set(t_ns)
        t = round(t_ns / self.tc_ns) * self.tc  # t_k = k Tc, as the engine computes it
        phi, theta, psi = quaternion_enu_to_euler_ned((qx, qy, qz, qw))
        eta = [*ned_enu3((px, py, pz)), phi, theta, psi]  # ENU -> NED
        nu = list(frd_flu6(twist))  # body FLU -> FRD
        wrench, zeta = self.loads.wrench_and_elevation(t, eta, nu, self.motion.update(nu))
        w = wrench.tolist()
        self.pub_wrench.publish(self.enc_wrench.encode(t_ns, frd_flu6(w)))  # FRD -> FLU
        self.pub_elev.publish(self.enc_elev.encode(t_ns, (zeta,)))
        self.replies += 1

    def run(self) -> int:
        """Reply to every odometry message until a stop signal."""
        spin = self.spinner.spin_once
        report = WaitReporter(self.node)
        while not stop_requested():
            spin(0.1)
            if not self.replies:
                report(lambda: inputs_waited_for(self.node))
        return 0


def main(args: list[str] | None = None) -> int:
    """Entry point (``ros2 run auv_waves wave_node``)."""
    return run_node(WaveNode, args)


if __name__ == '__main__':
    sys.exit(main())

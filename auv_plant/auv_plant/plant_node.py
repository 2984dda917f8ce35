"""Plant node: integrates NPS AUV II and its fins, owns the simulated clock, runs the lockstep.

Lockstep protocol (docs/reference/conventions.md and docs/reference/graph.md), per control period k:

1. publish ``/auv/odom`` (ground truth), ``/auv/imu``, ``/auv/fins/state`` stamped t_k, the DVL
   pings and depth readings released at t_k (``/auv/dvl``, ``/auv/depth``: realistic sensors
   only, stamped at their measurement), then ``/clock`` = t_k. What the IMU, fin state, DVL
   and depth carry is the sensed state (``auv_plant.sensing.Sensing``): the true state with
   ``sensors: ideal`` (the seed), the sensor models with ``sensors: realistic``;
2. wait until it holds the ``/auv/fins/cmd`` and the ``/waves/wrench`` stamped t_k (each
   node replies to the state of t_k; the controller's feedforward uses the wrench of
   t_{k-1}, so no sequential hop is added);
3. integrate t_k -> t_{k+1} with both held (``auv_plant.model.Plant.step``).

A missing input within ``lockstep_timeout_s`` stops the run with one line naming it
(``on_timeout: stop``), or holds the last one (``on_timeout: hold``). Before the first step
the node waits, up to ``startup_timeout_s``, until every topic in
``required_subscribers`` has that many matched readers and every input has a writer, so no
message is published to nobody. Run alone: ``tools/ros2run auv_plant plant_node``.
"""
from __future__ import annotations

from collections.abc import Mapping

import math
import sys
import time

from auv_stab_msgs.msg import FinRateCommand
from geometry_msgs.msg import PoseWithCovarianceStamped, TwistWithCovarianceStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState

from auv_core.actuator import ActuatorParams
from auv_plant.fin_actuator import FinEncoderParams
from auv_core.fins import FinParams
from auv_plant.sensing import Sensing, SensingParams, SensorMode, sensing_fields
from auv_plant.sensors import DepthParams, DvlParams, ImuParams, twist_covariance_flu
from auv_waves.params import WaveError, WaveParams
from auv_waves.sea import sea_from_params
from auv_core.frames import frd_flu3, frd_flu6, ned_enu3, quaternion_enu_from_euler_ned
from auv_plant.model import Plant, PlantParams
from auv_core.errors import CoreError
from auv_core.vehicle import InitialCondition, Lockstep, VehicleParams, check_lockstep
from auv_bag import cdr
from auv_io.contract import FIN_NAMES, QOS_LOCKSTEP, TOPICS
from auv_io.errors import ParamError, StartupError
from auv_io.lifecycle import run_node, stop_requested
from auv_io.params import declare, declare_field, parse_counts
from auv_io.spin import LeanSpinner, StampClock, WaitReporter, wait_for_matches
from auv_io.status import status

__all__ = ['PlantNode', 'main']


class PlantNode:
    """Thin adapter: ROS parameters -> PlantParams; Plant state -> messages; messages -> inputs."""

    def __init__(self, *, node_name: str = 'plant', topics: Mapping[str, str] = TOPICS,
                 lockstep_qos: QoSProfile = QOS_LOCKSTEP) -> None:
        """``topics``: contract key -> topic name (default: the contract's; ``--ros-args -r``
        remaps on top); ``lockstep_qos``: the QoS of its topics in the SIL lockstep."""
        node = Node(node_name)
        self.topics = dict(TOPICS) | dict(topics)
        self.node = node
        d = lambda *a, **k: declare(node, *a, **k)  # noqa: E731
        deg = 180.0 / math.pi
        # The plant's own numbers come from its cores' typed parameters (auv_core.spec);
        # only the node's run-time knobs (timeouts, what to wait for) are declared here.
        rate = declare_field(node, Lockstep, 'control_rate_hz')
        h = declare_field(node, PlantParams, 'h', name='plant_step_s')
        self.duration = declare_field(node, Lockstep, 'duration_s')
        initial = InitialCondition(**{name: declare_field(node, InitialCondition, name)
                                      for name in ('depth_m', 'initial_roll_deg', 'initial_pitch_deg')})
        half = d('hull_half_height_m', 0.5, "hull half-height (the wave model's R)", unit='m', low=0.01, high=10.0)
        if initial.depth_m <= half:
            raise ParamError(f'depth_m = {initial.depth_m:g}: allowed > hull_half_height_m = {half:g} (m; a '
                             f'shallower hull breaks the surface)')
        speed = declare_field(node, VehicleParams, 'U0', name='speed')
        actuator = ActuatorParams(
            time_constant=declare_field(node, ActuatorParams, 'time_constant', name='actuator.time_constant_s'),
            stuck_fin=declare_field(node, ActuatorParams, 'stuck_fin', name='actuator.stuck_fin'),
            mode=declare_field(node, ActuatorParams, 'mode', name='actuator.mode'),
            angle_max=declare_field(node, ActuatorParams, 'angle_max', name='actuator.angle_max_deg', scale=deg,
                                    unit='deg'),
            rate_max=declare_field(node, ActuatorParams, 'rate_max', name='actuator.rate_max_deg_s', scale=deg,
                                   unit='deg/s'),
            accel_max=declare_field(node, ActuatorParams, 'accel_max', name='actuator.accel_max_deg_s2',
                                    scale=deg, unit='deg/s^2'))
        self.lockstep_timeout = d('lockstep_timeout_s', 5.0, 'wait for a fin command / wave wrench',
                                  unit='s', low=0.001, high=3600.0)
        self.startup_timeout = d('startup_timeout_s', 30.0, 'wait for the graph before the first step',
                                 unit='s', low=0.0, high=3600.0)
        self.on_timeout = d('on_timeout', 'stop', 'what a missing lockstep input does',
                            choices=['stop', 'hold'])
        self.wait_waves = d('lockstep_waves', True, 'wait for /waves/wrench each step (false: zero wave load)')
        self.wait_cmd = d('lockstep_controller', True, 'wait for /auv/fins/cmd each step (false: zero command)')
        self.progress_s = d('progress_interval_s', 0.0, 'print a progress line every this much sim time '
                            '(0: never)', unit='s', low=0.0, high=1.0e6)
        steady_lift = declare_field(node, FinParams, 'steady_lift', name='fins.steady_lift')
        sensing = self._declare_sensing(rate)
        required = d('required_subscribers', [''], 'TOPIC=COUNT readers to wait for before step 0')
        self.required = parse_counts(required, 'required_subscribers')

        try:
            check_lockstep(rate, h)
            params = PlantParams(vehicle=VehicleParams(U0=speed), fins=FinParams(steady_lift=steady_lift),
                                 actuator=actuator, h=h).validate()
            sensing.validate(1.0 / rate)
        except CoreError as err:
            raise ParamError(str(err)) from err
        self.tc = 1.0 / rate
        self.tc_ns = int(round(1e9 / rate))
        self.plant = Plant(params, eta0=initial.eta0())
        self.g = params.vehicle.g
        self.realistic = sensing.mode is SensorMode.REALISTIC
        sea = None
        if self.realistic:  # the DVL's orbital velocity and the depth sensor's wave head
            try:
                waves = WaveParams(**self._sea_fields, speed=speed, rho=params.vehicle.rho, g=params.vehicle.g)
                waves.validate()
            except WaveError as err:
                raise ParamError(str(err)) from err
            sea = sea_from_params(waves)
        self.sensing = Sensing(sensing, tick=self.tc, seed=self._seed, sea=sea)
        self.dvl_angular_variance = sensing.dvl.angular_variance
        self.depth_variance = sensing.depth.noise_std ** 2

        qos = lockstep_qos
        self.pub_clock = node.create_publisher(Clock, self.topics['clock'], qos)
        self.pub_imu = node.create_publisher(Imu, self.topics['imu'], qos)
        self.pub_odom = node.create_publisher(Odometry, self.topics['odom'], qos)
        self.pub_fins = node.create_publisher(JointState, self.topics['fins_state'], qos)
        if self.realistic:
            self.pub_dvl = node.create_publisher(TwistWithCovarianceStamped, self.topics['dvl'], qos)
            self.pub_depth = node.create_publisher(PoseWithCovarianceStamped, self.topics['depth'], qos)
            self.enc_dvl = cdr.twist_covariance_encoder('base_link')
            self.enc_depth = cdr.pose_covariance_encoder('world')
        self._cmd: dict[int, tuple[float, ...]] = {}
        self._wrench: dict[int, list[float]] = {}
        # Inputs are taken as serialized bytes and decoded with struct (auv_bag.cdr): the
        # typed path would build a whole Python message per take to read a stamp and 4 or 6
        # numbers.
        self.sub_cmd = node.create_subscription(FinRateCommand, self.topics['fins_cmd'], self._on_cmd, qos, raw=True)
        self.sub_wrench = node.create_subscription(WrenchStamped, self.topics['wrench'], self._on_wrench, qos,
                                                   raw=True)
        # The plant is the clock's source: with use_sim_time its own sim clock is set directly
        # from each step time it publishes on /clock, not by taking its own message back over
        # DDS (a delivery and a take per step).
        self.clock = StampClock(node, 'stamps')
        self.spinner = LeanSpinner(node)
        # Outputs are encoded into per-topic templates (auv_bag.cdr), filled every step.
        self.enc_odom = cdr.odometry_encoder('world', 'base_link')
        self.enc_imu = cdr.imu_encoder('base_link')
        self.enc_fins = cdr.joint_state_encoder(FIN_NAMES, 'base_link')
        self.enc_clock = cdr.clock_encoder()

    def _declare_sensing(self, rate: float) -> SensingParams:
        """Declare the sensor models' parameters (``sensors``, ``imu.*``, ``dvl.*``,
        ``depth.*``, ``encoder.*``: specs from the cores) and the sea the DVL and the depth
        sensor see (``sea.*``, as the wave node's; ``seed`` also seeds the sensor noise).
        The IMU and the encoder report at the control rate (not declared)."""
        node = self.node
        mode = declare_field(node, SensingParams, 'mode', name='sensors')
        parts: dict[str, dict[str, object]] = {'imu': {'rate_hz': rate}, 'dvl': {}, 'depth': {},
                                               'encoder': {'rate_hz': rate}}
        for name, (cls, fld) in sensing_fields().items():
            parts[name.split('.')[0]][fld] = declare_field(node, cls, fld, name=name)
        self._seed = declare_field(node, WaveParams, 'seed', description='scenario seed: the sensor '
                                   'noise streams and the sea of the DVL and depth sensor (as the wave node\'s)')
        self._sea_fields = {fld: declare_field(node, WaveParams, fld, name=f'sea.{fld}')
                            for fld in ('H13', 'T1', 'n_components', 'encounter_deg', 'heading_deg')}
        self._sea_fields['seed'] = self._seed
        return SensingParams(mode=mode, imu=ImuParams(**parts['imu']), dvl=DvlParams(**parts['dvl']),
                             depth=DepthParams(**parts['depth']), encoder=FinEncoderParams(**parts['encoder']))

    # ------------------------------------------------------------------ inputs
    def _on_cmd(self, data: bytes) -> None:
        t_ns, rate = cdr.decode_fin_rate(data)
        self._cmd[t_ns] = rate

    def _on_wrench(self, data: bytes) -> None:
        t_ns, wrench = cdr.decode_wrench(data)
        self._wrench[t_ns] = list(frd_flu6(wrench))  # body FLU (REP-103) -> FRD (the core's frame)

    # ------------------------------------------------------------------ outputs
    def publish_state(self, t_ns: int) -> None:
        """Publish odometry (the wave node's input, the longest reply), fin state and IMU (the
        controller steps on the later of the two), then the clock."""
        p = self.plant
        x = p.state_list()
        n, e, d, phi, theta, psi, u, v, w, pr, qr, rr = x[:12]
        sensed = self.sensing.sense(t_ns // self.tc_ns, x)
        quat = quaternion_enu_from_euler_ned(phi, theta, psi)
        ang = frd_flu3((pr, qr, rr))  # body FRD -> FLU
        self.pub_odom.publish(self.enc_odom.encode(t_ns, ned_enu3((n, e, d)) + quat,  # NED -> ENU
                                                   frd_flu3((u, v, w)) + ang))
        self.pub_fins.publish(self.enc_fins.encode(t_ns, sensed.fin_angle, sensed.fin_rate))
        accel = self._specific_force(phi, theta, u, v, w, pr, qr, rr)  # not modelled: the true one
        if self.realistic:
            quat = quaternion_enu_from_euler_ned(*sensed.euler)
            ang = frd_flu3(sensed.rates)
        self.pub_imu.publish(self.enc_imu.encode(t_ns, quat, ang, frd_flu3(accel)))
        for ping in sensed.dvl:  # body FRD -> FLU, with its covariance
            self.pub_dvl.publish(self.enc_dvl.encode(
                ping.stamp_ns, frd_flu3(ping.velocity) + (0.0, 0.0, 0.0),
                twist_covariance_flu(ping.covariance, self.dvl_angular_variance) if ping.valid
                else [-1.0] + [0.0] * 35))
        for reading in sensed.depth:  # position z = -depth (ENU up); only z is measured
            cov = [0.0] * 36
            cov[0] = cov[7] = cov[21] = cov[28] = cov[35] = -1.0
            cov[14] = self.depth_variance
            self.pub_depth.publish(self.enc_depth.encode(
                reading.stamp_ns, (0.0, 0.0, -reading.depth, 0.0, 0.0, 0.0, 1.0), cov))
        self.pub_clock.publish(self.enc_clock.encode(t_ns))
        self.clock.set(t_ns)

    def _specific_force(self, phi, theta, u, v, w, p, q, r) -> tuple[float, float, float]:
        """Accelerometer reading at the origin, body FRD (m/s^2): v_dot + omega x v - R^T g."""
        a = self.plant.mean_acceleration.tolist()
        g = self.g
        sphi, cphi, sth, cth = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
        return (a[0] + q * w - r * v + g * sth,
                a[1] + r * u - p * w - g * cth * sphi,
                a[2] + p * v - q * u - g * cth * cphi)

    # ------------------------------------------------------------------ the loop
    def _wait_inputs(self, t_ns: int) -> tuple[list[float], list[float]]:
        need_cmd, need_w = self.wait_cmd, self.wait_waves
        deadline = time.monotonic() + (self.startup_timeout if t_ns == 0 else self.lockstep_timeout)
        spin = self.spinner.spin_once
        report = WaitReporter(self.node) if t_ns == 0 else None  # the first step: say what it waits for
        while (need_cmd and t_ns not in self._cmd) or (need_w and t_ns not in self._wrench):
            if report is not None:
                report(lambda: 'the first ' + ' and '.join(n for n, need, box in (
                    ('/auv/fins/cmd', need_cmd, self._cmd), ('/waves/wrench', need_w, self._wrench))
                    if need and t_ns not in box) + f' (stamped t = 0, start-up timeout {self.startup_timeout:g} s)')
            left = deadline - time.monotonic()
            if left <= 0.0:
                missing = [name for name, need, box in (('/auv/fins/cmd', need_cmd, self._cmd),
                                                        ('/waves/wrench', need_w, self._wrench))
                           if need and t_ns not in box]
                if self.on_timeout == 'hold' and t_ns > 0:
                    self.node.get_logger().warn(
                        f'no {" and ".join(missing)} for t = {t_ns * 1e-9:.3f} s within '
                        f'{self.lockstep_timeout:g} s; holding the last input', once=True)
                    break
                raise StartupError(f'plant: no {" and ".join(missing)} stamped t = {t_ns * 1e-9:.3f} s within '
                                   f'{self.lockstep_timeout if t_ns else self.startup_timeout:g} s '
                                   f'(lockstep_timeout_s); stopping')
            if stop_requested():
                raise KeyboardInterrupt
            spin(min(left, 0.1))
        cmd = self._cmd.pop(t_ns, None) if need_cmd else [0.0] * 4
        wrench = self._wrench.pop(t_ns, None) if need_w else [0.0] * 6
        if cmd is None:
            cmd = self._last_cmd
        if wrench is None:
            wrench = self._last_wrench
        self._last_cmd, self._last_wrench = cmd, wrench
        return cmd, wrench

    def run(self) -> int:
        """Wait for the graph, then run the lockstep until ``duration_s`` (0: forever)."""
        node = self.node
        subs_needed = {self.topics['fins_cmd']: 1 if self.wait_cmd else 0, self.topics['wrench']: 1 if self.wait_waves else 0}
        pubs = {self.topics[k]: getattr(self, 'pub_' + k) for k in ('clock', 'imu', 'odom')}
        pubs[self.topics['fins_state']] = self.pub_fins
        if self.realistic:
            pubs[self.topics['dvl']] = self.pub_dvl
            pubs[self.topics['depth']] = self.pub_depth
        wait_for_matches(node, pubs, self.required,
                         {self.topics['fins_cmd']: self.sub_cmd, self.topics['wrench']: self.sub_wrench}, subs_needed,
                         self.startup_timeout, spin=self.spinner.spin_once)
        self._last_cmd, self._last_wrench = [0.0] * 4, [0.0] * 6
        n_steps = int(round(self.duration / self.tc)) if self.duration > 0 else -1
        log = node.get_logger()
        log.info(f'lockstep start: Tc = {self.tc * 1e3:g} ms, {n_steps if n_steps >= 0 else "unbounded"} steps')
        wall0 = time.monotonic()
        self._cpu0 = time.process_time()
        next_progress = self.progress_s
        k = 0
        tc, tc_ns = self.tc, self.tc_ns
        try:
            while n_steps < 0 or k < n_steps:
                if stop_requested():
                    raise KeyboardInterrupt
                t_ns = k * tc_ns
                self.publish_state(t_ns)
                cmd, wrench = self._wait_inputs(t_ns)
                self.plant.step(cmd, wrench, tc)
                k += 1
                if self.progress_s > 0 and k * tc >= next_progress - 1e-12:
                    wall = time.monotonic() - wall0
                    status(f'PROGRESS sim_s={k * tc:.3f} wall_s={wall:.3f} rtf={k * tc / max(wall, 1e-9):.3f}')
                    next_progress += self.progress_s
            # The final state t_N, so that the record covers the whole duration.
            self.publish_state(k * tc_ns)
            wall = time.monotonic() - wall0
        except KeyboardInterrupt:
            wall = time.monotonic() - wall0
            status(f'STOPPED steps={k} sim_s={k * tc:.3f} (stop signal)')
            return 0
        status(f'DONE steps={k} sim_s={k * tc:.3f} wall_s={wall:.3f} rtf={k * tc / max(wall, 1e-9):.3f} '
               f'cpu_s={time.process_time() - self._cpu0:.3f}')
        return 0

def main(args: list[str] | None = None) -> int:
    """Entry point (``ros2 run auv_plant plant_node``)."""
    return run_node(PlantNode, args)


if __name__ == '__main__':
    sys.exit(main())

"""Controller node: the integrated roll/pitch sliding-mode controller on ROS topics.

Inputs: ``/auv/imu`` (attitude and body rates), ``/auv/fins/state`` (fin angles and rates),
in the paper's feedforward mode ``/waves/wrench``, and with ``model_terms`` paper or full
(the default) the body velocity v, w, r from the ``/auv/odom`` twist (ground truth in SIL, a
DVL-based odometry on a vehicle; docs/explanation/controller_findings.md), differenced over one period
exactly as the in-process engine does. Messages are taken and published as serialized CDR
(``auv_bag.cdr``). Outputs: ``/auv/fins/cmd`` and
``/controller/state``, stamped with the sample time.

Two triggers (parameter ``trigger``):

- ``sample`` (SIL): one control step per IMU sample t_k, computed as soon as the fin state
  of t_k (and, in feedforward mode, the wave wrench of t_{k-1}) is held. No lockstep
  knowledge: it simply answers each sample, so the plant's lockstep is what paces it.
- ``timer`` (a real vehicle): a timer at ``control_rate_hz`` on the node clock (wall time
  with ``use_sim_time: false``) uses the latest samples. Its topics then use the vehicle
  QoS (parameter ``qos``, default ``auto``): inputs best effort, which also matches a
  driver's best-effort sensor topics, and commands reliable, newest 10.

Input faults: a non-finite or stale (older than ``input_timeout_s``) IMU sample or fin
state, or in feedforward mode a stale wave wrench, makes the node command the safe state
(every fin back to neutral within ``safe_rate_deg_s``) and set ``input_fault`` in
``/controller/state``; it logs once per fault episode and says when it recovers.
Run alone: ``tools/ros2run auv_controller controller_node --ros-args --params-file
auv_controller/config/controller.yaml``.
"""
from __future__ import annotations

from collections.abc import Mapping

import math
import sys

from auv_core.actuator import ActuatorParams
from auv_core.fins import FinParams
from auv_core.frames import frd_flu3, frd_flu6, quaternion_enu_to_euler_ned
from auv_core.vehicle import Lockstep, VehicleParams
from auv_bag import cdr
from auv_io.contract import FIN_NAMES, QOS_LOCKSTEP, QOS_VEHICLE_IN, QOS_VEHICLE_OUT, TOPICS
from auv_io.errors import ParamError
from auv_io.lifecycle import run_node, stop_requested
from auv_io.params import declare, declare_clock_source, declare_field, parse_counts
from auv_io.spin import LeanSpinner, StampClock, WaitReporter, inputs_waited_for, wait_for_matches
from auv_stab_msgs.msg import ControllerState, FinRateCommand
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import QoSProfile
from sensor_msgs.msg import Imu, JointState

from auv_controller import registry
from auv_controller.allocation import safe_command
from auv_controller.law import Input, LawContext, Sample, make_params, param_names
from auv_controller.inputs import (FAULT_TEXT, MAX_PENDING, Fault, LatestInputs, SampleMatcher, StepInputs,
                                   VelocityDifferencer)
from auv_controller.params import ControllerError, ControllerParams, ControlMode

__all__ = ['ControllerNode', 'main']

class ControllerNode:
    """Thin adapter: IMU/JointState/Wrench (REP-103) -> core (FRD) -> FinRateCommand."""

    def __init__(self, *, node_name: str = 'controller', topics: Mapping[str, str] = TOPICS,
                 lockstep_qos: QoSProfile = QOS_LOCKSTEP) -> None:
        """``topics``: contract key -> topic name (default: the contract's; ``--ros-args -r``
        remaps on top); ``lockstep_qos``: the QoS of its topics in the SIL lockstep."""
        node = Node(node_name)
        self.topics = dict(TOPICS) | dict(topics)
        self.node = node
        d = lambda *a, **k: declare(node, *a, **k)  # noqa: E731
        core = {name: declare_field(node, ControllerParams, name)
                for name in ('mode', 'disturbance', 'model_terms')}
        law_name = d('law', 'paper_smc', 'the control law: a registered name (installed plug-ins add theirs, '
                     f'entry-point group {registry.ENTRY_POINT_GROUP}; sil laws lists them)')
        rate = declare_field(node, Lockstep, 'control_rate_hz', description='control rate 1/T (sample period '
                             'of [49])')
        self.trigger = d('trigger', 'sample', 'sample: one step per IMU sample (SIL); timer: own rate',
                         choices=['sample', 'timer'])
        qos_choice = d('qos', 'auto', 'QoS of the topics: lockstep (reliable, keep all: the SIL graph), '
                       'vehicle (inputs best effort, newest 10, matching a driver\'s sensor QoS; outputs '
                       'reliable, newest 10), auto (lockstep with trigger sample, vehicle with trigger timer)',
                       choices=['auto', 'lockstep', 'vehicle'])
        if qos_choice == 'auto':
            qos_choice = 'lockstep' if self.trigger == 'sample' else 'vehicle'
        self.qos = qos_choice
        self.input_timeout = d('input_timeout_s', 0.5, 'inputs older than this are faults', unit='s',
                               low=1e-4, high=3600.0)
        self.safe_rate = math.radians(d('safe_rate_deg_s', 60.0, 'fin rate limit of the safe state',
                                        unit='deg/s', low=0.1, high=5000.0))
        self.startup_timeout = d('startup_timeout_s', 30.0, 'wait for readers before the first command',
                                 unit='s', low=0.0, high=3600.0)
        self.required = parse_counts(d('required_subscribers', [''],
                                       'TOPIC=COUNT readers to wait for before the first command'),
                                     'required_subscribers')
        speed = declare_field(node, VehicleParams, 'U0', name='speed',
                              description='surge speed U0 of the law\'s design model (the inversion [40], [47])')
        try:
            law_cls = registry.get(law_name)
        except ControllerError as err:
            raise ParamError(str(err)) from err
        # the law's own parameters (law_params.*), declared from its typed Params
        law_values = {name: declare_field(node, law_cls.Params, name, name=f'law_params.{name}')
                      for name in param_names(law_cls)}
        deg = 180.0 / math.pi
        actuator = {
            'angle_max': declare_field(node, ActuatorParams, 'angle_max', name='actuator.angle_max_deg', scale=deg,
                                       unit='deg'),
            'rate_max': declare_field(node, ActuatorParams, 'rate_max', name='actuator.rate_max_deg_s', scale=deg,
                                      unit='deg/s'),
            'time_constant': declare_field(node, ActuatorParams, 'time_constant', name='actuator.time_constant_s')}
        try:
            # the bench's own fields (mode, disturbance, model terms, T); the paper law's own
            # constraints on them are checked with its parameters below (make_params)
            self.params = ControllerParams(T=1.0 / rate, **core)
            mode = self.params.mode
            context = LawContext(T=self.params.T, mode=ControlMode.INTEGRATED if mode is ControlMode.OFF else mode,
                                 vehicle=VehicleParams(U0=speed), fins=FinParams(), actuator=ActuatorParams(**actuator))
            law_params = make_params(law_cls, law_values, mode=context.mode, T=context.T,
                                     disturbance=self.params.disturbance, model_terms=self.params.model_terms)
            self.law_name = law_name
            # mode off: the bench's, no law is built or called (zero fin-rate commands)
            self.law = None if mode is ControlMode.OFF else law_cls(law_params, context)
            needs = frozenset() if self.law is None else law_cls.required_inputs(law_params)
            if self.law is not None:
                self.law.reset()
                # The first call of a compiled kernel loads it from numba's cache (0.3-1.5 s on
                # a loaded machine): make that call now, on a throwaway law, so that the first
                # control step on a vehicle's wall clock is not late and its inputs not stale.
                law_cls(law_params, context).step(Sample(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, (0.0,) * 4, (0.0,) * 4,
                                                         context.mode, (0.0,) * 3, (0.0,) * 3, (0.0,) * 6))
        except (ControllerError, ValueError) as err:
            raise ParamError(str(err)) from err
        self.mode = mode
        self.tc_ns = int(round(1e9 / rate))
        # what the law reads decides what the node subscribes to and waits for
        self.feedforward = Input.WAVE_WRENCH in needs
        self.coupled = Input.ODOMETRY in needs
        qos, qos_out = (lockstep_qos, lockstep_qos) if self.qos == 'lockstep' else (QOS_VEHICLE_IN, QOS_VEHICLE_OUT)
        self.pub_cmd = node.create_publisher(FinRateCommand, self.topics['fins_cmd'], qos_out)
        self.pub_state = node.create_publisher(ControllerState, self.topics['controller_state'], qos_out)
        # Inputs are taken as serialized bytes and decoded with struct (auv_bag.cdr).
        node.create_subscription(Imu, self.topics['imu'], self._on_imu, qos, raw=True)
        node.create_subscription(JointState, self.topics['fins_state'], self._on_fins, qos, raw=True)
        # Only what the configuration needs: the wave wrench in feedforward mode, the
        # odometry (ground truth in SIL) for model_terms paper / full. The realistic preset
        # needs neither: IMU and fin state only (a vehicle's drivers).
        if self.feedforward:
            node.create_subscription(WrenchStamped, self.topics['wrench'], self._on_wrench, qos, raw=True)
        if self.coupled:
            node.create_subscription(Odometry, self.topics['odom'], self._on_odom, qos, raw=True)
        self.clock = StampClock(node, declare_clock_source(node))
        self.spinner = LeanSpinner(node)
        # which samples make a step, staleness and faults: pure logic (auv_controller.inputs)
        if self.trigger == 'sample':
            self.inputs: SampleMatcher | LatestInputs = SampleMatcher(self.tc_ns, feedforward=self.feedforward,
                                                                      coupled=self.coupled)
        else:
            self.inputs = LatestInputs(feedforward=self.feedforward, coupled=self.coupled,
                                       timeout_ns=int(self.input_timeout * 1e9))
        self.velocity = VelocityDifferencer(self.params.T if self.trigger == 'sample' else None)
        self._fault = Fault.NONE
        self._matched = not self.required
        self.enc_cmd = cdr.fin_rate_encoder('base_link')
        self.enc_state = cdr.controller_state_encoder('base_link')
        self.enc_state.set_byte('mode', self.params.mode.value)
        self.enc_state.set_byte('disturbance', self.params.disturbance.value)
        self._state_values = [0.0] * 6  # s1, s2, eps1, eps2, M_roll, M_pitch
        self.steps = 0

    # ------------------------------------------------------------------ inputs
    def _on_imu(self, data: bytes) -> None:
        t_ns, quat, (wx, wy, wz), _ = cdr.decode_imu(data)
        if all(-math.inf < v < math.inf for v in quat) and any(quat):
            phi, theta, _ = quaternion_enu_to_euler_ned(quat)
        else:
            phi = theta = math.nan
        p, q, r = frd_flu3((wx, wy, wz))
        self._handle(self.inputs.add_imu(t_ns, (phi, theta, p, q, r)))

    def _on_fins(self, data: bytes) -> None:
        t_ns, names, pos, vel = cdr.decode_joint_state(data)
        if names != FIN_NAMES and len(names) == len(pos) == len(vel) and set(FIN_NAMES) <= set(names):
            index = [names.index(n) for n in FIN_NAMES]  # a driver may list the joints in any order
            pos, vel = [pos[i] for i in index], [vel[i] for i in index]
        if len(pos) != 4 or len(vel) != 4:
            pos, vel = [math.nan] * 4, [math.nan] * 4
        self._handle(self.inputs.add_fins(t_ns, (list(pos), list(vel))))

    def _on_wrench(self, data: bytes) -> None:
        t_ns, wrench = cdr.decode_wrench(data)
        self._handle(self.inputs.add_wrench(t_ns, list(frd_flu6(wrench))))

    def _on_odom(self, data: bytes) -> None:
        """Body velocity v, w, r (FRD) for ModelTerms PAPER / FULL (ground truth in SIL; a DVL
        based odometry on a vehicle)."""
        t_ns, _, twist = cdr.decode_odometry(data)
        _, v, w, _, _, r = frd_flu6(twist)
        self._handle(self.inputs.add_velocity(t_ns, (v, w, r)))

    def _handle(self, step: StepInputs | None) -> None:
        """Sample trigger: step when the matcher says a step is complete."""
        matcher = self.inputs
        if isinstance(matcher, SampleMatcher) and matcher.starved is not None:
            self.node.get_logger().error(
                f'{MAX_PENDING} IMU samples and no control step: nothing on {matcher.starved} '
                f'(mode {self.params.mode.name.lower()}, disturbance {self.params.disturbance.name.lower()}, '
                f'model_terms {self.params.model_terms.name.lower()}; model_terms measured needs no /auv/odom, '
                f'disturbance none no /waves/wrench)', once=True)
        if step is not None:
            self._step(step)

    # ------------------------------------------------------------------ stepping
    def _step(self, step: StepInputs) -> None:
        if not self._matched:
            wait_for_matches(self.node, {self.topics['fins_cmd']: self.pub_cmd,
                                         self.topics['controller_state']: self.pub_state},
                             self.required, {}, {}, self.startup_timeout)
            self._matched = True
        t_ns, fault = step.t_ns, step.fault
        self.clock.set(t_ns)
        alpha, omega = step.fins
        coupled = self.velocity.inputs(step.velocity) if self.coupled else {}
        values = self._state_values
        saturated = False
        law = self.law
        if fault == Fault.NONE and law is not None:
            phi, theta, p, q, r = step.imu
            t = self.inputs.step_time(t_ns, self.params.T) if isinstance(self.inputs, SampleMatcher) \
                else self.inputs.step_time(t_ns)
            x = Sample(t, phi, theta, p, q, r, tuple(alpha), tuple(omega), self.mode,
                       (coupled['v'], coupled['w'], step.velocity[1][2]) if coupled else None,
                       (coupled['vdot'], coupled['wdot'], coupled['rdot']) if coupled else None,
                       step.wrench if self.feedforward else None)
            try:
                out = law.step(x)
            except ControllerError:
                fault = Fault.NONFINITE_IMU
        if fault == Fault.NONE and law is None:
            rates = (0.0, 0.0, 0.0, 0.0)  # mode off: the bench's zero command
            values[:] = (0.0,) * 6
        elif fault == Fault.NONE:
            rates = out.omega_cmd
            values[:] = (out.s1, out.s2, out.eps1, out.eps2, out.M_roll_des, out.M_pitch_des)
            saturated = bool(out.saturated)
        else:
            # safe_command handles non-finite fin states itself (such a fin is commanded 0);
            # the sliding surfaces and gains keep their last values
            rates = safe_command(alpha, omega, self.safe_rate, self.params.T)
            values[4] = values[5] = 0.0
        self._report_fault(fault)
        enc = self.enc_state
        enc.set_byte('saturated', saturated)
        enc.set_byte('input_fault', fault != Fault.NONE)
        enc.set_byte('fault', int(fault))
        self.pub_cmd.publish(self.enc_cmd.encode(t_ns, rates))
        self.pub_state.publish(enc.encode(t_ns, values))
        self.steps += 1

    def _report_fault(self, fault: Fault) -> None:
        if fault == self._fault:
            return
        log = self.node.get_logger()
        if fault != Fault.NONE:
            log.error(f'input fault: {FAULT_TEXT[fault]}; commanding the fins back to neutral')
        else:
            log.info(f'inputs good again after "{FAULT_TEXT[self._fault]}"; control resumed')
        self._fault = fault

    # ------------------------------------------------------------------ timer trigger
    def _on_timer(self) -> None:
        self._step(self.inputs.take(self.node.get_clock().now().nanoseconds))

    def run(self) -> int:
        """Sample trigger: a lean loop over the subscriptions. Timer trigger: an executor."""
        report = WaitReporter(self.node)  # until the first step: what it waits for, every few seconds
        if self.trigger == 'sample':
            spin = self.spinner.spin_once
            while not stop_requested():
                spin(0.1)
                if not self.steps:
                    report(lambda: inputs_waited_for(self.node))
            return 0
        from rclpy.executors import SingleThreadedExecutor
        self.node.create_timer(self.params.T, self._on_timer)
        executor = SingleThreadedExecutor(context=self.node.context)
        executor.add_node(self.node)
        while not stop_requested():
            executor.spin_once(timeout_sec=0.1)
            if not self.steps:
                report(lambda: inputs_waited_for(self.node))
        return 0


def main(args: list[str] | None = None) -> int:
    """Entry point (``ros2 run auv_controller controller_node``)."""
    return run_node(ControllerNode, args)


if __name__ == '__main__':
    sys.exit(main())

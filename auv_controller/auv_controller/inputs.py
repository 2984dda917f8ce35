"""The controller's inputs: which samples make one control step, staleness and input faults.

Pure Python (no rclpy): the controller node decodes its messages, hands each sample to one
of these classes and steps the core with what comes back, so the matching, the staleness
rules and the fault logic are unit-tested without DDS (``tests/unit/test_controller_inputs.py``).

- :class:`SampleMatcher` (``trigger: sample``, the SIL lockstep): one step per IMU sample
  t_k, once the IMU sample, the fin state of t_k, in feedforward mode the wave wrench of
  t_{k-1} (one period of delay, as the engine), and with model terms paper / full the body
  velocity of t_k are held. Anything older than the step is dropped.
- :class:`LatestInputs` (``trigger: timer``, a vehicle on wall-clock time): the newest sample
  of each input; an input older than the timeout is a stale-input fault.
- :class:`VelocityDifferencer`: v, w and the backward differences v_dot, w_dot, r_dot over
  the last period, as ``auv_waves.motion.BackwardDifference`` computes them in the engine.

Frames: everything here is already in the core's FRD/NED convention (the node converts at
its edge with ``auv_core.frames``).
"""
from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass

__all__ = ['Fault', 'FAULT_TEXT', 'StepInputs', 'SampleMatcher', 'LatestInputs', 'VelocityDifferencer',
           'check_finite', 'MAX_PENDING']

#: Samples held while waiting for the rest of a step; beyond this an input is missing.
MAX_PENDING = 2000

Imu = tuple[float, float, float, float, float]  # phi, theta (rad), p, q, r (rad/s), FRD
Fins = tuple[list[float], list[float]]  # alpha (4,) rad, omega (4,) rad/s
Velocity = tuple[float, float, float]  # v, w (m/s), r (rad/s), FRD


class Fault(enum.IntEnum):
    """Input fault codes; the values are ``auv_stab_msgs/ControllerState``'s FAULT_* constants
    (``tests/unit/test_controller_inputs.py`` checks that they agree)."""

    NONE = 0
    NONFINITE_IMU = 1
    NONFINITE_FINS = 2
    STALE_IMU = 3
    STALE_FINS = 4
    STALE_WAVES = 5
    STALE_VELOCITY = 6


FAULT_TEXT = {
    Fault.NONFINITE_IMU: 'IMU sample is NaN or infinite',
    Fault.NONFINITE_FINS: 'fin state is NaN or infinite',
    Fault.STALE_IMU: 'no IMU sample within input_timeout_s',
    Fault.STALE_FINS: 'no fin state within input_timeout_s',
    Fault.STALE_WAVES: 'no wave wrench within input_timeout_s (feedforward mode)',
    Fault.STALE_VELOCITY: 'no /auv/odom body velocity within input_timeout_s (model_terms paper/full)',
}


def _finite(values: Sequence[float]) -> bool:
    return all(-math.inf < v < math.inf for v in values)


def check_finite(imu: Imu, fins: Fins) -> Fault:
    """NONFINITE_IMU / NONFINITE_FINS if a value is NaN or infinite, else NONE."""
    if not _finite(imu):
        return Fault.NONFINITE_IMU
    if not (_finite(fins[0]) and _finite(fins[1])):
        return Fault.NONFINITE_FINS
    return Fault.NONE


@dataclass
class StepInputs:
    """What one control step uses."""

    t_ns: int  # the step's sample time
    imu: Imu
    fins: Fins
    wrench: list[float] | None  # (6,) FRD, feedforward mode only (None: none yet, or not used)
    velocity: tuple[int, Velocity] | None  # (t_ns, (v, w, r)) for model terms paper / full
    fault: Fault


class SampleMatcher:
    """Sample trigger: collects samples by stamp and says when step t_k is complete."""

    def __init__(self, tc_ns: int, *, feedforward: bool, coupled: bool, max_pending: int = MAX_PENDING) -> None:
        self.tc_ns = tc_ns
        self.feedforward = feedforward
        self.coupled = coupled
        self.max_pending = max_pending
        self._imu: dict[int, Imu] = {}
        self._fins: dict[int, Fins] = {}
        self._wrench: dict[int, list[float]] = {}
        self._vel: dict[int, Velocity] = {}
        self.t_first: int | None = None
        #: set once when samples pile up without a step (the node logs it): what is missing
        self.starved: str | None = None

    # ------------------------------------------------------------------ samples in
    def add_imu(self, t_ns: int, imu: Imu) -> StepInputs | None:
        self._imu[t_ns] = imu
        return self._try(t_ns)

    def add_fins(self, t_ns: int, fins: Fins) -> StepInputs | None:
        self._fins[t_ns] = fins
        return self._try(t_ns)

    def add_wrench(self, t_ns: int, wrench: list[float]) -> StepInputs | None:
        """The wave wrench of t_ns (FRD); in feedforward mode it completes step t_ns + Tc."""
        if not self.feedforward:
            return None
        self._wrench[t_ns] = wrench
        return self._try(t_ns + self.tc_ns)

    def add_velocity(self, t_ns: int, vel: Velocity) -> StepInputs | None:
        if not self.coupled:
            return None
        self._vel[t_ns] = vel
        return self._try(t_ns)

    # ------------------------------------------------------------------ matching
    def _try(self, t_ns: int) -> StepInputs | None:
        if t_ns not in self._imu or t_ns not in self._fins or (self.coupled and t_ns not in self._vel):
            self._check_starved()
            return None
        if self.t_first is None:
            self.t_first = t_ns
        wrench = None
        if self.feedforward and t_ns > self.t_first:
            wrench = self._wrench.get(t_ns - self.tc_ns)
            if wrench is None:  # W_{k-1} still in flight
                self._check_starved()
                return None
        imu = self._imu.pop(t_ns)
        fins = self._fins.pop(t_ns)
        vel = (t_ns, self._vel.pop(t_ns)) if self.coupled else None
        for box in (self._imu, self._fins, self._wrench, self._vel):  # drop anything older than this step
            for key in [k for k in box if k < t_ns - self.tc_ns]:
                del box[key]
        return StepInputs(t_ns, imu, fins, wrench, vel, check_finite(imu, fins))

    def _check_starved(self) -> None:
        """Samples pile up without a step: name what is missing and drop the oldest."""
        if len(self._imu) <= self.max_pending:
            return
        missing = [name for name, box in (('fins_state', self._fins),
                                          ('odom', self._vel if self.coupled else None),
                                          ('wrench', self._wrench if self.feedforward else None))
                   if box is not None and not box]
        self.starved = ', '.join(missing) or 'a matching stamp'
        for box in (self._imu, self._fins, self._vel, self._wrench):
            while len(box) > self.max_pending // 2:
                del box[min(box)]

    def step_time(self, t_ns: int, period_s: float) -> float:
        """t = k T for step t_ns, computed as the engine computes it (bit-identical fading factor)."""
        assert self.t_first is not None
        return ((t_ns - self.t_first) // self.tc_ns) * period_s


class LatestInputs:
    """Timer trigger: the newest sample of each input, and staleness at the step time."""

    def __init__(self, *, feedforward: bool, coupled: bool, timeout_ns: int) -> None:
        self.feedforward = feedforward
        self.coupled = coupled
        self.timeout_ns = timeout_ns
        self._imu: dict[int, Imu] = {}
        self._fins: dict[int, Fins] = {}
        self._vel: dict[int, Velocity] = {}
        self._wrench: tuple[int, list[float]] | None = None
        self.t_first: int | None = None

    def add_imu(self, t_ns: int, imu: Imu) -> None:
        self._imu[t_ns] = imu

    def add_fins(self, t_ns: int, fins: Fins) -> None:
        self._fins[t_ns] = fins

    def add_wrench(self, t_ns: int, wrench: list[float]) -> None:
        self._wrench = (t_ns, wrench)

    def add_velocity(self, t_ns: int, vel: Velocity) -> None:
        if self.coupled:
            self._vel[t_ns] = vel

    def take(self, now_ns: int) -> StepInputs:
        """The inputs of a step at ``now_ns``: the newest samples, and the first fault found
        (stale IMU, stale fins, stale waves, stale velocity, then non-finite values)."""
        if self.t_first is None:
            self.t_first = now_ns
        imu_t = max(self._imu) if self._imu else None
        fin_t = max(self._fins) if self._fins else None
        timeout = self.timeout_ns
        fault = Fault.NONE
        imu = self._imu[imu_t] if imu_t is not None else (math.nan,) * 5
        fins = self._fins[fin_t] if fin_t is not None else ([0.0] * 4, [0.0] * 4)
        if imu_t is None or now_ns - imu_t > timeout:
            fault = Fault.STALE_IMU
        elif fin_t is None or now_ns - fin_t > timeout:
            fault = Fault.STALE_FINS
        wrench = None
        if self.feedforward:
            if self._wrench is None or now_ns - self._wrench[0] > timeout:
                fault = fault or Fault.STALE_WAVES
            else:
                wrench = self._wrench[1]
        vel_t = max(self._vel) if self._vel else None
        vel = None
        if self.coupled:
            if vel_t is None or now_ns - vel_t > timeout:
                fault = fault or Fault.STALE_VELOCITY
            else:
                vel = (vel_t, self._vel[vel_t])
        if fault == Fault.NONE:
            fault = check_finite(imu, fins)
        for box, keep in ((self._imu, imu_t), (self._fins, fin_t), (self._vel, vel_t)):
            for key in [k for k in box if k != keep]:
                del box[key]
        return StepInputs(now_ns, imu, fins, wrench, vel, Fault(fault))

    def step_time(self, t_ns: int) -> float:
        """t (s) since the first step (wall-clock)."""
        assert self.t_first is not None
        return (t_ns - self.t_first) * 1e-9


class VelocityDifferencer:
    """v, w and the backward differences v_dot, w_dot, r_dot over the last period, as
    ``auv_waves.motion.BackwardDifference`` computes them in the engine: (a - b) / Tc, zero
    at the first sample. With ``fixed_period_s`` None (the timer trigger) the divisor is the
    time between the two samples, and a sample used twice keeps its rates."""

    def __init__(self, fixed_period_s: float | None) -> None:
        self.fixed_period_s = fixed_period_s
        self._prev: tuple[int, Velocity, tuple[float, float, float]] | None = None

    def inputs(self, sample: tuple[int, Velocity] | None) -> dict[str, float]:
        """The core's keyword inputs ``v, w, vdot, wdot, rdot`` for ``sample`` ({} for None)."""
        if sample is None:
            return {}
        t_ns, vel = sample
        prev = self._prev
        if prev is None:
            rates = (0.0, 0.0, 0.0)
        elif prev[0] == t_ns:
            rates = prev[2]
        else:
            tc = self.fixed_period_s if self.fixed_period_s is not None else (t_ns - prev[0]) * 1e-9
            v0, w0, r0 = prev[1]
            rates = ((vel[0] - v0) / tc, (vel[1] - w0) / tc, (vel[2] - r0) / tc)
        self._prev = (t_ns, vel, rates)
        return {'v': vel[0], 'w': vel[1], 'vdot': rates[0], 'wdot': rates[1], 'rdot': rates[2]}

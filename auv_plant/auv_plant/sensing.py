"""What the vehicle's drivers publish at each lockstep tick: the sensed state.

Pure numpy/Python, no rclpy. The plant node and the in-process engine build one
:class:`Sensing` from the same parameters, seed and tick, and call :meth:`Sensing.sense`
with the plant state of every tick k (t_k = k Tc, before the plant steps), so both get the
same samples in the same order (graph == engine):

- ``SensorMode.IDEAL`` (the seed, the ``paper`` preset): the IMU and the fin state are the
  true state, no DVL and no depth sensor.
- ``SensorMode.REALISTIC`` (the ``realistic`` preset): the AHRS/IMU, DVL and depth models of
  :mod:`auv_plant.sensors` (one seeded noise stream each, from the scenario seed) and the fin
  encoder of :mod:`auv_plant.fin_actuator`. The DVL measures over ground: its reading is the
  water-relative body velocity plus the sea's orbital velocity at the DVL point (the plant's
  velocity is relative to the water); the depth sensor adds the dynamic pressure head of the
  waves.

Timing. The sensors sample at the lockstep ticks: the IMU and the fin encoder at every tick
(the controller steps on each IMU sample, so their rates must be the control rate), the DVL
and the depth sensor every 1/(rate Tc) ticks; a latency is rounded up to whole ticks
(``SensorSchedule``: the DVL's 4 ms is one 10 ms tick at 100 Hz).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np

from auv_core.spec import param
from auv_plant.fin_actuator import FinEncoder, FinEncoderParams
from auv_core.vehicle import check_named_fields
from auv_plant.errors import PlantParamError
from auv_plant.sensors import (
    DepthParams,
    DepthSample,
    DvlParams,
    DvlSample,
    ImuParams,
    ImuSample,
    SensorSchedule,
    SensorSuite,
)

__all__ = ['Sensed', 'Sensing', 'SensingParams', 'SensorMode', 'sensing_fields']


class SensorMode(Enum):
    """What the drivers publish."""

    IDEAL = 'ideal'  # the seed: the true attitude, rates and fin state; no DVL, no depth
    REALISTIC = 'realistic'  # AHRS/IMU, fin encoder, DVL and depth sensor models


@dataclass(frozen=True)
class SensingParams:
    """The sensor models of the vehicle (each part's values and sources in its own class)."""

    mode: SensorMode = param(SensorMode.IDEAL, doc='sensor models: ideal (the seed: the true state) or '
                             'realistic (AHRS/IMU noise and error, fin encoder, DVL over ground, depth)',
                             source='seed: ideal; docs/explanation/realistic-vehicle.md for the realistic models')
    imu: ImuParams = field(default_factory=ImuParams)
    dvl: DvlParams = field(default_factory=DvlParams)
    depth: DepthParams = field(default_factory=DepthParams)
    encoder: FinEncoderParams = field(default_factory=FinEncoderParams)

    def validate(self, tick: float | None = None) -> SensingParams:
        """Check every part; with ``tick`` (the control period Tc, s) also the timing:
        the IMU and the encoder at the control rate, no IMU latency (the controller steps
        on the IMU sample of t_k). Raises ``PlantParamError`` (one line)."""
        check_named_fields(self, error=PlantParamError)  # the mode; the parts below
        for part in (self.imu, self.dvl, self.depth, self.encoder):
            part.validate()
        if tick is not None and self.mode is SensorMode.REALISTIC:
            rate = 1.0 / tick
            for cls, name, value in ((ImuParams, 'rate_hz', self.imu.rate_hz),
                                     (FinEncoderParams, 'rate_hz', self.encoder.rate_hz)):
                if abs(value - rate) > 1e-9 * rate:
                    raise PlantParamError(
                        f'{cls.__name__}.{name} = {value:g}: allowed the control rate {rate:g} (Hz; the '
                        f'controller steps on each IMU sample and fin state)')
            for cls, part in ((DvlParams, self.dvl), (DepthParams, self.depth)):
                SensorSchedule.make(cls.__name__, part.rate_hz, part.latency, tick)  # whole ticks
            if self.imu.latency != 0.0:
                raise PlantParamError(
                    f'ImuParams.latency = {self.imu.latency:g}: allowed 0 (s; the lockstep controller '
                    f'steps on the IMU sample of t_k)')
        return self


@dataclass
class Sensed:
    """What the drivers publish at one tick (frames as the plant: NED earth, FRD body)."""

    stamp_ns: int  # t_k, the time of measurement of the IMU and fin state
    euler: tuple[float, float, float]  # attitude (rad), ZYX
    rates: tuple[float, float, float]  # body rates p, q, r (rad/s)
    fin_angle: list[float]  # (4,) rad
    fin_rate: list[float]  # (4,) rad/s
    dvl: list[DvlSample]  # pings released at this tick (stamped at their measurement)
    depth: list[DepthSample]  # depth readings released at this tick
    imu: ImuSample | None = None  # the IMU sample (realistic mode), with its truth parts


class Sensing:
    """The sensed state of every tick (module docstring).

    Args:
        params: the sensor models.
        tick: the lockstep tick = control period Tc (s).
        seed: the scenario seed (the sensor streams are independent of the sea's).
        sea: the sea (``auv_waves.sea.LongCrestedSea``) for the DVL's orbital velocity and
            the depth sensor's dynamic pressure head; None: still water.
    """

    def __init__(self, params: SensingParams, *, tick: float, seed: int, sea: Any = None) -> None:
        self.params = params.validate(tick)
        self.tick = float(tick)
        self.tick_ns = int(round(tick * 1e9))
        self.realistic = params.mode is SensorMode.REALISTIC
        self.sea = sea
        if self.realistic:
            self.suite = SensorSuite(seed, tick, params.imu, params.dvl, params.depth)
            self.encoder = FinEncoder(params.encoder)

    def _water_velocity(self, t: float, point: Any) -> Any:
        if self.sea is None:
            return (0.0, 0.0, 0.0)
        return self.sea.velocity(t, np.asarray(point, dtype=float).reshape(1, 3))[0]

    def _wave_head(self, t: float, point: Any) -> float:
        if self.sea is None:
            return 0.0
        from auv_waves.pressure import dynamic_pressure_head  # the plant does not need waves otherwise

        return float(dynamic_pressure_head(self.sea, t, np.asarray(point, dtype=float).reshape(1, 3))[0])

    def sense(self, k: int, x: list[float]) -> Sensed:
        """The sensed state at tick k from the plant state ``x`` (``Plant.state_list()``:
        eta (6), nu (6, water-relative, u = U0), alpha (4), omega (4))."""
        stamp = k * self.tick_ns
        if not self.realistic:
            return Sensed(stamp, (x[3], x[4], x[5]), (x[9], x[10], x[11]), x[12:16], x[16:20], [], [])
        samples = self.suite.step(k, x[0:6], x[6:12], self._water_velocity,
                                  self._wave_head if self.sea is not None else None)
        imu = None
        dvl: list[DvlSample] = []
        depth: list[DepthSample] = []
        for smp in samples:
            if isinstance(smp, ImuSample):
                imu = smp
            elif isinstance(smp, DvlSample):
                dvl.append(smp)
            else:
                depth.append(smp)
        if imu is None or imu.stamp_ns != stamp:  # cannot happen after validate(tick)
            raise RuntimeError(f'no IMU sample of t = {stamp * 1e-9:g} s at tick {k}')
        q, rate = self.encoder.report(x[12:16], x[16:20])
        return Sensed(stamp, imu.euler, imu.rates, q.tolist(), rate.tolist(), dvl, depth, imu)


def sensing_fields() -> dict[str, tuple[type, str]]:
    """Node parameter name -> (class, field) of every sensor parameter a plant node declares
    (``imu.gyro_noise_density``, ``dvl.rate_hz``, ``depth.noise_std``, ``encoder.bits``).
    The IMU's and the encoder's ``rate_hz`` are not among them: they are the control rate."""
    out: dict[str, tuple[type, str]] = {}
    for prefix, cls in (('imu', ImuParams), ('dvl', DvlParams), ('depth', DepthParams),
                        ('encoder', FinEncoderParams)):
        for f in dataclasses.fields(cls):
            if f.name == 'rate_hz' and cls in (ImuParams, FinEncoderParams):
                continue
            out[f'{prefix}.{f.name}'] = (cls, f.name)
    return out

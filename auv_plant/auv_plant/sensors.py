"""Sensor models of a realistic NPS AUV II: AHRS/IMU, DVL bottom track, depth (pressure).

Pure numpy, no rclpy. A node and the in-process engine call them identically: each sensor
is built once from its parameters, the plant step h and a seeded generator, and is then
called only at its own sample instants, given as the plant step index k (t_k = k h):

    rngs = SensorStreams(seed)                     # one independent stream per sensor
    imu = Imu(ImuParams(), plant_step=1e-3, rng=rngs.imu)
    for k in range(n):
        ...                                        # plant state at t_k
        if imu.due(k):
            s = imu.sample(k, euler, rates)        # s.stamp_ns = k h: time of measurement

Every call draws the same number of variates whatever the inputs (validity, dropouts), so
the stream depends only on the seed and the number of samples taken. The streams are
``SeedSequence(seed, spawn_key=(STREAM_DOMAIN, stream_id))`` with a fixed id per sensor,
so adding a sensor, or sampling one more or less often, never changes another sensor's
noise, and none coincides with the sea's ``default_rng(seed)`` (spawn key ``()``).

Sensors with a latency (the DVL) return samples stamped at the measurement time and carry
the plant step at which they may be published (``publish_step``); :class:`DelayLine` holds
them until then.

Frames: NED earth, FRD body, ZYX Euler angles (phi, theta, psi) as the plant
(``docs/reference/conventions.md``); the REP-103 conversion is the ROS edge's job, except
:func:`twist_covariance_flu`, which gives the 36-element covariance of a
``geometry_msgs/TwistWithCovarianceStamped`` in FLU.

Models, values and sources: ``docs/explanation/realistic-vehicle.md``.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_core.spec import Spec, check_value, format_value, param, spec_of
from auv_core.frames import rotation_zyx
from auv_core.vehicle import check_named_fields
from auv_plant.errors import PlantInputError, PlantParamError

__all__ = [
    'ADEV_PEAK_GM',
    'STREAM_DOMAIN',
    'DelayLine',
    'DepthParams',
    'DepthSample',
    'DepthSensor',
    'Dvl',
    'DvlParams',
    'DvlSample',
    'GaussMarkov',
    'Imu',
    'ImuParams',
    'ImuSample',
    'SensorSchedule',
    'SensorStreams',
    'SensorSuite',
    'allan_deviation',
    'sensor_rng',
    'twist_covariance_flu',
]

_DEG = math.pi / 180.0
_DEG_PER_H = _DEG / 3600.0

#: First spawn-key word of every sensor stream ('SE', 0x5345): keeps them apart from any
#: other SeedSequence use of the scenario seed.
STREAM_DOMAIN = 0x5345
#: Fixed stream ids. Never renumber; a new sensor takes a new id.
STREAM_IDS = {'imu': 1, 'dvl': 2, 'depth': 3}

#: Maximum Allan deviation of a first-order Gauss-Markov process over its steady std:
#: max_u sqrt((2u - 3 + 4e^-u - e^-2u)/u^2) = 0.61736 at u = tau/T = 1.893.
ADEV_PEAK_GM = 0.6173642831
ADEV_PEAK_TAU_OVER_T = 1.8926

_SEED_SPEC = Spec(low=0, doc='scenario seed of the sensor streams')
_PLANT_STEP_SPEC = Spec(unit='s', low=0.0, high=0.1, low_open=True,
                        doc='plant step h at which the sensors are asked (as PlantParams.h)')


def sensor_rng(seed: int, stream: str | int) -> np.random.Generator:
    """The generator of one sensor stream: PCG64 on SeedSequence(seed, spawn_key=(domain, id))."""
    sid = STREAM_IDS[stream] if isinstance(stream, str) else int(stream)
    if isinstance(seed, np.integer):
        seed = int(seed)
    check_value('seed', seed, _SEED_SPEC, int, error=PlantParamError)
    ss = np.random.SeedSequence(seed, spawn_key=(STREAM_DOMAIN, sid))
    return np.random.Generator(np.random.PCG64(ss))


class SensorStreams:
    """The sensor generators of one scenario seed; each attribute is a fresh generator."""

    def __init__(self, seed: int) -> None:
        self.seed = int(seed)
        self.imu = sensor_rng(seed, 'imu')
        self.dvl = sensor_rng(seed, 'dvl')
        self.depth = sensor_rng(seed, 'depth')


# ----------------------------------------------------------------------------- helpers
def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _finite_vec(name: str, value: ArrayLike, n: int) -> NDArray[np.float64]:
    a = np.asarray(value, dtype=float).reshape(-1)
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise PlantInputError(f'{name} = {value!r}: must be {n} finite numbers')
    return a


def _finite3(name: str, value: ArrayLike) -> list[float]:
    """Three finite floats from a sequence or array (fast path of ``_finite_vec``)."""
    try:
        a, b, c = (float(x) for x in value)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        raise PlantInputError(f'{name} = {value!r}: must be 3 finite numbers') from None
    if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(c)):
        raise PlantInputError(f'{name} = {value!r}: must be 3 finite numbers')
    return [a, b, c]


def twist_covariance_flu(cov_linear_frd: ArrayLike, angular_variance: float) -> list[float]:
    """Row-major 6x6 covariance of a TwistWithCovariance in FLU (REP-103).

    The FRD -> FLU map is diag(1, -1, -1) on the linear part, so cov' = S cov S (diagonal
    unchanged, the x-y and x-z terms change sign). The angular block is diagonal with
    ``angular_variance`` (a DVL does not measure rates); no cross terms.
    """
    c = np.asarray(cov_linear_frd, dtype=float).reshape(3, 3)
    s = np.array([1.0, -1.0, -1.0])
    cl = c * s[:, None] * s[None, :]
    out = np.zeros((6, 6))
    out[:3, :3] = cl
    out[3, 3] = out[4, 4] = out[5, 5] = angular_variance
    return [float(x) for x in out.reshape(-1)]


def allan_deviation(x: ArrayLike, dt: float, m: int) -> float:
    """Overlapping Allan deviation of the rate samples ``x`` (period dt) at tau = m dt."""
    y = np.asarray(x, dtype=float)
    c = np.concatenate(([0.0], np.cumsum(y))) * dt  # integral of the rate (angle)
    n = c.size - 1
    if n < 2 * m + 1:
        raise ValueError(f'record of {n} samples is too short for m = {m}')
    d = c[2 * m:] - 2.0 * c[m:-m] + c[:-2 * m]
    tau = m * dt
    return float(math.sqrt(np.mean(d * d) / (2.0 * tau * tau)))


class GaussMarkov:
    """First-order Gauss-Markov process, exactly discretised at period dt:

        x_{n+1} = a x_n + sigma sqrt(1 - a^2) w_n,   a = exp(-dt / T),   w_n ~ N(0, 1)

    steady std ``sigma``, correlation time ``T`` (autocorrelation sigma^2 e^{-|t|/T}).
    The state is vector-valued (one independent process per element) and starts at ``x0``
    (the sensors draw it from the steady distribution, sigma times a unit normal). The
    caller supplies the unit normals, so the process consumes exactly the draws it is
    given.
    """

    def __init__(self, sigma: ArrayLike, T: ArrayLike, dt: float, x0: ArrayLike) -> None:
        self.sigma = np.asarray(sigma, dtype=float)
        self.a = np.exp(-dt / np.asarray(T, dtype=float))
        self.b = self.sigma * np.sqrt(1.0 - self.a * self.a)
        self.x = np.array(x0, dtype=float)

    def advance(self, w: NDArray[np.float64]) -> None:
        """One step with the unit normals ``w`` (shape of the state)."""
        self.x = self.a * self.x + self.b * w


# ----------------------------------------------------------------------------- schedule
@dataclass(frozen=True)
class SensorSchedule:
    """When a sensor samples and publishes, in plant steps.

    The sensor samples at steps k with k >= offset and (k - offset) % period_steps == 0;
    a sample taken at step k is stamped t_k = k h and published at step k + latency_steps.
    ``period_steps`` = 1/(rate h) must be an integer (to 1e-9): a sensor never samples
    between plant steps. ``latency_steps`` = ceil(latency / h) (a latency of 4 ms at
    h = 1 ms is 4 steps).
    """

    plant_step_ns: int
    period_steps: int
    latency_steps: int
    offset_steps: int = 0

    @staticmethod
    def make(name: str, rate_hz: float, latency_s: float, plant_step: float,
             offset_steps: int = 0) -> SensorSchedule:
        check_value('plant_step', plant_step, _PLANT_STEP_SPEC, float, error=PlantParamError)
        step_ns = round(plant_step * 1e9)
        if abs(step_ns - plant_step * 1e9) > 1e-3:
            raise PlantParamError(
                f'plant_step = {format_value(plant_step)}: allowed a whole number of ns (s)')
        p = 1.0 / (rate_hz * plant_step)
        period = round(p)
        if period < 1 or abs(p - period) > 1e-9 * max(1.0, p):
            raise PlantParamError(
                f'{name}.rate_hz = {format_value(rate_hz)}: allowed rates with 1/(rate h) a whole '
                f'number of plant steps, h = {plant_step:g} s (Hz)')
        lat = math.ceil(latency_s / plant_step - 1e-9) if latency_s > 0 else 0
        return SensorSchedule(step_ns, period, lat, int(offset_steps))

    def due(self, k: int) -> bool:
        """True at the plant steps where the sensor samples."""
        return k >= self.offset_steps and (k - self.offset_steps) % self.period_steps == 0

    @property
    def period_s(self) -> float:
        return self.period_steps * self.plant_step_ns * 1e-9


class _Sampler:
    """Shared schedule bookkeeping: sampling only at due steps, strictly increasing."""

    _name = 'sensor'

    def __init__(self, schedule: SensorSchedule) -> None:
        self.schedule = schedule
        self._last_k: int | None = None
        self.n_samples = 0

    def due(self, k: int) -> bool:
        """True at the plant steps k where this sensor takes a sample."""
        return self.schedule.due(k)

    def _take(self, k: int) -> int:
        if isinstance(k, bool) or not isinstance(k, int | np.integer):
            raise PlantInputError(f'{self._name}: step k = {k!r} must be an integer')
        k = int(k)
        if not self.schedule.due(k):
            raise PlantInputError(f'{self._name}: step k = {k} is not a sample step '
                                  f'(period {self.schedule.period_steps} steps)')
        if self._last_k is not None and k <= self._last_k:
            raise PlantInputError(f'{self._name}: step k = {k} after {self._last_k}: '
                                  'samples must be taken in increasing order')
        self._last_k = k
        self.n_samples += 1
        return k * self.schedule.plant_step_ns


# ----------------------------------------------------------------------------- IMU / AHRS
@dataclass(frozen=True)
class ImuParams:
    """AHRS/IMU of the Xsens MTi-300 class (sources in ``docs/explanation/realistic-vehicle.md``)."""

    rate_hz: float = param(
        100.0, unit='Hz', low=1.0, high=1000.0,
        doc='AHRS/IMU sample and publish rate',
        source='ASSUMPTION: 100 Hz, inside the 100-400 Hz of issue 14 (MTi-300 bandwidth '
               '415 Hz, datasheet); 100x the fastest wave encounter frequency in the sea band')
    gyro_noise_density: float = param(
        0.01 * _DEG, unit='rad/s/sqrt(Hz)', low=0.0, high=0.01,
        doc='gyro angle random walk (white rate noise density) N',
        source='Xsens MTi-300 datasheet: 0.01 deg/s/sqrt(Hz)')
    gyro_bias_instability: float = param(
        10.0 * _DEG_PER_H, unit='rad/s', low=0.0, high=0.01,
        doc='gyro in-run bias instability B (Allan deviation minimum)',
        source='Xsens MTi-300 datasheet: in-run bias stability 10 deg/h (Allan minimum)')
    gyro_bias_corr_time: float = param(
        100.0, unit='s', low=0.0, high=1.0e6, low_open=True,
        doc='correlation time T_b of the Gauss-Markov gyro bias',
        source='ASSUMPTION: 100 s (no datasheet figure; puts the Allan minimum near 190 s)')
    roll_pitch_accuracy: float = param(
        0.3 * _DEG, unit='rad', low=0.0, high=0.2,
        doc='total RMS error of the roll and pitch output',
        source='Xsens MT0605P user manual: MTi-300 roll/pitch dynamic 0.3 deg typical (RMS)')
    heading_accuracy: float = param(
        1.0 * _DEG, unit='rad', low=0.0, high=0.5,
        doc='total RMS error of the heading (yaw) output',
        source='Xsens MTi-300 datasheet: heading 1 deg RMS')
    attitude_white_std: float = param(
        0.01 * _DEG, unit='rad', low=0.0, high=0.2,
        doc='per-sample white part sigma_w of the attitude error',
        source='ASSUMPTION: 0.01 deg white part per sample (the datasheet gives only the '
               'total); the slow part carries the rest of the RMS')
    attitude_corr_time: float = param(
        10.0, unit='s', low=0.0, high=1.0e4, low_open=True,
        doc='correlation time T_a of the slow (Gauss-Markov) attitude error',
        source='ASSUMPTION: 10 s correlation time of the AHRS attitude error (no source)')
    latency: float = param(
        0.0, unit='s', low=0.0, high=0.1,
        doc='delay from measurement to publication',
        source='ASSUMPTION: 0 (published at the step of measurement)')

    def validate(self) -> ImuParams:
        """Check every field; raise ``PlantParamError`` (one line) on the first bad one.

        The white part of the attitude error may be at most the attitude accuracy.
        """
        check_named_fields(self, error=PlantParamError)
        most = min(self.roll_pitch_accuracy, self.heading_accuracy)
        check_value('ImuParams.attitude_white_std', self.attitude_white_std,
                    dataclasses.replace(spec_of(ImuParams, 'attitude_white_std'), high=most),
                    error=PlantParamError)
        return self

    @property
    def gyro_white_std(self) -> float:
        """Per-sample std of the gyro white noise, N sqrt(rate) (rad/s)."""
        return self.gyro_noise_density * math.sqrt(self.rate_hz)

    @property
    def gyro_bias_std(self) -> float:
        """Steady std of the Gauss-Markov bias whose Allan maximum is the instability."""
        return self.gyro_bias_instability / ADEV_PEAK_GM

    @property
    def attitude_slow_std(self) -> NDArray[np.float64]:
        """(3,) steady std of the slow attitude error (roll, pitch, yaw), so that the total
        RMS sqrt(slow^2 + white^2) is the datasheet accuracy."""
        acc = np.array([self.roll_pitch_accuracy, self.roll_pitch_accuracy,
                        self.heading_accuracy])
        return np.sqrt(acc * acc - self.attitude_white_std ** 2)


@dataclass(frozen=True)
class ImuSample:
    """One AHRS output. ``stamp_ns``: time of measurement (ns of sim time)."""

    stamp_ns: int
    publish_step: int
    euler: tuple[float, float, float]  # measured roll, pitch, yaw (rad), ZYX, NED/FRD
    rates: tuple[float, float, float]  # measured p, q, r (rad/s), FRD
    gyro_bias: tuple[float, float, float]  # the bias inside ``rates`` (truth, for analysis)
    attitude_error: tuple[float, float, float]  # measured - true attitude (truth)


class Imu(_Sampler):
    """AHRS/IMU: rates with white noise and a wandering bias, attitude with a slow error.

        rates_m = rates + b + sigma_g w,  b: 3 GM processes (std B/0.6174, T_b)
        euler_m = euler + e + sigma_w v,  e: 3 GM processes (std sqrt(acc^2 - sigma_w^2), T_a)

    sigma_g = N sqrt(rate_hz). Draws per sample (one ``standard_normal(12)``): gyro white 3,
    attitude white 3, bias innovations 3, attitude innovations 3. The initial bias and
    attitude error are drawn from their steady distributions at construction (6 draws).
    """

    _name = 'Imu'

    def __init__(self, params: ImuParams, plant_step: float, rng: np.random.Generator,
                 offset_steps: int = 0) -> None:
        self.params = params.validate()
        super().__init__(SensorSchedule.make('ImuParams', params.rate_hz, params.latency,
                                             plant_step, offset_steps))
        self._rng = rng
        dt = self.schedule.period_s
        z0 = rng.standard_normal(6)
        # The two processes' definitions (sigma, a, b) and initial states; the per-sample
        # path keeps the running states as floats (``gyro_bias``, ``slow_attitude_error``).
        self.bias_model = GaussMarkov(np.full(3, params.gyro_bias_std),
                                np.full(3, params.gyro_bias_corr_time), dt,
                                params.gyro_bias_std * z0[:3])
        slow = params.attitude_slow_std
        self.att_model = GaussMarkov(slow, np.full(3, params.attitude_corr_time), dt,
                                     slow * z0[3:])
        self._gyro_std = params.gyro_white_std
        # scalar copies of the two processes (the per-sample path): x' = a x + b w
        bm, am = self.bias_model, self.att_model
        self._b = bm.x.tolist()
        self._e = am.x.tolist()
        self._gm = (bm.a.tolist(), bm.b.tolist(), am.a.tolist(), am.b.tolist())

    @property
    def gyro_bias(self) -> tuple[float, ...]:
        """The bias the next sample will carry (rad/s), truth for analysis."""
        return tuple(self._b)

    @property
    def slow_attitude_error(self) -> tuple[float, ...]:
        """The slow attitude error of the next sample (rad), truth for analysis."""
        return tuple(self._e)

    def sample(self, k: int, true_euler: ArrayLike, true_rates: ArrayLike) -> ImuSample:
        """The measurement at plant step k (must be due) of the true ZYX Euler angles (rad)
        and body rates p, q, r (rad/s, FRD)."""
        stamp = self._take(k)
        eu = _finite3('true_euler', true_euler)
        wr = _finite3('true_rates', true_rates)
        p = self.params
        z = self._rng.standard_normal(12).tolist()
        sg, sw = self._gyro_std, p.attitude_white_std
        b, e = self._b, self._e
        rates = tuple(wr[i] + b[i] + sg * z[i] for i in range(3))
        err = tuple(e[i] + sw * z[3 + i] for i in range(3))
        meas = [eu[i] + err[i] for i in range(3)]
        ab, bb, ae, be = self._gm
        self._b = [ab[i] * b[i] + bb[i] * z[6 + i] for i in range(3)]
        self._e = [ae[i] * e[i] + be[i] * z[9 + i] for i in range(3)]
        return ImuSample(
            stamp_ns=stamp, publish_step=int(k) + self.schedule.latency_steps,
            euler=(meas[0], meas[1], _wrap(meas[2])), rates=rates,  # type: ignore[arg-type]
            gyro_bias=(b[0], b[1], b[2]), attitude_error=err)  # type: ignore[arg-type]


# ----------------------------------------------------------------------------- DVL
@dataclass(frozen=True)
class DvlParams:
    """Bottom-tracking DVL (Water Linked A50 class; sources in docs/explanation/realistic-vehicle.md)."""

    rate_hz: float = param(
        5.0, unit='Hz', low=0.1, high=50.0,
        doc='bottom-track ping rate',
        source='Water Linked A50: 5-6 Hz ping rate at 1.5-14 m altitude')
    noise_floor: float = param(
        0.02626, unit='m/s', low=0.0, high=1.0,
        doc='per-ping velocity noise std at zero speed',
        source='HoloOcean default DVL velocity sigma 0.02626 m/s (simulator default, '
               'no datasheet per-ping figure found)')
    noise_fraction: float = param(
        0.01, unit='', low=0.0, high=0.5,
        doc='per-ping velocity noise std as a fraction of the speed over ground',
        source='Water Linked A50 accuracy 1 % (standard); ASSUMPTION: read as a per-ping '
               '1-sigma fraction of the speed')
    latency: float = param(
        0.004, unit='s', low=0.0, high=1.0,
        doc='delay from measurement (ping) to publication',
        source='Water Linked A50: Ethernet latency about 4 ms mean (2 ms std, 13 ms worst)')
    lever_x: float = param(0.0, unit='m', low=-2.65, high=2.65,
                           doc='DVL position in the body frame, x (FRD, forward)',
                           source='ASSUMPTION: DVL under the origin (x = 0)')
    lever_y: float = param(0.0, unit='m', low=-0.5, high=0.5,
                           doc='DVL position in the body frame, y (FRD, starboard)',
                           source='ASSUMPTION: on the centre line (y = 0)')
    lever_z: float = param(0.5, unit='m', low=-0.5, high=0.5,
                           doc='DVL position in the body frame, z (FRD, down)',
                           source='ASSUMPTION: on the keel, z = R = 0.5 m (hull radius, '
                                  'docs/explanation/model.md section 2)')
    seafloor_depth: float = param(
        20.0, unit='m', low=0.0, high=1.1e4, low_open=True,
        doc='water depth of the flat sea floor below the mean free surface',
        source='ASSUMPTION: 20 m of water (altitude 10-15 m at the 5-10 m runs, inside the '
               'A50 5-6 Hz band)')
    min_altitude: float = param(0.05, unit='m', low=0.0, high=1.0e3,
                                doc='lowest altitude above the sea floor with bottom lock',
                                source='Water Linked A50: lowest band 0.05 m')
    max_altitude: float = param(
        36.0, unit='m', low=0.0, high=1.0e4, low_open=True,
        doc='highest altitude above the sea floor with bottom lock',
        source='Water Linked A50: highest ping-rate band quoted ends at 36 m; ASSUMPTION: '
               'bottom lock lost above it')
    dropout_probability: float = param(
        0.0, unit='', low=0.0, high=1.0,
        doc='probability that a ping loses bottom lock at random',
        source='ASSUMPTION: 0 (no random loss of bottom lock); configurable')
    angular_variance: float = param(
        1.0e6, unit='rad^2/s^2', low=0.0, high=1.0e12,
        doc='variance of the (unmeasured) angular rates in the twist covariance',
        source='ASSUMPTION: rates not measured by a DVL; a large variance in the message')

    def validate(self) -> DvlParams:
        """Check every field; raise ``PlantParamError`` (one line) on the first bad one.

        ``min_altitude`` must be below ``max_altitude``.
        """
        check_named_fields(self, error=PlantParamError)
        check_value('DvlParams.min_altitude', self.min_altitude,
                    dataclasses.replace(spec_of(DvlParams, 'min_altitude'), high=self.max_altitude,
                                        high_open=True),
                    error=PlantParamError)
        return self

    @property
    def lever(self) -> NDArray[np.float64]:
        """(3,) DVL position in the body frame FRD (m)."""
        return np.array([self.lever_x, self.lever_y, self.lever_z])


@dataclass(frozen=True)
class DvlSample:
    """One bottom-track ping. ``velocity`` is NaN when ``valid`` is False."""

    stamp_ns: int  # time of measurement (time of validity)
    publish_step: int  # plant step at which it may be published (stamp + latency)
    valid: bool  # bottom lock: altitude inside [min, max] and no dropout
    velocity: tuple[float, float, float]  # measured velocity over ground, FRD (m/s)
    true_velocity: tuple[float, float, float]  # noise-free velocity over ground (truth)
    altitude: float  # true altitude of the DVL above the sea floor (m)
    covariance: tuple[float, ...]  # (9,) row-major 3x3 linear covariance, FRD (m^2/s^2)


class Dvl(_Sampler):
    """Bottom-track DVL: the velocity over ground of the DVL point, in the body frame,

        v_og = v_r + omega x r_d + R(euler)^T v_water(r_d)

    v_r the body's velocity relative to the water (the plant's nu[0:3]), omega = nu[3:6],
    v_water the water velocity (orbital wave + current, NED) at the DVL point, which the
    caller evaluates (e.g. ``LongCrestedSea.velocity`` plus a current). Noise: white,
    isotropic, sigma = sqrt(floor^2 + (fraction |v_og|)^2). Draws per ping: 3 normals and 1
    uniform (dropout), always, valid or not.
    """

    _name = 'Dvl'

    def __init__(self, params: DvlParams, plant_step: float, rng: np.random.Generator,
                 offset_steps: int = 0) -> None:
        self.params = params.validate()
        super().__init__(SensorSchedule.make('DvlParams', params.rate_hz, params.latency,
                                             plant_step, offset_steps))
        self._rng = rng
        self._lever = (params.lever_x, params.lever_y, params.lever_z)

    def point_ned(self, eta: ArrayLike) -> NDArray[np.float64]:
        """NED position (m) of the DVL for the vehicle pose eta = [n e d phi theta psi]."""
        e = _finite_vec('eta', eta, 6)
        return e[:3] + rotation_zyx(e[3], e[4], e[5]) @ self.params.lever

    def velocity_over_ground(self, euler: ArrayLike, nu: ArrayLike,
                             water_velocity_ned: ArrayLike) -> NDArray[np.float64]:
        """Noise-free v_og (3,) FRD (m/s); nu (6,) relative to the water, FRD."""
        eu = _finite_vec('euler', euler, 3)
        n = _finite_vec('nu', nu, 6)
        vw = _finite_vec('water_velocity_ned', water_velocity_ned, 3)
        return np.array(_v_og(_rot_rows(*eu.tolist()), n.tolist(), vw.tolist(),
                              self._lever))

    def sample(self, k: int, eta: ArrayLike, nu: ArrayLike,
               water_velocity_ned: ArrayLike) -> DvlSample:
        """The ping at plant step k (must be due).

        Args:
            k: plant step index.
            eta: (6,) pose [n, e, d, phi, theta, psi] (m, rad), NED.
            nu: (6,) body velocity relative to the water [u v w p q r] (m/s, rad/s), FRD.
            water_velocity_ned: (3,) water velocity at the DVL point (m/s), NED.
        """
        stamp = self._take(k)
        p = self.params
        e = _finite_vec('eta', eta, 6).tolist()
        n = _finite_vec('nu', nu, 6).tolist()
        vw = _finite3('water_velocity_ned', water_velocity_ned)
        rot = _rot_rows(e[3], e[4], e[5])
        v = _v_og(rot, n, vw, self._lever)
        z = self._rng.standard_normal(3).tolist()
        u = float(self._rng.random())
        lx, ly, lz = self._lever
        depth_dvl = e[2] + rot[2][0] * lx + rot[2][1] * ly + rot[2][2] * lz
        altitude = p.seafloor_depth - depth_dvl
        valid = (p.min_altitude <= altitude <= p.max_altitude) and not (
            u < p.dropout_probability)
        speed2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
        sigma2 = p.noise_floor ** 2 + p.noise_fraction ** 2 * speed2
        if valid:
            sg = math.sqrt(sigma2)
            vel = (v[0] + sg * z[0], v[1] + sg * z[1], v[2] + sg * z[2])
            cov = (sigma2, 0.0, 0.0, 0.0, sigma2, 0.0, 0.0, 0.0, sigma2)
        else:
            vel = (math.nan, math.nan, math.nan)
            cov = (-1.0,) + (0.0,) * 8
        return DvlSample(stamp_ns=stamp, publish_step=int(k) + self.schedule.latency_steps,
                         valid=valid, velocity=vel, true_velocity=(v[0], v[1], v[2]),
                         altitude=altitude, covariance=cov)


def _rot_rows(phi: float, theta: float, psi: float) -> tuple[tuple[float, ...], ...]:
    """Rows of R = Rz Ry Rx (body -> NED) as float tuples (same entries as auv_core.frames.rotation_zyx)."""
    cph, sph = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    cps, sps = math.cos(psi), math.sin(psi)
    return ((cps * cth, -sps * cph + cps * sth * sph, sps * sph + cps * cph * sth),
            (sps * cth, cps * cph + sph * sth * sps, -cps * sph + sth * sps * cph),
            (-sth, cth * sph, cth * cph))


def _v_og(rot, n, vw, lever) -> tuple[float, float, float]:  # type: ignore[no-untyped-def]
    """v_r + omega x r + R^T v_w, in floats."""
    p, q, r = n[3], n[4], n[5]
    lx, ly, lz = lever
    wx = q * lz - r * ly
    wy = r * lx - p * lz
    wz = p * ly - q * lx
    return (n[0] + wx + rot[0][0] * vw[0] + rot[1][0] * vw[1] + rot[2][0] * vw[2],
            n[1] + wy + rot[0][1] * vw[0] + rot[1][1] * vw[1] + rot[2][1] * vw[2],
            n[2] + wz + rot[0][2] * vw[0] + rot[1][2] * vw[1] + rot[2][2] * vw[2])


# ----------------------------------------------------------------------------- depth
@dataclass(frozen=True)
class DepthParams:
    """Pressure depth sensor (TE MS5837-30BA class, as in the Blue Robotics Bar30)."""

    rate_hz: float = param(
        10.0, unit='Hz', low=0.1, high=200.0,
        doc='depth sample and publish rate',
        source='ASSUMPTION: 10 Hz (the MS5837 converts in 0.5-18 ms; no vehicle rate '
               'source found)')
    noise_std: float = param(
        0.002, unit='m', low=0.0, high=1.0,
        doc='per-sample white noise std of the depth reading',
        source='TE MS5837-30BA datasheet: resolution 0.2 mbar = 2 mm of water (taken as '
               'the per-sample 1-sigma noise)')
    bias: float = param(0.0, unit='m', low=-10.0, high=10.0,
                        doc='constant offset of the depth reading (down +)',
                        source='ASSUMPTION: 0 (zero offset, calibrated at the surface)')
    lever_x: float = param(0.0, unit='m', low=-2.65, high=2.65,
                           doc='pressure port position in the body frame, x (FRD, forward)',
                           source='ASSUMPTION: at the origin (x = 0)')
    lever_y: float = param(0.0, unit='m', low=-0.5, high=0.5,
                           doc='pressure port position in the body frame, y (FRD, starboard)',
                           source='ASSUMPTION: on the centre line')
    lever_z: float = param(0.0, unit='m', low=-0.5, high=0.5,
                           doc='pressure port position in the body frame, z (FRD, down)',
                           source='ASSUMPTION: at the axis (z = 0)')
    latency: float = param(0.0, unit='s', low=0.0, high=1.0,
                           doc='delay from measurement to publication',
                           source='ASSUMPTION: 0')

    def validate(self) -> DepthParams:
        """Check every field; raise ``PlantParamError`` (one line) on the first bad one."""
        check_named_fields(self, error=PlantParamError)
        return self

    @property
    def lever(self) -> NDArray[np.float64]:
        return np.array([self.lever_x, self.lever_y, self.lever_z])


@dataclass(frozen=True)
class DepthSample:
    """One depth reading (m, down positive)."""

    stamp_ns: int
    publish_step: int
    depth: float  # measured depth (m)
    true_depth: float  # geometric depth of the sensor point (m), truth


class DepthSensor(_Sampler):
    """Depth from pressure: d_m = d_sensor + h_wave + bias + sigma w.

    d_sensor = eta[2] + (R r_s)_z is the geometric depth of the sensor point. h_wave is
    the optional dynamic pressure head of the waves (m of water; default 0, the plain
    hydrostatic reading): ``auv_waves.pressure.dynamic_pressure_head`` gives it for a
    sea. One normal per sample.
    """

    _name = 'DepthSensor'

    def __init__(self, params: DepthParams, plant_step: float, rng: np.random.Generator,
                 offset_steps: int = 0) -> None:
        self.params = params.validate()
        super().__init__(SensorSchedule.make('DepthParams', params.rate_hz, params.latency,
                                             plant_step, offset_steps))
        self._rng = rng

    def sample(self, k: int, eta: ArrayLike, wave_head: float = 0.0) -> DepthSample:
        """The reading at plant step k (must be due); eta (6,) NED pose, wave_head (m)."""
        stamp = self._take(k)
        e = _finite_vec('eta', eta, 6)
        if not math.isfinite(wave_head):
            raise PlantInputError(f'wave_head = {wave_head!r}: must be finite')
        z = float(self._rng.standard_normal())
        ph, th = float(e[3]), float(e[4])
        p = self.params
        d = float(e[2]) + (-math.sin(th) * p.lever_x + math.cos(th) * math.sin(ph) * p.lever_y
                           + math.cos(th) * math.cos(ph) * p.lever_z)
        meas = d + float(wave_head) + self.params.bias + self.params.noise_std * z
        return DepthSample(stamp_ns=stamp, publish_step=int(k) + self.schedule.latency_steps,
                           depth=meas, true_depth=d)


# ----------------------------------------------------------------------------- latency
class DelayLine:
    """Holds samples until their ``publish_step``; returns them in the order taken."""

    def __init__(self) -> None:
        self._queue: list = []

    def push(self, sample) -> None:  # type: ignore[no-untyped-def]
        self._queue.append(sample)

    def pop_due(self, k: int) -> list:  # type: ignore[type-arg]
        """The samples with publish_step <= k, oldest first, removed from the line."""
        out = [s for s in self._queue if s.publish_step <= k]
        if out:
            self._queue = [s for s in self._queue if s.publish_step > k]
        return out

    def __len__(self) -> int:
        return len(self._queue)


# ----------------------------------------------------------------------------- suite
class SensorSuite:
    """The vehicle's three sensors on one seed, sampled in a fixed order (IMU, DVL, depth)
    and released through one delay line, so a node and the engine that call
    :meth:`step` with the same inputs at every plant step get the same samples.

    ``water_velocity(t, point_ned)`` returns the water velocity (3,) NED at a point (the
    sea's orbital velocity plus any current); ``wave_head(t, point_ned)`` the dynamic
    pressure head (m) for the depth sensor, or None for the plain hydrostatic reading. Both
    are called only at the steps where the DVL (resp. the depth sensor) samples.
    """

    def __init__(self, seed: int, plant_step: float, imu: ImuParams | None = None,
                 dvl: DvlParams | None = None, depth: DepthParams | None = None) -> None:
        st = SensorStreams(seed)
        self.imu = Imu(imu or ImuParams(), plant_step, st.imu)
        self.dvl = Dvl(dvl or DvlParams(), plant_step, st.dvl)
        self.depth = DepthSensor(depth or DepthParams(), plant_step, st.depth)
        self.plant_step = float(plant_step)
        self._line = DelayLine()

    def step(self, k: int, eta: ArrayLike, nu: ArrayLike, water_velocity,  # type: ignore[no-untyped-def]
             wave_head=None) -> list:  # type: ignore[type-arg]
        """Sample the sensors due at plant step k from the true state (eta (6,) NED pose,
        nu (6,) water-relative body velocity) and return the samples whose publish step is
        k, oldest first (IMU before DVL before depth within one step). The water functions
        are evaluated at t = k h (float product, as the engine's t = k Tc)."""
        t = k * self.plant_step
        e = _finite_vec('eta', eta, 6)
        n = _finite_vec('nu', nu, 6)
        if self.imu.due(k):
            self._line.push(self.imu.sample(k, e[3:6], n[3:6]))
        if self.dvl.due(k):
            pt = self.dvl.point_ned(e)
            self._line.push(self.dvl.sample(k, e, n, water_velocity(t, pt)))
        if self.depth.due(k):
            head = 0.0
            if wave_head is not None:
                pt = e[:3] + rotation_zyx(e[3], e[4], e[5]) @ self.depth.params.lever
                head = float(wave_head(t, pt))
            self._line.push(self.depth.sample(k, e, head))
        return self._line.pop_due(k)

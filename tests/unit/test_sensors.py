"""Realistic-vehicle sensor models (auv_plant.sensors): AHRS/IMU, DVL, depth.

Every statistical check states its tolerance; the seeds are fixed, so each test is
deterministic. Tolerances are about 3 standard errors of the estimate at the record length
used (given in each test).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_plant.sensors import (
    ADEV_PEAK_GM,
    DelayLine,
    DepthParams,
    DepthSensor,
    Dvl,
    DvlParams,
    GaussMarkov,
    Imu,
    ImuParams,
    SensorStreams,
    SensorSuite,
    allan_deviation,
    sensor_rng,
    twist_covariance_flu,
)
from auv_plant.errors import PlantInputError, PlantParamError
from auv_waves.pressure import dynamic_pressure_head
from auv_waves.sea import regular_sea

H = 1e-3  # plant step (s)
DEG = math.pi / 180.0


def rot_zyx(phi: float, theta: float, psi: float) -> np.ndarray:
    """Independent Rz Ry Rx (body -> NED) for the tests."""
    rx = np.array([[1, 0, 0], [0, math.cos(phi), -math.sin(phi)],
                   [0, math.sin(phi), math.cos(phi)]])
    ry = np.array([[math.cos(theta), 0, math.sin(theta)], [0, 1, 0],
                   [-math.sin(theta), 0, math.cos(theta)]])
    rz = np.array([[math.cos(psi), -math.sin(psi), 0], [math.sin(psi), math.cos(psi), 0],
                   [0, 0, 1]])
    return rz @ ry @ rx


def run_imu(imu: Imu, n: int):
    """n samples at the IMU's due steps; the true attitude and rates are sinusoids."""
    per = imu.schedule.period_steps
    out = []
    for i in range(n):
        k = i * per
        t = k * H
        eu = (0.1 * math.sin(0.5 * t), 0.05 * math.cos(0.3 * t), 0.2)
        wr = (0.05 * math.cos(0.5 * t), -0.015 * math.sin(0.3 * t), 0.0)
        out.append((eu, wr, imu.sample(k, eu, wr)))
    return out


@pytest.fixture(scope='module')
def imu_record():
    """600 s of the default MTi-300-class IMU at 100 Hz (6e4 samples), seed 11."""
    imu = Imu(ImuParams(), H, sensor_rng(11, 'imu'))
    rec = run_imu(imu, 60_000)
    eu = np.array([r[0] for r in rec])
    wr = np.array([r[1] for r in rec])
    rates = np.array([r[2].rates for r in rec])
    euler = np.array([r[2].euler for r in rec])
    bias = np.array([r[2].gyro_bias for r in rec])
    err = np.array([r[2].attitude_error for r in rec])
    return imu, eu, wr, rates, euler, bias, err


# ----------------------------------------------------------------------------- IMU
def test_imu_schedule_and_stamp() -> None:
    """100 Hz at h = 1 ms: a sample every 10 plant steps, stamped at k h, no latency."""
    imu = Imu(ImuParams(), H, sensor_rng(1, 'imu'))
    assert imu.schedule.period_steps == 10 and imu.schedule.latency_steps == 0
    assert [k for k in range(35) if imu.due(k)] == [0, 10, 20, 30]
    s = imu.sample(20, (0, 0, 0), (0, 0, 0))
    assert s.stamp_ns == 20_000_000 and s.publish_step == 20
    with pytest.raises(PlantInputError, match='not a sample step'):
        imu.sample(25, (0, 0, 0), (0, 0, 0))
    with pytest.raises(PlantInputError, match='increasing order'):
        imu.sample(10, (0, 0, 0), (0, 0, 0))
    imu200 = Imu(dataclasses.replace(ImuParams(), rate_hz=200.0, latency=0.0025), H,
                 sensor_rng(1, 'imu'))
    assert imu200.schedule.period_steps == 5 and imu200.schedule.latency_steps == 3
    s = imu200.sample(15, (0, 0, 0), (0, 0, 0))
    assert s.stamp_ns == 15_000_000 and s.publish_step == 18


def test_gyro_white_noise_matches_the_noise_density(imu_record) -> None:
    """Per-sample std of the white part = N sqrt(fs) = 0.01 deg/s/sqrt(Hz) x 10 = 0.1 deg/s
    (6e4 samples/axis: std error 0.3 %, tol 1 %); Allan deviation of the gyro error at
    tau = 1 s = N (the ARW; 600 clusters, std error about 3 %, tol 10 %)."""
    imu, _, wr, rates, _, bias, _ = imu_record
    white = rates - wr - bias
    expected = 0.01 * DEG * math.sqrt(100.0)
    assert imu.params.gyro_white_std == pytest.approx(expected, rel=1e-12)
    np.testing.assert_allclose(white.std(axis=0), expected, rtol=0.01)
    assert np.all(np.abs(white.mean(axis=0)) < 4 * expected / math.sqrt(len(white)))
    for ax in range(3):
        adev = allan_deviation(rates[:, ax] - wr[:, ax], 0.01, 100)
        assert adev == pytest.approx(0.01 * DEG, rel=0.10)
    # white: the lag-1 autocorrelation of the white part is zero (|r| < 4/sqrt(n))
    w = white[:, 0]
    r1 = np.corrcoef(w[:-1], w[1:])[0, 1]
    assert abs(r1) < 4 / math.sqrt(len(w))


def test_gauss_markov_statistics() -> None:
    """The exact discretisation: steady std sigma at start and after 40 T (4000 processes,
    std error 1.1 %, tol 4 %), correlation e^{-1} over T (pooled, std error 0.004,
    tol 0.015), and the Allan deviation peak 0.6174 sigma at tau = 1.893 T (pooled,
    tol 4 %)."""
    rng = np.random.default_rng(3)
    sigma, T, dt, n_proc, n = 2.0, 10.0, 0.5, 4000, 800  # 40 T
    gm = GaussMarkov(np.full(n_proc, sigma), np.full(n_proc, T), dt,
                     sigma * rng.standard_normal(n_proc))
    xs = np.empty((n, n_proc))
    for i in range(n):
        xs[i] = gm.x
        gm.advance(rng.standard_normal(n_proc))
    assert xs[0].std() == pytest.approx(sigma, rel=0.04)
    assert xs[-1].std() == pytest.approx(sigma, rel=0.04)
    lag = round(T / dt)  # 10 s = T, pooled over 19 starts 2 T apart (76 000 pairs)
    x0 = np.concatenate([xs[i] for i in range(0, n - lag, 2 * lag)])
    x1 = np.concatenate([xs[i + lag] for i in range(0, n - lag, 2 * lag)])
    assert np.corrcoef(x0, x1)[0, 1] == pytest.approx(math.exp(-1.0), abs=0.015)
    m = round(1.8926 * T / dt)  # tau = 1.9 T
    adev2 = np.mean([allan_deviation(xs[:, j], dt, m) ** 2 for j in range(0, n_proc, 4)])
    u = m * dt / T
    analytic = sigma * math.sqrt((2 * u - 3 + 4 * math.exp(-u) - math.exp(-2 * u)) / u ** 2)
    assert analytic == pytest.approx(ADEV_PEAK_GM * sigma, rel=1e-4)
    assert math.sqrt(adev2) == pytest.approx(analytic, rel=0.04)


def test_gyro_bias_is_the_datasheet_instability() -> None:
    """The bias is a Gauss-Markov process whose Allan maximum is the 10 deg/h in-run bias
    stability: steady std 10/0.6174 = 16.2 deg/h, a = exp(-0.01 s / 100 s). The initial
    bias over 2000 IMUs (2000 seeds) has that std (std error 1.6 %, tol 5 %)."""
    p = ImuParams()
    imu = Imu(p, H, sensor_rng(0, 'imu'))
    b_std = 10.0 * DEG / 3600.0 / ADEV_PEAK_GM
    np.testing.assert_allclose(imu.bias_model.sigma, b_std, rtol=1e-9)
    np.testing.assert_allclose(imu.bias_model.a, math.exp(-0.01 / 100.0), rtol=1e-15)
    s0 = imu.sample(0, (0, 0, 0), (0, 0, 0))
    assert s0.gyro_bias == tuple(imu.bias_model.x)  # the first sample carries the initial bias
    b1 = imu.gyro_bias
    assert imu.sample(10, (0, 0, 0), (0, 0, 0)).gyro_bias == b1
    b0 = np.array([Imu(p, H, sensor_rng(s, 'imu')).sample(0, (0, 0, 0), (0, 0, 0)).gyro_bias
                   for s in range(2000)])
    np.testing.assert_allclose(b0.std(axis=0), b_std, rtol=0.05)


def test_attitude_error_is_slow_with_the_datasheet_rms() -> None:
    """Attitude error over 2000 IMUs at 1 Hz (plant step 0.1 s): ensemble RMS roll/pitch
    0.3 deg, heading 1 deg (std error 1.6 %, tol 5 %); correlation over T = 10 s is
    e^{-1} (slow, not white; std error 0.02, tol 0.06) and over 1 s e^{-0.1} (tol 0.02)."""
    p = dataclasses.replace(ImuParams(), rate_hz=1.0)
    errs = []
    for s in range(2000):
        imu = Imu(p, 0.1, sensor_rng(1000 + s, 'imu'))
        errs.append([imu.sample(10 * i, (0, 0, 0), (0, 0, 0)).attitude_error
                     for i in range(11)])
    e = np.array(errs)  # (seed, time, axis)
    rms0 = np.sqrt(np.mean(e[:, 0, :] ** 2, axis=0))
    np.testing.assert_allclose(rms0, [0.3 * DEG, 0.3 * DEG, 1.0 * DEG], rtol=0.05)
    w2 = (0.01 * DEG) ** 2
    for ax, acc in ((0, 0.3 * DEG), (1, 0.3 * DEG), (2, 1.0 * DEG)):
        slow = 1.0 - w2 / acc ** 2
        assert np.corrcoef(e[:, 0, ax], e[:, 10, ax])[0, 1] == pytest.approx(
            slow * math.exp(-1.0), abs=0.06)
        assert np.corrcoef(e[:, 0, ax], e[:, 1, ax])[0, 1] == pytest.approx(
            slow * math.exp(-0.1), abs=0.02)


def test_attitude_output_is_truth_plus_error_with_the_white_part(imu_record) -> None:
    """Measured = true + error (yaw wrapped); consecutive differences of the error at
    100 Hz have variance 2 sw^2 + 2 ss^2 (1 - e^{-dt/T}) (6e4 samples, tol 3 %)."""
    imu, eu, _, _, euler, _, err = imu_record
    d = euler - eu - err
    d[:, 2] = (d[:, 2] + math.pi) % (2 * math.pi) - math.pi
    assert np.max(np.abs(d)) < 1e-12
    p = imu.params
    ss = p.attitude_slow_std
    expected = 2 * p.attitude_white_std ** 2 + 2 * ss ** 2 * (1 - math.exp(-0.01 / 10.0))
    np.testing.assert_allclose(np.diff(err, axis=0).var(axis=0), expected, rtol=0.03)


def test_same_seed_same_samples_other_sensors_do_not_matter() -> None:
    """Same seed -> identical IMU samples, whether or not a DVL and a depth sensor are
    built and sampled from the same seed in between; another seed differs."""
    def imu_only(seed):
        imu = Imu(ImuParams(), H, SensorStreams(seed).imu)
        return [s.rates + s.euler for _, _, s in run_imu(imu, 300)]

    def imu_with_others(seed):
        st = SensorStreams(seed)
        dvl = Dvl(DvlParams(), H, st.dvl)
        dep = DepthSensor(DepthParams(), H, st.depth)
        imu = Imu(ImuParams(), H, st.imu)
        out = []
        for k in range(0, 3000):
            if dvl.due(k):
                dvl.sample(k, (0, 0, 5, 0, 0, 0), (1.8, 0, 0, 0, 0, 0), (0.1, 0, 0))
            if dep.due(k):
                dep.sample(k, (0, 0, 5, 0, 0, 0))
            if imu.due(k):
                t = k * H
                eu = (0.1 * math.sin(0.5 * t), 0.05 * math.cos(0.3 * t), 0.2)
                wr = (0.05 * math.cos(0.5 * t), -0.015 * math.sin(0.3 * t), 0.0)
                s = imu.sample(k, eu, wr)
                out.append(s.rates + s.euler)
        return out

    a = imu_only(42)
    assert a == imu_only(42)
    assert a == imu_with_others(42)
    assert a != imu_only(43)
    # the streams are distinct from each other and from the sea's default_rng(seed)
    first = [sensor_rng(42, s).random() for s in ('imu', 'dvl', 'depth')]
    assert len(set(first + [np.random.default_rng(42).random()])) == 4


# ----------------------------------------------------------------------------- DVL
def test_dvl_measures_over_ground_in_a_regular_wave() -> None:
    """Noise off. The reading minus the water-relative velocity of the DVL point equals the
    orbital velocity of the wave at the DVL point, rotated into the body frame (1e-12 m/s),
    computed here by hand: u_X = a w e^{-kz} cos th along the travel direction, w_D = a w
    e^{-kz} sin th down. The orbital part is 0.2-0.3 m/s, so the test can fail."""
    a, w, beta = 0.5, 1.0, 0.7  # m, rad/s, travel direction (rad)
    sea = regular_sea(a, w, phase=0.3, direction=beta)
    k_w = w * w / 9.81
    p = dataclasses.replace(DvlParams(), noise_floor=0.0, noise_fraction=0.0)
    dvl = Dvl(p, H, sensor_rng(5, 'dvl'))
    assert dvl.schedule.period_steps == 200 and dvl.schedule.latency_steps == 4
    r_d = np.array([0.0, 0.0, 0.5])
    diffs = []
    for i in range(40):  # 8 s at 5 Hz, more than one wave period
        k = 200 * i
        t = k * H
        eta = np.array([1.832 * t, 0.3, 5.0, 0.08 * math.sin(t), -0.04, 0.25])
        nu = np.array([1.832, 0.05 * math.cos(t), -0.02, 0.03, -0.01, 0.005])
        R = rot_zyx(*eta[3:])
        pt = eta[:3] + R @ r_d
        th = w * t - k_w * (pt[0] * math.cos(beta) + pt[1] * math.sin(beta)) + 0.3
        amp = a * w * math.exp(-k_w * pt[2])
        v_orb = np.array([amp * math.cos(th) * math.cos(beta),
                          amp * math.cos(th) * math.sin(beta), amp * math.sin(th)])
        np.testing.assert_allclose(sea.velocity(t, pt[None, :])[0], v_orb, atol=1e-12)
        s = dvl.sample(k, eta, nu, sea.velocity(t, pt[None, :])[0])
        assert s.valid and s.stamp_ns == k * 1_000_000 and s.publish_step == k + 4
        v_rel_point = nu[:3] + np.cross(nu[3:], r_d)
        diff = np.array(s.velocity) - v_rel_point
        np.testing.assert_allclose(diff, R.T @ v_orb, atol=1e-12)
        diffs.append(np.linalg.norm(diff))
    assert 0.2 < max(diffs) < 0.35  # a w e^{-k 5.5} = 0.285 m/s


def test_dvl_noise_and_covariance() -> None:
    """White isotropic noise of std sqrt(0.02626^2 + (0.01 |v|)^2) at |v| = 1.9 m/s:
    5000 pings, std error 1 %, tol 4 %; mean within 4 standard errors; covariance = std^2
    on the diagonal; successive pings uncorrelated (|r| < 4/sqrt(n))."""
    dvl = Dvl(DvlParams(), H, sensor_rng(8, 'dvl'))
    v_true = np.array([1.8, 0.5, -0.3])
    sig = math.sqrt(0.02626 ** 2 + (0.01 * np.linalg.norm(v_true)) ** 2)
    meas, covs = [], []
    for i in range(5000):
        s = dvl.sample(200 * i, (0, 0, 5, 0, 0, 0), np.r_[v_true, 0, 0, 0], (0, 0, 0))
        meas.append(s.velocity)
        covs.append(s.covariance)
    m = np.array(meas)
    np.testing.assert_allclose(m.std(axis=0), sig, rtol=0.04)
    assert np.all(np.abs(m.mean(axis=0) - v_true) < 4 * sig / math.sqrt(5000))
    np.testing.assert_allclose(np.array(covs[0]).reshape(3, 3), sig ** 2 * np.eye(3),
                               rtol=1e-12)
    r1 = np.corrcoef(m[:-1, 0], m[1:, 0])[0, 1]
    assert abs(r1) < 4 / math.sqrt(5000)
    cov = twist_covariance_flu([[1, 0.1, 0.2], [0.1, 2, 0.3], [0.2, 0.3, 3]], 1e6)
    c = np.array(cov).reshape(6, 6)
    np.testing.assert_array_equal(np.diag(c), [1, 2, 3, 1e6, 1e6, 1e6])
    assert c[0, 1] == -0.1 and c[0, 2] == -0.2 and c[1, 2] == 0.3 and c[1, 0] == -0.1


def test_dvl_validity_and_dropouts_do_not_shift_the_noise() -> None:
    """Invalid above max_altitude and below min_altitude (NaN velocity, covariance[0] = -1);
    with a 30 % dropout probability 30 +- 2 % of 5000 pings are invalid (std error 0.65 %);
    the valid pings carry the same noise as with no dropouts (same seed, fixed draws)."""
    p = DvlParams()
    dvl = Dvl(p, H, sensor_rng(2, 'dvl'))
    nu = (1.8, 0, 0, 0, 0, 0)
    s = dvl.sample(0, (0, 0, 5, 0, 0, 0), nu, (0, 0, 0))
    assert s.valid and s.altitude == pytest.approx(20 - 5.5, abs=1e-12)
    deep = dataclasses.replace(p, seafloor_depth=100.0)  # altitude 94.5 m > 36 m
    s = Dvl(deep, H, sensor_rng(2, 'dvl')).sample(0, (0, 0, 5, 0, 0, 0), nu, (0, 0, 0))
    assert not s.valid and all(math.isnan(v) for v in s.velocity) and s.covariance[0] == -1
    s = dvl.sample(200, (0, 0, 19.48, 0, 0, 0), nu, (0, 0, 0))  # altitude 0.02 m < 0.05 m
    assert not s.valid
    a = Dvl(p, H, sensor_rng(9, 'dvl'))
    b = Dvl(dataclasses.replace(p, dropout_probability=0.3), H, sensor_rng(9, 'dvl'))
    n_bad = 0
    for i in range(5000):
        sa = a.sample(200 * i, (0, 0, 5, 0, 0, 0), nu, (0, 0, 0))
        sb = b.sample(200 * i, (0, 0, 5, 0, 0, 0), nu, (0, 0, 0))
        if sb.valid:
            assert sb.velocity == sa.velocity
        else:
            n_bad += 1
    assert n_bad / 5000 == pytest.approx(0.3, abs=0.02)


def test_dvl_latency_through_the_delay_line() -> None:
    """Pings stamped at measurement, released by the delay line 4 steps (4 ms) later."""
    dvl = Dvl(DvlParams(), H, sensor_rng(1, 'dvl'))
    line = DelayLine()
    released = []
    for k in range(1001):
        if dvl.due(k):
            line.push(dvl.sample(k, (0, 0, 5, 0, 0, 0), (1.8, 0, 0, 0, 0, 0), (0, 0, 0)))
        for s in line.pop_due(k):
            released.append((k, s.stamp_ns))
    assert released == [(k + 4, k * 1_000_000) for k in (0, 200, 400, 600, 800)]
    assert len(line) == 1  # the ping of k = 1000 is still held
    assert Dvl(dataclasses.replace(DvlParams(), latency=0.0105), H,
               sensor_rng(1, 'dvl')).schedule.latency_steps == 11


# ----------------------------------------------------------------------------- depth
def test_depth_noise_rate_and_lever_arm() -> None:
    """10 Hz (every 100 steps); std 2 mm (5000 samples, tol 4 %); mean = geometric depth of
    the sensor point + bias (tol 4 std errors); a lever arm 1 m aft at 0.1 rad pitch adds
    +sin(0.1) m (1e-12)."""
    sen = DepthSensor(DepthParams(), H, sensor_rng(4, 'depth'))
    assert sen.schedule.period_steps == 100
    d = np.array([sen.sample(100 * i, (0, 0, 5.0, 0, 0, 0)).depth for i in range(5000)])
    assert d.std() == pytest.approx(0.002, rel=0.04)
    assert abs(d.mean() - 5.0) < 4 * 0.002 / math.sqrt(5000)
    p = dataclasses.replace(DepthParams(), noise_std=0.0, lever_x=-1.0, bias=0.01)
    s = DepthSensor(p, H, sensor_rng(4, 'depth')).sample(0, (0, 0, 5.0, 0, 0.1, 0))
    assert s.true_depth == pytest.approx(5.0 + math.sin(0.1), abs=1e-12)
    assert s.depth == pytest.approx(s.true_depth + 0.01, abs=1e-12)


def test_wave_pressure_head() -> None:
    """The dynamic head is the elevation at z = 0 and a e^{-kz} cos(th) below (1e-12)."""
    sea = regular_sea(0.5, 1.2, phase=0.4, direction=0.3)
    pts = np.array([[3.0, 1.0, 0.0], [3.0, 1.0, 5.0], [-2.0, 4.0, 10.0]])
    h = dynamic_pressure_head(sea, 2.5, pts)
    assert h[0] == pytest.approx(float(sea.elevation(2.5, 3.0, 1.0)), abs=1e-12)
    k = 1.2 ** 2 / 9.81
    for i in (1, 2):
        th = 1.2 * 2.5 - k * (pts[i, 0] * math.cos(0.3) + pts[i, 1] * math.sin(0.3)) + 0.4
        assert h[i] == pytest.approx(0.5 * math.exp(-k * pts[i, 2]) * math.cos(th), abs=1e-12)
    sen = DepthSensor(dataclasses.replace(DepthParams(), noise_std=0.0), H,
                      sensor_rng(4, 'depth'))
    assert sen.sample(0, (3, 1, 5, 0, 0, 0), wave_head=float(h[1])).depth == pytest.approx(
        5.0 + h[1], abs=1e-12)


# ----------------------------------------------------------------------------- suite
def test_suite_equals_the_sensors_called_one_by_one_and_repeats() -> None:
    """2 s at 1 ms in a regular wave: the suite publishes 200 IMU, 10 DVL (4 ms late) and
    20 depth samples, equal to the sensors called by hand on the same seed; a second
    suite on the same seed gives the same samples, another seed different ones."""
    sea = regular_sea(0.5, 1.0, direction=1.2)

    def vel(t, pt):
        return sea.velocity(t, np.asarray(pt)[None, :])[0]

    def head(t, pt):
        return float(dynamic_pressure_head(sea, t, np.asarray(pt)[None, :])[0])

    def truth(k):
        t = k * H
        return (np.array([1.832 * t, 0, 5 + 0.01 * t, 0.05 * math.sin(t), 0.02, 0.1]),
                np.array([1.832, 0.1 * math.cos(t), 0.0, 0.05 * math.cos(t), 0.0, 0.0]))

    def run(seed):
        suite = SensorSuite(seed, H)
        return [(k, s) for k in range(2000) for s in suite.step(k, *truth(k), vel, head)]

    out = run(3)
    kinds = [type(s).__name__ for _, s in out]
    assert (kinds.count('ImuSample'), kinds.count('DvlSample'),
            kinds.count('DepthSample')) == (200, 10, 20)
    st = SensorStreams(3)
    imu, dvl, dep = Imu(ImuParams(), H, st.imu), Dvl(DvlParams(), H, st.dvl), \
        DepthSensor(DepthParams(), H, st.depth)
    by_hand = []
    for k in range(2000):
        eta, nu = truth(k)
        if imu.due(k):
            by_hand.append((k, imu.sample(k, eta[3:], nu[3:])))
        if dvl.due(k):
            pt = dvl.point_ned(eta)
            by_hand.append((k + 4, dvl.sample(k, eta, nu, vel(k * H, pt))))
        if dep.due(k):
            by_hand.append((k, dep.sample(k, eta, head(k * H, eta[:3]))))
    by_hand.sort(key=lambda x: x[0])  # stable: the suite's order within a step
    assert out == by_hand
    assert out == run(3)
    assert out != run(4)


# ----------------------------------------------------------------------------- bad input
def test_every_parameter_has_unit_range_and_source_and_the_defaults_validate() -> None:
    """auv_core.spec.specs lists every field of the realistic-vehicle parameter classes with a
    meaning, a unit (unless dimensionless), a range (or choices) and a source (a citation or
    'ASSUMPTION: ...'), and each default is inside its range."""
    from auv_core.spec import specs
    from auv_plant.fin_actuator import FinEncoderParams, FinServoParams
    from auv_core.fin_lift import FinLiftParams
    n_assumptions = 0
    unitless = set()
    for cls in (ImuParams, DvlParams, DepthParams, FinServoParams, FinEncoderParams,
                FinLiftParams):
        rows = specs(cls)
        assert list(rows) == [f.name for f in dataclasses.fields(cls)]
        for name, spec in rows.items():
            what = f'{cls.__name__}.{name}'
            assert spec.doc and len(spec.source) > 10, what
            assert spec.range_text(name) or spec.choices, what
            if not spec.unit:
                unitless.add(what)
            n_assumptions += 'ASSUMPTION' in spec.source
        cls().validate()
    assert unitless == {'DvlParams.noise_fraction', 'DvlParams.dropout_probability',
                        'FinLiftParams.law', 'FinEncoderParams.rate_source'}
    assert n_assumptions >= 15



@pytest.mark.parametrize(('cls', 'field', 'value', 'message'), [
    (ImuParams, 'gyro_noise_density', -1.0,
     'ImuParams.gyro_noise_density = -1: allowed 0 <= ImuParams.gyro_noise_density <= 0.01 (rad/s/sqrt(Hz))'),
    (ImuParams, 'rate_hz', math.nan, 'ImuParams.rate_hz = nan: allowed 1 <= ImuParams.rate_hz <= 1000 (Hz)'),
    (ImuParams, 'attitude_corr_time', 0.0,
     'ImuParams.attitude_corr_time = 0: allowed 0 < ImuParams.attitude_corr_time <= 10000 (s)'),
    (DvlParams, 'noise_fraction', 2.0,
     'DvlParams.noise_fraction = 2: allowed 0 <= DvlParams.noise_fraction <= 0.5'),
    (DvlParams, 'latency', 'x', "DvlParams.latency = 'x': allowed 0 <= DvlParams.latency <= 1 (s)"),
    (DepthParams, 'noise_std', -0.1,
     'DepthParams.noise_std = -0.1: allowed 0 <= DepthParams.noise_std <= 1 (m)'),
])
def test_bad_parameter_one_line(cls, field, value, message) -> None:
    with pytest.raises(PlantParamError) as err:
        dataclasses.replace(cls(), **{field: value}).validate()
    assert str(err.value) == message and '\n' not in str(err.value)


def test_bad_rate_and_cross_field_checks() -> None:
    """A rate that is not a whole number of plant steps, and the cross-field checks."""
    with pytest.raises(PlantParamError, match=r'^ImuParams.rate_hz = 300: allowed rates'):
        Imu(dataclasses.replace(ImuParams(), rate_hz=300.0), H, sensor_rng(1, 'imu'))
    with pytest.raises(PlantParamError, match=r'^DvlParams.min_altitude = 40'):
        dataclasses.replace(DvlParams(), min_altitude=40.0).validate()
    with pytest.raises(PlantParamError, match=r'^ImuParams.attitude_white_std'):
        dataclasses.replace(ImuParams(), attitude_white_std=0.01).validate()
    with pytest.raises(PlantParamError, match=r'^seed = -1'):
        sensor_rng(-1, 'imu')
    with pytest.raises(PlantInputError, match='true_rates'):
        Imu(ImuParams(), H, sensor_rng(1, 'imu')).sample(0, (0, 0, 0), (0, math.nan, 0))

"""The compiled sensor models (``auv_plant.sensors_jit``) against their references.

Claims checked here:

- the IMU's unit normals drawn up front (``predraw_imu``: one ``standard_normal((n, 12))``)
  are the very samples that n calls of ``Imu.sample`` draw (``standard_normal(12)`` each),
  for several seeds: the same noise stream;
- ``imu_sample`` fed with those rows gives every field of ``Imu.sample``'s ``ImuSample``
  (euler with the wrapped yaw, rates, gyro bias, attitude error) bit for bit, over a long
  record with the Gauss-Markov states running, with default and changed parameters;
- ``wrap`` is Python's ``(a + pi) % (2 pi) - pi`` bit for bit, including its edge values;
- ``encoder_report`` is ``FinEncoder.report`` bit for bit (angles on and near the half-count
  ties, negative zero, large angles; both rate sources), and both refuse non-finite angles.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from auv_plant import sensors_jit
from auv_plant.fin_actuator import FinEncoder, FinEncoderParams
from auv_plant.errors import PlantInputError
from auv_plant.sensors import Imu, ImuParams, sensor_rng

SEED = 20261222


def _imus(seed: int, params: ImuParams, h: float = 0.01) -> tuple[Imu, Imu]:
    return Imu(params, h, sensor_rng(seed, 'imu')), Imu(params, h, sensor_rng(seed, 'imu'))


@pytest.mark.parametrize('seed', [0, 1, 7, 123456789])
def test_predrawn_normals_are_the_samples_the_reference_draws(seed):
    ref, fast = _imus(seed, ImuParams())
    n = 700
    block = sensors_jit.predraw_imu(fast, n)
    rng = ref._rng
    calls = np.array([rng.standard_normal(12) for _ in range(n)])
    assert np.array_equal(block, calls)
    # and both generators are left at the same point of the stream
    assert fast._rng.bit_generator.state == rng.bit_generator.state


@pytest.mark.parametrize('params', [ImuParams(), ImuParams(gyro_bias_corr_time=5.0, attitude_corr_time=0.3,
                                                          roll_pitch_accuracy=0.05, gyro_noise_density=0.008)],
                         ids=['default', 'changed'])
def test_imu_sample_is_bit_identical_to_the_reference(params):
    ref, fast = _imus(SEED, params)
    n = 20000
    st, kc = sensors_jit.pack_imu(fast)
    z = sensors_jit.predraw_imu(fast, n)
    out = np.empty(12)
    rng = np.random.default_rng(SEED)
    for k in range(n):
        eu = rng.normal(0.0, 0.3, 3) + [0.0, 0.0, 8.0 * math.sin(k * 1e-3)]  # yaw over several turns
        wr = rng.normal(0.0, 0.5, 3)
        s = ref.sample(k, eu, wr)
        sensors_jit.imu_sample(st, kc, z, k, *eu.tolist(), *wr.tolist(), out)
        got = out.tolist()
        assert (tuple(got[0:3]), tuple(got[3:6]), tuple(got[6:9]), tuple(got[9:12])) == \
            (s.euler, s.rates, s.gyro_bias, s.attitude_error), k
    assert st.tolist() == list(ref.gyro_bias) + list(ref.slow_attitude_error)


def test_wrap_is_pythons_float_modulo():
    pi = math.pi
    rng = np.random.default_rng(SEED + 1)
    values = np.concatenate([rng.uniform(-40.0, 40.0, 20000), rng.normal(0.0, 1e-3, 1000),
                             [0.0, -0.0, pi, -pi, 2 * pi, -2 * pi, 3 * pi, -3 * pi, np.nextafter(pi, 0),
                              np.nextafter(-pi, 0), 1e17, -1e17, 5e-324]]).tolist()
    for a in values:
        want = (a + pi) % (2.0 * pi) - pi
        got = sensors_jit.wrap(a)
        assert math.copysign(1.0, got) == math.copysign(1.0, want) and got == want, a


@pytest.mark.parametrize('rate_source', ['difference', 'servo'])
@pytest.mark.parametrize('bits', [12, 3, 24])
def test_encoder_report_is_bit_identical_to_the_reference(rate_source, bits):
    params = FinEncoderParams(bits=bits, rate_source=rate_source)
    enc = FinEncoder(params)
    lsb = params.lsb
    es = np.zeros(5)
    q, rate = np.empty(4), np.empty(4)
    rng = np.random.default_rng(SEED + bits)
    for k in range(6000):
        kind = k % 4
        if kind == 0:
            a = rng.uniform(-0.4, 0.4, 4)
        elif kind == 1:  # exactly on the half-count ties, both signs
            a = (rng.integers(-200, 200, 4) + 0.5) * lsb
        elif kind == 2:  # tiny, negative zero, near a tie
            a = np.array([-0.0, -1e-300, 0.49 * lsb, -0.5 * lsb])
        else:
            a = rng.normal(0.0, 50.0, 4)
        w = rng.normal(0.0, 1.0, 4)
        q_ref, r_ref = enc.report(a, w)
        st = sensors_jit.encoder_report(es, lsb, enc.period, rate_source == 'servo', *a.tolist(),
                                        *w.tolist(), q, rate)
        assert st == 0
        assert q.tobytes() == q_ref.tobytes() and rate.tobytes() == r_ref.tobytes(), k
    bad = [0.1, math.nan, 0.0, 0.0]
    with pytest.raises(PlantInputError):
        enc.report(bad, [0.0] * 4)
    before = es.copy()
    assert sensors_jit.encoder_report(es, lsb, enc.period, False, *bad, 0.0, 0.0, 0.0, 0.0, q, rate) == 1
    assert np.array_equal(es, before)

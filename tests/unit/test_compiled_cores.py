"""The compiled cores (numba) against their readable reference implementations.

Claims checked here:

- plant (``plant_jit``) and controller (``controller_jit``): bit-identical to the
  plain-Python-float reference paths of ``Plant`` / ``IntegratedController``
  (``compiled=False``), on random and physical inputs, every mode; in the SERVO actuator
  mode the compiled servo motion (``plant_jit.servo_advance`` / ``servo_ramp_advance``)
  equals ``fin_actuator``'s bit for bit (numba's ``math.exp`` / ``math.log`` are the libm
  functions CPython calls: checked here too), and the plant with it equals the reference
  plant stepping ``FinServo`` bit for bit;
- the IMU round trip compiled (``engine_jit.roll_pitch``): bit-identical to
  ``frames.roll_pitch_via_rep103``;
- wave wrench (``loads_jit``): equal to the numpy reference to 1e-12 of the largest
  component of the wrench over the sample (the kernel's sincos, rank-r map and summation
  order round differently; measured about 3e-14), elevation to 1e-12 m;
- wave wrench from Python (``loads_jit.wrench_packed`` / ``wrench_packed_state`` on the one
  buffer of ``pack_blob``, what ``HullWaveLoads.wrench`` calls): bit-identical to
  ``wrench_into`` on the arrays of ``kernel_args`` (what the fused engine loop calls);
- engine: the fused compiled loop (``engine_jit.run_loop``) equals the per-step path
  through the classes (what the nodes call) bit for bit; the compiled engine stays within
  a stated tolerance of the all-reference engine.
"""
from __future__ import annotations

import dataclasses
import itertools
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from auv_controller.controller import IntegratedController
from auv_controller.params import ControllerInputError, ControlMode, ModelTerms
from auv_plant import fin_actuator, plant_jit
from auv_core.actuator import ActuatorMode, ActuatorParams
from auv_core.frames import roll_pitch_via_rep103
from auv_plant.model import Plant
from auv_plant.errors import PlantInputError
from auv_sil.sim import engine
from auv_sil.sim.scenario import DepthReference, Scenario, core_params
from auv_waves import loads_jit
from auv_waves.loads import HullWaveLoads
from auv_waves.params import PhaseReference, WaveInputError

BASE = Scenario()
RNG_SEED = 20261213


def _plant_params(mode: ActuatorMode):
    p = core_params(BASE).plant
    return dataclasses.replace(p, actuator=ActuatorParams(mode=mode))


@pytest.mark.parametrize('mode', [ActuatorMode.IDEAL, ActuatorMode.LIMITED])
def test_plant_step_is_bit_identical_to_the_plain_float_reference(mode):
    rng = np.random.default_rng(RNG_SEED)
    pp = _plant_params(mode)
    eta0 = [0.0, 0.0, 5.0, 0.2, -0.1, 0.3]
    pc = Plant(pp, eta0=eta0)
    pr = Plant(pp, eta0=eta0, compiled=False)
    assert pc.compiled and not pr.compiled
    near_stop = 0
    for k in range(4000):
        scale = 10.0 if k % 500 < 250 else 0.5  # large commands drive LIMITED fins to the stops
        cmd = (rng.normal(size=4) * scale).tolist()
        if k % 97 == 0:
            cmd[k % 4] = math.nan  # non-finite command reads as 0 in both
        if k % 5 == 0:
            cmd[2], cmd[3] = cmd[0], cmd[1]  # mirrored pairs: the twin shortcut
        wave = (rng.normal(size=6) * [0, 80, 200, 20, 60, 10]).tolist()
        tc = (1e-3, 2e-3, 5e-3)[k % 3]
        pc.step(cmd, wave, tc)
        pr.step(cmd, wave, tc)
        if mode is ActuatorMode.LIMITED and np.max(np.abs(pr.alpha)) > pp.actuator.angle_max * 0.9:
            near_stop += 1
        assert pc.state_list() == pr.state_list(), k
    assert pc.t == pr.t
    assert np.array_equal(pc.mean_acceleration, pr.mean_acceleration)
    assert np.array_equal(pc.fin_wrench_mean, pr.fin_wrench_mean)
    if mode is ActuatorMode.LIMITED:
        assert near_stop > 100  # the near-stop / split sub-step paths were exercised
    with pytest.raises(Exception, match='tau_wave'):
        pc.step([0.0] * 4, [0.0, math.inf, 0.0, 0.0, 0.0, 0.0], 1e-3)
    assert pc.state_list() == pr.state_list()


def test_numba_exp_and_log_are_the_libm_functions_cpython_calls():
    """The servo motion's only transcendental functions: the compiled ones equal
    CPython's ``math.exp`` / ``math.log`` bit for bit."""
    import numba

    @numba.njit
    def exp_log(x, y, ex, lg):
        for i in range(x.size):
            ex[i] = math.exp(x[i])
        for i in range(y.size):
            lg[i] = math.log(y[i])

    rng = np.random.default_rng(RNG_SEED + 5)
    x = np.concatenate([-rng.uniform(0.0, 1.0, 20000), -rng.exponential(1.0, 20000),
                        rng.uniform(-745.0, 709.0, 5000), -np.logspace(-15, 2, 2000), [0.0, -0.0]])
    y = np.concatenate([rng.uniform(0.0, 1.0, 20000), np.logspace(-300, 300, 2000)])
    ex, lg = np.empty_like(x), np.empty_like(y)
    exp_log(x, y, ex, lg)
    assert ex.tolist() == [math.exp(v) for v in x.tolist()]
    assert lg.tolist() == [math.log(v) for v in y.tolist()]


def test_servo_kernels_are_bit_identical_to_fin_actuator():
    rng = np.random.default_rng(RNG_SEED + 6)
    amax = math.radians(20.0)
    n_slew = n_ramp_stop = 0
    for k in range(20000):
        T = float(rng.choice([0.1, 0.02, 0.5, float(rng.uniform(0.005, 1.0))]))
        wmax = float(rng.choice([math.radians(60.0), 100.0, float(rng.uniform(0.05, 5.0))]))
        alpha = float(rng.uniform(-amax, amax))
        ref = float(rng.choice([alpha, amax, -amax, float(rng.uniform(-amax, amax))]))
        h = float(rng.choice([1e-3, 1e-2, 1e-9, float(rng.uniform(0.0, 0.05))]))
        if h <= 0.0:
            continue
        v = float(rng.choice([0.0, 1e4, -1e4, float(rng.normal() * 5.0), float(rng.normal() * 0.01),
                              wmax, -wmax]))
        if k % 11 == 0:  # the fin exactly on the band edge
            ref = max(-amax, min(amax, alpha + math.copysign(T * wmax, v or 1.0)))
        got = plant_jit.servo_advance(alpha, ref, h, T, wmax)
        assert got == fin_actuator.servo_advance(alpha, ref, h, T, wmax), (alpha, ref, h, T, wmax)
        got = plant_jit.servo_ramp_advance(alpha, ref, v, h, T, wmax, amax)
        want = fin_actuator.servo_ramp_advance(alpha, ref, v, h, T, wmax, amax)
        assert got == want, (alpha, ref, v, h, T, wmax, amax)
        n_slew += abs(want[1]) == wmax
        n_ramp_stop += abs(want[2]) == amax and v != 0.0
    assert n_slew > 1000 and n_ramp_stop > 1000  # the slew and stop pieces were exercised


SERVO_CASES = [
    {},  # the realistic vehicle's servo: T = 0.1 s, 60 deg/s
    {'steady_lift': True},  # as in the realistic preset
    {'time_constant': 0.02, 'rate_max': 100.0},  # mostly the linear lag
    {'time_constant': 0.5, 'rate_max': 0.2, 'steady_lift': True},  # mostly slewing
]


@pytest.mark.parametrize('case', SERVO_CASES, ids=lambda c: ','.join(f'{k}={v}' for k, v in c.items()) or 'default')
def test_servo_plant_step_is_bit_identical_to_the_finservo_reference(case):
    """Random rate commands with NaN, +-inf, +-1e300 and > 1e4 rad/s entries, phases that
    drive the fins onto both stops, mirrored pairs, 100 Hz (10 sub-steps) and other periods:
    the compiled SERVO plant equals the reference (FinServo) plant bit for bit, and the fin
    state stays inside the stops and the rate limit."""
    case = dict(case)
    lift = case.pop('steady_lift', False)
    base = core_params(BASE).plant
    pp = dataclasses.replace(base, fins=dataclasses.replace(base.fins, steady_lift=lift),
                             actuator=ActuatorParams(mode=ActuatorMode.SERVO, **case))
    ap = pp.actuator
    kw = dict(eta0=[0.0, 0.0, 5.0, 0.2, -0.1, 0.3], alpha0=[0.1, -0.2, 0.0, ap.angle_max])
    pc = Plant(pp, **kw)
    pr = Plant(pp, compiled=False, **kw)
    assert pc.compiled and not pr.compiled
    assert pc.state_list() == pr.state_list()
    rng = np.random.default_rng(RNG_SEED + 7)
    specials = [math.nan, math.inf, -math.inf, 1e300, -1e300, 3e4, -0.0]
    near_stop = mid = 0
    for k in range(2500):
        if k == 1200:  # reset with a fin on a stop: both start again from rest there
            for p in (pc, pr):
                p.reset(eta0=[0.0, 0.0, 5.0, 0.0, 0.0, 0.0], alpha0=[-ap.angle_max, 0.0, 0.05, 0.0])
        mean = (8.0, -8.0, 0.0, 0.5, -0.5)[(k // 250) % 5]  # to both stops, then about
        cmd = (rng.normal(mean, 3.0, 4)).tolist()
        if k % 7 == 0:
            cmd[k % 4] = specials[k % len(specials)]
        if k % 13 == 0:
            cmd = [0.0] * 4  # held reference: the lag settles
        if k % 5 == 0:
            cmd[2], cmd[3] = cmd[0], cmd[1]  # mirrored pairs: the twin shortcut
        wave = (rng.normal(size=6) * [0, 80, 200, 20, 60, 10]).tolist()
        tc = (1e-2, 1e-2, 1e-2, 1e-3, 5e-3, 3e-3)[k % 6]
        cmd_arr = np.array(cmd) if k % 2 else cmd  # as the engine (arrays) and nodes (lists) pass it
        pc.step(cmd_arr, wave, tc)
        pr.step(cmd, wave, tc)
        assert pc.state_list() == pr.state_list(), k
        assert np.array_equal(pc.mean_acceleration, pr.mean_acceleration), k
        assert np.array_equal(pc.fin_wrench_mean, pr.fin_wrench_mean), k
        al, om = pc.alpha, pc.omega
        assert np.all(np.abs(al) <= ap.angle_max) and np.all(np.abs(om) <= ap.rate_max * (1 + 1e-12)), k
        near_stop += int(np.any(np.abs(al) > 0.99 * ap.angle_max))
        mid += int(np.all(np.abs(al) < 0.9 * ap.angle_max))
    assert pc.t == pr.t
    assert near_stop > 200 and mid > 200  # the fins were driven onto the stops, and away again
    # the same errors, state unchanged in both
    for p in (pc, pr):
        with pytest.raises(PlantInputError, match='tau_wave'):
            p.step([0.0] * 4, [0.0, math.inf, 0.0, 0.0, 0.0, 0.0], 1e-2)
        with pytest.raises(PlantInputError, match='omega0'):
            p.reset(omega0=[0.0, 0.1, 0.0, 0.0])
    assert pc.state_list() == pr.state_list()


def test_servo_plant_kernel_args_carry_the_servo_state():
    """The servo's state lives in the kernel's state array after the 19 plant states, so
    that ``plant_jit.step`` (what the fused engine calls) steps it with the plant's own
    arguments: a step through the kernel equals a step through the class."""
    pp = dataclasses.replace(core_params(BASE).plant, actuator=ActuatorParams(mode=ActuatorMode.SERVO))
    a, b = Plant(pp, alpha0=[0.1, 0.0, 0.0, -0.1]), Plant(pp, alpha0=[0.1, 0.0, 0.0, -0.1])
    s, aux, kc = a.kernel_args
    assert s.shape == (plant_jit.S_LEN,) and kc.shape == (plant_jit.K_LEN,)
    assert s[19:23].tolist() == [0.1, 0.0, 0.0, -0.1] and not np.any(s[23:])
    for k in range(30):
        cmd = [3.0, -1.0, math.nan, 0.5] if k < 20 else [0.0] * 4
        assert plant_jit.step(s, aux, kc, *cmd, 10.0, 50.0, 5.0, 20.0, 1.0, 1e-2, 10) == 0
        b.step(cmd, [0.0, 10.0, 50.0, 5.0, 20.0, 1.0], 1e-2)
        assert a.state_list() == b.state_list() and np.array_equal(a.fin_wrench_mean, b.fin_wrench_mean)
    # a period that ends on the sub-step: the ramp is over, the reference held
    assert s[27] == 0.0 and not np.any(s[23:27])


@pytest.mark.parametrize('mode,terms,adapt', list(itertools.product(
    list(ControlMode), list(ModelTerms), [True, False])))
def test_controller_step_is_bit_identical_to_the_plain_float_reference(mode, terms, adapt):
    rng = np.random.default_rng(RNG_SEED + 1)
    base = core_params(BASE)
    cp = dataclasses.replace(base.controller, mode=mode, model_terms=terms, adapt_eps=adapt)
    args = (cp, base.plant.vehicle, base.plant.fins)
    a = IntegratedController(*args)
    b = IntegratedController(*args, compiled=False)
    assert a.compiled and not b.compiled
    for k in range(1500):
        big = 30.0 if k % 300 < 20 else 1.0  # drives the neurons into their clamps
        x = (rng.normal(size=6) * 0.1 * big).tolist()
        al = (rng.normal(size=4) * 0.4).tolist()
        om = (rng.normal(size=4)).tolist()
        if k % 400 == 7:
            al[0] = al[2] = 1.5707  # the cos floor of [48]
        wave = (rng.normal(size=6) * 100).tolist()
        kw = {}
        if terms is not ModelTerms.MEASURED:
            kw = dict(zip(('v', 'w', 'vdot', 'wdot', 'rdot'), (rng.normal(size=5) * 0.1).tolist()))
        if k % 9 == 0:
            al = om = None
        t = k * 1e-3
        oa = a.step(t, *x[:5], al, om, wave, **kw)
        ob = b.step(t, *x[:5], al, om, wave, **kw)
        assert oa == ob, k
        if k % 250 == 3:  # a non-finite input: the same error, state unchanged in both
            for c in (a, b):
                with pytest.raises(ControllerInputError, match='phi'):
                    c.step(t, math.nan, *x[1:5], al, om, wave, **kw)
    a.reset()
    b.reset()
    assert a.step(0.0, 0.1, 0.1, 0.0, 0.0, 0.0, None, None, None, **kw) == \
        b.step(0.0, 0.1, 0.1, 0.0, 0.0, 0.0, None, None, None, **kw)


def test_compiled_imu_round_trip_is_bit_identical():
    from auv_sil.sim.engine_jit import roll_pitch
    rng = np.random.default_rng(RNG_SEED + 2)
    angles = np.concatenate([rng.normal(size=(2000, 3)) * 0.2,
                             rng.uniform(-math.pi, math.pi, size=(2000, 3)),
                             [[0.0, math.pi / 2, 0.0], [0.0, -math.pi / 2, 1.0], [1e-300, 0.0, -3.0]]])
    for phi, theta, psi in angles.tolist():
        assert roll_pitch(phi, theta, psi) == roll_pitch_via_rep103(phi, theta, psi)


def test_sincos_kernel_against_libm():
    rng = np.random.default_rng(RNG_SEED + 3)
    a = np.concatenate([rng.uniform(-2000, 2000, 5000), rng.uniform(-1e5, 1e5, 1000),
                        [0.0, -0.0, math.pi / 4, math.pi / 2, math.pi, 1e-9]])
    c, s = np.empty_like(a), np.empty_like(a)
    loads_jit.sincos_into(a, c, s, a.size)
    # about 1 ulp of the result; the reduction is exact to ~1e-31 * |a|
    assert np.max(np.abs(c - np.cos(a))) < 4e-16
    assert np.max(np.abs(s - np.sin(a))) < 4e-16
    big = np.array([2e5, -3e7, 1e12])  # beyond the reduction's range: libm
    c, s = np.empty(3), np.empty(3)
    loads_jit.sincos_into(big, c, s, 3)
    assert c.tolist() == [math.cos(x) for x in big] and s.tolist() == [math.sin(x) for x in big]


WAVE_CASES = [
    {},
    {'encounter_deg': 45.0},
    {'encounter_deg': 135.0, 'depth_m': 10.0},
    {'encounter_deg': 90.0, 'depth_reference': DepthReference.ACTUAL},
    {'n_components': 37, 'encounter_deg': 60.0},
]


@pytest.mark.parametrize('case', WAVE_CASES, ids=lambda c: ','.join(f'{k}={v}' for k, v in c.items()) or 'default')
def test_wave_wrench_kernel_matches_the_numpy_reference(case):
    s = dataclasses.replace(BASE, **case)
    p = core_params(s)
    wc = HullWaveLoads(p.waves, s.control_period)
    wr = HullWaveLoads(p.waves, s.control_period, compiled=False)
    assert wc.compiled and not wr.compiled
    rng = np.random.default_rng(RNG_SEED + 4)
    got, ref, dz = [], [], []
    for _ in range(300):  # random states
        t = float(rng.uniform(0.0, 400.0))
        eta = [rng.normal() * 100, rng.normal() * 10, s.depth_m + rng.normal() * 0.3,
               rng.normal() * 0.1, rng.normal() * 0.1, 0.0]
        nu = [s.speed, *(rng.normal(size=5) * 0.1)]
        nd = (rng.normal(size=6) * 0.1).tolist()
        a, za = wc.wrench_and_elevation(t, eta, nu, nd)
        b, zb = wr.wrench_and_elevation(t, eta, nu, nd)
        assert np.array_equal(wc.wrench(t, eta, nu, nd), a)  # the two entry points agree
        got.append(a)
        ref.append(b)
        dz.append(za - zb)
    got, ref = np.array(got), np.array(ref)
    scale = np.max(np.abs(ref))
    assert scale > 1.0
    assert np.max(np.abs(got - ref)) <= 1e-12 * scale
    assert np.max(np.abs(dz)) <= 1e-12


def test_wave_wrench_on_a_physical_trajectory():
    s = dataclasses.replace(BASE, duration_s=3.0, transient_s=1.0, encounter_deg=45.0)
    res = engine.run(s, record=True)
    p = core_params(s)
    wr = HullWaveLoads(p.waves, s.control_period, compiled=False)
    # a plant driven by the reference wrench and a fin pattern: physical states and rates
    ref_k = []
    plant = Plant(p.plant, eta0=[0.0, 0.0, s.depth_m, 0.0, 0.0, 0.0])
    wc = HullWaveLoads(p.waves, s.control_period)
    worst = 0.0
    prev = None
    for k in range(0, s.n_steps, 50):
        x = plant.state_list()
        eta, nu = x[0:6], x[6:12]
        nd = [0.0] * 6 if prev is None else [(a - b) / s.control_period for a, b in zip(nu, prev)]
        prev = nu
        a = wc.wrench(k * s.control_period, eta, nu, nd)
        b = wr.wrench(k * s.control_period, eta, nu, nd)
        ref_k.append(b[3])
        worst = max(worst, float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b))))))
        plant.step([0.5, -0.5, 0.5, -0.5], b, s.control_period)
    assert worst <= 1e-12
    # the engine's recorded wave roll moment is of the same magnitude as the reference's
    assert 0.1 < np.max(np.abs(res.record.wave_roll_moment)) / np.max(np.abs(ref_k)) < 10.0


PACKED_CASES = list(itertools.product([DepthReference.NOMINAL, DepthReference.ACTUAL],
                                      [PhaseReference.ODOMETRY, PhaseReference.NOMINAL_TRACK]))


@pytest.mark.parametrize('depth_ref,phase_ref', PACKED_CASES,
                         ids=lambda v: v.name.lower())
def test_wave_wrench_packed_entry_is_bit_identical_to_wrench_into(depth_ref, phase_ref):
    s = dataclasses.replace(BASE, encounter_deg=60.0, depth_reference=depth_ref)
    p = dataclasses.replace(core_params(s).waves, phase_reference=phase_ref)
    wc = HullWaveLoads(p, s.control_period)
    ka = wc.kernel_args
    blob = wc._blob
    views = loads_jit._views(blob)
    assert len(views) == len(ka) and all(v.shape == a.shape for v, a in zip(views, ka))
    assert all(np.array_equal(v, a) for v, a in zip(views[:8], ka[:8]))  # the constants
    rng = np.random.default_rng(RNG_SEED + 5)
    for _ in range(300):
        t = float(rng.uniform(0.0, 400.0))
        eta = [rng.normal() * 100, rng.normal() * 10, s.depth_m + rng.normal() * 0.3,
               rng.normal() * 0.1, rng.normal() * 0.1, 0.0]
        nu = [s.speed, *(rng.normal(size=5) * 0.1).tolist()]
        nd = (rng.normal(size=6) * 0.1).tolist()
        e, v, a = np.array(eta), np.array(nu), np.array(nd)
        ref = np.empty(6)
        z_ref = loads_jit.wrench_into(t, e, v, a, *ka, ref)
        w, z = wc.wrench_and_elevation(t, eta, nu, nd)  # lists: the buffer's state block
        assert np.array_equal(w, ref) and z == z_ref
        assert np.array_equal(wc.wrench(t, eta, nu, nd), ref)
        w, z = wc.wrench_and_elevation(t, e, v, a)  # float64 arrays: wrench_packed_state
        assert np.array_equal(w, ref) and z == z_ref
        assert np.array_equal(wc.wrench(t, e, v, a), ref)
        out = np.empty(6)
        assert loads_jit.wrench_packed_state(t, e, v, a, blob, out) == z_ref
        assert np.array_equal(out, ref)
    assert np.max(np.abs(ref)) > 1.0


def test_wave_wrench_accepts_any_array_like_state():
    wc = HullWaveLoads(core_params(BASE).waves, BASE.control_period)
    eta = [3.0, -1.0, 5.1, 0.01, -0.02, 0.0]
    nu = [1.832, 0.01, -0.02, 0.01, 0.02, 0.0]
    nd = [0.0, 0.1, -0.1, 0.0, 0.2, 0.0]
    ref = wc.wrench(1.5, np.array(eta), np.array(nu), np.array(nd))
    for args in ((1.5, tuple(eta), tuple(nu), tuple(nd)),
                 (np.float64(1.5), eta, np.array(nu), nd),  # mixed list / array
                 (1.5, [np.float64(x) for x in eta], nu, nd),  # numpy scalars
                 (1.5, eta, nu, np.array(nd)[None, :][0]),  # a view
                 (1.5, eta, [str(x) for x in nu], nd)):  # numpy reads strings: so does wrench
        assert np.array_equal(wc.wrench(*args), ref)
        assert np.array_equal(wc.wrench_and_elevation(*args)[0], ref)
    ints = wc.wrench(2, [3, -1, 5, 0, 0, 0], [2, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0])
    assert np.array_equal(ints, wc.wrench(2.0, [3.0, -1.0, 5.0, 0, 0, 0], np.array([2.0, 0, 0, 0, 0, 0]),
                                          np.zeros(6)))
    f32 = np.array(eta, dtype=np.float32)
    assert np.array_equal(wc.wrench(1.5, f32, nu, nd), wc.wrench(1.5, f32.tolist(), nu, nd))
    for bad in ((eta[:5], nu + [0.0], nd + [0.0]),  # 19 numbers in all, split wrongly
                (eta[:5], nu + [0.0], nd), (eta, nu[:5], nd), (eta, nu, nd + [0.0]),
                (np.array(eta[:5]), nu, nd), (eta, nu, np.zeros((1, 6))), (eta, 1.0, nd)):
        with pytest.raises(WaveInputError):
            wc.wrench(1.5, *bad)
        with pytest.raises(WaveInputError):
            wc.wrench_and_elevation(1.5, *bad)


FUSED_CASES = [
    {},
    {'mode': 'roll_only', 'encounter_deg': 45.0},
    {'mode': 'off', 'depth_m': 10.0},
    {'model_terms': 'measured', 'depth_reference': 'actual', 'encounter_deg': 135.0},
    {'actuator': 'limited', 'initial_roll_deg': 10.0, 'control_rate_hz': 200.0},
    {'disturbance': 'none', 'initial_pitch_deg': 5.0},
    {'actuator': 'servo'},  # the compiled servo in the fused loop, 1 kHz
    {'actuator': 'servo', 'steady_lift': True, 'control_rate_hz': 100.0, 'model_terms': 'measured',
     'initial_roll_deg': 10.0},  # the realistic preset's plant and rate, ideal sensors
]


@pytest.mark.parametrize('case', FUSED_CASES, ids=lambda c: ','.join(f'{k}={v}' for k, v in c.items()) or 'default')
def test_fused_engine_equals_the_per_step_class_path_bit_for_bit(case):
    s = Scenario.from_mapping({'duration_s': 4.0, 'transient_s': 1.0, **case})
    fused = engine.run(s, record=True, fused=True)
    step = engine.run(s, record=True, fused=False)
    for name in ('phi', 'theta', 'wave_roll_moment', 'wave_pitch_moment', 'fin_angle',
                 'fin_rate', 'rate_cmd'):
        assert np.array_equal(getattr(fused.record, name), getattr(step.record, name)), name
    assert fused.stats == step.stats
    assert np.max(np.abs(fused.record.rate_cmd)) > 0.0 or s.mode is ControlMode.OFF


def test_compiled_engine_stays_close_to_the_reference_engine():
    """Open loop the compiled engine follows the reference to 1e-12. Closed loop it does not
    stay near the reference trajectory: the sliding-mode law (|s|^beta, beta < 1, and the
    adaptive neuron) amplifies the wave kernel's ~1e-14 rounding differences to the size of
    the controlled residual within about 1 s (as it would any 1e-14 perturbation); the
    efficiencies, which the experiment reports, agree to a fraction of a percent point."""
    s = Scenario.from_mapping({'duration_s': 5.0, 'transient_s': 1.0, 'encounter_deg': 45.0})
    off = dataclasses.replace(s, mode=ControlMode.OFF)
    res = {}
    for name, sc in (('off', off), ('int', s)):
        res[name] = (engine.run(sc, record=True), engine.run(sc, record=True, compiled=False))
    c, r = res['off']
    for name in ('phi', 'theta', 'wave_roll_moment', 'wave_pitch_moment'):
        a, b = getattr(c.record, name), getattr(r.record, name)
        assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(b)), name
    assert not np.array_equal(c.record.wave_roll_moment, r.record.wave_roll_moment)
    (ci, ri), (co, ro) = res['int'], res['off']
    for var in ('roll_var_deg2', 'pitch_var_deg2'):
        eff_c = 1.0 - getattr(ci.stats, var) / getattr(co.stats, var)
        eff_r = 1.0 - getattr(ri.stats, var) / getattr(ro.stats, var)
        assert eff_r > 0.9 and abs(eff_c - eff_r) < 0.005, var


def test_reference_switch_environment_variable():
    code = ('from auv_plant.model import Plant; from auv_waves.loads import HullWaveLoads; '
            'from auv_core import jit; print(jit.COMPILED, Plant().compiled)')
    env = dict(os.environ, AUV_SIL_CORES='reference')
    out = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ['False', 'False']
    env['AUV_SIL_CORES'] = 'bogus'
    bad = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True, text=True)
    assert bad.returncode != 0 and 'AUV_SIL_CORES' in bad.stderr

"""In-process engine: the wave, plant and controller cores coupled without DDS.

The loop is the step order of ``docs/reference/conventions.md``, the same one the node graph runs:

1. the plant's state at t_k (what the plant node publishes);
2. the backward-difference acceleration nu_dot_k = (nu_k - nu_{k-1})/Tc of the odometry's
   body velocity (``auv_waves.motion.BackwardDifference``, zero at k = 0), computed once,
   and the wave wrench W_k from t_k, the odometry and nu_dot_k, as the wave node computes it;
3. the controller's command u_k from the IMU attitude and rates and the fin state at t_k,
   in feedforward mode the wave wrench W_{k-1} (one period of delay), and, when its
   ``model_terms`` is PAPER or FULL (the Scenario default), the body velocity v, w at t_k
   and the same backward difference's v_dot, w_dot, r_dot (the controller node takes them
   from the odometry twist with the same formula);
4. the plant integrates t_k -> t_{k+1} with u_k and W_k held.

The controller sees the attitude after the same Euler -> REP-103 quaternion -> Euler round
trip that the IMU message imposes in the graph, so that the engine and the graph compute
bit-identical trajectories.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from auv_controller.controller import IntegratedController
from auv_controller.law import Input, Law, Sample
from auv_controller.params import ControllerParams, ControlMode, Disturbance, ModelTerms
from auv_core.fins import FinParams
from auv_core.vehicle import VehicleParams
from auv_core.frames import roll_pitch_via_rep103 as roll_pitch
from auv_plant.model import Plant
from auv_plant.sensing import Sensing
from auv_waves.loads import HullWaveLoads
from auv_waves.motion import BackwardDifference

from auv_sil.errors import NoRecordError
from auv_sil.sim import core_cache, engine_realistic
from auv_sil.sim.scenario import Scenario, build_law, core_params
from auv_sil.sim.stats import RunStats, run_stats

__all__ = ['Cores', 'build_cores', 'RunRecord', 'RunResult', 'run', 'record_columns', 'NU_COLUMNS']


@dataclass
class Cores:
    """The three cores of one run, built from a scenario (as the nodes build them)."""

    plant: Plant
    waves: HullWaveLoads
    law: Law | None  # None: mode off (the bench owns OFF: zero fin-rate commands, no law called)
    motion: BackwardDifference
    sensing: Sensing
    off_core: IntegratedController | None = None  # OFF in the fused loop: the bench's zero-command kernel

    @property
    def fused_controller(self) -> IntegratedController | None:
        """The compiled controller kernel the fused loop runs: the law's, or the bench's OFF one."""
        return self.off_core if self.law is None else self.law.fused_core


def build_cores(s: Scenario, *, compiled: bool | None = None) -> Cores:
    """Build the cores for scenario ``s``; the plant starts at the scenario's depth and angles.

    ``compiled``: True / False builds every core compiled / as its reference; None (default)
    leaves each core's default (compiled unless ``AUV_SIL_CORES=reference``), as the nodes do.
    """
    p = core_params(s)
    kw = {} if compiled is None else {'compiled': compiled}
    plant = Plant(p.plant, eta0=[0.0, 0.0, s.depth_m, math.radians(s.initial_roll_deg),
                                 math.radians(s.initial_pitch_deg), 0.0], **kw)
    waves = core_cache.wave_loads(p.waves, s.control_period, **kw)  # built once per sea and thread
    law = build_law(s, compiled=compiled)
    off_core = None
    if law is None:
        # The bench's OFF: zero rate commands. The fused loop takes them from the paper
        # kernel in mode OFF, whose command is exactly 0 whatever its inputs (test_plugins).
        off_core = IntegratedController(ControllerParams(mode=ControlMode.OFF, T=s.control_period,
                                                         disturbance=Disturbance.NONE,
                                                         model_terms=ModelTerms.MEASURED),
                                        VehicleParams(U0=s.speed), FinParams(), **kw)
    # the sensed state from the same models, seed, tick and sea as the plant node's
    sensing = Sensing(p.sensing, tick=s.control_period, seed=s.seed, sea=waves.sea)
    return Cores(plant=plant, waves=waves, law=law, motion=BackwardDifference(s.control_period),
                 sensing=sensing, off_core=off_core)


@dataclass
class RunRecord:
    """Time series of one run, one row per control step k (at t_k, before the step)."""

    t: NDArray[np.float64]  # (n,) s
    phi: NDArray[np.float64]  # (n,) roll, rad (FRD)
    theta: NDArray[np.float64]  # (n,) pitch, rad (FRD)
    wave_roll_moment: NDArray[np.float64]  # (n,) K of W_k, N m (FRD)
    wave_pitch_moment: NDArray[np.float64]  # (n,) M of W_k, N m (FRD)
    fin_angle: NDArray[np.float64]  # (n, 4) rad
    fin_rate: NDArray[np.float64]  # (n, 4) rad/s
    rate_cmd: NDArray[np.float64]  # (n, 4) rad/s
    nu: NDArray[np.float64]  # (n, 6) body velocity [u v w p q r] relative to the water (FRD)

    def to_pandas(self) -> Any:
        """The record as a ``pandas.DataFrame``: one row per control step k, indexed by t_k.

        The index is ``t_s`` (s, sim time, t_k = k Tc). Columns are in SI units, the unit in
        the name (radians, not degrees): ``phi_rad``, ``theta_rad`` (FRD),
        ``wave_roll_moment_N_m``, ``wave_pitch_moment_N_m``, per fin i = 1..4
        ``fin<i>_angle_rad``, ``fin<i>_rate_rad_s``, ``fin<i>_rate_cmd_rad_s``, and the body
        velocity ``u_m_s``, ``v_m_s``, ``w_m_s``, ``p_rad_s``, ``q_rad_s``, ``r_rad_s`` (FRD,
        relative to the water). Every column holds exactly the array's float64 values.

        pandas is an optional dependency of the bench: imported here only.
        """
        import pandas as pd  # optional dependency

        return pd.DataFrame(record_columns(self), index=pd.Index(self.t, name='t_s'))


@dataclass
class RunResult:
    """What one in-process run produced."""

    scenario: Scenario
    stats: RunStats
    record: RunRecord | None
    wall_s: float
    steps: int
    extra: dict[str, float] = field(default_factory=dict)

    @property
    def us_per_step(self) -> float:
        """Wall-clock microseconds per control step (all cores)."""
        return 1e6 * self.wall_s / max(self.steps, 1)

    def to_pandas(self) -> Any:
        """The run's time series as a ``pandas.DataFrame`` (:meth:`RunRecord.to_pandas`).

        Raises :class:`auv_sil.errors.NoRecordError` for a run made with ``record=False``.
        """
        if self.record is None:
            raise NoRecordError(f'run {self.scenario.label} was made with record=False: it has no time series; '
                                f'run it with record=True')
        return self.record.to_pandas()


#: Body-velocity components of ``RunRecord.nu`` and their units, in the column names.
NU_COLUMNS = ('u_m_s', 'v_m_s', 'w_m_s', 'p_rad_s', 'q_rad_s', 'r_rad_s')


def record_columns(rec: RunRecord) -> dict[str, NDArray[np.float64]]:
    """The columns of :meth:`RunRecord.to_pandas`, name -> (n,) array (views of the record's arrays)."""
    cols: dict[str, NDArray[np.float64]] = {'phi_rad': rec.phi, 'theta_rad': rec.theta,
                                            'wave_roll_moment_N_m': rec.wave_roll_moment,
                                            'wave_pitch_moment_N_m': rec.wave_pitch_moment}
    for name, array, unit in (('angle', rec.fin_angle, 'rad'), ('rate', rec.fin_rate, 'rad_s'),
                              ('rate_cmd', rec.rate_cmd, 'rad_s')):
        for i in range(array.shape[1]):
            cols[f'fin{i + 1}_{name}_{unit}'] = array[:, i]
    for i, name in enumerate(NU_COLUMNS):
        cols[name] = rec.nu[:, i]
    return cols


def _fusable(cores: Cores) -> bool:
    ctl = cores.fused_controller
    return (cores.plant.compiled and cores.waves.compiled and ctl is not None and ctl.compiled
            and not cores.sensing.realistic and not cores.plant.params.actuator.stuck_fin)


def run(s: Scenario, *, record: bool = False, fused: bool | None = None,
        compiled: bool | None = None) -> RunResult:
    """Run scenario ``s`` in-process; return statistics (and the time series if ``record``).

    ``fused`` (default: whenever the cores are compiled) runs the whole loop in one
    compiled call (``engine_jit.run_loop``; with realistic sensors
    ``engine_realistic_jit.run_loop``) over the same per-step kernels that the
    classes call; ``fused=False`` steps through the classes from Python, as the nodes do.
    Both give bit-identical results (``tests/unit/test_compiled_cores.py``). ``compiled``: as
    for :func:`build_cores` (``compiled=False`` is the reference path, never fused).
    """
    s.validate()
    cores = build_cores(s, compiled=compiled)
    if fused is None:
        fused = _fusable(cores) or engine_realistic.fusable(cores)
    if fused:
        if cores.sensing.realistic:  # sensors and law compiled too (engine_realistic_jit)
            return engine_realistic.run_fused(s, cores, record)
        return _run_fused(s, cores, record)
    plant, waves, law, motion = cores.plant, cores.waves, cores.law, cores.motion
    sense = cores.sensing.sense
    n, tc = s.n_steps, s.control_period
    phi_log = np.empty(n)
    theta_log = np.empty(n)
    if record:
        k_log, m_log = np.empty(n), np.empty(n)
        a_log, w_log, c_log = np.empty((n, 4)), np.empty((n, 4)), np.empty((n, 4))
        nu_log = np.empty((n, 6))
    wave_prev = [0.0] * 6
    needs = law.required_inputs(law.params) if law is not None else frozenset()
    odometry = Input.ODOMETRY in needs  # v, w, r and their differences
    wrench_in = Input.WAVE_WRENCH in needs
    mode = s.mode
    zero = (0.0, 0.0, 0.0, 0.0)
    t0 = time.perf_counter()
    for k in range(n):
        t = k * tc
        x = plant.state_list()
        eta, nu, alpha, omega = x[0:6], x[6:12], x[12:16], x[16:20]
        phi_log[k] = eta[3]
        theta_log[k] = eta[4]
        accel = motion.update(nu)
        wave = waves.wrench(t, eta, nu, accel)
        sn = sense(k, x)  # what the plant node publishes: the IMU and the fin state of t_k
        if law is None:
            cmd = zero  # mode off: the bench's, no law called
        else:
            phi, theta = roll_pitch(*sn.euler)  # as the controller reads the IMU quaternion
            p_m, q_m, r_m = sn.rates
            x_k = Sample(t, phi, theta, p_m, q_m, r_m, sn.fin_angle, sn.fin_rate, mode,
                         (nu[1], nu[2], nu[5]) if odometry else None,
                         (accel[1], accel[2], accel[5]) if odometry else None,
                         wave_prev if wrench_in else None)
            cmd = law.step(x_k).omega_cmd
        plant.step(cmd, wave, tc)
        if record:
            k_log[k], m_log[k] = wave[3], wave[4]
            a_log[k], w_log[k], c_log[k] = alpha, omega, cmd
            nu_log[k] = nu
        wave_prev = wave
    wall = time.perf_counter() - t0
    logs = (k_log, m_log, a_log, w_log, c_log, nu_log) if record else None
    return _result(s, phi_log, theta_log, logs, wall)


def _run_fused(s: Scenario, cores: Cores, record: bool) -> RunResult:
    """``run``'s loop as one call of ``engine_jit.run_loop`` (compiled cores only)."""
    from auv_sil.sim import engine_jit  # numba compiles (or loads from its cache) on first use

    if not _fusable(cores):
        raise ValueError('the fused engine needs compiled cores (AUV_SIL_CORES is reference) and ideal sensors')
    plant, waves, controller = cores.plant, cores.waves, cores.fused_controller
    n, tc = s.n_steps, s.control_period
    n_sub = 1 if tc == plant.params.h else plant._substeps(tc)
    phi_log = np.empty(n)
    theta_log = np.empty(n)
    m = n if record else 0
    k_log, m_log = np.empty(m), np.empty(m)
    a_log, w_log, c_log = np.empty((m, 4)), np.empty((m, 4)), np.empty((m, 4))
    nu_log = np.empty((m, 6))
    coupled = controller.params.model_terms is not ModelTerms.MEASURED
    feedforward = controller._feedforward
    ps, paux, pkc = plant.kernel_args
    cs, ckc, cout = controller.kernel_args
    t0 = time.perf_counter()
    bad = engine_jit.run_loop(n, float(tc), n_sub, coupled, feedforward,
                              float(plant.params.vehicle.U0), ps, paux, pkc,
                              *waves.kernel_args, cs, ckc, cout, phi_log, theta_log, record,
                              k_log, m_log, a_log, w_log, c_log, nu_log)
    wall = time.perf_counter() - t0
    if bad >= 0:  # replay the failing step through the classes for their own exception
        raise RuntimeError(f'fused engine: non-finite input at step {bad} (t = {bad * tc:g} s)')
    logs = (k_log, m_log, a_log, w_log, c_log, nu_log) if record else None
    return _result(s, phi_log, theta_log, logs, wall)


def _result(s: Scenario, phi_log: NDArray[np.float64], theta_log: NDArray[np.float64],
            logs: tuple[NDArray[np.float64], ...] | None, wall: float) -> RunResult:
    """Statistics (and the time series, with ``logs`` = wave K, M, fin angle, rate, command)
    of a run of either loop."""
    n = s.n_steps
    t_axis = np.arange(n) * s.control_period
    stats = run_stats(t_axis, phi_log, theta_log, s.statistics_from_s)
    rec = None
    if logs is not None:
        k_log, m_log, a_log, w_log, c_log, nu_log = logs
        rec = RunRecord(t=t_axis, phi=phi_log, theta=theta_log, wave_roll_moment=k_log,
                        wave_pitch_moment=m_log, fin_angle=a_log, fin_rate=w_log, rate_cmd=c_log, nu=nu_log)
    return RunResult(scenario=s, stats=stats, record=rec, wall_s=wall, steps=n)

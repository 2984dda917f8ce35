"""Full nonlinear 6-DOF NPS AUV II (Healey & Lienard 1993, coefficients of MSS ``npsauv.m``).

A second vehicle core beside the seed's simplified plant (``auv_plant.model``). Pure numpy,
no rclpy. Frames and layouts of ``docs/conventions.md``: earth NED, body FRD, origin at the
centre of buoyancy at mid-length, Euler angles ZYX; fins 1..4 numbered and signed as there
(1 stern starboard, 2 bow starboard, 3 bow port, 4 stern port; mounting signs s = +1, +1,
-1, -1). The equations, their sources and every deviation from MSS are in ``docs/explanation/sixdof.md``.

State x (23,), the simplified plant's 20 first:

    x = [eta (6): n, e, d (m), phi, theta, psi (rad);
         nu (6): u, v, w (m/s), p, q, r (rad/s);
         alpha (4): fin angles (rad); omega (4): fin rates (rad/s);
         delta_r (rad): rudder; delta_t (rad): stern-plane trim of the depth hold;
         n (rpm): propeller speed]

Input u (25,):

    u = [omegadot (4) (rad/s^2): fin accelerations (the actuator's output, as model.f);
         delta_r_cmd (rad), delta_t_cmd (rad), n_cmd (rpm): autopilot / propeller commands
             (first-order lag T_actuator, limits of MSS);
         tau_ext (6) [X Y Z K M N] (N, N m): external wrench on the hull (wave loads);
         v_flow (12) = 4 x [u_f, v_f, w_f] (m/s): water (orbital) velocity at fins 1..4,
             body FRD]

Dynamics: ``M nu_dot = tau_hyd(nu) + tau_rb_coriolis(nu) + tau_crossflow(nu) + g(eta) +
tau_planes + tau_rudder + tau_prop + tau_ext`` with the constant 6x6 rigid-body + added mass
matrix M of MSS, kinematics ``eta_dot = J(eta) nu`` (Fossen 2021 eqs. 2.18, 2.29).

Fin lift (``fin_model='local'``, the default): each horizontal surface i at (x_i, y_i, 0)
lifts on its own local angle of attack, quasi-steadily:

    relative velocity   c_i = (u + q z_i - r y_i, ., w + p y_i - q x_i) - v_flow_i
    angle of attack     a_i = delta_i + atan2(c_w, c_u),  delta_i = -s_i alpha_i (+ trim)
    lift (vertical)     Fz_i = -(rho/2) (S C_La)_i (c_u^2 + c_w^2) a_i

(delta_i is the deflection in MSS's sense: positive pushes the surface up, -z). The
linear part of the planes' lift on the vehicle's own motion is already inside MSS's hull
derivatives (Zw, Zq, Mw, Mq, Kp ...); it is taken out of them once (``_plane_share``) so
that the linearised 6-DOF is MSS's exactly, and the local angle of attack replaces it. With
``fin_model='mss'`` the planes are MSS's literal control terms (deflection only, u^2).
``planes_kept`` (``with_seed_fins()``): the planes stay as MSS's terms (their motion lift in
the derivatives, the trim through Z'ds, M'ds, their orbital lift by
``kept_planes_flow_wrench`` in tau_ext) and fins 1..4 are extra surfaces lifting as above.
The compiled twin is ``auv_plant.sixdof_jit`` (equal to 1e-12).

Two readings: ``rigid_body='newton'`` (default) writes the rigid-body Coriolis terms from
Newton-Euler; ``'mss'`` keeps npsauv.m's signs of the heave term m(v p - u q ...) and of the
pitch term (Iz - Ix) p r, which are opposite to Newton-Euler (docs/explanation/sixdof.md section 2).
``crossflow='consistent'`` (default) integrates the pitch cross-flow moment on w - x q
(the local heave velocity, as MSS's heave force does); ``'mss'`` keeps npsauv.m's w + x q.
"""
from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_core.frames import rotation_zyx
from auv_core.spec import check_fields, param
from auv_core.vehicle import check_named_fields
from auv_plant.errors import PlantInputError, PlantParamError

__all__ = [
    'DepthHold',
    'DepthHoldParams',
    'HeadingAutopilotParams',
    'IX',
    'IU',
    'N_INPUT',
    'N_STATE',
    'SixDofParams',
    'SixDofPlant',
    'energy',
    'f',
    'fin_inflow',
    'heading_autopilot',
    'input_vector',
    'jacobian',
    'mass_matrix',
    'kept_planes_flow_wrench',
    'plane_positions',
    'propeller_rpm_for_speed',
    'rk4_step',
    'simulate',
    'ssa',
    'state_vector',
]

N_STATE = 23
N_INPUT = 25
FloatVector = Sequence[float] | NDArray[np.float64]


class IX:
    """Indices of the state x (23,)."""

    ETA = slice(0, 6)
    NU = slice(6, 12)
    ALPHA = slice(12, 16)
    OMEGA = slice(16, 20)
    N, E, D, PHI, THETA, PSI = range(6)
    U, V, W, P, Q, R = range(6, 12)
    DELTA_R, DELTA_T, RPM = 20, 21, 22


class IU:
    """Indices of the input u (25,)."""

    OMEGADOT = slice(0, 4)
    DELTA_R, DELTA_T, RPM = 4, 5, 6
    TAU = slice(7, 13)
    FLOW = slice(13, 25)


_SRC = 'MSS npsauv.m (Fossen, rev. 2025-06-05) / Healey & Lienard 1993, IEEE JOE 18(3)'
_MOUNT = (1.0, 1.0, -1.0, -1.0)  # conventions.md: fins 1, 2 +1; fins 3, 4 -1
_STERN = (0, 3)  # fins 1 and 4: the stern planes (delta_s)


def _nd(value: float, scale: str, doc: str) -> float:
    """A non-dimensional (prime) coefficient of MSS npsauv.m."""
    return param(value, unit='1', doc=f'{doc} (prime, x (rho/2) {scale})', source=_SRC)


# Whicker & Fehlner (1958) lift slope of the seed's fin (chord 0.5 m, span 0.25 m), as
# auv_core.fin_lift.FinLiftParams.seed_fins (tests/unit/test_sixdof.py checks they agree).
_AR_SEED = 0.25 ** 2 / (0.5 * 0.25)
_SCLA_SEED = 0.5 * 0.25 * 1.8 * math.pi * _AR_SEED / (1.8 + math.sqrt(_AR_SEED ** 2 + 4.0))


@dataclass(frozen=True)
class SixDofParams:
    """Every number of the 6-DOF NPS AUV II: rigid body, MSS prime coefficients, planes,
    rudder, propeller, actuators and the fins' geometry. Frozen and hashable."""

    # --- rigid body (npsauv.m; nps-auv-ii.md "Rigid body") ---
    L: float = param(5.3, unit='m', low=0.0, low_open=True, doc='vehicle length', source=_SRC)
    g: float = param(9.81, unit='m/s^2', low=0.0, low_open=True, doc='gravity', source=_SRC)
    rho: float = param(1025.0, unit='kg/m^3', low=900.0, high=1100.0, doc='sea-water density',
                       source=_SRC)
    W: float = param(53400.0, unit='N', low=0.0, low_open=True, doc='weight', source=_SRC)
    B: float = param(53400.0, unit='N', low=0.0, low_open=True, doc='buoyancy (W = B: neutral)',
                     source=_SRC)
    xG: float = param(0.0, unit='m', doc='centre of gravity x (FRD, from the CB)', source=_SRC)
    yG: float = param(0.0, unit='m', doc='centre of gravity y', source=_SRC)
    zG: float = param(0.061, unit='m', doc='centre of gravity z (below the CB)', source=_SRC)
    Ix: float = param(2038.0, unit='kg m^2', low=0.0, low_open=True, doc='roll inertia', source=_SRC)
    Iy: float = param(13587.0, unit='kg m^2', low=0.0, low_open=True, doc='pitch inertia', source=_SRC)
    Iz: float = param(13587.0, unit='kg m^2', low=0.0, low_open=True, doc='yaw inertia', source=_SRC)
    Ixy: float = param(-13.58, unit='kg m^2', doc='product of inertia (matrix holds -Ixy)', source=_SRC)
    Iyz: float = param(-13.58, unit='kg m^2', doc='product of inertia (matrix holds -Iyz)', source=_SRC)
    Ixz: float = param(-13.58, unit='kg m^2', doc='product of inertia (matrix holds -Ixz)', source=_SRC)
    Cdy: float = param(0.5, unit='1', low=0.0, doc='cross-flow drag coefficient, sway', source=_SRC)
    Cdz: float = param(0.6, unit='1', low=0.0, doc='cross-flow drag coefficient, heave', source=_SRC)
    Hx: float = param(0.53, unit='m', low=0.0, doc='mean hull height of the cross-flow strips',
                      source=_SRC + ' (current MSS: constant 0.53 m; h(x) unpublished)')
    Bx: float = param(0.53, unit='m', low=0.0, doc='mean hull width of the cross-flow strips',
                      source=_SRC + ' (current MSS: constant 0.53 m)')
    n_strips: int = param(10, low=1, high=1000, doc='cross-flow strips: MSS sums n+1 points '
                          'x = -L/2 .. L/2, each weighted L/n', source=_SRC + ': dxL = L/10')

    # --- surge X ---
    Xpp: float = _nd(7.0e-3, 'L^4', 'X p^2')
    Xqq: float = _nd(-1.5e-2, 'L^4', 'X q^2')
    Xrr: float = _nd(4.0e-3, 'L^4', 'X r^2')
    Xpr: float = _nd(7.5e-4, 'L^4', 'X p r')
    Xudot: float = _nd(-7.6e-3, 'L^3', 'X udot (added mass)')
    Xwq: float = _nd(-2.0e-1, 'L^3', 'X w q')
    Xvp: float = _nd(-3.0e-3, 'L^3', 'X v p')
    Xvr: float = _nd(2.0e-2, 'L^3', 'X v r')
    Xqds: float = _nd(2.5e-2, 'L^3', 'X u q delta_s')
    Xqdb2: float = _nd(-1.3e-3, 'L^3', 'X u q delta_b (each bow plane)')
    Xrdr: float = _nd(-1.0e-3, 'L^3', 'X u r delta_r')
    Xvv: float = _nd(5.3e-2, 'L^2', 'X v^2')
    Xww: float = _nd(1.7e-1, 'L^2', 'X w^2')
    Xvdr: float = _nd(1.7e-3, 'L^2', 'X u v delta_r')
    Xwds: float = _nd(4.6e-2, 'L^2', 'X u w delta_s')
    Xwdb2: float = _nd(0.5e-2, 'L^2', 'X u w delta_b (each bow plane)')
    Xdsds: float = _nd(-1.0e-2, 'L^2', 'X u^2 delta_s^2')
    Xdrdr: float = _nd(-1.0e-2, 'L^2', 'X u^2 delta_r^2')
    Xqdsn: float = _nd(2.0e-3, 'L^3', 'X u q delta_s epsilon (propeller)')
    Xwdsn: float = _nd(3.5e-3, 'L^2', 'X u w delta_s epsilon')
    Xdsdsn: float = _nd(-1.6e-3, 'L^2', 'X u^2 delta_s^2 epsilon')
    # --- sway Y ---
    Ypdot: float = _nd(1.2e-4, 'L^4', 'Y pdot')
    Yrdot: float = _nd(1.2e-3, 'L^4', 'Y rdot')
    Ypq: float = _nd(4.0e-3, 'L^4', 'Y p q')
    Yqr: float = _nd(-6.5e-3, 'L^4', 'Y q r')
    Yvdot: float = _nd(-5.5e-2, 'L^3', 'Y vdot')
    Yp: float = _nd(3.0e-3, 'L^3', 'Y u p')
    Yr: float = _nd(3.0e-2, 'L^3', 'Y u r')
    Yvq: float = _nd(2.4e-2, 'L^3', 'Y v q')
    Ywp: float = _nd(2.3e-1, 'L^3', 'Y w p')
    Ywr: float = _nd(-1.9e-2, 'L^3', 'Y w r')
    Yv: float = _nd(-1.0e-1, 'L^2', 'Y u v')
    Yvw: float = _nd(6.8e-2, 'L^2', 'Y v w')
    Ydr: float = _nd(2.7e-2, 'L^2', 'Y u^2 delta_r')
    # --- heave Z ---
    Zqdot: float = _nd(-6.8e-3, 'L^4', 'Z qdot')
    Zpp: float = _nd(1.3e-4, 'L^4', 'Z p^2')
    Zpr: float = _nd(6.7e-3, 'L^4', 'Z p r')
    Zrr: float = _nd(-7.4e-3, 'L^4', 'Z r^2')
    Zwdot: float = _nd(-2.4e-1, 'L^3', 'Z wdot')
    Zq: float = _nd(-1.4e-1, 'L^3', 'Z u q')
    Zvp: float = _nd(-4.8e-2, 'L^3', 'Z v p')
    Zvr: float = _nd(4.5e-2, 'L^3', 'Z v r')
    Zw: float = _nd(-3.0e-1, 'L^2', 'Z u w')
    Zvv: float = _nd(-6.8e-2, 'L^2', 'Z v^2')
    Zds: float = _nd(-7.3e-2, 'L^2', 'Z u^2 delta_s (stern-plane pair)')
    Zdb2: float = _nd(-1.3e-2, 'L^2', 'Z u^2 delta_b (each bow plane)')
    Zqn: float = _nd(-2.9e-3, 'L^3', 'Z u q epsilon')
    Zwn: float = _nd(-5.1e-3, 'L^2', 'Z u w epsilon')
    Zdsn: float = _nd(-1.0e-2, 'L^2', 'Z u^2 delta_s epsilon')
    # --- roll K ---
    Kpdot: float = _nd(-1.0e-3, 'L^5', 'K pdot')
    Krdot: float = _nd(-3.4e-5, 'L^5', 'K rdot')
    Kpq: float = _nd(-6.9e-5, 'L^5', 'K p q')
    Kqr: float = _nd(1.7e-2, 'L^5', 'K q r')
    Kvdot: float = _nd(1.2e-4, 'L^4', 'K vdot')
    Kp: float = _nd(-1.1e-2, 'L^4', 'K u p')
    Kr: float = _nd(-8.4e-4, 'L^4', 'K u r')
    Kvq: float = _nd(-5.1e-3, 'L^4', 'K v q')
    Kwp: float = _nd(-1.3e-4, 'L^4', 'K w p')
    Kwr: float = _nd(1.4e-2, 'L^4', 'K w r')
    Kv: float = _nd(3.1e-3, 'L^3', 'K u v')
    Kvw: float = _nd(-1.9e-1, 'L^3', 'K v w')
    Kdb2: float = _nd(0.0, 'L^3', 'K u^2 delta_b (MSS: 0)')
    Kpn: float = _nd(-5.7e-4, 'L^4', 'K u p epsilon')
    Kprop: float = _nd(0.0, 'L^3', 'K u^3 propeller torque (MSS: 0)')
    # --- pitch M ---
    Mqdot: float = _nd(-1.7e-2, 'L^5', 'M qdot')
    Mpp: float = _nd(5.3e-5, 'L^5', 'M p^2')
    Mpr: float = _nd(5.0e-3, 'L^5', 'M p r')
    Mrr: float = _nd(2.9e-3, 'L^5', 'M r^2')
    Mwdot: float = _nd(-6.8e-3, 'L^4', 'M wdot')
    Muq: float = _nd(-6.8e-2, 'L^4', 'M u q')
    Mvp: float = _nd(1.2e-3, 'L^4', 'M v p')
    Mvr: float = _nd(1.7e-2, 'L^4', 'M v r')
    Muw: float = _nd(1.0e-1, 'L^3', 'M u w')
    Mvv: float = _nd(-2.6e-2, 'L^3', 'M v^2')
    Mds: float = _nd(-4.1e-2, 'L^3', 'M u^2 delta_s (stern-plane pair)')
    Mdb2: float = _nd(3.5e-3, 'L^3', 'M u^2 delta_b (each bow plane)')
    Mqn: float = _nd(-1.6e-3, 'L^4', 'M u q epsilon')
    Mwn: float = _nd(-2.9e-3, 'L^3', 'M u w epsilon')
    Mdsn: float = _nd(-5.2e-3, 'L^3', 'M u^2 delta_s epsilon')
    # --- yaw N ---
    Npdot: float = _nd(-3.4e-5, 'L^5', 'N pdot')
    Nrdot: float = _nd(-3.4e-3, 'L^5', 'N rdot')
    Npq: float = _nd(-2.1e-2, 'L^5', 'N p q')
    Nqr: float = _nd(2.7e-3, 'L^5', 'N q r')
    Nvdot: float = _nd(1.2e-3, 'L^4', 'N vdot')
    Np: float = _nd(-8.4e-4, 'L^4', 'N u p')
    Nr: float = _nd(-1.6e-2, 'L^4', 'N u r')
    Nvq: float = _nd(-1.0e-2, 'L^4', 'N v q')
    Nwp: float = _nd(-1.7e-2, 'L^4', 'N w p')
    Nwr: float = _nd(7.4e-3, 'L^4', 'N w r')
    Nv: float = _nd(-7.4e-3, 'L^3', 'N u v')
    Nvw: float = _nd(-2.7e-2, 'L^3', 'N v w')
    Ndr: float = _nd(-1.3e-2, 'L^3', 'N u^2 delta_r')
    Nprop: float = _nd(0.0, 'L^3', 'N u^2 propeller (MSS: 0)')

    # --- propeller (npsauv.m: prop = 0.012 n/u, Xprop = Cd0 (|prop| prop - 1)) ---
    Cd0: float = param(0.00385, unit='1', low=0.0, doc='hull drag coefficient of the propulsion '
                       'balance (prime, x (rho/2) L^2 u^2)', source=_SRC)
    prop_ratio: float = param(0.012, unit='m/rad', low=0.0, low_open=True,
                              doc='advance ratio constant: thrust balances drag at u = prop_ratio n',
                              source=_SRC + ': prop = 0.012 n_p / u')
    Ct_coeff: float = param(0.008, unit='1', low=0.0, doc='thrust coefficient of epsilon '
                            '(Ct = Ct_coeff L^2 |prop| prop / 2)', source=_SRC)
    # --- actuators of the autopilot surfaces and the propeller ---
    T_actuator: float = param(0.1, unit='s', low=0.0, low_open=True, high=10.0,
                              doc='first-order lag of rudder, trim and propeller speed',
                              source=_SRC + ': T_actuator = 0.1 s')
    delta_max: float = param(math.radians(20.0), unit='rad', low=0.0, low_open=True, high=0.8,
                             doc='rudder and trim command limit', source=_SRC + ': 20 deg')
    rpm_max: float = param(1500.0, unit='rpm', low=0.0, low_open=True,
                           doc='propeller speed command limit', source=_SRC + ': 1500 rpm')

    # --- the four horizontal surfaces (seed numbering, conventions.md) ---
    fin_model: str = param('local', choices=('local', 'mss'),
                           doc="planes' lift: 'local' (each surface on its local angle of attack, "
                           "orbital flow included) or 'mss' (npsauv.m's deflection terms only)",
                           source='issue 23; docs/explanation/sixdof.md section 3')
    fin_lift_area: tuple[float, float, float, float] = param(
        (5.3 ** 2 * 7.3e-2 / 2, 5.3 ** 2 * 1.3e-2, 5.3 ** 2 * 1.3e-2, 5.3 ** 2 * 7.3e-2 / 2),
        unit='m^2/rad', low=0.0, high=10.0,
        doc='lift gain S C_La of fins 1..4 (the surfaces that lift on their angle of attack)',
        source=_SRC + ': L^2 |Zds| / 2 per stern fin, L^2 |Zdb2| per bow fin '
               '(= FinLiftParams.npsauv_mss); with_seed_fins(): seed Table I x Whicker & Fehlner')
    fin_x: tuple[float, float, float, float] = param(
        (-5.3 * 4.1e-2 / 7.3e-2, 5.3 * 3.5e-3 / 1.3e-2, 5.3 * 3.5e-3 / 1.3e-2, -5.3 * 4.1e-2 / 7.3e-2),
        unit='m', low=-4.0, high=4.0, doc='x of fins 1..4 (FRD)',
        source=_SRC + ': x = -L M\'/Z\' (stern -2.977 m, bow +1.427 m); seed: L_f = 2 m')
    fin_y: tuple[float, float, float, float] = param(
        (0.625, 0.625, -0.625, -0.625), unit='m', low=-3.0, high=3.0,
        doc='y (span position) of fins 1..4 (FRD)',
        source='ASSUMPTION: the seed\'s l_f = 0.625 m (MSS has Kdb2 = 0: no span given)')
    planes_kept: bool = param(False, doc="True: MSS's planes stay on the vehicle (their lift inside the "
                              "hull derivatives, the depth hold's trim on them through npsauv.m's "
                              "stern-plane terms) and fins 1..4 are extra surfaces; False: fins 1..4 "
                              "are the planes", source='docs/explanation/sixdof.md section 3')
    plane_span: float = param(0.625, unit='m', low=0.0, high=3.0,
                              doc="span position of MSS's planes in their share of Kp, Kr (the "
                              "linear lift taken out of the hull derivatives)",
                              source='ASSUMPTION: the seed\'s l_f = 0.625 m')
    flapping: bool = param(False, doc="add the seed's flapping force s_i (a1 w|w| + a2 wdot) cos(alpha) "
                           'on fins 1..4', source='seed [14]-[17]; auv_core.fins')
    a1: float = param(5.021815999348958, unit='kg m', low=0.0,
                      doc='flapping drag coefficient a1 [15]', source='auv_core.fins.FinParams() '
                      'defaults (seed fin, flat-plate Cd and k)')
    a2: float = param(2.380508085680332, unit='kg m', low=0.0,
                      doc='flapping added-inertia coefficient a2 = J/d [16]',
                      source='auv_core.fins.FinParams() defaults')
    rigid_body: str = param('newton', choices=('newton', 'mss'),
                            doc="rigid-body Coriolis terms: 'newton' (Newton-Euler) or 'mss' "
                            "(npsauv.m's signs of m(vp - uq ...) in Z and (Iz - Ix) p r in M)",
                            source='docs/explanation/sixdof.md section 2')
    crossflow: str = param('consistent', choices=('consistent', 'mss'),
                           doc="pitch cross-flow moment on w - x q ('consistent') or npsauv.m's "
                           "w + x q ('mss')", source='docs/explanation/sixdof.md section 2')

    # ------------------------------------------------------------------ derived
    @property
    def mass(self) -> float:
        """W / g (kg): 5443 kg with the defaults."""
        return self.W / self.g

    def q(self, k: int) -> float:
        """(rho/2) L^k."""
        return 0.5 * self.rho * self.L ** k

    def validate(self) -> SixDofParams:
        """Check every field; raise ``PlantParamError`` (one line) on the first bad one."""
        for name in ('fin_lift_area', 'fin_x', 'fin_y'):
            v = getattr(self, name)
            if not (isinstance(v, tuple) and len(v) == 4):
                raise PlantParamError(f'SixDofParams.{name} = {v!r}: allowed a tuple of 4 numbers '
                                      '(fins 1..4)')
        check_named_fields(self, error=PlantParamError)
        if self.planes_kept and self.fin_model != 'local':
            raise PlantParamError(f'SixDofParams.planes_kept = true with fin_model = {self.fin_model!r}: '
                                  "allowed only with fin_model 'local'")
        ev = np.linalg.eigvalsh(0.5 * (mass_matrix(self) + mass_matrix(self).T))
        if not ev[0] > 0.0:
            raise PlantParamError(f'SixDofParams gives a mass matrix with eigenvalue {ev[0]:g}: '
                                  'allowed > 0 (positive definite)')
        return self

    def with_seed_fins(self, keep_planes: bool = True) -> SixDofParams:
        """The seed's small fins (Table I: S = 0.125 m^2, Whicker & Fehlner C_La = 0.732/rad)
        at the seed's arms L_f = 2 m, l_f = 0.625 m as fins 1..4. ``keep_planes`` (default):
        the NPS AUV II planes stay, for the depth hold's trim, and the fins are extra surfaces;
        False: the fins replace the planes (their share of the hull derivatives is taken out,
        and the trim acts on the small stern fins)."""
        return dataclasses.replace(self, fin_lift_area=(_SCLA_SEED,) * 4,
                                   fin_x=(-2.0, 2.0, 2.0, -2.0), planes_kept=bool(keep_planes))

    def msslike(self) -> SixDofParams:
        """npsauv.m as written: MSS's plane terms, rigid-body signs and cross-flow moment."""
        return dataclasses.replace(self, fin_model='mss', rigid_body='mss', crossflow='mss')


@functools.lru_cache(maxsize=64)
def _mass_matrix(p: SixDofParams) -> NDArray[np.float64]:
    m, (xg, yg, zg) = p.mass, (p.xG, p.yG, p.zG)
    s_rg = np.array([[0.0, -zg, yg], [zg, 0.0, -xg], [-yg, xg, 0.0]])
    i_g = np.array([[p.Ix, -p.Ixy, -p.Ixz], [-p.Ixy, p.Iy, -p.Iyz], [-p.Ixz, -p.Iyz, p.Iz]])
    mrb = np.block([[m * np.eye(3), -m * s_rg], [m * s_rg, i_g]])
    q3, q4, q5 = p.q(3), p.q(4), p.q(5)
    ma = -np.array([
        [q3 * p.Xudot, 0, 0, 0, 0, 0],
        [0, q3 * p.Yvdot, 0, q4 * p.Ypdot, 0, q4 * p.Yrdot],
        [0, 0, q3 * p.Zwdot, 0, q4 * p.Zqdot, 0],
        [0, q4 * p.Kvdot, 0, q5 * p.Kpdot, 0, q5 * p.Krdot],
        [0, 0, q4 * p.Mwdot, 0, q5 * p.Mqdot, 0],
        [0, q4 * p.Nvdot, 0, q5 * p.Npdot, 0, q5 * p.Nrdot],
    ])
    out = mrb + ma
    out.setflags(write=False)
    return out


def mass_matrix(p: SixDofParams) -> NDArray[np.float64]:
    """(6, 6) M = M_RB + M_A (kg, kg m, kg m^2), npsauv.m's; read-only."""
    return _mass_matrix(p)


@functools.lru_cache(maxsize=64)
def _minv(p: SixDofParams) -> NDArray[np.float64]:
    out = np.asarray(np.linalg.inv(_mass_matrix(p)), dtype=np.float64)
    out.setflags(write=False)
    return out


@functools.lru_cache(maxsize=64)
def _plane_share(p: SixDofParams) -> NDArray[np.float64]:
    """(6, 3) D with tau = u * D @ [w, p, q]: the linear lift of MSS's planes on the
    vehicle's own motion (part of Zw, Zq, Kp, Mw, Mq ... already), taken out of the hull
    derivatives when the fins lift on their local angle of attack. Planes: stern pair at
    x_s = -L Mds/Zds with gain (rho/2) L^2 |Zds| / 2 each, bow planes at x_b = -L Mdb2/Zdb2
    with (rho/2) L^2 |Zdb2| each, all at y = +-plane_span (4 surfaces)."""
    half = 0.5 * p.rho
    xs, xb = -p.L * p.Mds / p.Zds, -p.L * p.Mdb2 / p.Zdb2
    ks, kb = half * p.L ** 2 * abs(p.Zds) / 2.0, half * p.L ** 2 * abs(p.Zdb2)
    d = np.zeros((6, 3))
    for x, y, k in ((xs, p.plane_span, ks), (xb, p.plane_span, kb), (xb, -p.plane_span, kb),
                    (xs, -p.plane_span, ks)):
        # Fz = -k u (w + y p - x q); Z = Fz, K = y Fz, M = -x Fz
        row = -k * np.array([1.0, y, -x])
        d[2] += row
        d[3] += y * row
        d[4] += -x * row
    d.setflags(write=False)
    return d


def plane_positions(p: SixDofParams) -> NDArray[np.float64]:
    """(4, 3) body positions (m) of MSS's four planes in fin order (stern starboard, bow
    starboard, bow port, stern port): x = -L M'/Z', y = +-plane_span, z = 0."""
    xs, xb = -p.L * p.Mds / p.Zds, -p.L * p.Mdb2 / p.Zdb2
    y = p.plane_span
    return np.array([[xs, y, 0.0], [xb, y, 0.0], [xb, -y, 0.0], [xs, -y, 0.0]])


def kept_planes_flow_wrench(nu: ArrayLike, v_flow_planes: ArrayLike, p: SixDofParams) -> NDArray[np.float64]:
    """(6,) the extra lift of MSS's planes on an external (orbital) flow when they are kept
    (``planes_kept``): their lift on the vehicle's own motion is inside the hull derivatives,
    their lift on the water's motion is not. Linear, as those derivatives: per plane
    Fz = (rho/2) (S C_La) u w_f with u the surge and w_f the flow's z at the plane (body,
    m/s); the flow's x part is second order and left out. Add it to tau_ext; zero unless
    ``planes_kept``."""
    if not p.planes_kept:
        return np.zeros(6)
    u = float(np.asarray(nu, dtype=float)[0])
    vf = np.asarray(v_flow_planes, dtype=float).reshape(4, 3)
    k = 0.5 * p.rho * p.L ** 2 * np.array([abs(p.Zds) / 2, abs(p.Zdb2), abs(p.Zdb2), abs(p.Zds) / 2])
    fz = k * u * vf[:, 2]
    r = plane_positions(p)
    return np.array([0.0, 0.0, fz.sum(), float(r[:, 1] @ fz), -float(r[:, 0] @ fz), 0.0])


def propeller_rpm_for_speed(u: float, p: SixDofParams | None = None) -> float:
    """Propeller speed (rpm) at which npsauv.m's thrust balances its drag at surge u (m/s) in
    a straight run (prop = prop_ratio n / u = 1): 1457.9 rpm at 1.832 m/s."""
    p = p or SixDofParams()
    return u / p.prop_ratio * 60.0 / (2.0 * math.pi)


def ssa(angle: float) -> float:
    """Smallest signed angle, wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def _rot_and_t(phi: float, theta: float, psi: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    sph, cph, sth, cth = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
    rot = rotation_zyx(phi, theta, psi)  # R_zyx, the same expressions as here before
    tmat = np.array([
        [1.0, sph * sth / cth, cph * sth / cth],
        [0.0, cph, -sph],
        [0.0, sph / cth, cph / cth],
    ])
    return rot, tmat


def fin_inflow(nu: ArrayLike, v_flow: ArrayLike, params: SixDofParams,
               delta: ArrayLike | None = None) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Each fin's relative inflow and local angle of attack.

    Args:
        nu: (6,) body velocity [u v w p q r] (m/s, rad/s), FRD.
        v_flow: (4, 3) or (12,) water velocity at fins 1..4, body FRD (m/s).
        params: fin positions ``fin_x``, ``fin_y`` (z = 0).
        delta: (4,) deflections in MSS's sense (rad; + pushes the surface up), default 0.
    Returns:
        (c, a): c (4, 3) the velocity of each fin relative to the water, (nu_lin + omega x
        r_i) - v_flow_i (m/s); a (4,) the angle of attack delta_i + atan2(c_w, c_u) (rad).
        A surface moving down relative to the water (c_w > 0) sees the water come from
        below: positive angle, upward lift.
    """
    nu = np.asarray(nu, dtype=float)
    vf = np.asarray(v_flow, dtype=float).reshape(4, 3)
    u, v, w, p, q, r = nu
    x, y = np.asarray(params.fin_x), np.asarray(params.fin_y)
    z = np.zeros(4)
    c = np.stack([u + q * z - r * y, v + r * x - p * z, w + p * y - q * x], axis=1) - vf
    d = np.zeros(4) if delta is None else np.asarray(delta, dtype=float)
    return c, d + np.arctan2(c[:, 2], c[:, 0])


def _epsilon(u: float, n_rad: float, p: SixDofParams) -> tuple[float, float]:
    """(Xprop, epsilon) of npsauv.m (eps_prop = 1e-10 as there)."""
    eps_prop = 1e-10
    prop = p.prop_ratio * n_rad / (u + eps_prop)
    xprop = p.Cd0 * (abs(prop) * prop - 1.0)
    ct = p.Ct_coeff * p.L ** 2 * abs(prop) * prop / 2.0
    ct1 = p.Ct_coeff * p.L ** 2 / 2.0
    sgn_u = math.copysign(1.0, u + eps_prop) if u + eps_prop != 0.0 else 0.0
    sgn_n = 0.0 if n_rad == 0.0 else math.copysign(1.0, n_rad)
    ratio = sgn_n / sgn_u if sgn_u != 0.0 else 0.0
    epsilon = -1.0 + ratio * (math.sqrt(ct + 1.0) - 1.0) / (math.sqrt(ct1 + 1.0) - 1.0 + eps_prop)
    return xprop, epsilon


def _crossflow(nu: NDArray[np.float64], p: SixDofParams) -> NDArray[np.float64]:
    """(6,) cross-flow drag of npsauv.m: strip sum over n_strips + 1 points x = -L/2..L/2."""
    _, v, w, _, q, r = nu
    dx = p.L / p.n_strips
    xs = -0.5 * p.L + dx * np.arange(p.n_strips + 1)
    vy = v + xs * r
    wz = w - xs * q
    ucf = np.sqrt(vy * vy + wz * wz) + 1e-6
    drag = p.Cdy * p.Hx * vy * vy + p.Cdz * p.Bx * wz * wz
    cy = dx * np.sum(drag * vy / ucf)
    cz = dx * np.sum(drag * wz / ucf)
    wm = (w + xs * q) if p.crossflow == 'mss' else wz
    # M = -x Fz: with Fz = -(rho/2) drag wz/ucf, M = +(rho/2) sum x drag wz / ucf
    cm = dx * np.sum(drag * wm / ucf * xs)
    cn = dx * np.sum(drag * vy / ucf * xs)
    half = 0.5 * p.rho
    m_sign = -1.0 if p.crossflow == 'mss' else 1.0
    return np.array([0.0, -half * cy, -half * cz, 0.0, m_sign * half * cm, -half * cn])


def _restoring(eta: NDArray[np.float64], p: SixDofParams) -> NDArray[np.float64]:
    """(6,) -g(eta) of Fossen (2021) eq. 4.6 with r_B = 0 (npsauv.m's -gvect)."""
    phi, theta = eta[3], eta[4]
    sph, cph, sth, cth = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
    wb = p.W - p.B
    xw, yw, zw = p.xG * p.W, p.yG * p.W, p.zG * p.W  # r_B = 0
    g = np.array([wb * sth, -wb * cth * sph, -wb * cth * cph,
                  -yw * cth * cph + zw * cth * sph, zw * sth + xw * cth * cph,
                  -xw * cth * sph - yw * sth])
    return -g


def _hydro(nu: NDArray[np.float64], p: SixDofParams) -> NDArray[np.float64]:
    """(6,) npsauv.m's hydrodynamic and rigid-body Coriolis terms X_h .. N_h (no current)."""
    u, v, w, pr_, q, r = nu
    pp_ = pr_  # roll rate p (the name p is the parameters)
    P = p
    m_kg, xg, yg, zg, L = P.mass, P.xG, P.yG, P.zG, P.L
    r2, r3, r4, r5 = P.q(2), P.q(3), P.q(4), P.q(5)
    m = m_kg / r3
    X = (r2 * (P.Xvv * v * v + P.Xww * w * w)
         + r3 * ((m + P.Xvr) * v * r + (P.Xwq - m) * w * q + P.Xvp * v * pp_)
         + r4 * ((m * xg / L + P.Xqq) * q * q + (m * xg / L + P.Xrr) * r * r
                 - m * yg / L * pp_ * q + (P.Xpr - m * zg / L) * pp_ * r + P.Xpp * pp_ * pp_))
    Y = (r2 * (P.Yv * u * v + P.Yvw * v * w)
         + r3 * (P.Yp * u * pp_ + P.Yr * u * r + P.Yvq * v * q + P.Ywp * w * pp_ + P.Ywr * w * r)
         + r4 * (P.Ypq * pp_ * q + P.Yqr * q * r)
         - m_kg * (u * r - w * pp_ + xg * pp_ * q - yg * (pp_ * pp_ + r * r) + zg * q * r))
    z_rb = m_kg * (v * pp_ - u * q + xg * pp_ * r + yg * q * r - zg * (pp_ * pp_ + q * q))
    Z = (r2 * (P.Zw * w * u + P.Zvv * v * v)
         + r3 * (P.Zq * u * q + P.Zvp * v * pp_ + P.Zvr * v * r)
         + r4 * (P.Zpp * pp_ * pp_ + P.Zpr * pp_ * r + P.Zrr * r * r)
         + (z_rb if P.rigid_body == 'mss' else -z_rb))
    K = (r3 * (P.Kv * u * v + P.Kvw * v * w)
         + r4 * (P.Kp * u * pp_ + P.Kr * u * r + P.Kvq * v * q + P.Kwp * w * pp_ + P.Kwr * w * r)
         + r5 * (P.Kpq * pp_ * q + P.Kqr * q * r)
         + (P.Iy - P.Iz) * q * r - P.Ixy * pp_ * r - (r * r - q * q) * P.Iyz + P.Ixz * pp_ * q
         - m_kg * (yg * (v * pp_ - u * q) - zg * (u * r - w * pp_)))
    m_pr = (P.Iz - P.Ix) * pp_ * r
    M = (r3 * (P.Muw * u * w + P.Mvv * v * v)
         + r4 * (P.Muq * u * q + P.Mvp * v * pp_ + P.Mvr * v * r)
         + r5 * (P.Mpp * pp_ * pp_ + P.Mpr * pp_ * r + P.Mrr * r * r)
         + (-m_pr if P.rigid_body == 'mss' else m_pr)
         + P.Ixy * q * r - P.Iyz * pp_ * q - (pp_ * pp_ - r * r) * P.Ixz
         + m_kg * (xg * (v * pp_ - u * q) - zg * (w * q - v * r)))
    N = (r3 * (P.Nv * u * v + P.Nvw * v * w)
         + r4 * (P.Np * u * pp_ + P.Nr * u * r + P.Nvq * v * q + P.Nwp * w * pp_ + P.Nwr * w * r)
         + r5 * (P.Npq * pp_ * q + P.Nqr * q * r)
         + (P.Ix - P.Iy) * pp_ * q + (pp_ * pp_ - q * q) * P.Ixy + P.Iyz * pp_ * r - P.Ixz * q * r
         - m_kg * (xg * (u * r - w * pp_) - yg * (w * q - v * r)))
    return np.array([X, Y, Z, K, M, N])


def plane_deflections(alpha: ArrayLike, delta_t: float = 0.0) -> NDArray[np.float64]:
    """(4,) deflections of fins 1..4 in MSS's sense, delta_i = -s_i alpha_i, with the depth
    hold's stern-plane trim delta_t added on the stern fins 1 and 4 (rad)."""
    d = -np.asarray(_MOUNT) * np.asarray(alpha, dtype=float)
    d[list(_STERN)] += delta_t
    return d


def _control(nu: NDArray[np.float64], ds: float, dbs: float, dbp: float, delta_r: float,
             n_rpm: float, p: SixDofParams, plane_terms: bool) -> NDArray[np.float64]:
    """(6,) npsauv.m's control terms: propeller, rudder, the planes' X and epsilon terms on the
    plane deflections ds, dbs, dbp (rad, MSS sense) and, if ``plane_terms``, the planes' Z, K,
    M on them (fin_model 'mss', or the kept planes' trim)."""
    u, v, w, _, q, r = nu
    r2, r3, r4 = p.q(2), p.q(3), p.q(4)
    xprop, eps = _epsilon(u, n_rpm / 60.0 * 2.0 * math.pi, p)
    pr_ = nu[3]
    t1 = (r3 * (p.Xrdr * u * r * delta_r + (p.Xqds * ds + p.Xqdb2 * dbp + p.Xqdb2 * dbs) * u * q)
          + r2 * (p.Xvdr * u * v * delta_r + (p.Xwds * ds + p.Xwdb2 * dbs + p.Xwdb2 * dbp) * u * w
                  + (p.Xdsds * ds * ds + p.Xdrdr * delta_r * delta_r) * u * u)
          + r3 * p.Xqdsn * u * q * ds * eps
          + r2 * (p.Xwdsn * u * w * ds + p.Xdsdsn * u * u * ds * ds) * eps
          + r2 * u * u * xprop)
    t2 = r2 * p.Ydr * u * u * delta_r
    t3 = r3 * p.Zqn * u * q * eps + r2 * (p.Zwn * u * w + p.Zdsn * u * u * ds) * eps
    t4 = r4 * p.Kpn * u * pr_ * eps + r3 * u ** 3 * p.Kprop
    t5 = r4 * p.Mqn * u * q * eps + r3 * (p.Mwn * w * u + p.Mdsn * u * u * ds) * eps
    t6 = r3 * u * u * p.Nprop + r3 * u * u * p.Ndr * delta_r
    if plane_terms:
        t3 += r2 * u * u * (p.Zds * ds + p.Zdb2 * dbs + p.Zdb2 * dbp)
        t4 += r3 * u * u * (p.Kdb2 * dbp + p.Kdb2 * dbs)
        t5 += r3 * u * u * (p.Mds * ds + p.Mdb2 * dbp + p.Mdb2 * dbs)
    return np.array([t1, t2, t3, t4, t5, t6])


def fin_forces(nu: ArrayLike, alpha: ArrayLike, omega: ArrayLike, omegadot: ArrayLike,
               v_flow: ArrayLike, delta_t: float, params: SixDofParams) -> NDArray[np.float64]:
    """(4,) vertical force Fz_i (N, FRD, + down) of fins 1..4 in ``fin_model='local'``:
    lift on the local angle of attack (``fin_inflow``), -(rho/2) (S C_La)_i |c_i|^2 a_i with
    |c_i|^2 = c_u^2 + c_w^2, plus the flapping force if ``params.flapping``."""
    d = plane_deflections(alpha, 0.0 if params.planes_kept else delta_t)
    c, a = fin_inflow(nu, v_flow, params, d)
    k = 0.5 * params.rho * np.asarray(params.fin_lift_area)
    fz = -k * (c[:, 0] ** 2 + c[:, 2] ** 2) * a
    if params.flapping:
        om = np.asarray(omega, dtype=float)
        fz = fz + np.asarray(_MOUNT) * (params.a1 * om * np.abs(om)
                                        + params.a2 * np.asarray(omegadot, dtype=float)) \
            * np.cos(np.asarray(alpha, dtype=float))
    return fz


def generalised_forces(x: ArrayLike, u: ArrayLike, params: SixDofParams) -> dict[str, NDArray[np.float64]]:
    """The parts of the right-hand side M nu_dot = sum, each (6,) [X Y Z K M N] (N, N m):
    'hydro' (hull + rigid-body Coriolis, the planes' linear share taken out in 'local'),
    'crossflow', 'restoring', 'control' (propeller, rudder, planes' X and epsilon terms),
    'fins' (local lift and flapping; zero in 'mss'), 'external'."""
    x = np.asarray(x, dtype=float)
    u = np.asarray(u, dtype=float)
    p = params
    eta, nu = x[IX.ETA], x[IX.NU]
    alpha, omega = x[IX.ALPHA], x[IX.OMEGA]
    delta_r, delta_t, n_rpm = x[IX.DELTA_R], x[IX.DELTA_T], x[IX.RPM]
    hydro = _hydro(nu, p)
    fins = np.zeros(6)
    if p.fin_model == 'local':
        if not p.planes_kept:
            hydro = hydro - nu[0] * (_plane_share(p) @ nu[[2, 3, 4]])
        fz = fin_forces(nu, alpha, omega, u[IU.OMEGADOT], u[IU.FLOW], delta_t, p)
        fins[2] = fz.sum()
        fins[3] = float(np.asarray(p.fin_y) @ fz)
        fins[4] = -float(np.asarray(p.fin_x) @ fz)
    if p.planes_kept:  # the planes carry the trim; the bow planes stay at zero
        ds, dbs, dbp, plane_terms = delta_t, 0.0, 0.0, True
    else:  # fins 1..4 are the planes: delta_s = mean of fins 1, 4; bow: fins 2, 3
        d = plane_deflections(alpha, delta_t)
        ds, dbs, dbp, plane_terms = 0.5 * (d[0] + d[3]), d[1], d[2], p.fin_model == 'mss'
    return {
        'hydro': hydro,
        'crossflow': _crossflow(nu, p),
        'restoring': _restoring(eta, p),
        'control': _control(nu, ds, dbs, dbp, delta_r, n_rpm, p, plane_terms),
        'fins': fins,
        'external': u[IU.TAU].copy(),
    }


def f(t: float, x: ArrayLike, u: ArrayLike, params: SixDofParams) -> NDArray[np.float64]:
    """State derivative dx/dt (23,) of the 6-DOF vehicle; python-control signature.

    Args:
        t: time (s); unused (time-invariant).
        x: (23,) state (module docstring, ``IX``).
        u: (25,) input (module docstring, ``IU``).
        params: ``SixDofParams`` (not validated here: validate once, outside the loop).
    Returns:
        (23,) [eta_dot (m/s, rad/s), nu_dot (m/s^2, rad/s^2), alpha_dot = omega,
        omega_dot = omegadot, delta_r_dot, delta_t_dot (rad/s), n_dot (rpm/s)].
    """
    del t
    x = np.asarray(x, dtype=float)
    u = np.asarray(u, dtype=float)
    p = params
    parts = generalised_forces(x, u, p)
    tau = (parts['hydro'] + parts['crossflow'] + parts['restoring'] + parts['control']
           + parts['fins'] + parts['external'])
    nu_dot = _minv(p) @ tau
    eta, nu = x[IX.ETA], x[IX.NU]
    rot, tmat = _rot_and_t(eta[3], eta[4], eta[5])
    dm = p.delta_max
    act = np.array([
        (min(max(u[IU.DELTA_R], -dm), dm) - x[IX.DELTA_R]) / p.T_actuator,
        (min(max(u[IU.DELTA_T], -dm), dm) - x[IX.DELTA_T]) / p.T_actuator,
        (min(max(u[IU.RPM], -p.rpm_max), p.rpm_max) - x[IX.RPM]) / p.T_actuator,
    ])
    return np.concatenate([rot @ nu[:3], tmat @ nu[3:], nu_dot, x[IX.OMEGA], u[IU.OMEGADOT], act])


def rk4_step(x: ArrayLike, u: ArrayLike, h: float, params: SixDofParams,
             t: float = 0.0) -> NDArray[np.float64]:
    """One classical RK4 step of ``f`` with the input held: x(t) (23,) -> x(t + h) (23,)."""
    x = np.asarray(x, dtype=float)
    k1 = f(t, x, u, params)
    k2 = f(t + 0.5 * h, x + 0.5 * h * k1, u, params)
    k3 = f(t + 0.5 * h, x + 0.5 * h * k2, u, params)
    k4 = f(t + h, x + h * k3, u, params)
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def state_vector(*, eta: FloatVector | None = None, nu: FloatVector | None = None,
                 alpha: FloatVector | None = None, omega: FloatVector | None = None,
                 delta_r: float = 0.0, delta_t: float = 0.0, rpm: float = 0.0) -> NDArray[np.float64]:
    """The (23,) state from its parts (zeros by default)."""
    x = np.zeros(N_STATE)
    for sl, v, n in ((IX.ETA, eta, 6), (IX.NU, nu, 6), (IX.ALPHA, alpha, 4), (IX.OMEGA, omega, 4)):
        if v is not None:
            arr = np.asarray(v, dtype=float).reshape(-1)
            if arr.shape != (n,):
                raise PlantInputError(f'state part of shape {arr.shape}: must be ({n},)')
            x[sl] = arr
    x[IX.DELTA_R], x[IX.DELTA_T], x[IX.RPM] = delta_r, delta_t, rpm
    return x


def input_vector(*, omegadot: ArrayLike | None = None, delta_r: float = 0.0,
                 delta_t: float = 0.0, rpm: float = 0.0, tau_ext: ArrayLike | None = None,
                 v_flow: ArrayLike | None = None) -> NDArray[np.float64]:
    """The (25,) input from its parts (zeros by default; v_flow (4, 3) or (12,))."""
    u = np.zeros(N_INPUT)
    if omegadot is not None:
        u[IU.OMEGADOT] = np.asarray(omegadot, dtype=float).reshape(4)
    u[IU.DELTA_R], u[IU.DELTA_T], u[IU.RPM] = delta_r, delta_t, rpm
    if tau_ext is not None:
        u[IU.TAU] = np.asarray(tau_ext, dtype=float).reshape(6)
    if v_flow is not None:
        u[IU.FLOW] = np.asarray(v_flow, dtype=float).reshape(12)
    return u


def energy(x: ArrayLike, params: SixDofParams) -> float:
    """Mechanical energy (J): the kinetic energy 0.5 nu^T M nu with the added mass (M is
    symmetric in npsauv.m) plus the potential of the restoring terms, W zG (1 - cos(phi)
    cos(theta)) (for W = B, xG = yG = 0, r_B = 0: checked). Without forcing, thrust or
    dissipation-free terms it can only decrease (tests/unit/test_sixdof.py)."""
    x = np.asarray(x, dtype=float)
    p = params
    if p.W != p.B or p.xG != 0.0 or p.yG != 0.0:
        raise PlantParamError(f'SixDofParams (W - B = {p.W - p.B:g} N, xG = {p.xG:g} m, yG = '
                              f'{p.yG:g} m): energy() needs W = B and xG = yG = 0')
    nu = x[IX.NU]
    ke = 0.5 * float(nu @ mass_matrix(p) @ nu)
    return ke + p.W * p.zG * (1.0 - math.cos(x[IX.PHI]) * math.cos(x[IX.THETA]))


def jacobian(x0: ArrayLike, u0: ArrayLike, params: SixDofParams,
             step: float = 1e-6) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(A (23, 23), B (23, 25)) by central differences of ``f`` at (x0, u0)."""
    x0 = np.asarray(x0, dtype=float)
    u0 = np.asarray(u0, dtype=float)
    a = np.zeros((N_STATE, N_STATE))
    b = np.zeros((N_STATE, N_INPUT))
    for j in range(N_STATE):
        d = np.zeros(N_STATE)
        d[j] = step * max(1.0, abs(x0[j]))
        a[:, j] = (f(0.0, x0 + d, u0, params) - f(0.0, x0 - d, u0, params)) / (2.0 * d[j])
    for j in range(N_INPUT):
        d = np.zeros(N_INPUT)
        d[j] = step * max(1.0, abs(u0[j]))
        b[:, j] = (f(0.0, x0, u0 + d, params) - f(0.0, x0, u0 - d, params)) / (2.0 * d[j])
    return a, b


# ---------------------------------------------------------------------- autopilots
@dataclass(frozen=True)
class HeadingAutopilotParams:
    """PD heading autopilot on the rudder: delta_r = kp ssa(psi - psi_d) + kd r, limited.
    Ndr < 0 (npsauv.m): a positive rudder turns to port, hence the signs."""

    kp: float = param(1.0, unit='rad/rad', low=0.0, high=20.0,
                      doc='heading gain (rudder per heading error)',
                      source='ASSUMPTION: yaw stiffness kp r3 U0^2 |Ndr| = 3.3 kN m/rad, '
                      'omega_n ~ 0.4 rad/s with Iz + added inertia 2.1e4 kg m^2')
    kd: float = param(1.0, unit='s', low=0.0, high=50.0, doc='yaw-rate gain',
                      source='ASSUMPTION: docs/explanation/sixdof.md section 5')
    delta_max: float = param(math.radians(20.0), unit='rad', low=0.0, low_open=True, high=0.8,
                             doc='rudder limit', source=_SRC + ': 20 deg')

    def validate(self) -> HeadingAutopilotParams:
        """Check every field; raise ``PlantParamError`` (one line)."""
        check_fields(self, error=PlantParamError, prefix='HeadingAutopilotParams.')
        return self


def heading_autopilot(psi: float, r: float, psi_d: float,
                      params: HeadingAutopilotParams = HeadingAutopilotParams()) -> float:
    """Rudder command (rad) of the PD heading autopilot (pure function)."""
    cmd = params.kp * ssa(psi - psi_d) + params.kd * r
    return min(max(cmd, -params.delta_max), params.delta_max)


@dataclass(frozen=True)
class DepthHoldParams:
    """Slow depth hold on the stern planes (a common-mode trim of fins 1 and 4):
    outer PI loop theta_d = kz (z - z_d) + kzdot z_dot + ki int(z - z_d) (limited to
    theta_max), inner
    delta_t = -ktheta (theta_d - theta) + kq q (limited). Positive delta_t (MSS sense) pushes
    the stern up: nose down, the vehicle goes deeper."""

    kz: float = param(0.03, unit='rad/m', low=0.0, high=1.0, doc='depth gain of theta_d',
                      source='ASSUMPTION: depth loop ~ kz U0 = 0.055 rad/s, far below the '
                      'wave band (docs/explanation/sixdof.md section 5)')
    kzdot: float = param(0.3, unit='rad s/m', low=0.0, high=10.0, doc='depth-rate gain of theta_d',
                         source='ASSUMPTION: damps the depth loop (docs/explanation/sixdof.md section 5)')
    ki: float = param(0.0002, unit='rad/(m s)', low=0.0, high=1.0, doc='depth integral gain',
                      source='ASSUMPTION: ki/kz << kz U0, no integral overshoot')
    theta_max: float = param(math.radians(10.0), unit='rad', low=0.0, low_open=True, high=0.8,
                             doc='pitch reference limit', source='ASSUMPTION')
    ktheta: float = param(0.5, unit='rad/rad', low=0.0, high=20.0, doc='pitch gain of the trim',
                          source='ASSUMPTION: pitch stiffness 0.5 r3 U0^2 |Mds| = 5.2 kN m/rad')
    kq: float = param(1.0, unit='s', low=0.0, high=50.0, doc='pitch-rate gain of the trim',
                      source='ASSUMPTION')
    delta_max: float = param(math.radians(10.0), unit='rad', low=0.0, low_open=True, high=0.8,
                             doc='trim limit (leaves the stabiliser half of the 20 deg)',
                             source='ASSUMPTION')

    def validate(self) -> DepthHoldParams:
        """Check every field; raise ``PlantParamError`` (one line)."""
        check_fields(self, error=PlantParamError, prefix='DepthHoldParams.')
        return self


class DepthHold:
    """The depth hold's state (the integral) and its step; call once per control period."""

    def __init__(self, params: DepthHoldParams | None = None, z_d: float = 5.0) -> None:
        self.params = (params or DepthHoldParams()).validate()
        self.z_d = float(z_d)
        self.integral = 0.0

    def step(self, z: float, theta: float, q: float, dt: float, z_dot: float = 0.0) -> float:
        """Trim command delta_t (rad) from depth z (m, NED), pitch theta (rad), rate q (rad/s)
        and depth rate z_dot (m/s, NED); the integral advances by dt (s) with anti-windup
        (held while theta_d is limited)."""
        p = self.params
        e = z - self.z_d
        raw = p.kz * e + p.kzdot * z_dot + p.ki * self.integral
        theta_d = min(max(raw, -p.theta_max), p.theta_max)
        if raw == theta_d:
            self.integral += e * dt
        cmd = -p.ktheta * (theta_d - theta) + p.kq * q
        return min(max(cmd, -p.delta_max), p.delta_max)


# ---------------------------------------------------------------------- stepping
def simulate(params: SixDofParams, x0: ArrayLike, t_end: float, h: float,
             inputs: Callable[[float, NDArray[np.float64]], NDArray[np.float64]] | ArrayLike,
             ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Fixed-step RK4 from x0 over [0, t_end]: returns (t (K+1,), X (K+1, 23)). ``inputs`` is
    a (25,) input held throughout or a function u(t_k, x_k) held over each step (a sampled
    controller)."""
    n = int(round(t_end / h))
    if n < 1 or abs(n * h - t_end) > 1e-9 * max(1.0, t_end):
        raise PlantInputError(f't_end = {t_end!r} s: must be a whole number >= 1 of h = {h!r} s')
    xs = np.empty((n + 1, N_STATE))
    xs[0] = np.asarray(x0, dtype=float)
    if callable(inputs):
        fn = inputs
        for k in range(n):
            xs[k + 1] = rk4_step(xs[k], np.asarray(fn(k * h, xs[k]), dtype=float), h, params, k * h)
    else:
        held = np.asarray(inputs, dtype=float)
        for k in range(n):
            xs[k + 1] = rk4_step(xs[k], held, h, params, k * h)
    times: NDArray[np.float64] = h * np.arange(n + 1, dtype=float)
    return times, xs


class SixDofPlant:
    """The 6-DOF vehicle with its state, stepped once per control period like ``model.Plant``:
    ``step(omega_cmd, tau_wave, v_flow, tc)`` integrates tc in whole RK4 sub-steps of ``h``
    with the fins' rate ramped to the command over the period (the ideal actuator of
    ``model.Plant``: omegadot = (omega_cmd - omega) / tc), the wave wrench and flow held, and
    the heading autopilot and depth hold (if given) sampled at the start of the period.
    ``compiled`` (default: ``auv_core.jit.COMPILED``) steps with ``sixdof_jit.rk4`` (~7 us per
    RK4 step), otherwise with ``rk4_step`` (~1.6 ms); they agree to 1e-12 (tested)."""

    def __init__(self, params: SixDofParams | None = None, *, x0: ArrayLike | None = None,
                 h: float = 1e-3, heading: HeadingAutopilotParams | None = None,
                 psi_d: float = 0.0, depth: DepthHold | None = None, rpm: float | None = None,
                 compiled: bool | None = None) -> None:
        from auv_core.jit import COMPILED
        self.params = (params or SixDofParams()).validate()
        self.compiled = COMPILED if compiled is None else bool(compiled)
        if self.compiled:
            from auv_plant import sixdof_jit
            self._rk4 = sixdof_jit.rk4
            self._k = sixdof_jit.pack(self.params)
        self.h = float(h)
        self.heading = heading.validate() if heading is not None else None
        self.psi_d = float(psi_d)
        self.depth = depth
        u0 = 1.832
        self.rpm_cmd = propeller_rpm_for_speed(u0, self.params) if rpm is None else float(rpm)
        self.x = (state_vector(nu=[u0, 0, 0, 0, 0, 0], rpm=self.rpm_cmd) if x0 is None
                  else np.asarray(x0, dtype=float).copy())
        self.t = 0.0

    def step(self, omega_cmd: ArrayLike, tau_wave: ArrayLike | None = None,
             v_flow: ArrayLike | None = None, tc: float = 1e-3) -> NDArray[np.float64]:
        """Advance by tc (s); returns the new state (a copy)."""
        n_sub = int(round(tc / self.h))
        if n_sub < 1 or abs(n_sub * self.h - tc) > 1e-12:
            raise PlantInputError(f'tc = {tc!r} s: must be a whole number >= 1 of h = {self.h!r} s')
        x = self.x
        delta_r = (heading_autopilot(x[IX.PSI], x[IX.R], self.psi_d, self.heading)
                   if self.heading is not None else 0.0)
        if self.depth is not None:
            rot, _ = _rot_and_t(x[IX.PHI], x[IX.THETA], x[IX.PSI])
            z_dot = float(rot[2] @ x[IX.U:IX.W + 1])
            delta_t = self.depth.step(x[IX.D], x[IX.THETA], x[IX.Q], tc, z_dot)
        else:
            delta_t = 0.0
        omegadot = (np.asarray(omega_cmd, dtype=float) - x[IX.OMEGA]) / tc
        u = input_vector(omegadot=omegadot, delta_r=delta_r, delta_t=delta_t, rpm=self.rpm_cmd,
                         tau_ext=tau_wave, v_flow=v_flow)
        if self.compiled:
            x = x.copy()
            self._rk4(x, u, self.h, self._k, n_sub)
        else:
            for j in range(n_sub):
                x = rk4_step(x, u, self.h, self.params, self.t + j * self.h)
        self.x = x
        self.t += tc
        return x.copy()

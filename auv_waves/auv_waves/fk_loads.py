"""Wave loads on the hull for a plant that carries its own added mass: Froude-Krylov plus
diffraction, with the moment taken as a cross product (issue 23; docs/explanation/sixdof.md section 7).

The seed's loads (``auv_waves.loads``) act on the relative acceleration, C_M rho (a_W - a).
A plant whose mass matrix already holds the hull's added mass (the 6-DOF, ``auv_plant.sixdof``)
would then count the -C_A rho a part twice. Here the load depends on the undisturbed flow
alone. The body's own radiation (added mass, damping) stays in the plant.

For a hull point r (body FRD) at the earth position p = p0 + R(Theta) r, with the fluid
acceleration a_W(t, p) of the linear sea (``LongCrestedSea``) written in body axes, a_b:

    dF = rho (a_b + C_a a_b) dV,    C_a = diag(C_ax, C_at, C_at)
    F = sum dF,                     M = sum r x dF      (about the centre of buoyancy)

- Froude-Krylov: -grad p_dyn = rho d u_W/dt in linear waves, so the undisturbed pressure's
  force is the volume integral of rho a_W (hydrostatics are the plant's restoring terms).
- Diffraction (G. I. Taylor; slender-body strip theory): the flow that the body deflects adds
  m_a(x) a_W per unit length, with m_a(x) = C_a rho A(x). The coefficients come once from the
  plant's added mass: C_at = -(rho/2) L^3 Y'vdot / (rho V) and C_ax = -(rho/2) L^3 X'udot /
  (rho V) (``from_sixdof``). With the defaults that is 1.050 (a circular section has exactly
  1) and 0.145. MSS's heave added mass Z'wdot is 4.4 times its Y'vdot, because it includes
  the planes. That surplus acts at the planes, not along the hull, so it is not spread over
  the hull here (docs/explanation/sixdof.md section 7).
- No drag on the orbital velocity (second order at these amplitudes; the plant's cross-flow
  drag uses the body's velocity).

Pure numpy, no rclpy.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_core.spec import check_fields, param

from .hull import HullGeometry, volume_quadrature
from .params import WaveInputError, WaveParamError
from .sea import LongCrestedSea

__all__ = ['FKLoadParams', 'FroudeKrylovLoads', 'rotation_zyx']


def rotation_zyx(phi: float, theta: float, psi: float) -> NDArray[np.float64]:
    """(3, 3) R_zyx: body FRD -> NED (Fossen 2021, eq. 2.18)."""
    sph, cph, sth, cth, sps, cps = (math.sin(phi), math.cos(phi), math.sin(theta),
                                    math.cos(theta), math.sin(psi), math.cos(psi))
    return np.array([
        [cps * cth, -sps * cph + cps * sth * sph, sps * sph + cps * cph * sth],
        [sps * cth, cps * cph + sph * sth * sps, -cps * sph + sth * sps * cph],
        [-sth, cth * sph, cth * cph],
    ])


@dataclass(frozen=True)
class FKLoadParams:
    """Hull, water and diffraction coefficients of the Froude-Krylov + diffraction load."""

    R: float = param(0.5, unit='m', low=0.0, high=5.0, low_open=True, doc='hull radius',
                     source='seed: R = 0.5 m (WaveParams.R)')
    L: float = param(5.3, unit='m', low=0.0, high=100.0, low_open=True, doc='hull length',
                     source='nps-auv-ii.md: L = 5.3 m')
    rho: float = param(1025.0, unit='kg/m^3', low=900.0, high=1100.0, doc='sea-water density',
                       source='nps-auv-ii.md')
    C_at: float = param(1.0, unit='1', low=0.0, high=10.0,
                        doc='transverse (y, z) diffraction coefficient on rho dV',
                        source='2-D circle: C_a = 1; from_sixdof(): -(rho/2)L^3 Yvdot / (rho V)')
    C_ax: float = param(0.054, unit='1', low=0.0, high=10.0, doc='axial diffraction coefficient',
                        source='spheroid L/D = 5.3 (WaveParams.C_M_axial - 1); from_sixdof(): '
                        '-(rho/2)L^3 Xudot / (rho V)')
    n_axial: int = param(16, low=1, high=200, doc='Gauss points along the cylinder')
    n_radial: int = param(6, low=1, high=100, doc='Gauss radii (and cap polar angles)')
    n_azimuth: int = param(16, low=1, high=200, doc='uniform azimuths')

    def validate(self) -> FKLoadParams:
        """Check every field; raise ``WaveParamError`` (one line)."""
        check_fields(self, error=WaveParamError, prefix='FKLoadParams.')
        if self.L < 2.0 * self.R:
            raise WaveParamError(f'FKLoadParams.L = {self.L:g} m: allowed >= 2 R = {2 * self.R:g} m')
        return self

    @property
    def volume(self) -> float:
        """Hull volume (m^3)."""
        return HullGeometry(R=self.R, L=self.L).volume

    @staticmethod
    def from_sixdof(p: Any, **kw: Any) -> FKLoadParams:
        """Diffraction coefficients from a ``SixDofParams``' own added mass (counted once)."""
        base = FKLoadParams(**kw)
        rho_v = p.rho * base.volume
        r3 = 0.5 * p.rho * p.L**3
        return FKLoadParams(**{**kw, 'rho': p.rho, 'C_at': -r3 * p.Yvdot / rho_v, 'C_ax': -r3 * p.Xudot / rho_v})


class FroudeKrylovLoads:
    """The Froude-Krylov + diffraction wrench of a sea on the hull at a pose (module text)."""

    def __init__(self, sea: LongCrestedSea, params: FKLoadParams | None = None) -> None:
        self.sea = sea
        self.params = (params or FKLoadParams()).validate()
        p = self.params
        pts, w = volume_quadrature(HullGeometry(R=p.R, L=p.L), p.n_axial, p.n_radial, p.n_azimuth)
        self._r = pts  # (P, 3) body FRD
        self._w = w  # (P,) m^3
        self._coef = p.rho * (1.0 + np.array([p.C_ax, p.C_at, p.C_at]))

    @property
    def points(self) -> NDArray[np.float64]:
        """(P, 3) quadrature points, body FRD (m)."""
        return self._r.copy()

    def _earth(self, eta: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        e = np.asarray(eta, dtype=float).reshape(-1)
        if e.shape != (6,) or not np.all(np.isfinite(e)):
            raise WaveInputError(f'eta = {eta!r}: must be 6 finite numbers')
        rot = rotation_zyx(e[3], e[4], e[5])
        return rot, e[:3] + self._r @ rot.T

    def wrench(self, t: float, eta: ArrayLike) -> NDArray[np.float64]:
        """(6,) [X Y Z K M N] (N, N m), body FRD about the centre of buoyancy, at time t (s)
        and pose eta (6,) [n e d phi theta psi]. It depends on the pose and the flow only,
        never on the body's velocity or acceleration."""
        rot, p_earth = self._earth(eta)
        _, acc = self.sea.kinematics(t, p_earth)  # (P, 3) NED
        a_b = acc @ rot  # body components: R^T a for each row
        df = (a_b * self._coef) * self._w[:, None]
        out = np.empty(6)
        out[:3] = df.sum(axis=0)
        out[3:] = np.cross(self._r, df).sum(axis=0)
        return out

    def flow_at(self, t: float, eta: ArrayLike, points: ArrayLike) -> NDArray[np.float64]:
        """(P, 3) water velocity (m/s) in body axes at body points (P, 3) (m), e.g. the fins:
        the ``v_flow`` input of ``auv_plant.sixdof``."""
        e = np.asarray(eta, dtype=float).reshape(6)
        rot = rotation_zyx(e[3], e[4], e[5])
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        vel, _ = self.sea.kinematics(t, e[:3] + pts @ rot.T)
        return vel @ rot

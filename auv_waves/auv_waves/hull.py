"""Simplified hull of the seed [9]-[10] and its quadratures.

The hull is a cylinder of radius R with hemispherical ends, overall length L (seed Fig. 2,
eq. [9]), in body FRD about the centre of buoyancy at mid-length. With a = L/2 - R the
half-length of the cylindrical part and rho(x) the local section radius,

    rho(x) = R                          |x| <= a
    rho(x) = sqrt(R^2 - (|x| - a)^2)    a <= |x| <= L/2                       [9]

the seed's column lengths [10] are

    plan view (x, y), column along z:  (z - z') = 2 sqrt(rho(x)^2 - y^2)
    side view (x, z), column along y:  (y - y') = 2 sqrt(rho(x)^2 - z^2)
    end view  (y, z), column along x:  (x - x') = 2a + 2 sqrt(R^2 - y^2 - z^2)  [10]

(the seed prints the last as "2 sqrt(R^2-y^2-z^2) +- (2R - L)" split at y = 0; read as the
full nose-to-tail chord, which is the same for either sign of y).

Quadratures (all exact for polynomials of moderate degree and spectrally accurate for the
smooth wave kinematics; every one is symmetric in y and z, so that symmetric loads cancel
to rounding):
- projected (plan, side) views: Gauss-Legendre tensor grid on the rectangle
  [-a, a] x [-R, R] plus polar Gauss grids on the two half-discs;
- end view: polar Gauss grid on the disc r <= R (uniform azimuth);
- volume: cylinder as x-Gauss times polar disc; caps in spherical coordinates.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .params import WaveParamError

__all__ = [
    "ColumnQuadrature",
    "HullGeometry",
    "View",
    "column_quadrature",
    "volume_quadrature",
]


class View(enum.Enum):
    """Projection of a column integral; the value is the column (and force) axis index.

    END: end view (y, z), columns along x: surge force dF_yz.
    SIDE: side view (x, z), columns along y: sway force dF_xz.
    PLAN: plan view (x, y), columns along z: heave force dF_xy.
    """

    END = 0
    SIDE = 1
    PLAN = 2


@dataclass(frozen=True)
class HullGeometry:
    """Cylinder with hemispherical ends [9]: radius R (m), overall length L (m), L >= 2R.

    ``height`` (m), when given, flattens the section to an ellipse of half-width R and
    half-height c = height/2 (caps: half-ellipsoids of semi-axes R, R, c); this is the
    seed's Table I "height 0.5 m, width 1 m" option. ``None``: circular, c = R (eq. [9]).
    """

    R: float = 0.5  # radius, = half-width (m)
    L: float = 5.3  # overall length (m)
    height: float | None = None  # section height 2c (m); None: 2R

    def __post_init__(self) -> None:
        if not (self.R > 0.0 and math.isfinite(self.R)):
            raise WaveParamError(f"R = {self.R} m is out of range: must be > 0")
        if not (self.L >= 2.0 * self.R and math.isfinite(self.L)):
            raise WaveParamError(f"L = {self.L} m is out of range: must be >= 2 R = {2 * self.R} m")
        if self.height is not None and not (self.height > 0.0 and math.isfinite(self.height)):
            raise WaveParamError(f"height = {self.height} m is out of range: must be > 0")

    @property
    def a(self) -> float:
        """Half-length of the cylindrical part, L/2 - R (m)."""
        return 0.5 * self.L - self.R

    @property
    def c(self) -> float:
        """Half-height of the section (m): height/2, or R for the circular section."""
        return self.R if self.height is None else 0.5 * self.height

    @property
    def z_scale(self) -> float:
        """c/R: the vertical stretch of the circular hull into this one (-)."""
        return self.c / self.R

    @property
    def volume(self) -> float:
        """Displaced volume (pi R^2 (L - 2R) + (4/3) pi R^3) c/R (m^3); 3.901 m^3 for defaults."""
        return (math.pi * self.R**2 * (self.L - 2.0 * self.R)
                + 4.0 / 3.0 * math.pi * self.R**3) * self.z_scale

    def section_radius(self, x: ArrayLike) -> NDArray[np.float64]:
        """Local section half-width rho(x) (m) of [9]; 0 outside |x| <= L/2."""
        xa = np.abs(np.asarray(x, dtype=np.float64))
        out = np.where(xa <= self.a, self.R, 0.0)
        cap = (xa > self.a) & (xa <= 0.5 * self.L)
        out = np.where(cap, np.sqrt(np.clip(self.R**2 - (xa - self.a) ** 2, 0.0, None)), out)
        return out

    def contains(self, points: ArrayLike) -> NDArray[np.bool_]:
        """(P,) True where the (P, 3) body points lie inside the hull."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        rho = self.section_radius(p[:, 0])
        zz = p[:, 2] / self.z_scale
        return (p[:, 1] ** 2 + zz**2 <= rho**2) & (np.abs(p[:, 0]) <= 0.5 * self.L)


@dataclass(frozen=True, eq=False)
class ColumnQuadrature:
    """Columns of one projected view of [10].

    Attributes:
        view: which projection (and force axis).
        centres: (P, 3) body FRD centre of each column (m); the column runs along axis
            ``view.value`` from centre - half_length to centre + half_length.
        area: (P,) projected-area weight of each column (m^2); sums to the projected area.
        half_length: (P,) half of the column length [10] (m).
    """

    view: View
    centres: NDArray[np.float64]
    area: NDArray[np.float64]
    half_length: NDArray[np.float64]

    @property
    def axis(self) -> int:
        """Column (and force) axis index: 0 x, 1 y, 2 z."""
        return self.view.value

    def volume(self) -> float:
        """Sum of column length x area (m^3): the hull volume, approximately."""
        return float(np.sum(2.0 * self.half_length * self.area))


def _gauss(n: int, lo: float, hi: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """n-point Gauss-Legendre nodes and weights on [lo, hi]."""
    s, w = np.polynomial.legendre.leggauss(n)
    half = 0.5 * (hi - lo)
    return lo + half * (s + 1.0), half * w


def _azimuth(m: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """m equally spaced azimuths (m + 1/2) 2 pi/m and their weights 2 pi/m (rad)."""
    phi = (np.arange(m) + 0.5) * (2.0 * math.pi / m)
    return phi, np.full(m, 2.0 * math.pi / m)


def column_quadrature(
    geom: HullGeometry, view: View, n_axial: int, n_transverse: int, n_azimuth: int
) -> ColumnQuadrature:
    """Columns and projected-area weights of one view of the hull [10].

    Plan and side views: n_axial x n_transverse Gauss points on the rectangle
    [-a, a] x [-R, R], and on each half-disc cap ceil(n_transverse/2) radial Gauss points
    (weight r) times n_azimuth Gauss azimuths on [-pi/2, pi/2]. End view: ceil(n_transverse/2)
    radial points times 2 n_azimuth uniform azimuths on the disc r <= R.

    Args:
        geom: hull. view: projection. n_axial, n_transverse, n_azimuth: grid sizes (>= 1).

    A flattened section (``geom.height``) is the circular one stretched by c/R in z.

    Returns:
        ColumnQuadrature with centres in body FRD.
    """
    cq = _circular_columns(geom, view, n_axial, n_transverse, n_azimuth)
    sz = geom.z_scale
    if sz == 1.0:
        return cq
    centres = cq.centres * np.array([1.0, 1.0, sz])
    if view is View.PLAN:
        return ColumnQuadrature(view, centres, cq.area, cq.half_length * sz)
    return ColumnQuadrature(view, centres, cq.area * sz, cq.half_length)


def _circular_columns(
    geom: HullGeometry, view: View, n_axial: int, n_transverse: int, n_azimuth: int
) -> ColumnQuadrature:
    """column_quadrature for the circular section of radius R."""
    R, a = geom.R, geom.a
    n_r = max(1, (n_transverse + 1) // 2)
    if view is View.END:
        r, wr = _gauss(n_r, 0.0, R)
        phi, wphi = _azimuth(2 * n_azimuth)
        rr, pp = np.meshgrid(r, phi, indexing="ij")
        area = (wr[:, None] * r[:, None] * wphi[None, :]).reshape(-1)
        y = (rr * np.cos(pp)).reshape(-1)
        z = (rr * np.sin(pp)).reshape(-1)
        centres = np.stack([np.zeros_like(y), y, z], axis=1)
        half = a + np.sqrt(np.clip(R**2 - y**2 - z**2, 0.0, None))
        return ColumnQuadrature(view, centres, area, half)
    # plan or side view: coordinates (x, s), s = y (plan) or z (side)
    xs, ss, ws, hs = [], [], [], []
    if a > 0.0:
        x, wx = _gauss(n_axial, -a, a)
        s, wsv = _gauss(n_transverse, -R, R)
        xx, sg = np.meshgrid(x, s, indexing="ij")
        xs.append(xx.reshape(-1))
        ss.append(sg.reshape(-1))
        ws.append((wx[:, None] * wsv[None, :]).reshape(-1))
        hs.append(np.sqrt(np.clip(R**2 - sg**2, 0.0, None)).reshape(-1))
    r, wr = _gauss(n_r, 0.0, R)
    phi, wphi = _gauss(n_azimuth, -0.5 * math.pi, 0.5 * math.pi)
    rr, pp = np.meshgrid(r, phi, indexing="ij")
    wcap = (wr[:, None] * r[:, None] * wphi[None, :]).reshape(-1)
    hcap = np.sqrt(np.clip(R**2 - rr**2, 0.0, None)).reshape(-1)
    for sign in (1.0, -1.0):
        xs.append((sign * (a + rr * np.cos(pp))).reshape(-1))
        ss.append((rr * np.sin(pp)).reshape(-1))
        ws.append(wcap)
        hs.append(hcap)
    xv, sv = np.concatenate(xs), np.concatenate(ss)
    zero = np.zeros_like(xv)
    if view is View.PLAN:
        centres = np.stack([xv, sv, zero], axis=1)
    else:
        centres = np.stack([xv, zero, sv], axis=1)
    return ColumnQuadrature(view, centres, np.concatenate(ws), np.concatenate(hs))


def volume_quadrature(
    geom: HullGeometry, n_axial: int, n_radial: int, n_azimuth: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Volume quadrature of the hull (body FRD).

    Cylinder: n_axial Gauss points in x times a polar disc (n_radial Gauss radii with
    weight r, n_azimuth uniform azimuths). Each cap: spherical coordinates about its centre
    (n_radial Gauss radii, weight rho^2; n_radial Gauss polar angles on [0, pi/2], weight
    sin; n_azimuth uniform azimuths).

    A flattened section (``geom.height``) is the circular one stretched by c/R in z.

    Returns:
        (points (P, 3) in m, weights (P,) in m^3); the weights sum to the hull volume.
    """
    R, a = geom.R, geom.a
    phi, wphi = _azimuth(n_azimuth)
    pts, wts = [], []
    r, wr = _gauss(n_radial, 0.0, R)
    if a > 0.0:
        x, wx = _gauss(n_axial, -a, a)
        X, Rr, P = np.meshgrid(x, r, phi, indexing="ij")
        W = wx[:, None, None] * (wr * r)[None, :, None] * wphi[None, None, :]
        pts.append(np.stack([X, Rr * np.cos(P), Rr * np.sin(P)], axis=-1).reshape(-1, 3))
        wts.append(W.reshape(-1))
    th, wth = _gauss(n_radial, 0.0, 0.5 * math.pi)
    Rs, T, P = np.meshgrid(r, th, phi, indexing="ij")
    W = (wr * r * r)[:, None, None] * (wth * np.sin(th))[None, :, None] * wphi[None, None, :]
    for sign in (1.0, -1.0):
        xc = sign * (a + Rs * np.cos(T))
        pts.append(np.stack([xc, Rs * np.sin(T) * np.cos(P), Rs * np.sin(T) * np.sin(P)],
                            axis=-1).reshape(-1, 3))
        wts.append(W.reshape(-1))
    sz = geom.z_scale
    return np.concatenate(pts) * np.array([1.0, 1.0, sz]), np.concatenate(wts) * sz

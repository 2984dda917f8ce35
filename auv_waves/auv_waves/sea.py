"""Long-crested irregular sea [4]-[7]: linear (Airy) deep-water kinematics in NED.

A sea is a sum of N regular components travelling in the earth-frame direction beta
(rad from north, clockwise: the NED angle of the wave's travel direction). Component i has
frequency w_i (rad/s), amplitude a_i (m), random phase eps_i (rad) and wave number
k_i = w_i^2/g (deep water). With X = x cos(beta) + y sin(beta) the distance along the
travel direction and z the depth (NED, down positive, z = 0 the calm surface):

    elevation (up)   zeta  = sum a_i cos(th_i),   th_i = w_i t - k_i X + eps_i        [4], [6]
    velocity         u_X   = sum a_i w_i e^{-k_i z} cos(th_i)   (along beta)
                     w_D   = sum a_i w_i e^{-k_i z} sin(th_i)   (down)                [7]
    acceleration     du_X  = -sum a_i w_i^2 e^{-k_i z} sin(th_i)
                     dw_D  = sum a_i w_i^2 e^{-k_i z} cos(th_i)                       [7]

e^{-k z} is the depth attenuation [5]. The seed's [7] is the vertical (up) part at one
depth: V_W = -w sum e^{-kh} zeta_i sin(.), a_W = -w^2 sum e^{-kh} zeta_i cos(.) (up = -D).
Reference: Journee & Massie, "Offshore Hydromechanics" (2001), ch. 5; Faltinsen, "Sea
Loads on Ships and Offshore Structures" (1990), Table 2.1.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .params import G, WaveInputError, WaveParams
from .spectrum import ittc_spectrum

__all__ = [
    "LongCrestedSea",
    "depth_attenuation",
    "encounter_frequency",
    "irregular_sea",
    "regular_sea",
    "sea_from_params",
    "wave_number",
]


def wave_number(omega: ArrayLike, g: float = G) -> NDArray[np.float64]:
    """Deep-water dispersion k = w^2/g (rad/m) for w in rad/s."""
    w = np.asarray(omega, dtype=np.float64)
    return w * w / g


def depth_attenuation(k: ArrayLike, depth: ArrayLike) -> NDArray[np.float64]:
    """Orbit-radius ratio zeta_B/zeta_A = exp(-k h_B) [5] (-), k in rad/m, depth in m (down)."""
    return np.exp(-np.asarray(k, dtype=np.float64) * np.asarray(depth, dtype=np.float64))


def encounter_frequency(
    omega: ArrayLike, speed: float, encounter_angle: float, g: float = G
) -> NDArray[np.float64]:
    """Encounter frequency w_e = w - (w^2/g) U cos(gamma) (rad/s).

    Args:
        omega: wave frequencies w (rad/s), any shape.
        speed: vehicle speed U (m/s).
        encounter_angle: gamma (rad): 0 following seas, pi/2 beam, pi head seas.
    """
    w = np.asarray(omega, dtype=np.float64)
    return w - w * w / g * speed * math.cos(encounter_angle)


@dataclass(frozen=True, eq=False)
class LongCrestedSea:
    """N regular components travelling in the earth direction ``direction`` (NED).

    Attributes:
        omega: (N,) frequencies w_i (rad/s), > 0.
        amplitude: (N,) amplitudes a_i (m), >= 0.
        phase: (N,) phases eps_i (rad).
        direction: travel direction beta (rad from north, towards east positive).
        g: gravity (m/s^2).
        k: (N,) deep-water wave numbers w^2/g (rad/m), derived.
    """

    omega: NDArray[np.float64]
    amplitude: NDArray[np.float64]
    phase: NDArray[np.float64]
    direction: float = 0.0
    g: float = G
    k: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        arrays = []
        for name in ("omega", "amplitude", "phase"):
            a = np.array(getattr(self, name), dtype=np.float64, copy=True).reshape(-1)
            if not np.all(np.isfinite(a)):
                raise WaveInputError(f"{name} has non-finite values: must be finite")
            a.setflags(write=False)
            arrays.append(a)
        w, amp, eps = arrays
        if not (w.shape == amp.shape == eps.shape) or w.size == 0:
            raise WaveInputError(
                f"omega, amplitude, phase have sizes {w.size}, {amp.size}, {eps.size}: "
                "must be equal and >= 1")
        if np.any(w <= 0.0):
            raise WaveInputError(f"omega min = {w.min()} rad/s is out of range: must be > 0")
        if np.any(amp < 0.0):
            raise WaveInputError(f"amplitude min = {amp.min()} m is out of range: must be >= 0")
        k = w * w / self.g
        k.setflags(write=False)
        object.__setattr__(self, "omega", w)
        object.__setattr__(self, "amplitude", amp)
        object.__setattr__(self, "phase", eps)
        object.__setattr__(self, "direction", float(self.direction))
        object.__setattr__(self, "k", k)

    @property
    def n_components(self) -> int:
        """Number of components N."""
        return int(self.omega.size)

    def variance(self) -> float:
        """Elevation variance of the realisation, sum a_i^2 / 2 (m^2)."""
        return float(0.5 * np.sum(self.amplitude**2))

    def encounter_frequency(self, speed: float, encounter_angle: float) -> NDArray[np.float64]:
        """(N,) encounter frequencies w_e = w - k U cos(gamma) (rad/s); see module function."""
        return encounter_frequency(self.omega, speed, encounter_angle, self.g)

    def _theta(
        self, t: ArrayLike, x: ArrayLike, y: ArrayLike
    ) -> tuple[NDArray[np.float64], tuple[int, ...]]:
        """(N, M) phases th_i = w_i t - k_i X + eps_i at M broadcast samples, and their shape."""
        tb, xb, yb = np.broadcast_arrays(
            np.asarray(t, dtype=np.float64), np.asarray(x, dtype=np.float64),
            np.asarray(y, dtype=np.float64))
        shape = tb.shape
        X = xb.reshape(-1) * math.cos(self.direction) + yb.reshape(-1) * math.sin(self.direction)
        th = (self.omega[:, None] * tb.reshape(-1)[None, :] - self.k[:, None] * X[None, :]
              + self.phase[:, None])
        return th, shape

    def elevation(
        self, t: ArrayLike, x: ArrayLike = 0.0, y: ArrayLike = 0.0
    ) -> NDArray[np.float64]:
        """Surface elevation zeta (m, positive UP) [4], [6] at h_B = 0.

        Args:
            t: time (s); x, y: north, east position (m). Broadcast together.

        Returns:
            zeta with the broadcast shape of (t, x, y) (0-d array for scalars).
        """
        th, shape = self._theta(t, x, y)
        return (self.amplitude @ np.cos(th)).reshape(shape)

    def kinematics(
        self, t: float, points: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Particle velocity and acceleration [7] at points and one time, NED.

        Args:
            t: time (s).
            points: (P, 3) NED positions (north, east, down) (m); down > 0 is submerged.

        Returns:
            (velocity (P, 3) in m/s, acceleration (P, 3) in m/s^2), NED components.
        """
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        th, _ = self._theta(t, p[:, 0], p[:, 1])  # (N, P)
        att = np.exp(-self.k[:, None] * p[None, :, 2])  # (N, P) depth attenuation [5]
        c = np.cos(th) * att
        s = np.sin(th) * att
        aw = self.amplitude * self.omega
        aw2 = aw * self.omega
        u_x = aw @ c  # along beta
        w_d = aw @ s
        du_x = -(aw2 @ s)
        dw_d = aw2 @ c
        cb, sb = math.cos(self.direction), math.sin(self.direction)
        vel = np.stack([u_x * cb, u_x * sb, w_d], axis=1)
        acc = np.stack([du_x * cb, du_x * sb, dw_d], axis=1)
        return vel, acc

    def velocity(self, t: float, points: ArrayLike) -> NDArray[np.float64]:
        """(P, 3) NED particle velocity (m/s) at (P, 3) NED points; see :meth:`kinematics`."""
        return self.kinematics(t, points)[0]

    def acceleration(self, t: float, points: ArrayLike) -> NDArray[np.float64]:
        """(P, 3) NED particle acceleration (m/s^2) at (P, 3) NED points."""
        return self.kinematics(t, points)[1]


def regular_sea(
    amplitude: float, omega: float, phase: float = 0.0, direction: float = 0.0, g: float = G
) -> LongCrestedSea:
    """One regular component: amplitude (m), frequency (rad/s), phase (rad), direction (rad)."""
    return LongCrestedSea(np.array([omega]), np.array([amplitude]), np.array([phase]),
                          direction, g)


def irregular_sea(
    H13: float,
    T1: float,
    n_components: int,
    w_min: float,
    w_max: float,
    seed: int,
    direction: float = 0.0,
    g: float = G,
) -> LongCrestedSea:
    """Seeded realisation of the ITTC sea [4], [6], [8].

    The band [w_min, w_max] is cut into N equal bins of width dw = (w_max - w_min)/N.
    Component i takes one frequency uniformly at random inside bin i (so the frequencies
    share no common grid and the record never repeats), a phase uniform on [0, 2 pi) [4]
    and the amplitude a_i = sqrt(2 S(w_i) dw).

    Random draws, in this order, from ``numpy.random.default_rng(seed)``: N bin offsets
    (``random``), then N phases (``uniform(0, 2 pi)``).

    Args:
        H13: significant wave height (m). T1: mean period (s).
        n_components: N. w_min, w_max: band (rad/s). seed: integer seed.
        direction: travel direction beta (rad from north). g: gravity (m/s^2).
    """
    if not (isinstance(n_components, int) and n_components >= 1):
        raise WaveInputError(f"n_components = {n_components!r} is out of range: must be >= 1")
    if not 0.0 < w_min < w_max:
        raise WaveInputError(
            f"w_min = {w_min} rad/s, w_max = {w_max} rad/s: must be 0 < w_min < w_max")
    rng = np.random.default_rng(seed)
    dw = (w_max - w_min) / n_components
    offsets = rng.random(n_components)
    phase = rng.uniform(0.0, 2.0 * math.pi, n_components)
    omega = w_min + (np.arange(n_components) + offsets) * dw
    amplitude = np.sqrt(2.0 * ittc_spectrum(omega, H13, T1) * dw)
    return LongCrestedSea(omega, amplitude, phase, direction, g)


def sea_from_params(params: WaveParams) -> LongCrestedSea:
    """The irregular sea of ``params``, travelling at beta = psi0 + gamma (earth frame)."""
    lo, hi = params.resolved_band()
    return irregular_sea(params.H13, params.resolved_T1(), params.n_components, lo, hi,
                         params.seed, params.heading + params.encounter_angle, params.g)

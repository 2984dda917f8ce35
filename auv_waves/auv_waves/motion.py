"""The vehicle's acceleration as the wave model sees it (relative motion, seed [13]).

The wave node only receives the vehicle's odometry (pose and body velocity) once per
control period, so the body acceleration that the relative-motion inertia term needs is
the backward difference of the body velocity over the last period. The in-process engine
uses this same class in the same order, so both see identical numbers
(``docs/reference/conventions.md``, step 2).
"""
from __future__ import annotations

from collections.abc import Sequence

__all__ = ['BackwardDifference']


class BackwardDifference:
    """nu_dot(t_k) = (nu(t_k) - nu(t_{k-1})) / Tc; zero at the first sample.

    ``update(nu)`` takes the body velocity (6,) [u v w p q r] (m/s, rad/s, FRD) of the
    current sample and returns the acceleration (6,) as a list of floats (m/s^2, rad/s^2).
    """

    def __init__(self, period: float) -> None:
        if not period > 0.0:
            raise ValueError(f'period = {period!r} s is out of range; allowed: > 0')
        self._period = float(period)
        self._prev: list[float] | None = None

    def reset(self) -> None:
        """Forget the previous sample (the next update returns zeros)."""
        self._prev = None

    def update(self, nu: Sequence[float]) -> list[float]:
        """Acceleration (6,) from this sample and the previous one."""
        cur = list(map(float, nu))
        prev, self._prev = self._prev, cur
        if prev is None:
            return [0.0] * len(cur)
        tc = self._period
        if len(cur) == 6 and len(prev) == 6:  # the per-step case, written out (same arithmetic)
            a0, a1, a2, a3, a4, a5 = cur
            b0, b1, b2, b3, b4, b5 = prev
            return [(a0 - b0) / tc, (a1 - b1) / tc, (a2 - b2) / tc, (a3 - b3) / tc, (a4 - b4) / tc,
                    (a5 - b5) / tc]
        return [(a - b) / tc for a, b in zip(cur, prev)]

"""Adaptive neuron that tunes a reaching-law gain eps every sample, seed eqs. [30-33].

    e(k)   = r_d(k) - s(k),  r_d = 0                                   [31]
    x1(k)  = e(k)
    x2(k)  = e(k) - e(k-1)
    x3(k)  = e(k) - 2 e(k-1) + e(k-2)                                 [32]
    w_i(k) = w_i(k-1) + eta e(k) s(k) x_i(k)   (supervised Hebb)      [30], [33]
    w_i'(k) = w_i(k) / sum_j |w_j(k)|                                  [30]
    eps(k) = k' sum_i w_i'(k) x_i(k) + eps(k-1)                       [30]

Choices the paper leaves open (reasons in docs/explanation/model.md section 8.2):
- initial weights ``w0`` (default 1/3 each);
- eps is clamped to [eps_min, eps_max] every sample (the paper asks eps > 0 but its
  update does not keep it so); the clamped value is the one remembered as eps(k-1),
  so the integrator does not wind up beyond a bound;
- ``sum |w_i| = 0``: the normalised weights are taken as 0, so eps(k) = eps(k-1) for
  that sample; if the sum is not finite (overflow, NaN) the weights restart from w0 and
  eps(k) = eps(k-1);
- a non-finite s is skipped (no update of weights, history or eps);
- first sample after reset: e(k-1) = e(k-2) = e(0), so x2 = x3 = 0 (no difference kick
  from an assumed zero history).

Plain Python floats only: it runs once per axis per 1 ms control period.
"""
from __future__ import annotations

import math

__all__ = ["AdaptiveNeuron"]

_INF = math.inf


class AdaptiveNeuron:
    """Single adaptive neuron [30-33] producing a bounded reaching-law gain eps.

    Args:
        eps0: eps(0), the Table I value, in (rad/s^2)/(rad/s)^beta.
        eps_min, eps_max: clamp bounds of eps, same unit, 0 < eps_min <= eps0 <= eps_max.
        k_prime: neuron gain k' (>= 0).
        eta: Hebb learning rate (>= 0).
        w0: initial weights (w1, w2, w3), not all zero.
    """

    __slots__ = (
        "_eps0", "_eps_min", "_eps_max", "_k_prime", "_eta", "_w0",
        "eps", "w1", "w2", "w3", "_e1", "_e2", "_started", "clamped",
    )

    def __init__(
        self,
        eps0: float,
        eps_min: float,
        eps_max: float,
        k_prime: float,
        eta: float,
        w0: tuple[float, float, float] = (1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0),
    ) -> None:
        self._eps0 = float(eps0)
        self._eps_min = float(eps_min)
        self._eps_max = float(eps_max)
        self._k_prime = float(k_prime)
        self._eta = float(eta)
        self._w0 = (float(w0[0]), float(w0[1]), float(w0[2]))
        self.eps = self._eps0
        self.w1, self.w2, self.w3 = self._w0
        self._e1 = 0.0
        self._e2 = 0.0
        self._started = False
        self.clamped = False
        self.reset()

    def reset(self) -> None:
        """Back to eps(0) = eps0, w = w0, empty error history."""
        self.eps = min(max(self._eps0, self._eps_min), self._eps_max)
        self.w1, self.w2, self.w3 = self._w0
        self._e1 = 0.0
        self._e2 = 0.0
        self._started = False
        self.clamped = False

    @property
    def weights(self) -> tuple[float, float, float]:
        """Current (unnormalised) weights w_i(k), [30]."""
        return (self.w1, self.w2, self.w3)

    def update(self, s: float) -> float:
        """One sample of [30-33] with sliding-surface value ``s`` (rad/s); return eps(k).

        Sets ``self.clamped`` when eps(k) was limited to [eps_min, eps_max]. A
        non-finite ``s`` is ignored: the state is left unchanged and eps(k-1) returned.
        """
        if s - s != 0.0:  # NaN or +-inf: skip the sample, keep the history clean
            return self.eps
        e = -s  # [31], r_d = 0
        if self._started:
            e1 = self._e1
            e2 = self._e2
        else:
            e1 = e2 = e
            self._started = True
        x1 = e  # [32]
        x2 = e - e1
        x3 = e - 2.0 * e1 + e2
        g = self._eta * e * s  # Hebb signal factor, [33]: r_i = e s x_i
        w1 = self.w1 + g * x1
        w2 = self.w2 + g * x2
        w3 = self.w3 + g * x3
        self.w1 = w1
        self.w2 = w2
        self.w3 = w3
        norm = abs(w1) + abs(w2) + abs(w3)
        eps = self.eps
        if 0.0 < norm < _INF:
            eps += self._k_prime * (w1 * x1 + w2 * x2 + w3 * x3) / norm  # [30]
        elif norm != 0.0:  # weights overflowed or NaN: restart them from w0
            self.w1, self.w2, self.w3 = self._w0
        if eps < self._eps_min:
            eps = self._eps_min
            self.clamped = True
        elif eps > self._eps_max:
            eps = self._eps_max
            self.clamped = True
        else:
            self.clamped = False
        self.eps = eps
        self._e2 = e1
        self._e1 = e
        return eps

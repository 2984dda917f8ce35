"""Parameters, modes and errors of the integrated roll/pitch sliding-mode controller.

All gains default to the seed paper's Table I, read as in
``shared/reference/reading-the-seed.md`` item 12: eps1 = 0.04, alpha1 = 0.1, beta1 = 2,
k1 = 0.6, eps2 = 0.01, alpha2 = 0.1, beta2 = 2, k2 = 0.8, C_roll = C_pitch = 0.3,
k' = 0.5, eta = 2, with the sample time T = 1 ms of [49].

The choices the paper leaves open (bounds on the adaptive reaching gains, the adaptive
neuron's initial weights, the cos(alpha) floor of the fin allocation) are fields here, with
the reasons in ``docs/model.md`` section 8.

Units: s, rad, rad/s. The sliding surfaces s1, s2 are in rad/s, so the reaching gains
eps1, eps2 are in (rad/s^2) / (rad/s)^beta and k1, k2, C_roll, C_pitch in 1/s.
"""
from __future__ import annotations

import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass, fields

__all__ = [
    "ControlMode",
    "ControllerError",
    "ControllerInputError",
    "ControllerParamError",
    "ControllerParams",
    "Disturbance",
    "ModelTerms",
]


class ControllerError(Exception):
    """Base class of every error raised by ``auv_controller``."""


class ControllerParamError(ControllerError, ValueError):
    """A controller parameter is out of its allowed range (one-line message)."""


class ControllerInputError(ControllerError, ValueError):
    """A controller input (attitude, rate, fin state, wave wrench) is NaN or infinite."""


class ControlMode(enum.Enum):
    """What the fins are asked to do. Values match ``auv_stab_msgs/ControllerState``.

    OFF: every fin rate command is 0 (fins at rest stay at rest and make no force).
    ROLL_ONLY: the roll righting moment [40] only; all four fins at one rate, so
        F1 = F2 and the pitch righting moment is exactly 0 ([25-26] with w1 = w2).
    INTEGRATED: roll [40] and pitch [47] righting moments, allocated to the two fin
        pairs by [48] (the paper's integrated controller).
    """

    OFF = 0
    ROLL_ONLY = 1
    INTEGRATED = 2

    @classmethod
    def parse(cls, value: ControlMode | str | int) -> ControlMode:
        """Return the mode named by ``value`` (member, case-insensitive name or value)."""
        return _parse_enum(cls, "mode", value)


class Disturbance(enum.Enum):
    """What the controller knows of the wave disturbance. Values match the message.

    NONE: feedback only; the wave moments M_wx, M_wy of [40], [47] are taken as 0.
    FEEDFORWARD: the paper's mode; the measured wave wrench's roll (K) and pitch (M)
        moments are fed forward in [40] and [47].
    """

    NONE = 0
    FEEDFORWARD = 1

    @classmethod
    def parse(cls, value: Disturbance | str | int) -> Disturbance:
        """Return the disturbance mode named by ``value`` (member, name or value)."""
        return _parse_enum(cls, "disturbance", value)


#: Longest control period FULL is allowed at (s). Measured on the paper's scenario (5 m, beam
#: sea, 30 s, in-process): roll variance 1.4e-4 deg^2 at 500 Hz, 2.2e-4 at 200 Hz, 2.1e-3 at
#: 125 Hz, and the roll diverges (NaN) at 100 Hz.
FULL_TERMS_MAX_T = 1.0 / 200.0


class ModelTerms(enum.Enum):
    """Which terms of the roll and pitch equations the inversion [40], [47] keeps.

    MEASURED: attitude and body rates only (the default, a vehicle with an IMU alone):
        I_roll phi_dd = K'p u p + K'r u r - zG W sin(phi) + M_wx + M_fin, and the pitch
        row with M'q u q; the terms in v, v_dot, r_dot, w, w_dot are dropped.
    PAPER: every term of [34] and [41] as printed, so [40] and [47] literally. Adds
        (rho/2)L^5 K'rdot r_dot + (rho/2)L^4 K'vdot v_dot + (rho/2)L^3 K'v u v to roll and
        (rho/2)L^4 M'wdot w_dot + (rho/2)L^3 M'w u w to pitch. Needs v, w (e.g. a DVL)
        and v_dot, w_dot, r_dot (e.g. their backward differences) at every step.
    FULL: the complete roll row of [2] and pitch row of [3], as the plant integrates
        them: PAPER plus the rigid-body couplings that [34] leaves out, m zG v_dot (in
        a21), Ixz r_dot (in a23), m zG u r (in b23), and the restoring moment
        zG W cos(theta) sin(phi). The pitch row is the same as PAPER's. Same inputs.

    The values are this package's own (there is no message field for it yet).
    """

    MEASURED = 0
    PAPER = 1
    FULL = 2

    @classmethod
    def parse(cls, value: ModelTerms | str | int) -> ModelTerms:
        """Return the member named by ``value`` (member, case-insensitive name or value)."""
        return _parse_enum(cls, "model_terms", value)


def _parse_enum(cls: type[enum.Enum], name: str, value: object):  # type: ignore[no-untyped-def]
    if isinstance(value, cls):
        return value
    if isinstance(value, str):
        key = value.strip().upper().replace("-", "_")
        if key in cls.__members__:
            return cls.__members__[key]
    elif isinstance(value, int) and not isinstance(value, bool):
        for member in cls:
            if member.value == value:
                return member
    allowed = ", ".join(m.name.lower() for m in cls)
    raise ControllerParamError(f"{name} = {value!r} is not a known value; allowed: {allowed}")


@dataclass(frozen=True, kw_only=True)
class ControllerParams:
    """Gains and options of the integrated controller (Table I defaults).

    Reaching law [37], [44]: s_dot = -eps e^{-alpha t} |s|^beta sgn(s) - k s.
    Sliding surfaces [36], [43]: s1 = -phi_dot - C_roll phi, s2 = -theta_dot - C_pitch theta.
    Adaptive neuron [30-33]: eps(k) = k' sum w_i' x_i + eps(k-1), Hebb rate eta.
    """

    # --- roll reaching law [37] and sliding surface [36] (Table I)
    eps1: float = 0.04  # initial reaching gain, roll, (rad/s^2)/(rad/s)^beta1
    alpha1: float = 0.1  # fading-factor rate, roll, 1/s (0 disables the fading)
    beta1: float = 2.0  # reaching-law exponent, roll, - (|s|^beta sgn s, reading 7)
    k1: float = 0.6  # exponential reaching rate, roll, 1/s
    C_roll: float = 0.3  # sliding-surface slope, roll, 1/s
    # --- pitch reaching law [44] and sliding surface [43] (Table I)
    eps2: float = 0.01  # initial reaching gain, pitch, (rad/s^2)/(rad/s)^beta2
    alpha2: float = 0.1  # fading-factor rate, pitch, 1/s
    beta2: float = 2.0  # reaching-law exponent, pitch, -
    k2: float = 0.8  # exponential reaching rate, pitch, 1/s
    C_pitch: float = 0.3  # sliding-surface slope, pitch, 1/s
    # --- adaptive neuron [30-33] (Table I)
    k_prime: float = 0.5  # neuron gain k', (units of eps) per (rad/s); 0 freezes eps
    eta: float = 2.0  # Hebb learning rate, 1/(rad/s)^3 per sample
    adapt_eps: bool = True  # False: eps1, eps2 stay at their Table I values
    neuron_w0: tuple[float, float, float] = (1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0)  # initial w_i, -
    # bounds that keep eps > 0 ([29] asks eps > 0) and bounded: a decade either side of Table I
    eps1_min: float = 0.004  # (rad/s^2)/(rad/s)^beta1
    eps1_max: float = 0.4  # (rad/s^2)/(rad/s)^beta1
    eps2_min: float = 0.001  # (rad/s^2)/(rad/s)^beta2
    eps2_max: float = 0.1  # (rad/s^2)/(rad/s)^beta2
    # --- allocation [48-49]
    T: float = 0.001  # control (sample) period, s ([49]: 1 ms)
    cos_floor: float = 0.02  # floor on |cos(alpha)| in w_dot = (F/cos(alpha) - a1 w|w|)/a2, -
    # --- modes
    mode: ControlMode = ControlMode.INTEGRATED
    disturbance: Disturbance = Disturbance.FEEDFORWARD
    # terms of [34]/[41] kept in the inversion [40]/[47]; PAPER and FULL need step()'s
    # v, w, vdot, wdot, rdot (docs/controller_findings.md)
    model_terms: ModelTerms = ModelTerms.MEASURED

    def validate(self) -> ControllerParams:
        """Check every field; return ``self``.

        Raises:
            ControllerParamError: one line naming the parameter, its value and the
                allowed range.
        """
        inf = math.inf
        _check_range("alpha1", self.alpha1, 0.0, inf, lo_open=False)
        _check_range("alpha2", self.alpha2, 0.0, inf, lo_open=False)
        for name in ("beta1", "beta2", "k1", "k2", "C_roll", "C_pitch"):
            _check_range(name, getattr(self, name), 0.0, inf)
        _check_range("k_prime", self.k_prime, 0.0, inf, lo_open=False)
        _check_range("eta", self.eta, 0.0, inf, lo_open=False)
        _check_range("T", self.T, 0.0, 1.0, hi_open=False)
        _check_range("cos_floor", self.cos_floor, 0.0, 1.0, hi_open=False)
        _check_range("eps1_min", self.eps1_min, 0.0, inf)
        _check_range("eps2_min", self.eps2_min, 0.0, inf)
        _check_range("eps1_max", self.eps1_max, self.eps1_min, inf, lo_open=False)
        _check_range("eps2_max", self.eps2_max, self.eps2_min, inf, lo_open=False)
        _check_range("eps1", self.eps1, self.eps1_min, self.eps1_max, lo_open=False, hi_open=False)
        _check_range("eps2", self.eps2, self.eps2_min, self.eps2_max, lo_open=False, hi_open=False)
        w0 = self.neuron_w0
        if (
            not isinstance(w0, tuple)
            or len(w0) != 3
            or not all(_is_real(w) and math.isfinite(w) for w in w0)
            or sum(abs(w) for w in w0) == 0.0
        ):
            raise ControllerParamError(
                f"neuron_w0 = {w0!r} is out of range; allowed: three finite floats, not all 0"
            )
        if not isinstance(self.adapt_eps, bool):
            raise ControllerParamError(
                f"adapt_eps = {self.adapt_eps!r} is out of range; allowed: true, false"
            )
        for name, cls in (
            ("mode", ControlMode),
            ("disturbance", Disturbance),
            ("model_terms", ModelTerms),
        ):
            value = getattr(self, name)
            if not isinstance(value, cls):
                allowed = ", ".join(f"{cls.__name__}.{m.name}" for m in cls)
                raise ControllerParamError(
                    f"{name} = {value!r} is not a {cls.__name__} (use {cls.__name__}.parse() "
                    f"for names); allowed: {allowed}"
                )
        if self.model_terms is ModelTerms.FULL and self.T > FULL_TERMS_MAX_T * (1.0 + 1e-12):
            raise ControllerParamError(
                f"model_terms = full with T = {self.T:g} s ({1.0 / self.T:g} Hz) is not allowed: its "
                f"backward-difference v_dot term destabilises the loop at 100 Hz "
                f"(docs/controller_findings.md); allowed: T <= {FULL_TERMS_MAX_T:g} s "
                f"(>= {1.0 / FULL_TERMS_MAX_T:g} Hz), or model_terms paper / measured"
            )
        return self

    @classmethod
    def from_mapping(cls, values: Mapping[str, object]) -> ControllerParams:
        """Build validated parameters from a mapping (e.g. a YAML section).

        Keys are the field names; ``mode``, ``disturbance`` and ``model_terms`` may be
        names ("integrated", "roll_only", "off"; "feedforward", "none"; "measured",
        "paper", "full"). Missing keys keep their Table I defaults.

        Raises:
            ControllerParamError: unknown key, wrong type or value out of range.
        """
        known = {f.name for f in fields(cls)}
        kwargs: dict[str, object] = {}
        for key, value in values.items():
            if key not in known:
                raise ControllerParamError(
                    f"{key} is not a controller parameter; allowed: {', '.join(sorted(known))}"
                )
            if key == "mode":
                value = ControlMode.parse(value)  # type: ignore[arg-type]
            elif key == "disturbance":
                value = Disturbance.parse(value)  # type: ignore[arg-type]
            elif key == "model_terms":
                value = ModelTerms.parse(value)  # type: ignore[arg-type]
            elif key == "neuron_w0":
                if not isinstance(value, (list, tuple)):
                    raise ControllerParamError(
                        f"neuron_w0 = {value!r} is out of range; allowed: three finite floats"
                    )
                value = tuple(
                    float(v) if _is_real(v) else v for v in value  # type: ignore[arg-type]
                )
            elif key == "adapt_eps":
                if not isinstance(value, bool):
                    raise ControllerParamError(
                        f"adapt_eps = {value!r} is out of range; allowed: true, false"
                    )
            elif _is_real(value):
                value = float(value)  # type: ignore[arg-type]
            else:
                raise ControllerParamError(f"{key} = {value!r} is out of range; allowed: a number")
            kwargs[key] = value
        return cls(**kwargs).validate()  # type: ignore[arg-type]


def _is_real(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _check_range(
    name: str,
    value: object,
    lo: float,
    hi: float,
    *,
    lo_open: bool = True,
    hi_open: bool = True,
) -> None:
    """Raise ControllerParamError unless ``lo < value < hi`` (or <= where closed)."""
    ok = _is_real(value) and math.isfinite(value)  # type: ignore[arg-type]
    if ok:
        v = float(value)  # type: ignore[arg-type]
        ok = (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)
    if not ok:
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        raise ControllerParamError(
            f"{name} = {value!r} is out of range; allowed: {left}{lo:g}, {hi:g}{right}"
        )

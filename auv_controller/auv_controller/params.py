"""Parameters, modes and errors of the integrated roll/pitch sliding-mode controller.

All gains default to the seed paper's Table I, read as in
``shared/reference/reading-the-seed.md`` item 12: eps1 = 0.04, alpha1 = 0.1, beta1 = 2,
k1 = 0.6, eps2 = 0.01, alpha2 = 0.1, beta2 = 2, k2 = 0.8, C_roll = C_pitch = 0.3,
k' = 0.5, eta = 2, with the sample time T = 1 ms of [49].

The choices the paper leaves open (bounds on the adaptive reaching gains, the adaptive
neuron's initial weights, the cos(alpha) floor of the fin allocation) are fields here, with
the reasons in ``docs/explanation/model.md`` section 8.

Units: s, rad, rad/s. The sliding surfaces s1, s2 are in rad/s, so the reaching gains
eps1, eps2 are in (rad/s^2) / (rad/s)^beta and k1, k2, C_roll, C_pitch in 1/s.
"""
from __future__ import annotations

import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass

from auv_core.spec import check_fields, default_of, param, parse_enum, spec_of
from auv_core.vehicle import Lockstep
from auv_core.spec import from_mapping as spec_from_mapping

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

    MEASURED: attitude and body rates only (a vehicle with an IMU alone):
        I_roll phi_dd = K'p u p + K'r u r - zG W sin(phi) + M_wx + M_fin, and the pitch
        row with M'q u q; the terms in v, v_dot, r_dot, w, w_dot are dropped.
    PAPER: every term of [34] and [41] as printed, so [40] and [47] literally. Adds
        (rho/2)L^5 K'rdot r_dot + (rho/2)L^4 K'vdot v_dot + (rho/2)L^3 K'v u v to roll and
        (rho/2)L^4 M'wdot w_dot + (rho/2)L^3 M'w u w to pitch. Needs v, w (e.g. a DVL)
        and v_dot, w_dot, r_dot (e.g. their backward differences) at every step.
    FULL: (the default, the paper's experiment) the complete roll row of [2] and pitch row of [3], as the plant integrates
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
    return parse_enum(cls, name, value, error=ControllerParamError)


@dataclass(frozen=True, kw_only=True)
class ControllerParams:
    """Gains and options of the integrated controller (Table I defaults).

    Reaching law [37], [44]: s_dot = -eps e^{-alpha t} |s|^beta sgn(s) - k s.
    Sliding surfaces [36], [43]: s1 = -phi_dot - C_roll phi, s2 = -theta_dot - C_pitch theta.
    Adaptive neuron [30-33]: eps(k) = k' sum w_i' x_i + eps(k-1), Hebb rate eta.

    Every field is declared with :func:`auv_core.spec.param` (default, unit, range, source in
    one place; the controller node's ROS parameters and ``Scenario`` derive from it).
    """

    # --- roll reaching law [37] and sliding surface [36] (Table I)
    eps1: float = param(0.04, unit='(rad/s^2)/(rad/s)^beta1', low=0.0, high=1e3, low_open=True,
                        doc='initial reaching gain, roll', source='seed Table I (reading 12)')
    alpha1: float = param(0.1, unit='1/s', low=0.0, high=1e3, doc='fading-factor rate, roll (0: no fading)',
                          source='seed Table I (reading 12)')
    beta1: float = param(2.0, low=0.0, high=10.0, low_open=True, doc='reaching-law exponent, roll (reading 7)',
                         source='seed Table I (reading 12)')
    k1: float = param(0.6, unit='1/s', low=0.0, high=1e3, low_open=True, doc='exponential reaching rate, roll',
                      source='seed Table I (reading 12)')
    C_roll: float = param(0.3, unit='1/s', low=0.0, high=1e3, low_open=True, doc='sliding-surface slope, roll',
                          source='seed Table I (reading 12)')
    # --- pitch reaching law [44] and sliding surface [43] (Table I)
    eps2: float = param(0.01, unit='(rad/s^2)/(rad/s)^beta2', low=0.0, high=1e3, low_open=True,
                        doc='initial reaching gain, pitch', source='seed Table I (reading 12)')
    alpha2: float = param(0.1, unit='1/s', low=0.0, high=1e3, doc='fading-factor rate, pitch', source='seed Table I (reading 12)')
    beta2: float = param(2.0, low=0.0, high=10.0, low_open=True, doc='reaching-law exponent, pitch',
                         source='seed Table I (reading 12)')
    k2: float = param(0.8, unit='1/s', low=0.0, high=1e3, low_open=True, doc='exponential reaching rate, pitch',
                      source='seed Table I (reading 12)')
    C_pitch: float = param(0.3, unit='1/s', low=0.0, high=1e3, low_open=True, doc='sliding-surface slope, pitch',
                           source='seed Table I (reading 12)')
    # --- adaptive neuron [30-33] (Table I)
    k_prime: float = param(0.5, low=0.0, high=1e3, doc="neuron gain k' (units of eps per rad/s; 0 freezes eps)",
                           source='seed Table I (reading 12)')
    eta: float = param(2.0, unit='1/(rad/s)^3', low=0.0, high=1e6, doc='Hebb learning rate per sample',
                       source='seed Table I (reading 12)')
    adapt_eps: bool = param(True, doc='tune eps1, eps2 by the adaptive neuron [30-33]')
    neuron_w0: tuple[float, float, float] = (1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0)  # initial w_i, - (model.md 9)
    # bounds that keep eps > 0 ([29] asks eps > 0) and bounded: a decade either side of Table I
    eps1_min: float = param(0.004, unit='(rad/s^2)/(rad/s)^beta1', low=0.0, high=1e3, low_open=True,
                            doc='lower bound of the adapted eps1', source='docs/explanation/model.md 9: Table I / 10')
    eps1_max: float = param(0.4, unit='(rad/s^2)/(rad/s)^beta1', low=0.0, high=1e3, low_open=True,
                            doc='upper bound of the adapted eps1', source='docs/explanation/model.md 9: Table I x 10')
    eps2_min: float = param(0.001, unit='(rad/s^2)/(rad/s)^beta2', low=0.0, high=1e3, low_open=True,
                            doc='lower bound of the adapted eps2', source='docs/explanation/model.md 9: Table I / 10')
    eps2_max: float = param(0.1, unit='(rad/s^2)/(rad/s)^beta2', low=0.0, high=1e3, low_open=True,
                            doc='upper bound of the adapted eps2', source='docs/explanation/model.md 9: Table I x 10')
    # --- allocation [48-49]
    T: float = param(1.0 / default_of(Lockstep, 'control_rate_hz'), unit='s', low=0.0, high=1.0, low_open=True,
                     doc='control (sample) period', source='1 / Lockstep.control_rate_hz (seed [49]: 1 ms)')
    cos_floor: float = param(0.02, low=0.0, high=1.0, low_open=True,
                             doc='floor on |cos(alpha)| in w_dot = (F/cos(alpha) - a1 w|w|)/a2',
                             source='docs/explanation/model.md 8.4')
    # --- modes
    mode: ControlMode = param(ControlMode.INTEGRATED, doc='what the fins are asked to do',
                              source='the paper\'s integrated controller')
    disturbance: Disturbance = param(Disturbance.FEEDFORWARD, doc='wave knowledge: feedforward of the '
                                     'wave wrench, or none', source='seed [40], [47]')
    # terms of [34]/[41] kept in the inversion [40]/[47]; PAPER and FULL need step()'s
    # v, w, vdot, wdot, rdot (docs/explanation/controller_findings.md)
    model_terms: ModelTerms = param(ModelTerms.FULL, doc='terms of the inversion [40]/[47]: measured (IMU '
                                    'and fins only), paper (+ v, w terms as printed), full (+ rigid-body '
                                    'm zG v_dot)', source='the paper\'s experiment (docs/explanation/controller_findings.md)')

    def validate(self) -> ControllerParams:
        """Check every field; return ``self``.

        Raises:
            ControllerParamError: one line naming the parameter, its value and what is allowed.
        """
        check_fields(self, error=ControllerParamError)
        for name, lo, hi in (("eps1", self.eps1_min, self.eps1_max), ("eps2", self.eps2_min, self.eps2_max)):
            unit = spec_of(ControllerParams, name).unit
            if hi < lo:
                raise ControllerParamError(f"{name}_max = {hi:g}: allowed >= {name}_min = {lo:g} ({unit})")
            value = getattr(self, name)
            if not lo <= value <= hi:
                raise ControllerParamError(
                    f"{name} = {value:g}: allowed {lo:g} <= {name} <= {hi:g} ({unit}; "
                    f"{name}_min, {name}_max)")
        w0 = self.neuron_w0
        if (
            not isinstance(w0, tuple)
            or len(w0) != 3
            or not all(_is_real(w) and math.isfinite(w) for w in w0)
            or sum(abs(w) for w in w0) == 0.0
        ):
            raise ControllerParamError(f"neuron_w0 = {w0!r}: allowed three finite floats, not all 0")
        if (self.model_terms is ModelTerms.FULL
                and self.T > FULL_TERMS_MAX_T * (1.0 + 1e-12)):
            raise ControllerParamError(
                f"model_terms = full: allowed with T <= {FULL_TERMS_MAX_T:g} (s), i.e. >= "
                f"{1.0 / FULL_TERMS_MAX_T:g} Hz, not T = {self.T:g} s (its backward-difference v_dot term "
                f"destabilises the loop at 100 Hz, docs/explanation/controller_findings.md); or model_terms paper / measured"
            )
        return self

    @classmethod
    def from_mapping(cls, values: Mapping[str, object]) -> ControllerParams:
        """Build validated parameters from a mapping (e.g. a YAML section).

        Keys are the field names; ``mode``, ``disturbance`` and ``model_terms`` may be
        names ("integrated", "roll_only", "off"; "feedforward", "none"; "measured",
        "paper", "full"). Missing keys keep their Table I defaults.

        Raises:
            ControllerParamError: unknown key, wrong type or value not allowed.
        """
        values = dict(values)
        if "neuron_w0" in values:
            w0 = values["neuron_w0"]
            if not isinstance(w0, (list, tuple)):
                raise ControllerParamError(f"neuron_w0 = {w0!r}: allowed three finite floats, not all 0")
            values["neuron_w0"] = tuple(float(v) if _is_real(v) else v for v in w0)  # type: ignore[union-attr]
        return spec_from_mapping(cls, values, error=ControllerParamError,
                                 what="controller parameter").validate()


def _is_real(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)

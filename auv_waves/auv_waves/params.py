"""Parameters, modes and errors of the wave core (sea, hull, wave loads).

Defaults follow the seed paper (sea state h1/3 = 1 m, ITTC two-parameter spectrum [8],
speed U0 = 1.832 m/s [1], simplified hull R = 0.5 m, L = 5.3 m [9]) and, where the paper is
silent, the choices written in ``docs/explanation/model.md`` sections 1-3 (mean period, frequency cut-offs,
force coefficients, moment arms, relative motion).

Units: SI (m, s, rad, kg, N). Angles are degrees only in fields whose name ends in ``_deg``.
"""
from __future__ import annotations

import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass

from auv_core.spec import check_fields, param, parse_enum
from auv_core.spec import from_mapping as spec_from_mapping

__all__ = [
    "G",
    "RHO",
    "DepthReference",
    "MomentArms",
    "PhaseReference",
    "WaveError",
    "WaveInputError",
    "WaveParamError",
    "WaveParams",
]

G: float = 9.81  # gravity (m/s^2), as the plant (nps-auv-ii.md)
RHO: float = 1025.0  # sea-water density (kg/m^3), as the plant (nps-auv-ii.md)


class WaveError(Exception):
    """Base class of every error raised by ``auv_waves``."""


class WaveParamError(WaveError, ValueError):
    """A wave/hull parameter is out of its allowed range (one line: name, value, range)."""


class WaveInputError(WaveError, ValueError):
    """A run-time input (time, state array, sea components) is not usable."""


class MomentArms(enum.Enum):
    """Which moment arms turn the hull's force density into the moments K, M, N.

    CROSS_PRODUCT: the full moment about the origin of every force element,
        K = y dFz - z dFy, M = z dFx - x dFz, N = x dFy - y dFx (body FRD).
    SEED: the seed's own moment integrals, literally: dM_x = y dF_xy (roll from the heave
        plan view only), dM_y = x dF_xy (pitch from the heave plan view only, with the FRD
        sign, M = -x dFz) and dM_z = x dF_xz (yaw from the sway side view only, N = x dFy;
        the seed prints z, read as x). On the axisymmetric hull the two roll terms of
        CROSS_PRODUCT cancel almost exactly, SEED keeps the heave one (docs/explanation/model.md 3.1).
    """

    CROSS_PRODUCT = 0
    SEED = 1

    @classmethod
    def parse(cls, value: MomentArms | str | int) -> MomentArms:
        """Return the member named by ``value`` (member, case-insensitive name or value)."""
        return _parse_enum(cls, "moment_arms", value)


class PhaseReference(enum.Enum):
    """Where the vehicle is, horizontally, for the wave phase k (x cos b + y sin b).

    ODOMETRY: the vehicle's actual north/east position ``eta[0:2]``. The encounter
        frequency w_e = w - k U cos(gamma) then follows from the vehicle's own advance.
    NOMINAL_TRACK: the straight nominal track n = U t cos(psi0), e = U t sin(psi0), whatever
        ``eta[0:2]`` says (for a plant that does not integrate its position). The depth is
        set separately, by :class:`DepthReference`.
    """

    ODOMETRY = 0
    NOMINAL_TRACK = 1

    @classmethod
    def parse(cls, value: PhaseReference | str | int) -> PhaseReference:
        """Return the member named by ``value`` (member, case-insensitive name or value)."""
        return _parse_enum(cls, "phase_reference", value)


class DepthReference(enum.Enum):
    """Which depth of the hull axis the wave kinematics are attenuated with, e^{-k (d + z)} [5]-[7].

    NOMINAL: the fixed ``WaveParams.nominal_depth`` h_B, whatever ``eta[2]`` says. This is
        the paper's condition: the vehicle is assumed held at h_B by a depth keeping loop
        outside this study (seed section 6 gives fixed depths of 5 m and 10 m, and [5]-[6]
        attenuate with that h_B). Without it the uncontrolled vehicle of this bench rises
        and the loads grow as it does (docs/explanation/results.md section 14.1).
    ACTUAL: the vehicle's actual depth ``eta[2]``: the attenuation follows the vehicle (for
        a plant with its own depth keeping, or to study the drift).

    Only the attenuation changes; the phase (``PhaseReference``) and the relative velocity
    and acceleration of [13] are the same in both.
    """

    NOMINAL = "nominal"
    ACTUAL = "actual"

    @classmethod
    def parse(cls, value: DepthReference | str) -> DepthReference:
        """Return the member named by ``value`` (member, or case-insensitive name or value)."""
        return _parse_enum(cls, "depth_reference", value)


@dataclass(frozen=True, kw_only=True)
class WaveParams:
    """Sea state, hull and wave-load options (seed [4]-[13]).

    Every field is declared with :func:`auv_core.spec.param`: default, unit, range and source
    in one place; the wave node's ROS parameters, its shipped YAML and ``Scenario`` derive
    from them. The defaults are the seed paper's experiment (section 6), the bench's
    default configuration (the ``paper`` preset).

    ``T1``, ``w_min`` and ``w_max`` may be ``None``: then T1 = 3.86 sqrt(H13) (ITTC
    one-parameter relation) and the cut-offs leave 0.25 % of m0 below w_min and 0.25 % above
    w_max (99.5 % captured). Use :meth:`resolved_T1` and :meth:`resolved_band`.
    """

    # --- sea state [4]-[8]
    H13: float = param(1.0, unit='m', low=0.0, high=20.0, low_open=True,
                       doc='significant wave height h1/3', source='seed section 6: 1 m')
    T1: float | None = param(None, unit='s', low=0.0, high=60.0, low_open=True, optional=True,
                             doc='mean (centroid) period 2 pi m0/m1; none: 3.86 sqrt(H13)',
                             source='ITTC one-parameter relation (reading 1)')
    n_components: int = param(100, low=1, high=100_000, doc='number of wave components N in [6]',
                              source='docs/explanation/model.md 1.2')
    w_min: float | None = param(None, unit='rad/s', low=0.0, low_open=True, optional=True,
                                doc='lowest frequency of the bins; none: 0.25 % of m0 below')
    w_max: float | None = param(None, unit='rad/s', low=0.0, low_open=True, optional=True,
                                doc='highest frequency of the bins; none: 0.25 % of m0 above')
    seed: int = param(1, low=0, high=2**63 - 1, doc='sea realisation seed (numpy default_rng)',
                      source='bench convention: seeds 1..N')
    encounter_deg: float = param(90.0, unit='deg', low=0.0, high=360.0,
                                 doc='encounter angle gamma: 0 following, 90 beam, 180 head',
                                 source='seed section 6: 45, 90, 135 deg')
    speed: float = param(1.832, unit='m/s', low=0.0, high=10.0, doc='vehicle surge speed U = U0 [1]',
                         source='nps-auv-ii.md: U0 = 6 ft/s')
    heading_deg: float = param(0.0, unit='deg', low=-360.0, high=360.0,
                               doc='nominal heading psi0 of the hull grid and track (from north)')
    phase_reference: PhaseReference = param(PhaseReference.ODOMETRY, doc='where the wave phase is taken')
    depth_reference: DepthReference = param(
        DepthReference.NOMINAL, doc='depth that attenuates the kinematics: nominal = nominal_depth '
        '(the paper: depth held at h_B), actual = the vehicle depth eta[2]', source='seed section 6')
    nominal_depth: float | None = param(5.0, unit='m', low=0.0, high=10_000.0, low_open=True, optional=True,
                                        doc='h_B of depth_reference nominal, depth of the hull axis; > R',
                                        source='seed section 6: 5 m and 10 m')
    # --- water
    rho: float = param(RHO, unit='kg/m^3', low=900.0, high=1100.0, doc='sea-water density',
                       source='nps-auv-ii.md')
    g: float = param(G, unit='m/s^2', low=9.7, high=9.9, doc='gravity', source='nps-auv-ii.md')
    # --- simplified hull [9]-[10]: cylinder with hemispherical ends
    R: float = param(0.5, unit='m', low=0.0, high=5.0, low_open=True, doc='hull radius = half-width',
                     source='seed: radius R is 0.5 m, width B is 1 m')
    L: float = param(5.3, unit='m', low=0.0, high=100.0, low_open=True, doc='hull overall length',
                     source='nps-auv-ii.md: L = 5.3 m')
    height: float | None = param(None, unit='m', low=0.0, high=10.0, low_open=True, optional=True,
                                 doc='section height; none: 2R (circular, [9])', source='Table I gives 0.5')
    n_axial: int = param(8, low=1, high=200, doc='Gauss points along the cylindrical part')
    n_transverse: int = param(6, low=1, high=100, doc='Gauss points across the cylinder and radial in the caps')
    n_azimuth: int = param(6, low=1, high=100, doc='azimuth points in each half-disc cap')
    # --- force coefficients [11]-[12] (sources in docs/explanation/model.md 3.1)
    C_D: float = param(1.0, low=0.0, high=10.0, doc='cross-flow drag coefficient on projected area',
                       source='docs/explanation/model.md 3.1')
    C_M: float = param(2.0, low=0.0, high=10.0, doc='cross-flow inertia coefficient 1 + C_A',
                       source='circular cylinder C_A = 1')
    C_D_axial: float = param(0.138, low=0.0, high=10.0, doc='axial drag coefficient on pi R^2',
                             source='docs/explanation/model.md 3.1')
    C_M_axial: float = param(1.054, low=0.0, high=10.0, doc='axial inertia coefficient 1 + k1',
                             source='spheroid L/D = 5.3')
    relative_velocity: bool = param(True, doc='drag on the relative velocity V_W - V [11], [13]')
    relative_acceleration: bool = param(True, doc='inertia on the relative acceleration a_W - a [12], [13]')
    moment_arms: MomentArms = param(MomentArms.SEED, doc='moment integrals of the wrench (see MomentArms)',
                                    source='the seed\'s dM integrals (docs/explanation/model.md 3.1)')

    # ------------------------------------------------------------------ derived values
    def resolved_T1(self) -> float:
        """Mean period T1 (s): the field, or 3.86 sqrt(H13) when it is None."""
        if self.T1 is None:
            return 3.86 * math.sqrt(self.H13)
        return float(self.T1)

    def resolved_band(self) -> tuple[float, float]:
        """Frequency band (w_min, w_max) (rad/s), filling ``None`` by the 99.5 % rule."""
        from .spectrum import energy_band  # local: spectrum imports nothing from here

        lo, hi = energy_band(self.resolved_T1(), 0.995)
        return (lo if self.w_min is None else float(self.w_min),
                hi if self.w_max is None else float(self.w_max))

    @property
    def encounter_angle(self) -> float:
        """Encounter angle gamma (rad)."""
        return math.radians(self.encounter_deg)

    @property
    def heading(self) -> float:
        """Nominal heading psi0 (rad)."""
        return math.radians(self.heading_deg)

    # ------------------------------------------------------------------ validation
    def validate(self) -> WaveParams:
        """Check every field; return ``self``.

        Raises:
            WaveParamError: one line naming the parameter, its value and what is allowed.
        """
        check_fields(self, error=WaveParamError)
        if self.L < 2.0 * float(self.R):
            raise WaveParamError(f"L = {self.L:g}: allowed >= 2 R = {2.0 * self.R:g} (m)")
        T1 = self.resolved_T1()
        if not T1 ** 4 > 0.0:  # a tiny H13 or T1: the spectrum's 691 / T1^4 would divide by zero
            given = f"T1 = {T1:g}" if self.T1 is not None else f"H13 = {self.H13:g} (T1 = 3.86 sqrt(H13) = {T1:g} s)"
            raise WaveParamError(f"{given}: allowed T1 > {1e-77:g} s (the spectrum 691 / T1^4 is not finite)")
        lo, hi = self.resolved_band()
        if not hi > lo:
            raise WaveParamError(f"w_max = {hi:g}: allowed > w_min = {lo:g} (rad/s)")
        if self.nominal_depth is not None and not self.nominal_depth > self.R:
            raise WaveParamError(f"nominal_depth = {self.nominal_depth:g}: allowed > R = {self.R:g} (m)")
        if self.depth_reference is DepthReference.NOMINAL and self.nominal_depth is None:
            raise WaveParamError(f"nominal_depth = none: allowed > R = {self.R:g} (m) when "
                                 "depth_reference = nominal")
        return self

    @classmethod
    def from_mapping(cls, values: Mapping[str, object]) -> WaveParams:
        """Build validated parameters from a mapping (e.g. a YAML section).

        Keys are the field names; Enum fields may be names ("seed", "cross_product";
        "odometry", "nominal_track"; "nominal", "actual"); optional fields may be None.
        Missing keys keep their defaults.

        Raises:
            WaveParamError: unknown key, wrong type or value not allowed.
        """
        return spec_from_mapping(cls, values, error=WaveParamError, what="wave parameter").validate()


def _parse_enum(cls: type[enum.Enum], name: str, value: object):  # type: ignore[no-untyped-def]
    return parse_enum(cls, name, value, error=WaveParamError)

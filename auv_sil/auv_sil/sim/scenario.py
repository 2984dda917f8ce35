"""One SIL run's scenario: sea, vehicle condition, controller mode, timing and recording.

A :class:`Scenario` is what both the in-process engine (:mod:`auv_sil.sim.engine`) and the node
graph runner (:mod:`auv_sil.graph.runner`) take. It maps onto the cores' own parameter objects
(``WaveParams``, ``PlantParams``, ``ControllerParams``) in one place, :func:`core_params`, so
that engine and graph are configured identically.

**One place for each number.** Every field that a core also has is declared here with
:func:`auv_core.spec.derived`: its default, unit, range and source are the core's
(``WaveParams.H13``, ``ControllerParams.model_terms``, ``InitialCondition.depth_m``, ...).
Only what is the run's own (record length, statistics window, rate) is declared here, with
:func:`auv_core.spec.param`. The cores' defaults are the seed paper's configuration (section 6,
Table I: h1/3 = 1 m, U0 = 1.832 m/s, the Table I gains, T = 1 ms, the ideal fin actuator,
the full inversion ``model_terms = full``, the loads at the nominal depth), so ``Scenario()``
is the paper's experiment, the ``paper`` preset.

**Presets** (:mod:`auv_sil.sim.presets`) are named overlays shipped as YAML in
``auv_sil/config/presets/``; :meth:`Scenario.from_mapping` applies the one named by a
``preset`` key before the other fields.

**The statistics window** starts at ``transient_s``; left at ``None`` it is a quarter of the
record (:attr:`Scenario.statistics_from_s`), which is the documented protocol's 50 s of 200 s
(``docs/explanation/results.md`` section 11) and works for any record length.

Every field is checked by :meth:`Scenario.validate`, which raises :class:`ScenarioError`
with one line naming the field, the value and what is allowed.
"""
from __future__ import annotations

import dataclasses
import enum
import hashlib
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import json

from auv_controller import registry as law_registry
from auv_controller.law import Law, LawContext, LawParamError, make_params, param_names
from auv_controller.params import (
    ControllerError,
    ControllerParams,
    ControlMode,
    Disturbance,
    ModelTerms,
)
from auv_core.spec import check_fields, derived, format_value, param, parse_field
from auv_core.actuator import ActuatorMode, ActuatorParams
from auv_core.fins import FinParams
from auv_plant.model import PlantParams
from auv_plant.fin_actuator import FinEncoderParams
from auv_core.errors import CoreError, CoreParamError
from auv_core.vehicle import InitialCondition, Lockstep, VehicleParams, check_lockstep
from auv_plant.sensing import SensingParams, SensorMode
from auv_plant.sensors import DepthParams, DvlParams, ImuParams
from auv_waves.loads import check_size as check_wave_size
from auv_waves.params import DepthReference, MomentArms, WaveError, WaveParams

from auv_sil.errors import ScenarioError, did_you_mean

__all__ = ['Scenario', 'ScenarioError', 'CoreParams', 'core_params', 'ControlMode', 'Disturbance',
           'ActuatorMode', 'MomentArms', 'ModelTerms', 'DepthReference', 'SensorMode', 'STATISTICS_FRACTION']

#: The paper's experiment grid (section 6).
PAPER_DEPTHS_M = (5.0, 10.0)
PAPER_ENCOUNTER_DEG = (45.0, 90.0, 135.0)
PAPER_MODES = (ControlMode.OFF, ControlMode.ROLL_ONLY, ControlMode.INTEGRATED)

#: With ``transient_s = None`` the statistics start after this fraction of the record: the
#: documented protocol's 50 s of 200 s (docs/explanation/model.md section 11).
STATISTICS_FRACTION = 0.25


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """Everything that defines one run. Units in the specs; angles in degrees here."""

    # --- which preset the scenario was built from (an overlay of the fields below)
    preset: str = param('paper', doc='the preset (named overlay, auv_sil/config/presets/) the fields '
                        'were built from', source='the paper preset is the default')
    # --- condition (the paper's grid)
    depth_m: float = derived(InitialCondition, 'depth_m', doc='depth of the hull axis h_B (start depth, '
                             'and the loads\' nominal depth)')
    encounter_deg: float = derived(WaveParams, 'encounter_deg')
    mode: ControlMode = derived(ControllerParams, 'mode')
    disturbance: Disturbance = derived(ControllerParams, 'disturbance')
    model_terms: ModelTerms = derived(ControllerParams, 'model_terms')
    law: str = param('paper_smc', doc='the control law: a registered name (sil laws lists them; installed '
                     'plug-ins add theirs)', source="the seed's integrated sliding-mode controller")
    law_params: tuple[tuple[str, Any], ...] = param((), doc='the law\'s own parameters that differ from its '
                                                     'defaults: a mapping (YAML/JSON, or law_params.NAME=VALUE '
                                                     'keys); sil laws lists each law\'s', source='the law\'s Params')
    # --- sea (ITTC two-parameter spectrum [8])
    H13: float = derived(WaveParams, 'H13')
    T1: float | None = derived(WaveParams, 'T1')
    n_components: int = derived(WaveParams, 'n_components')
    seed: int = derived(WaveParams, 'seed')
    moment_arms: MomentArms = derived(WaveParams, 'moment_arms')
    depth_reference: DepthReference = derived(WaveParams, 'depth_reference')
    # --- vehicle and fins
    speed: float = derived(VehicleParams, 'U0')
    actuator: ActuatorMode = derived(ActuatorParams, 'mode')
    fin_angle_max: float = derived(ActuatorParams, 'angle_max')
    fin_rate_max: float = derived(ActuatorParams, 'rate_max')
    fin_accel_max: float = derived(ActuatorParams, 'accel_max')
    fin_time_constant: float = derived(ActuatorParams, 'time_constant')
    stuck_fin: int = derived(ActuatorParams, 'stuck_fin')
    steady_lift: bool = derived(FinParams, 'steady_lift')
    # --- sensors (the realistic vehicle; docs/explanation/realistic-vehicle.md)
    sensors: SensorMode = derived(SensingParams, 'mode')
    gyro_noise_density: float = derived(ImuParams, 'gyro_noise_density')
    gyro_bias_instability: float = derived(ImuParams, 'gyro_bias_instability')
    roll_pitch_accuracy: float = derived(ImuParams, 'roll_pitch_accuracy')
    attitude_white_std: float = derived(ImuParams, 'attitude_white_std')
    dvl_rate_hz: float = derived(DvlParams, 'rate_hz')
    dvl_noise_floor: float = derived(DvlParams, 'noise_floor')
    dvl_noise_fraction: float = derived(DvlParams, 'noise_fraction')
    dvl_latency: float = derived(DvlParams, 'latency')
    depth_noise_std: float = derived(DepthParams, 'noise_std')
    encoder_bits: int = derived(FinEncoderParams, 'bits')
    encoder_rate: str = derived(FinEncoderParams, 'rate_source')
    initial_roll_deg: float = derived(InitialCondition, 'initial_roll_deg')
    initial_pitch_deg: float = derived(InitialCondition, 'initial_pitch_deg')
    # --- timing
    duration_s: float = derived(Lockstep, 'duration_s', doc='simulated record length')
    transient_s: float | None = param(None, unit='s', low=0.0, high=1.0e6, optional=True,
                                      doc='start of the statistics window; none: a quarter of the record',
                                      source='docs/explanation/model.md section 11: 50 s of 200 s')
    control_rate_hz: float = derived(Lockstep, 'control_rate_hz')
    plant_step_s: float = derived(PlantParams, 'h')

    # ------------------------------------------------------------------ derived
    @property
    def control_period(self) -> float:
        """Control period Tc (s)."""
        return 1.0 / self.control_rate_hz

    @property
    def statistics_from_s(self) -> float:
        """Start of the statistics window (s): ``transient_s``, or a quarter of the record."""
        return STATISTICS_FRACTION * self.duration_s if self.transient_s is None else self.transient_s

    @property
    def n_steps(self) -> int:
        """Number of control periods in the record."""
        return int(round(self.duration_s * self.control_rate_hz))

    @property
    def label(self) -> str:
        """A short, file-name-safe name of the run, e.g. ``d05_g090_integrated_ff_s1`` (a
        ``_measured`` / ``_paper`` / ``_actual`` suffix when those options differ from the
        paper's configuration)."""
        dist = 'ff' if self.disturbance is Disturbance.FEEDFORWARD else 'nff'
        # the paper's configuration (full terms, nominal depth) has no suffix; others say theirs
        extra = ''.join(f'_{value.name.lower()}' for value, default in
                        ((self.model_terms, ModelTerms.FULL), (self.depth_reference, DepthReference.NOMINAL))
                        if value is not default)
        if self.law != 'paper_smc':
            extra += f'_{self.law}'
        if self.law_params:
            extra += '_p' + hashlib.sha256(self.law_params_json().encode()).hexdigest()[:6]
        if self.preset != 'paper':
            extra += f'_{self.preset}'
        return (f'd{self.depth_m:02.0f}_g{self.encounter_deg:03.0f}_{self.mode.name.lower()}_{dist}'
                f'_s{self.seed}{extra}')

    def replace(self, **changes: Any) -> Scenario:
        """A copy with some fields changed (values parsed and validated)."""
        return Scenario.from_mapping({**self.to_mapping(), **changes})

    # ------------------------------------------------------------------ (de)serialisation
    def to_mapping(self) -> dict[str, Any]:
        """Plain dict (Enums as lower-case names), suitable for YAML and CSV."""
        out: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            out[f.name] = value.name.lower() if isinstance(value, enum.Enum) else value
        out['law_params'] = self.law_params_json()
        return out

    def value(self, key: str) -> Any:
        """A field as ``to_mapping`` gives it, or ``law_params.NAME``: the law parameter's value
        (the scenario's, else the law's default; Enums as lower-case names)."""
        if key.startswith('law_params.'):
            v = getattr(build_law_params(self), key.removeprefix('law_params.'))
            return v.name.lower() if isinstance(v, enum.Enum) else v
        return self.to_mapping()[key]

    def law_params_dict(self) -> dict[str, Any]:
        """The law's parameters set by this scenario, ``{name: value}`` (typed; the law's
        defaults for the others)."""
        return dict(self.law_params)

    def law_params_json(self) -> str:
        """``law_params`` as canonical JSON (sorted keys, Enums by lower-case name): the form
        in ``to_mapping``, CSV rows and run identities."""
        return json.dumps({k: (v.name.lower() if isinstance(v, enum.Enum) else v) for k, v in self.law_params},
                          sort_keys=True, separators=(',', ':'))

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> Scenario:
        """Build and validate a scenario from a mapping (YAML section, CLI overrides).

        A ``preset`` key (default ``paper``) names the overlay applied first
        (:func:`auv_sil.sim.presets.load`); the other keys go on top. Enum fields take their
        names (case-insensitive). Unknown keys are errors.
        """
        from auv_sil.sim.presets import load as load_preset  # local: presets import this module

        values = dict(values)
        name = values.pop('preset', None)
        name = 'paper' if name is None else str(name)
        merged = {**load_preset(name).overlay, **values}
        known = {f.name for f in fields(cls)}
        kwargs: dict[str, Any] = {'preset': name}
        law_values: dict[str, Any] = _law_values(merged.pop('law_params', None))
        for key, value in merged.items():
            if key.startswith('law_params.'):
                law_values[key.removeprefix('law_params.')] = value
                continue
            if key not in known:
                allowed = sorted(known - {'law_params'})
                hint = did_you_mean(key, allowed)
                if hint:  # the near miss, not the whole list (sil run --help and scenario.yaml have it)
                    raise ScenarioError(f'{key} is not a scenario field:{hint} (all {len(allowed)} fields are in '
                                        f'auv_sil/config/scenario.yaml)')
                raise ScenarioError(f'{key} is not a scenario field: allowed {", ".join(allowed)}, law_params.NAME')
            kwargs[key] = parse_field(cls, key, value, error=ScenarioError)
        law = kwargs.get('law', cls.law)
        try:
            law_cls = law_registry.get(law_registry.check_name(law))
            typed = make_params(law_cls, law_values)  # names and values checked against the law's Params
        except LawParamError as err:
            raise ScenarioError(str(err)) from err
        kwargs['law_params'] = tuple(sorted((k, getattr(typed, k)) for k in law_values))
        return cls(**kwargs).validate()

    # ------------------------------------------------------------------ validation
    def validate(self) -> Scenario:
        """Check every field; return ``self`` or raise :class:`ScenarioError` (one line)."""
        check_fields(self, error=ScenarioError, skip=('transient_s', 'law_params'))
        if not self.duration_s > 0.0:
            raise ScenarioError(f'duration_s = {self.duration_s:g}: allowed 0 < duration_s <= 1e+06 (s)')
        try:
            check_lockstep(self.control_rate_hz, self.plant_step_s)
        except CoreParamError as err:
            raise ScenarioError(str(err)) from err
        if abs(self.duration_s * self.control_rate_hz - self.n_steps) > 1e-6:
            raise ScenarioError(f'duration_s = {self.duration_s:g}: allowed n * {self.control_period:g}, '
                                f'n = 1, 2, ... (s; whole control periods)')
        t = self.transient_s
        if t is not None and (isinstance(t, bool) or not isinstance(t, (int, float)) or not 0.0 <= t < self.duration_s):
            raise ScenarioError(f'transient_s = {format_value(t)}: allowed 0 <= transient_s < duration_s '
                                f'= {self.duration_s:g} (s), or none (a quarter of the record)')
        # The start depth first (it is also the wave loads' nominal depth, which the wave
        # core would otherwise refuse under its own name), then the cores' deeper checks.
        params = core_params(self)
        half_height = params.waves.R if params.waves.height is None else 0.5 * params.waves.height
        if self.depth_m <= half_height:
            raise ScenarioError(
                f'depth_m = {self.depth_m:g}: allowed > {half_height:g} (m; the hull half-height: '
                f'a shallower hull breaks the surface)')
        try:
            params.waves.validate()
            check_wave_size(params.waves)
            params.plant.validate()
            params.sensing.validate(self.control_period)
        except (WaveError, CoreError, ControllerError) as err:
            raise ScenarioError(str(err)) from err
        try:
            build_law_params(self)
        except LawParamError as err:
            raise ScenarioError(str(err)) from err
        from auv_sil.sim.presets import check_name  # local: presets import this module

        check_name(self.preset)
        return self


@dataclass(frozen=True)
class CoreParams:
    """The cores' parameter objects for one scenario."""

    waves: WaveParams
    plant: PlantParams
    controller: ControllerParams
    initial: InitialCondition
    sensing: SensingParams


def core_params(s: Scenario) -> CoreParams:
    """Map a scenario onto the wave, plant and controller parameters (one place only)."""
    vehicle = VehicleParams(U0=s.speed)
    actuator = ActuatorParams(mode=s.actuator, angle_max=s.fin_angle_max, rate_max=s.fin_rate_max,
                              accel_max=s.fin_accel_max, time_constant=s.fin_time_constant,
                              stuck_fin=s.stuck_fin)
    plant = PlantParams(vehicle=vehicle, fins=FinParams(steady_lift=s.steady_lift), actuator=actuator,
                        h=s.plant_step_s)
    waves = WaveParams(H13=s.H13, T1=s.T1, n_components=s.n_components, seed=s.seed,
                       encounter_deg=s.encounter_deg, speed=s.speed, moment_arms=s.moment_arms,
                       depth_reference=s.depth_reference, nominal_depth=s.depth_m,
                       rho=vehicle.rho, g=vehicle.g)
    controller = ControllerParams(mode=s.mode, disturbance=s.disturbance, T=s.control_period,
                                  model_terms=s.model_terms)
    rate = s.control_rate_hz  # the IMU and the fin encoder report at the control rate
    sensing = SensingParams(
        mode=s.sensors,
        imu=ImuParams(rate_hz=rate, gyro_noise_density=s.gyro_noise_density,
                      gyro_bias_instability=s.gyro_bias_instability,
                      roll_pitch_accuracy=s.roll_pitch_accuracy, attitude_white_std=s.attitude_white_std),
        dvl=DvlParams(rate_hz=s.dvl_rate_hz, noise_floor=s.dvl_noise_floor,
                      noise_fraction=s.dvl_noise_fraction, latency=s.dvl_latency),
        depth=DepthParams(noise_std=s.depth_noise_std),
        encoder=FinEncoderParams(bits=s.encoder_bits, rate_source=s.encoder_rate, rate_hz=rate))
    return CoreParams(waves=waves, plant=plant, controller=controller, sensing=sensing,
                      initial=InitialCondition(depth_m=s.depth_m, initial_roll_deg=s.initial_roll_deg,
                                               initial_pitch_deg=s.initial_pitch_deg))


def paper_grid(base: Scenario, *, modes=PAPER_MODES) -> list[Scenario]:
    """The paper's 2 depths x 3 encounter angles x modes, from ``base``."""
    return [dataclasses.replace(base, depth_m=d, encounter_deg=g, mode=m).validate()
            for d in PAPER_DEPTHS_M for g in PAPER_ENCOUNTER_DEG for m in modes]


def _law_values(value: Any) -> dict[str, Any]:
    """A scenario's ``law_params`` value: a mapping, its JSON text, or none."""
    if value is None or value == '':
        return {}
    if isinstance(value, str):
        try:
            value = json.loads(value)
        except json.JSONDecodeError as err:
            raise ScenarioError(f'law_params = {value!r}: allowed a mapping of law parameters (YAML or JSON '
                                f'text, e.g. {{"kp_roll": 2.0}}): {err.msg} at column {err.colno}') from None
    if not isinstance(value, Mapping) or not all(isinstance(k, str) for k in value):
        raise ScenarioError(f'law_params = {value!r}: allowed a mapping of law parameter names to values')
    return dict(value)


def law_context(s: Scenario, *, compiled: bool | None = None) -> LawContext:
    """The context a law is built with for scenario ``s`` (not for ``mode = off``: the bench
    owns OFF). The design model: the nominal vehicle at the scenario's speed, the nominal fins
    and lift, and the fin actuator's limits and lag as the controller node is told them."""
    act = ActuatorParams(angle_max=s.fin_angle_max, rate_max=s.fin_rate_max, time_constant=s.fin_time_constant)
    return LawContext(T=s.control_period, mode=s.mode, vehicle=VehicleParams(U0=s.speed), fins=FinParams(),
                      actuator=act, compiled=compiled)


def build_law_params(s: Scenario) -> Any:
    """The typed parameters of ``s.law`` with ``s.law_params`` and the bench's fields."""
    cls = law_registry.get(s.law)
    mode = ControlMode.INTEGRATED if s.mode is ControlMode.OFF else s.mode
    return make_params(cls, s.law_params_dict(), mode=mode, T=s.control_period, disturbance=s.disturbance,
                       model_terms=s.model_terms)


def build_law(s: Scenario, *, compiled: bool | None = None) -> Law | None:
    """The law of scenario ``s``, built and reset; None for ``mode = off`` (an OFF run calls no law)."""
    if s.mode is ControlMode.OFF:
        return None
    law = law_registry.get(s.law)(build_law_params(s), law_context(s, compiled=compiled))
    law.reset()
    return law


def law_parameter_names(name: str) -> list[str]:
    """The ``law_params`` names of law ``name``."""
    return param_names(law_registry.get(name))

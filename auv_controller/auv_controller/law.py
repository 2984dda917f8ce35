"""The control-law plug-in interface: what a stabilising law is to the bench.

A law is a class derived from :class:`Law`. The bench (the in-process engine, the
controller node, a sweep) builds it from its typed parameters and a :class:`LawContext`,
calls :meth:`Law.reset` once, then :meth:`Law.step` once per control period with a
:class:`Sample` of what the vehicle measured, and sends the fin-rate commands of the
returned :class:`LawOutput` to the fins. Pure Python: no rclpy, no plant, no sea.

Example (a proportional-derivative law on the rates, the example package
``examples/pd_rate_law``)::

    from dataclasses import dataclass
    from auv_core.spec import param
    from auv_controller.law import Law, LawOutput

    @dataclass(frozen=True, kw_only=True)
    class PdParams:
        kp_roll: float = param(0.5, unit='s', low=0.0, high=100.0, doc='fin rate per roll rate')

    class PdRate(Law):
        name = 'pd_rate'
        Params = PdParams

        def step(self, x):
            u = -self.params.kp_roll * x.p  # roll: all four fins at one rate (docs: conventions)
            return LawOutput((u, u, u, u))

What the bench guarantees a law:

- **The bench owns ``mode = off``.** An OFF run never builds or calls the law: the fins get
  zero rate commands (the OFF baseline of every efficiency is the same whatever the law
  does). A law sees only ``ControlMode.ROLL_ONLY`` or ``ControlMode.INTEGRATED``, in
  :attr:`LawContext.mode` and in every :attr:`Sample.mode`; in ROLL_ONLY it should leave
  the pitch alone.
- **Inputs.** Every sample carries the IMU attitude and body rates and the fin state. A
  law that needs more declares it in :attr:`Law.inputs` (or :meth:`Law.required_inputs`
  when it depends on the parameters): :attr:`Input.ODOMETRY` (body velocity v, w, r and
  their one-period differences), :attr:`Input.WAVE_WRENCH` (the wave wrench of the
  previous period, SIL only), :attr:`Input.DVL`, :attr:`Input.DEPTH`. The controller node
  subscribes to, and waits for, exactly what the law declares.
- **Faults.** A non-finite or stale input never reaches the law: the node commands the
  safe state instead. A law that raises :class:`LawInputError` from ``step`` gets the
  same treatment for that period.
- **Frames and units.** Body FRD, NED Euler angles (rad), rates (rad/s), fins 1..4 as in
  ``docs/reference/conventions.md``; fin angles (rad) and rates (rad/s).

Parameters: :attr:`Law.Params` is a frozen dataclass whose fields are declared with
:func:`auv_core.spec.param` (default, unit, range, source). The scenario's ``law_params``,
the node's ``law_params.*`` ROS parameters, the YAML files, the docs and the sweep specs
all derive from it.
"""
from __future__ import annotations

import abc
import dataclasses
import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, NamedTuple

from auv_core.actuator import ActuatorParams
from auv_core.fin_lift import FinLiftParams
from auv_core.fins import FinParams
from auv_core.spec import check_fields, parse_field, specs
from auv_core.vehicle import VehicleParams

from .params import ControllerInputError, ControllerParamError, ControlMode

__all__ = ['Input', 'LawContext', 'Sample', 'LawOutput', 'Law', 'LawInputError', 'LawParamError',
           'NoParams', 'make_params', 'param_names']

LawInputError = ControllerInputError
"""Raised by :meth:`Law.step` for an input it cannot use (the node then commands the safe state)."""
LawParamError = ControllerParamError
"""A law parameter is not allowed (one line: name, value, what is allowed)."""


class Input(enum.Enum):
    """What a law may read beyond the IMU and the fin state (always there)."""

    ODOMETRY = 'odometry'  #: body velocity v, w, r (m/s, rad/s) and their differences over one period
    WAVE_WRENCH = 'wave_wrench'  #: the wave wrench of the previous period (SIL only: the paper's feedforward)
    DVL = 'dvl'  #: the latest DVL bottom-track velocity (body FRD, m/s), NaN when invalid
    DEPTH = 'depth'  #: the latest pressure depth (m, positive down)


@dataclass(frozen=True)
class LawContext:
    """What a law is built with: the control period, the mode, and the vehicle description.

    The vehicle objects are the design model the bench gives the law (the nominal vehicle);
    a law may ignore them, or use them to scale its gains (``auv_core`` documents each).
    """

    T: float  #: control period (s)
    mode: ControlMode  #: ROLL_ONLY or INTEGRATED (never OFF: the bench owns OFF)
    vehicle: VehicleParams = field(default_factory=VehicleParams)
    fins: FinParams = field(default_factory=FinParams)
    actuator: ActuatorParams = field(default_factory=ActuatorParams)
    lift: FinLiftParams = field(default_factory=FinLiftParams.seed_fins)
    #: for laws with a compiled kernel: True / False forces it / its reference; None: its default
    compiled: bool | None = None

    def __post_init__(self) -> None:
        if self.mode is ControlMode.OFF:
            raise LawParamError('mode = off: allowed roll_only, integrated (the bench owns off: an OFF run '
                                'calls no law)')
        if not (isinstance(self.T, float | int) and 0.0 < self.T <= 1.0):
            raise LawParamError(f'T = {self.T!r}: allowed 0 < T <= 1 (s)')


@dataclass(slots=True)
class Sample:
    """One control period's inputs (body FRD, NED Euler angles; SI units)."""

    t: float  #: time since the run started (s)
    phi: float  #: roll (rad), from the IMU attitude
    theta: float  #: pitch (rad)
    p: float  #: body roll rate (rad/s), from the gyro
    q: float  #: body pitch rate (rad/s)
    r: float  #: body yaw rate (rad/s)
    fin_angle: tuple[float, float, float, float]  #: measured fin angles (rad), fins 1..4
    fin_rate: tuple[float, float, float, float]  #: measured fin rates (rad/s)
    mode: ControlMode  #: ROLL_ONLY or INTEGRATED
    velocity: tuple[float, float, float] | None = None  #: (v, w, r) with Input.ODOMETRY
    acceleration: tuple[float, float, float] | None = None  #: (v_dot, w_dot, r_dot) with Input.ODOMETRY
    wave_wrench: tuple[float, float, float, float, float, float] | None = None  #: with Input.WAVE_WRENCH
    dvl: tuple[float, float, float] | None = None  #: with Input.DVL
    depth: float | None = None  #: with Input.DEPTH


class LawOutput(NamedTuple):
    """One control period's result: the fin-rate commands, and optional telemetry that the
    controller node publishes on ``/controller/state`` (NaN: the law does not say)."""

    omega_cmd: tuple[float, float, float, float]  #: fin rate commands (rad/s), fins 1..4
    s1: float = math.nan  #: roll sliding surface or error signal
    s2: float = math.nan  #: pitch sliding surface or error signal
    eps1: float = math.nan  #: a roll gain or estimate the law reports
    eps2: float = math.nan  #: a pitch gain or estimate
    M_roll_des: float = math.nan  #: the roll moment asked of the fins (N m)
    M_pitch_des: float = math.nan  #: the pitch moment asked of the fins (N m)
    saturated: bool = False  #: the law limited its command


@dataclass(frozen=True, kw_only=True)
class NoParams:
    """The parameters of a law that has none."""


class Law(abc.ABC):
    """Base class of a control law (module docstring).

    Subclasses set :attr:`name` (the registry key, ``[a-z][a-z0-9_]*``), :attr:`Params` and,
    when they read more than the IMU and the fins, :attr:`inputs`; they implement
    :meth:`step` and, when they keep state, :meth:`reset`.
    """

    name: ClassVar[str]
    Params: ClassVar[type] = NoParams
    inputs: ClassVar[frozenset[Input]] = frozenset()
    #: Fields of ``Params`` the bench sets itself (they are not ``law_params``).
    bench_fields: ClassVar[frozenset[str]] = frozenset()

    def __init__(self, params: Any, context: LawContext) -> None:
        self.params = params
        self.context = context

    @classmethod
    def required_inputs(cls, params: Any) -> frozenset[Input]:
        """The inputs this law needs with ``params`` (default: :attr:`inputs`)."""
        return cls.inputs

    def reset(self) -> None:  # noqa: B027  (a law without state keeps the default)
        """Back to the state before the first step."""

    @abc.abstractmethod
    def step(self, x: Sample) -> LawOutput:
        """One control period: the fin-rate commands from the sample."""

    #: Built-in laws with a compiled kernel expose it for the engine's fused loop.
    fused_core: Any = None


def param_names(cls: type[Law]) -> list[str]:
    """The ``law_params`` names of a law: its ``Params`` fields with a spec, less the bench's."""
    return [n for n in specs(cls.Params) if n not in cls.bench_fields]


def make_params(cls: type[Law], values: Mapping[str, Any] | None = None, **bench: Any) -> Any:
    """The law's ``Params`` from ``values`` (parsed: YAML / CLI strings or typed values) and
    the bench-owned fields ``bench``; raise :class:`LawParamError` (one line) on a bad name or
    value. Validated with the Params' own ``validate()`` when it has one."""
    values = dict(values or {})
    names = param_names(cls)
    kwargs: dict[str, Any] = {}
    for key, value in values.items():
        if key not in names:
            raise LawParamError(f'law_params.{key} is not a parameter of law {cls.name}: allowed '
                                f'{", ".join(names) or "none (the law has no parameters)"}')
        kwargs[key] = parse_field(cls.Params, key, value, error=LawParamError)
    known = {f.name for f in dataclasses.fields(cls.Params)}
    kwargs.update({k: v for k, v in bench.items() if k in known})
    try:
        params = cls.Params(**kwargs)
    except TypeError as err:
        raise LawParamError(f'law {cls.name}: {err}') from err
    validate = getattr(params, 'validate', None)
    if callable(validate):
        params = validate() or params
    else:
        check_fields(params, error=LawParamError)
    return params

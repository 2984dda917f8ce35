"""Typed parameters: the one place where a number's default, unit, range and source live.

A core's parameter dataclass declares each field with :func:`param`::

    H13: float = param(1.0, unit='m', low=0.0, high=20.0, low_open=True,
                       doc='significant wave height h1/3', source='seed section 6')

and everything else derives from that declaration:

- the core's ``validate()`` checks every declared field with :func:`check_fields`;
- ``from_mapping`` parses a YAML section or CLI values with :func:`parse_field`;
- a node declares its ROS parameters from it (``auv_io.params.declare_field``: default,
  range and unit go into the ``ParameterDescriptor``);
- ``auv_sil.sim.scenario.Scenario`` takes its fields from it (:func:`derived`);
- the shipped YAML files are generated from the nodes' declarations and checked by
  ``tests/unit/test_param_sources.py``.

Every range check of the bench goes through :func:`check_value`, so every bad value gets
the same one line: ``<name> = <value>: allowed <range> (<unit>)``.

Pure Python: no rclpy, no numpy (the cores import it).
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import math
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from auv_core.errors import CoreParamError

__all__ = [
    'SpecError',
    'Spec',
    'param',
    'derived',
    'spec_of',
    'specs',
    'check_value',
    'check_fields',
    'parse_value',
    'parse_enum',
    'parse_field',
    'default_of',
    'field_kind',
    'from_mapping',
    'allowed_text',
    'format_value',
]

_MISSING = dataclasses.MISSING


class SpecError(CoreParamError):
    """A value is not allowed for its parameter (one line: name, value, what is allowed)."""


@dataclass(frozen=True)
class Spec:
    """What is allowed for one parameter, and where its default comes from."""

    unit: str = ''  # SI unit ('' for dimensionless or non-numeric)
    low: float | None = None  # lower bound (None: none)
    high: float | None = None  # upper bound (None: none)
    low_open: bool = False  # the lower bound itself is not allowed
    high_open: bool = False  # the upper bound itself is not allowed
    choices: tuple[str, ...] | None = None  # allowed names (Enums: derived from the type)
    doc: str = ''  # one-line meaning
    source: str = ''  # where the default comes from (paper, datasheet, reference file, ASSUMPTION)
    optional: bool = False  # None is allowed (meaning given in doc)

    def range_text(self, name: str) -> str:
        """``0 < H13 <= 20`` style text of the numeric range ('' when unbounded)."""
        lo = '' if self.low is None else f'{_g(self.low)} {"<" if self.low_open else "<="} '
        hi = '' if self.high is None else f' {"<" if self.high_open else "<="} {_g(self.high)}'
        if not lo and not hi:
            return ''
        return f'{lo}{name}{hi}'

    def contains(self, v: float) -> bool:
        """True when the finite number ``v`` is inside the range."""
        if self.low is not None and not (v > self.low if self.low_open else v >= self.low):
            return False
        if self.high is not None and not (v < self.high if self.high_open else v <= self.high):
            return False
        return True


def _g(x: float) -> str:
    if isinstance(x, int) and not isinstance(x, bool):
        return str(x)
    if float(x).is_integer() and abs(x) < 1e6:
        return str(int(x))
    return f'{x:g}'


def param(
    default: Any = _MISSING,
    *,
    default_factory: Any = _MISSING,
    unit: str = '',
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    choices: Sequence[str] | None = None,
    doc: str = '',
    source: str = '',
    optional: bool = False,
) -> Any:
    """A dataclass field with its :class:`Spec` in the field's metadata."""
    spec = Spec(
        unit=unit,
        low=low,
        high=high,
        low_open=low_open,
        high_open=high_open,
        choices=tuple(choices) if choices is not None else None,
        doc=doc,
        source=source,
        optional=optional,
    )
    kwargs: dict[str, Any] = {'metadata': {'spec': spec}}
    if default_factory is not _MISSING:
        kwargs['default_factory'] = default_factory
    else:
        kwargs['default'] = default
    return dataclasses.field(**kwargs)


def derived(cls: type, name: str, **changes: Any) -> Any:
    """A field of another dataclass that takes its default and spec from ``cls.name``.

    ``changes`` may override spec entries (e.g. ``doc``); overriding the default or the
    range is deliberately not possible, so the numbers stay in one place.
    """
    forbidden = {'default', 'low', 'high', 'low_open', 'high_open', 'unit'} & set(changes)
    if forbidden:
        raise TypeError(f'derived({cls.__name__}.{name}) cannot override {sorted(forbidden)}')
    f = _field(cls, name)
    spec = dataclasses.replace(spec_of(cls, name), **changes)
    kwargs: dict[str, Any] = {'metadata': {'spec': spec, 'derived_from': (cls, name)}}
    if f.default_factory is not _MISSING:
        kwargs['default_factory'] = f.default_factory
    else:
        kwargs['default'] = f.default
    return dataclasses.field(**kwargs)


def _field(cls: type, name: str) -> dataclasses.Field[Any]:
    for f in dataclasses.fields(cls):
        if f.name == name:
            return f
    raise KeyError(f'{cls.__name__} has no field {name!r}')


def spec_of(cls: type, name: str) -> Spec:
    """The :class:`Spec` of field ``name`` of dataclass ``cls``."""
    spec: Spec | None = _field(cls, name).metadata.get('spec')
    if spec is None:
        raise KeyError(f'{cls.__name__}.{name} has no parameter spec (declare it with param())')
    return spec


def specs(cls: type) -> dict[str, Spec]:
    """Every field of ``cls`` that has a spec, in declaration order."""
    return {f.name: f.metadata['spec'] for f in dataclasses.fields(cls) if 'spec' in f.metadata}


def default_of(cls: type, name: str) -> Any:
    """The default value of field ``name`` of ``cls``."""
    f = _field(cls, name)
    return f.default_factory() if f.default_factory is not _MISSING else f.default


def format_value(value: Any) -> str:
    """A value as the error line shows it."""
    if isinstance(value, enum.Enum):
        return value.name.lower()
    if isinstance(value, bool) or value is None:
        return str(value).lower() if isinstance(value, bool) else 'none'
    if isinstance(value, float):
        return _g(value) if math.isfinite(value) else str(value)
    if isinstance(value, int):
        return str(value)
    return repr(value)


def allowed_text(name: str, spec: Spec, kind: type | None = None) -> str:
    """What is allowed for ``name``, in the one message style (after ``allowed``)."""
    unit = f' ({spec.unit})' if spec.unit else ''
    none = ', or none' if spec.optional else ''
    if kind is not None and isinstance(kind, type) and issubclass(kind, enum.Enum):
        return ', '.join(m.name.lower() for m in kind) + none
    if spec.choices is not None:
        return ', '.join(spec.choices) + none
    if kind is bool:
        return 'true, false'
    rng = spec.range_text(name)
    if kind is int:
        return (f'an integer {rng}' if rng else 'an integer') + unit + none
    return (rng or 'a finite number') + unit + none


def _fail(name: str, value: Any, spec: Spec, kind: type | None, error: type[Exception]) -> None:
    raise error(f'{name} = {format_value(value)}: allowed {allowed_text(name, spec, kind)}')


def check_value(
    name: str, value: Any, spec: Spec, kind: type | None = float, *, error: type[Exception] = SpecError
) -> Any:
    """Return ``value`` if it is allowed by ``spec``; raise ``error`` with one line if not.

    ``kind`` is the field's type: ``float`` (any real number), ``int``, ``bool``, ``str``
    (then ``spec.choices``) or an ``Enum`` class (a member).
    """
    if value is None:
        if spec.optional:
            return value
        _fail(name, value, spec, kind, error)
    if isinstance(kind, type) and issubclass(kind, enum.Enum):
        if not isinstance(value, kind):
            _fail(name, value, spec, kind, error)
        return value
    if kind is bool:
        if not isinstance(value, bool):
            _fail(name, value, spec, kind, error)
        return value
    if kind is str:
        if not isinstance(value, str) or (spec.choices is not None and value not in spec.choices):
            _fail(name, value, spec, kind, error)
        return value
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, int) or not spec.contains(value):
            _fail(name, value, spec, kind, error)
        return value
    if kind is float:
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not math.isfinite(value)
            or not spec.contains(value)
        ):
            _fail(name, value, spec, kind, error)
        return value
    return value  # other kinds (tuples, nested dataclasses) are checked by their owner


@functools.cache
def _type_hints(cls: type) -> dict[str, Any]:
    # typing.get_type_hints evaluates every annotation string of the class and its bases:
    # about 1 ms per call, and a Scenario check makes dozens (a sweep plans thousands)
    return typing.get_type_hints(cls)


def field_kind(cls: type, name: str) -> Any:
    """The field's type as :func:`check_value` takes it (Optional[X] -> X)."""
    kind = _type_hints(cls)[name]
    args = typing.get_args(kind)
    if args and type(None) in args:
        rest = [a for a in args if a is not type(None)]
        kind = rest[0] if len(rest) == 1 else kind
    return kind


def check_fields(obj: Any, *, error: type[Exception] = SpecError, prefix: str = '', skip: Sequence[str] = ()) -> None:
    """Check every field of dataclass instance ``obj`` that has a spec."""
    cls = type(obj)
    for name, spec in specs(cls).items():
        if name in skip:
            continue
        check_value(prefix + name, getattr(obj, name), spec, field_kind(cls, name), error=error)


def parse_value(name: str, value: Any, spec: Spec, kind: Any, *, error: type[Exception] = SpecError) -> Any:
    """Convert a YAML / CLI value to the field's type (names to Enum members, '3' to 3 ...);
    the range is checked by :func:`check_value` afterwards."""
    if value is None or (spec.optional and isinstance(value, str) and value.strip().lower() in ('none', 'null', '')):
        if spec.optional:
            return None
        _fail(name, value, spec, kind, error)
    if isinstance(kind, type) and issubclass(kind, enum.Enum):
        if isinstance(value, kind):
            return value
        wanted = str(value).strip().lower().replace('-', '_')
        for member in kind:
            if member.name.lower() == wanted or (not isinstance(value, bool) and str(member.value) == str(value)):
                return member
        _fail(name, value, spec, kind, error)
    if kind is bool:
        if isinstance(value, bool):
            return value
        if isinstance(value, str) and value.strip().lower() in ('true', 'false'):
            return value.strip().lower() == 'true'
        _fail(name, value, spec, kind, error)
    if kind is int:
        if isinstance(value, bool):
            _fail(name, value, spec, kind, error)
        if isinstance(value, int):
            return value
        if isinstance(value, float) and value.is_integer():
            return int(value)
        if isinstance(value, str):
            try:
                return int(value.strip())
            except ValueError:
                pass
        _fail(name, value, spec, kind, error)
    if kind is float:
        if isinstance(value, bool):
            _fail(name, value, spec, kind, error)
        if isinstance(value, (int, float)):
            return float(value)
        if isinstance(value, str):
            try:
                return float(value.strip())
            except ValueError:
                pass
        _fail(name, value, spec, kind, error)
    if kind is str:
        return str(value)
    return value


def parse_enum(kind: type[enum.Enum], name: str, value: Any, *, error: type[Exception] = SpecError) -> Any:
    """The member of ``kind`` named by ``value`` (a member, a case-insensitive name or a value)."""
    return parse_value(name, value, Spec(), kind, error=error)


def parse_field(cls: type, name: str, value: Any, *, error: type[Exception] = SpecError) -> Any:
    """:func:`parse_value` for field ``name`` of ``cls``."""
    return parse_value(name, value, spec_of(cls, name), field_kind(cls, name), error=error)


def from_mapping(
    cls: type,
    values: Mapping[str, Any],
    *,
    error: type[Exception] = SpecError,
    what: str = 'parameter',
    extra: Mapping[str, Any] | None = None,
) -> Any:
    """Build ``cls`` from a mapping of field names (unknown keys are errors); the caller
    validates. Fields without a spec are passed through as they are."""
    known = {f.name for f in dataclasses.fields(cls)}
    spec_fields = specs(cls)
    kwargs: dict[str, Any] = dict(extra or {})
    for key, value in values.items():
        if key not in known:
            raise error(f'{key} is not a {what}: allowed {", ".join(sorted(known))}')
        kwargs[key] = parse_field(cls, key, value, error=error) if key in spec_fields else value
    return cls(**kwargs)

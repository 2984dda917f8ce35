"""ROS parameter declaration with descriptors, derived from the cores' typed parameters.

:func:`declare_field` declares one ROS parameter from a core dataclass field
(``auv_core.spec.param``): its default, range and unit go into the
``ParameterDescriptor`` (``ros2 param describe`` shows them) and are checked here, so a bad
value from YAML or ``-p`` raises :class:`ParamError` with the bench's one line
``<name> = <value>: allowed <range> (<unit>)``. Node-only parameters (timeouts, QoS
choices) use :func:`declare` with their own range.
"""
from __future__ import annotations

import enum
from collections.abc import Iterable, Sequence
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import InvalidParameterValueException, ParameterException
from rclpy.node import Node

from auv_core import spec as _spec
from auv_io.errors import ParamError

__all__ = ['declare', 'declare_field', 'declare_clock_source', 'parse_counts', 'parse_topic_types', 'ros_default']


def declare(node: Node, name: str, default: Any, description: str, *, unit: str = '',
            low: float | None = None, high: float | None = None,
            choices: Sequence[str] | None = None, low_open: bool = False, high_open: bool = False,
            optional_zero: bool = False) -> Any:
    """Declare parameter ``name`` with a descriptor (range, unit) and return its value.

    ``optional_zero``: 0 is also allowed (it stands for "none" / "derive it", said in the
    description) whatever the range.
    """
    spec = _spec.Spec(unit=unit, low=low, high=high, low_open=low_open, high_open=high_open,
                      choices=tuple(choices) if choices is not None else None)
    kind: Any = type(default)
    if isinstance(default, list):
        kind = list
    text = description + (f' [{unit}]' if unit else '')
    desc = ParameterDescriptor(name=name, description=text)
    if choices:
        desc.additional_constraints = 'one of: ' + ', '.join(choices)
    if low is not None and high is not None and not optional_zero:
        if isinstance(default, bool):
            pass
        elif isinstance(default, int):
            desc.integer_range = [IntegerRange(from_value=int(low), to_value=int(high), step=0)]
        elif isinstance(default, float):
            desc.floating_point_range = [FloatingPointRange(from_value=float(low), to_value=float(high),
                                                            step=0.0)]
    elif low is not None or high is not None:
        desc.additional_constraints = _spec.allowed_text(name, spec, kind) + (', or 0' if optional_zero else '')
    try:
        value = node.declare_parameter(name, default, desc).value
    except (InvalidParameterValueException, ParameterException) as err:
        # rclpy refused the override (out of the descriptor's range, or of the wrong type):
        # the same one line as every other bad value, with the value the user gave
        given = _override(node, name)
        shown = _spec.format_value(given) if given is not None else repr(str(err).splitlines()[0])
        raise ParamError(f'{name} = {shown}: allowed {_spec.allowed_text(name, spec, kind)}') from err
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if kind is list:
        return value
    if type(value) is not kind:
        raise ParamError(f'{name} = {_spec.format_value(value)}: allowed {_spec.allowed_text(name, spec, kind)}')
    if optional_zero and value == 0:
        return value
    _spec.check_value(name, value, spec, kind, error=ParamError)
    return value


def _override(node: Node, name: str) -> Any:
    """The value given for ``name`` by ``-p`` or a parameter file (None if none)."""
    overrides = getattr(node, '_parameter_overrides', {}) or {}
    param = overrides.get(name)
    return None if param is None else param.value


def ros_default(cls: type, field: str, scale: float = 1.0) -> Any:
    """The ROS-side default of a core field: Enum names in lower case, None as 0.0,
    numbers times ``scale`` (e.g. rad -> deg)."""
    value = _spec.default_of(cls, field)
    return _to_ros(value, scale)


def _to_ros(value: Any, scale: float) -> Any:
    if isinstance(value, enum.Enum):
        return value.name.lower()
    if value is None:
        return 0.0
    if isinstance(value, bool) or isinstance(value, int) or scale == 1.0:
        return value
    return float(value) * scale


def declare_field(node: Node, cls: type, field: str, *, name: str | None = None, scale: float = 1.0,
                  unit: str | None = None, description: str | None = None) -> Any:
    """Declare ROS parameter ``name`` (default: the field's name) for field ``field`` of the
    core dataclass ``cls``, and return the value in the core's units and type.

    - default, range and unit come from the field's :class:`auv_core.spec.Spec`; ``scale``
      converts the core unit to the ROS one (e.g. ``180/pi`` with ``unit='deg'``);
    - Enum fields take their member names (``choices``);
    - an optional field (``None`` allowed) is 0 on the ROS side (ROS has no None).
    """
    sp = _spec.spec_of(cls, field)
    kind = _spec.field_kind(cls, field)
    ros_name = name or field
    doc = description or sp.doc or field
    if sp.source:
        doc += f' (default: {sp.source})'
    default = ros_default(cls, field, scale)
    if isinstance(kind, type) and issubclass(kind, enum.Enum):
        value = declare(node, ros_name, default, doc, choices=[m.name.lower() for m in kind])
        return _spec.parse_value(ros_name, value, sp, kind, error=ParamError)
    if kind is bool or kind is str:
        return declare(node, ros_name, default, doc, choices=sp.choices)
    lo = None if sp.low is None else sp.low * scale
    hi = None if sp.high is None else sp.high * scale
    if kind is int:
        return declare(node, ros_name, int(default), doc, unit=unit if unit is not None else sp.unit,
                       low=lo, high=hi, low_open=sp.low_open, high_open=sp.high_open)
    value = declare(node, ros_name, float(default), doc, unit=unit if unit is not None else sp.unit,
                    low=lo, high=hi, low_open=sp.low_open, high_open=sp.high_open, optional_zero=sp.optional)
    if sp.optional and value == 0.0:
        return None
    return value / scale if scale != 1.0 else value


def declare_clock_source(node: Node) -> str:
    """The ``clock_source`` parameter of the lockstep nodes (see :class:`StampClock`)."""
    source: str = declare(node, 'clock_source', 'topic',
                   'with use_sim_time: topic = subscribe /clock (rclpy default); stamps = follow the '
                   'stamps of the lockstep messages (no /clock reader, used by the SIL runner)',
                          choices=['topic', 'stamps'])
    return source


def parse_counts(entries: Iterable[str], what: str) -> dict[str, int]:
    """Parse ``["/topic=2", ...]`` into ``{"/topic": 2}``; ParamError on a bad entry."""
    out: dict[str, int] = {}
    for entry in entries:
        if not entry:
            continue
        topic, sep, count = entry.partition('=')
        try:
            n = int(count) if sep else 1
        except ValueError:
            n = -1
        if not topic.startswith('/') or n < 0:
            raise ParamError(f'parameter {what}: entry {entry!r} is not TOPIC=COUNT with an absolute '
                             f'topic and a count >= 0')
        if topic in out:  # two counts for one topic: neither silently wins
            raise ParamError(f'parameter {what}: {topic} is listed twice ({topic}={out[topic]} and {entry!r}); '
                             f'allowed: each topic once')
        out[topic] = n
    return out


def parse_topic_types(entries: Iterable[str], what: str = 'topics') -> dict[str, str]:
    """Parse ``["/topic=pkg/msg/Type", ...]`` into ``{"/topic": "pkg/msg/Type"}``; ParamError
    (one line) on a bad entry."""
    out: dict[str, str] = {}
    for entry in entries:
        name, sep, type_name = entry.partition('=')
        if not sep or not name.startswith('/') or type_name.count('/') != 2:
            raise ParamError(f'{what} = {entry!r}: allowed /TOPIC=pkg/msg/Type entries')
        if name in out:
            raise ParamError(f'{what}: {name} is listed twice ({name}={out[name]} and {entry!r}); allowed: each '
                             f'topic once')
        out[name] = type_name
    return out

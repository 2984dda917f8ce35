"""The registry of control laws, keyed by name, open to installed packages.

The bench's own laws are registered here (``paper_smc``, ``observer_smc``, and the reference
laws ``lqg`` and ``mpc`` of issue 25); any installed
Python distribution adds laws through the entry-point group :data:`ENTRY_POINT_GROUP`::

    # pyproject.toml of a law package
    [project.entry-points."auv_stab.laws"]
    pd_rate = "pd_rate_law:PdRateLaw"

No file of the bench changes: ``--set law=pd_rate`` then selects it in ``sil run``,
``sil experiment`` and ``sil sweep``, and ``-p law:=pd_rate`` in the controller node.
Entry points are read once per process, on first use.
"""
from __future__ import annotations

import functools
import importlib
import re
from importlib import metadata
from typing import Any

from .law import Law, LawParamError

__all__ = ['ENTRY_POINT_GROUP', 'BUILTIN', 'LawNotFoundError', 'get', 'names', 'describe', 'check_name']

ENTRY_POINT_GROUP = 'auv_stab.laws'
#: The bench's own laws: name -> ``module:Class``.
BUILTIN = {
    'paper_smc': 'auv_controller.builtin_laws:PaperSmcLaw',
    'observer_smc': 'auv_controller.builtin_laws:ObserverSmcLaw',
    'lqg': 'auv_controller.lqg:LqgLaw',
    'mpc': 'auv_controller.mpc:MpcLaw',
}
_NAME = re.compile(r'^[a-z][a-z0-9_]{0,47}$')


class LawNotFoundError(LawParamError):
    """No law of that name is registered, or its plug-in does not load (one line)."""


@functools.lru_cache(maxsize=1)
def _entry_points() -> dict[str, Any]:
    found: dict[str, Any] = {}
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        if ep.name not in BUILTIN:  # a plug-in cannot shadow a built-in law
            found.setdefault(ep.name, ep)
    return found


def names() -> list[str]:
    """Every registered law: the built-ins, then the installed plug-ins, sorted."""
    return sorted(BUILTIN) + sorted(n for n in _entry_points() if n not in BUILTIN)


def check_name(name: object) -> str:
    """``name`` if a law of that name is registered, else :class:`LawNotFoundError`."""
    if not isinstance(name, str) or (name not in BUILTIN and name not in _entry_points()):
        raise LawNotFoundError(f'law = {name!r}: allowed {", ".join(names())} (installed plug-ins register '
                               f'in the entry-point group {ENTRY_POINT_GROUP})')
    return name


@functools.lru_cache(maxsize=64)
def get(name: str) -> type[Law]:
    """The law class registered as ``name`` (:class:`LawNotFoundError`, one line, if none or
    if its plug-in fails to import or is not a :class:`Law`)."""
    check_name(name)
    try:
        if name in BUILTIN:
            module, _, attr = BUILTIN[name].partition(':')
            cls = getattr(importlib.import_module(module), attr)
            where = BUILTIN[name]
        else:
            ep = _entry_points()[name]
            where = f'{ep.value} (entry point {name} of {ENTRY_POINT_GROUP})'
            cls = ep.load()
    except Exception as err:  # a plug-in's own import error: say which plug-in, in one line
        raise LawNotFoundError(f'law = {name!r}: its plug-in does not load: {type(err).__name__}: '
                               f'{" ".join(str(err).split())}') from err
    if not (isinstance(cls, type) and issubclass(cls, Law)):
        raise LawNotFoundError(f'law = {name!r}: {where} is not a subclass of auv_controller.law.Law')
    if getattr(cls, 'name', None) != name or not _NAME.match(name):
        raise LawNotFoundError(f'law = {name!r}: {where} has name = {getattr(cls, "name", None)!r}; '
                               f'its name must equal the registered one, [a-z][a-z0-9_]*')
    return cls


def describe(name: str) -> str:
    """One paragraph on a law: its docstring's first line, inputs and parameters."""
    from auv_core.spec import specs

    from .law import param_names

    cls = get(name)
    doc = (cls.__doc__ or '').strip().splitlines()[0] if cls.__doc__ else ''
    sp = specs(cls.Params)
    params = ', '.join(f'{n} ({sp[n].unit})' if sp[n].unit else n for n in param_names(cls)) or 'none'
    inputs = ', '.join(sorted(i.value for i in cls.inputs)) or 'IMU and fins only'
    return f'{name}: {doc}\n  inputs: {inputs}\n  law_params: {params}'

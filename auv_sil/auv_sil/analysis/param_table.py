"""``docs/reference/parameters.md``: every typed parameter of the cores and of ``Scenario`` in one table
(default, unit, allowed range, meaning, source), generated from ``auv_core.spec``.

``python -m auv_sil.analysis.param_table --write`` (inside ``tools/with-env.sh``) rewrites the page;
``tests/unit/test_param_sources.py`` fails when the page and the specs disagree.
"""
from __future__ import annotations

import argparse
import enum
import pathlib
import sys
from collections.abc import Sequence

from auv_core.spec import Spec, default_of, field_kind, format_value, specs

__all__ = ['CLASSES', 'render', 'main']


def _classes() -> list[type]:
    from auv_controller.observer_smc import ObserverSmcParams
    from auv_controller.params import ControllerParams
    from auv_core.actuator import ActuatorParams
    from auv_plant.fin_actuator import FinEncoderParams, FinServoParams
    from auv_core.fin_lift import FinLiftParams
    from auv_plant.model import PlantParams
    from auv_core.vehicle import InitialCondition, Lockstep, VehicleParams
    from auv_core.fins import FinParams
    from auv_plant.sensing import SensingParams
    from auv_plant.sensors import DepthParams, DvlParams, ImuParams
    from auv_sil.sim.scenario import Scenario
    from auv_waves.params import WaveParams

    return [Scenario, WaveParams, VehicleParams, InitialCondition, Lockstep, PlantParams, ActuatorParams,
            FinParams, ControllerParams, ObserverSmcParams, SensingParams, ImuParams, DvlParams, DepthParams,
            FinServoParams, FinEncoderParams, FinLiftParams]


CLASSES = _classes


def _allowed(name: str, spec: Spec, kind: object) -> str:
    if isinstance(kind, type) and issubclass(kind, enum.Enum):
        return ', '.join(m.name.lower() for m in kind)
    if spec.choices is not None:
        return ', '.join(spec.choices)
    if kind is bool:
        return 'true, false'
    if kind is str:
        return 'a name (see the meaning)'
    text = spec.range_text('x') or 'any finite'
    return text + (', or none' if spec.optional else '')


def _cell(text: str) -> str:
    return ' '.join(str(text).split()).replace('|', '\\|')


def render() -> str:
    """The Markdown text of the page."""
    out = ['# Parameters: defaults, units, ranges and sources', '',
           'Generated from the typed parameters (`auv_core.spec.param`) by `tools/with-env.sh python -m',
           'auv_sil.analysis.param_table --write`; do not edit by hand (`tests/unit/test_param_sources.py` fails when',
           'this page and the code disagree). Each number has exactly one place, the field of its class;',
           "`Scenario`'s fields marked *derived* take default, unit and range from the core field named.",
           'A value outside "allowed" is refused with one line, `<name> = <value>: allowed <range> (<unit>)`.',
           'Sources: the seed paper (`shared/seed`), `shared/reference/nps-auv-ii.md`,',
           '`shared/reference/realistic-vehicle.md` (the realistic-vehicle classes, `docs/explanation/realistic-vehicle.md`);',
           'ASSUMPTION marks a value chosen where nothing citable exists.', '']
    for cls in CLASSES():
        doc = (cls.__doc__ or '').strip().splitlines()[0]
        out += [f'## {cls.__name__} (`{cls.__module__}`)', '', doc, '',
                '| field | default | unit | allowed | meaning | source |', '|---|---|---|---|---|---|']
        for name, spec in specs(cls).items():
            kind = field_kind(cls, name)
            f = cls.__dataclass_fields__[name]
            origin = f.metadata.get('derived_from')
            source = spec.source
            if origin is not None:
                source = f'*derived* from {origin[0].__name__}.{origin[1]}' + (f' ({spec.source})' if spec.source else '')
            value = default_of(cls, name)
            shown = format_value(value) if not isinstance(value, str) else value
            out.append(f'| `{name}` | {_cell(shown)} | {_cell(spec.unit) or "-"} | {_cell(_allowed(name, spec, kind))} '
                       f'| {_cell(spec.doc)} | {_cell(source) or "-"} |')
        out.append('')
    return '\n'.join(out)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m auv_sil.analysis.param_table --write | --check [--out FILE]``."""
    parser = argparse.ArgumentParser(prog='auv_sil.analysis.param_table', description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument('--write', action='store_true')
    group.add_argument('--check', action='store_true')
    parser.add_argument('--out', default='docs/reference/parameters.md')
    args = parser.parse_args(argv)
    path = pathlib.Path(args.out)
    text = render()
    if args.write:
        path.write_text(text)
        return 0
    if not path.is_file() or path.read_text() != text:
        print(f'{path} differs from the typed parameters (regenerate: python -m auv_sil.analysis.param_table --write)')
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())

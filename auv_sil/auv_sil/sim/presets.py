"""Presets: named scenario overlays, shipped as YAML files in ``auv_sil/config/presets/``.

A preset file holds a one-line ``description`` and a ``scenario`` mapping of
:class:`auv_sil.sim.scenario.Scenario` fields. :meth:`Scenario.from_mapping` applies the preset
named by its ``preset`` key first and the other fields on top (``sil run --preset NAME
--set KEY=VALUE``). A preset is data: a new file in that folder (and ``make setup``, which
installs it) is a new preset, with no code.

The ``paper`` preset is the default. Its overlay is empty: the cores' typed parameters
default to the paper's configuration, so the numbers live there and nowhere else.

Where the files are found: the installed share directory ``share/auv_sil/config/presets``
on ``AMENT_PREFIX_PATH`` (what ``ros2 run`` sees), else the package's source tree.
"""
from __future__ import annotations

import functools
import os
import pathlib
import re
from dataclasses import dataclass
from typing import Any

import yaml

from auv_sil.errors import PresetError, did_you_mean, yaml_error_text

__all__ = ['Preset', 'available', 'load', 'check_name', 'preset_dir']

_NAME = re.compile(r'^[a-z][a-z0-9_]*$')


@dataclass(frozen=True)
class Preset:
    """One preset: its name, what it is for, and the scenario fields it sets."""

    name: str
    description: str
    overlay: dict[str, Any]
    path: pathlib.Path


def preset_dir() -> pathlib.Path:
    """The folder the presets are read from."""
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix:
            path = pathlib.Path(prefix, 'share', 'auv_sil', 'config', 'presets')
            if path.is_dir():
                return path
    return pathlib.Path(__file__).resolve().parents[2] / 'config' / 'presets'


def available() -> list[str]:
    """The names of the presets there are, sorted."""
    return sorted(p.stem for p in preset_dir().glob('*.yaml'))


def check_name(name: str) -> None:
    """Raise :class:`PresetError` unless a preset ``name`` exists."""
    load(name)


def load(name: str) -> Preset:
    """The preset ``name``; :class:`PresetError` (one line) if there is none or it is malformed."""
    return _load(str(name), preset_dir())


@functools.lru_cache(maxsize=32)
def _load(name: str, folder: pathlib.Path) -> Preset:
    names = sorted(p.stem for p in folder.glob('*.yaml'))
    if not _NAME.match(name) or name not in names:
        raise PresetError(f'preset = {name!r}:{did_you_mean(name, names)} allowed '
                          f'{", ".join(names) or "(no preset files found in " + str(folder) + ")"}')
    path = folder / f'{name}.yaml'
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as err:
        raise PresetError(f'preset file {path.name} cannot be read: {err.strerror or err}') from err
    except yaml.YAMLError as err:
        raise PresetError(f'preset file {path.name} is not valid YAML: {yaml_error_text(err)}') from err
    if not isinstance(data, dict) or set(data) - {'description', 'scenario'}:
        raise PresetError(f'preset file {path.name} must hold a mapping with the keys description and scenario')
    overlay = data.get('scenario') or {}
    if not isinstance(overlay, dict) or 'preset' in overlay:
        raise PresetError(f'preset file {path.name}: scenario must be a mapping of scenario fields '
                          f'(without preset)')
    return Preset(name=name, description=str(data.get('description', '')), overlay=dict(overlay), path=path)

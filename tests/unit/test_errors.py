"""One exception base per package, every error of the package under it, and the CLI's one
place that catches them (a one-line ``ERROR:`` and exit 2)."""
from __future__ import annotations

import importlib
import inspect
import pkgutil

import pytest

from auv_bag.errors import BagCorruptError
from auv_sil import cli, errors

#: package -> (module of its base, base class name)
BASES = {
    'auv_core': ('auv_core.errors', 'CoreError'),
    'auv_bag': ('auv_bag.errors', 'BagError'),
    'auv_io': ('auv_io.errors', 'IoError'),
    'auv_waves': ('auv_waves.params', 'WaveError'),
    'auv_plant': ('auv_plant.errors', 'PlantError'),
    'auv_controller': ('auv_controller.params', 'ControllerError'),
    'auv_recorder': ('auv_recorder.errors', 'RecorderError'),
    'auv_sil': ('auv_sil.errors', 'SilError'),
}


def _package_errors(pkg: str) -> set[type]:
    root = importlib.import_module(pkg)
    modules = [root] + [importlib.import_module(i.name) for i in pkgutil.walk_packages(root.__path__, pkg + '.')
                        if not i.name.endswith('__main__')]
    return {obj for m in modules for name, obj in inspect.getmembers(m, inspect.isclass)
            if issubclass(obj, Exception) and obj.__module__.split('.')[0] == pkg and not name.startswith('_')}


@pytest.mark.parametrize('pkg', sorted(BASES))
def test_every_error_of_a_package_is_under_its_one_base(pkg):
    module, name = BASES[pkg]
    base = getattr(importlib.import_module(module), name)
    found = _package_errors(pkg)
    assert base in found
    stray = sorted(c.__qualname__ for c in found if not issubclass(c, base))
    assert not stray, f'{pkg}: {stray} not under {name}'


def test_the_bases_keep_what_callers_caught_before():
    from auv_core.errors import CoreParamError
    from auv_plant.errors import PlantParamError

    assert issubclass(errors.ScenarioError, ValueError) and issubclass(errors.RunFailed, RuntimeError)
    assert issubclass(PlantParamError, CoreParamError)  # a caller catching CoreParamError catches both
    from auv_bag.errors import BagExistsError, BagWriteError
    assert issubclass(BagExistsError, BagWriteError)
    assert set(errors.USER_ERRORS) >= {errors.SilError}


@pytest.mark.parametrize('cls', [errors.SilError, errors.ScenarioError, errors.RunFailed, BagCorruptError])
def test_messages_are_one_line(cls):
    assert str(cls('a\n  b\tc')) == 'a b c'


@pytest.mark.parametrize('argv, needle', [
    (['report', '/nonexistent/bag', '--no-plots'], 'no such file or directory'),  # NotABagError
    (['run', '--set', 'no_equals_sign'], 'is not KEY=VALUE'),  # ScenarioError
    (['campaign', '--jobs', '0', '--out', '/nonexistent/campaign'], '--jobs 0 is out of range'),  # RunFailed
])
def test_cli_prints_one_error_line_and_exits_2(argv, needle, capsys):
    assert cli.main(argv) == 2
    out, err = capsys.readouterr()
    assert err.count('\n') == 1 and err.startswith('ERROR: ') and needle in err, err

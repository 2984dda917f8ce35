"""The set-up fails loudly and rebuilds cleanly: tools/setup.sh, tools/fix_wheel_cmake.py, the pins.

setup.sh runs here on a temporary copy of the repository's tools/ with a fake interpreter on
PATH (a shell script that answers the version probe, makes a "venv", and plays pip, the wheel
fix and colcon), so each case takes a fraction of a second and needs no network. The pins are
checked against the real project venv.
"""
from __future__ import annotations

import importlib.metadata
import os
import pathlib
import re
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
PACKAGES = ('auv_stab_msgs', 'auv_core', 'auv_bag', 'auv_io', 'auv_waves', 'auv_plant', 'auv_controller',
            'auv_recorder', 'auv_sil')

# The fake interpreter. As "python3" it answers setup.sh's version probe and creates venvs
# (copying itself to <venv>/bin/python); as <venv>/bin/python it plays `-m pip install`
# (appending each requirement to <venv>/installed.txt, as a package would land in
# site-packages, and failing like pip on a pin that contains "bogus"), the wheel fix and colcon.
FAKE_PYTHON = r'''#!/usr/bin/env bash
echo "$*" >> "$FAKE_CALLS"
if [ "$1" = -c ]; then echo CPython-3.11; exit 0; fi
if [ "$1" = -m ] && [ "$2" = venv ]; then
  dir="${@: -1}"
  if [ "$3" = --clear ]; then rm -rf "$dir"; fi
  mkdir -p "$dir/bin"; cp "$0" "$dir/bin/python"; echo "home = fake" > "$dir/pyvenv.cfg"
  exit 0
fi
venv="$(cd "$(dirname "$0")/.." && pwd)"
if [ "$1" = -m ] && [ "$2" = pip ]; then
  shift 2; req=""; cons=""
  while [ $# -gt 0 ]; do case "$1" in -r) req="$2"; shift ;; -c) cons="$2"; shift ;; esac; shift; done
  echo "WARNING: Location '/nowhere/index' is ignored: it is neither a file nor a directory."
  bad="$(grep -h bogus "$req" "$cons" | grep -v '^#' | head -n1)"
  if [ -n "$bad" ]; then
    echo "ERROR: Could not find a version that satisfies the requirement $bad (from versions: none)"
    echo "ERROR: No matching distribution found for $bad"
    exit 1
  fi
  grep -v '^#' "$req" >> "$venv/installed.txt"
  exit 0
fi
if [ "$1" = -m ] && [ "$2" = colcon ]; then mkdir -p install; exit 0; fi
case "$1" in *fix_wheel_cmake.py) exit "${FAKE_FIX_STATUS:-0}" ;; esac
echo "fake python: unexpected arguments: $*" >&2; exit 3
'''


@pytest.fixture
def sandbox(tmp_path: pathlib.Path) -> pathlib.Path:
    """A repository copy with the real tools/ and empty package folders, and the fake python3."""
    repo = tmp_path / 'repo with space'
    shutil.copytree(ROOT / 'tools', repo / 'tools')
    for pkg in PACKAGES:
        (repo / pkg).mkdir()
        (repo / pkg / 'package.xml').write_text('<package/>\n')
    (repo / 'ros2_ws').mkdir()
    plugin = repo / 'examples' / 'pd_rate_law'
    plugin.mkdir(parents=True)
    shutil.copy(ROOT / 'examples' / 'pd_rate_law' / 'pyproject.toml', plugin / 'pyproject.toml')
    fake_bin = tmp_path / 'bin'
    fake_bin.mkdir()
    fake = fake_bin / 'python3'
    fake.write_text(FAKE_PYTHON)
    fake.chmod(0o755)
    return repo


def run_setup(repo: pathlib.Path, **env: str) -> subprocess.CompletedProcess:
    full_env = {k: v for k, v in os.environ.items() if k not in ('PYTHON', 'AUV_SIL_VENV', 'VIRTUAL_ENV')}
    full_env.update(PATH=f'{repo.parent / "bin"}{os.pathsep}/usr/bin{os.pathsep}/bin',
                    FAKE_CALLS=str(repo.parent / 'calls.txt'), AUV_SIL_JIT_WARMUP='0', **env)
    return subprocess.run(['bash', str(repo / 'tools' / 'setup.sh')], capture_output=True, text=True,
                          env=full_env, timeout=60)


def calls(repo: pathlib.Path) -> list[str]:
    path = repo.parent / 'calls.txt'
    return path.read_text().splitlines() if path.exists() else []


def test_failed_pip_install_prints_one_line_and_exits_nonzero(sandbox: pathlib.Path) -> None:
    cons = sandbox / 'tools' / 'constraints.txt'
    cons.write_text(cons.read_text() + 'numpy==0.0.0.bogus\n')
    res = run_setup(sandbox)
    assert res.returncode == 1, res
    errors = res.stderr.splitlines()
    assert len(errors) == 1, f'expected one line on stderr, got {errors!r}'
    assert errors[0].startswith('setup: error: pip install failed (exit 1): ERROR: '), errors[0]
    assert 'numpy==0.0.0.bogus' in errors[0]
    assert 'pip-install.log' in errors[0]
    assert not any('colcon' in c for c in calls(sandbox)), 'setup went on to build after pip failed'
    # No stamp: the next run tries again instead of taking the half-installed venv as up to date.
    res = run_setup(sandbox)
    assert res.returncode == 1 and 'pip install failed' in res.stderr


def test_changed_pins_rebuild_the_venv_from_scratch(sandbox: pathlib.Path) -> None:
    req = sandbox / 'tools' / 'requirements.txt'
    res = run_setup(sandbox)
    assert res.returncode == 0, res.stderr
    venv = sandbox / '.venv'
    first = (venv / 'installed.txt').read_text().splitlines()
    assert 'scipy==1.17.1' in first
    (venv / 'leftover-from-old-pins').write_text('x')
    req.write_text(''.join(line + '\n' for line in req.read_text().splitlines() if not line.startswith('scipy')))
    res = run_setup(sandbox)
    assert res.returncode == 0, res.stderr
    second = (venv / 'installed.txt').read_text().splitlines()
    assert second == [line for line in first if not line.startswith('scipy')], 'a removed pin lingers in the venv'
    assert not (venv / 'leftover-from-old-pins').exists()


def test_second_run_with_nothing_changed_installs_and_builds_nothing(sandbox: pathlib.Path) -> None:
    assert run_setup(sandbox).returncode == 0
    before = len(calls(sandbox))
    res = run_setup(sandbox)
    assert res.returncode == 0, res.stderr
    assert 'venv up to date' in res.stdout and 'workspace up to date' in res.stdout, res.stdout
    new = calls(sandbox)[before:]
    assert not any(' pip ' in f' {c} ' or 'colcon' in c or 'venv' in c for c in new), new


def test_a_failing_wheel_fix_stops_the_setup(sandbox: pathlib.Path) -> None:
    res = run_setup(sandbox, FAKE_FIX_STATUS='1')
    assert res.returncode != 0
    assert not any('colcon' in c for c in calls(sandbox))


def test_setup_refuses_to_clear_a_folder_that_is_not_a_venv(sandbox: pathlib.Path) -> None:
    other = sandbox / 'precious'
    other.mkdir()
    (other / 'data.txt').write_text('keep me')
    res = run_setup(sandbox, AUV_SIL_VENV=str(other))
    assert res.returncode == 2 and 'is not a venv' in res.stderr
    assert (other / 'data.txt').read_text() == 'keep me'


# --- tools/fix_wheel_cmake.py -------------------------------------------------------------

PY_INC = '/opt/python/cp311-cp311/include/python3.11'
NP_INC = '/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include'


def run_fix(prefix: pathlib.Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(ROOT / 'tools' / 'fix_wheel_cmake.py'), '--prefix', str(prefix)],
                          capture_output=True, text=True, timeout=60)


def export_file(prefix: pathlib.Path, pkg: str, text: str) -> pathlib.Path:
    path = prefix / 'share' / pkg / 'cmake' / f'export_{pkg}__rosidl_generator_pyExport.cmake'
    path.parent.mkdir(parents=True)
    path.write_text(text)
    return path


def test_fix_wheel_cmake_rewrites_both_builder_paths_idempotently(tmp_path: pathlib.Path) -> None:
    path = export_file(tmp_path, 'std_msgs', f'INTERFACE_INCLUDE_DIRECTORIES "{PY_INC};{NP_INC}"\n')
    res = run_fix(tmp_path)
    assert res.returncode == 0, res.stderr
    assert '1 CMake export file(s) rewritten' in res.stdout
    text = path.read_text()
    assert '/opt/python' not in text
    import numpy
    assert numpy.get_include() in text
    res = run_fix(tmp_path)
    assert res.returncode == 0 and '0 CMake export file(s) rewritten' in res.stdout
    assert path.read_text() == text


def test_fix_wheel_cmake_fails_on_a_builder_path_it_cannot_rewrite(tmp_path: pathlib.Path) -> None:
    export_file(tmp_path, 'geometry_msgs', f'"{PY_INC}"\n')
    bad = export_file(tmp_path, 'nav_msgs', '"/opt/python/cp311-cp311/lib/python3.11/site-packages/other/include"\n')
    res = run_fix(tmp_path)
    assert res.returncode == 1
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and str(bad) in lines[0] and 'wheel builder path' in lines[0], lines


def test_the_project_venv_has_no_builder_path_left() -> None:
    if sys.prefix == sys.base_prefix:
        pytest.skip('not running in the project venv')
    res = subprocess.run([sys.executable, str(ROOT / 'tools' / 'fix_wheel_cmake.py')], capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 0, res.stderr


# --- the pins -----------------------------------------------------------------------------

def _norm(name: str) -> str:
    return re.sub(r'[-_.]+', '-', name).lower()


def pins(path: pathlib.Path) -> dict[str, str]:
    out = {}
    for line in path.read_text().splitlines():
        line = line.split('#', 1)[0].strip()
        if line:
            name, _, version = line.partition('==')
            assert version, f'{path.name}: {line!r} is not pinned with =='
            out[_norm(name.split('[')[0])] = version
    return out


def test_constraints_are_exactly_what_pip_installed_in_the_venv() -> None:
    """Every pin is a distribution pip installed (not an egg-info name inside a ROS wheel, not an
    uninstalled plugin), and every distribution pip installed is pinned at its version. The
    repository's own example law package (examples/pd_rate_law, installed editable by the set-up)
    is the project's code, not a pin."""
    if sys.prefix == sys.base_prefix:
        pytest.skip('not running in the project venv')
    installed = {}
    for dist in importlib.metadata.distributions():
        editable = '"editable": true' in (dist.read_text('direct_url.json') or '').replace('":true', '": true')
        if (dist.read_text('INSTALLER') or '').strip() == 'pip' and _norm(dist.metadata['Name']) != 'pip' \
                and not editable:
            installed[_norm(dist.metadata['Name'])] = dist.version
    pinned = pins(ROOT / 'tools' / 'constraints.txt')
    assert sorted(set(pinned) - set(installed)) == [], 'pinned in constraints.txt but not installed by pip'
    assert sorted(set(installed) - set(pinned)) == [], 'installed by pip but not pinned in constraints.txt'
    assert {k: v for k, v in pinned.items() if installed[k] != v} == {}, 'pin and installed version differ'


def test_requirements_are_pinned_in_constraints_and_cite_only_existing_files() -> None:
    req = ROOT / 'tools' / 'requirements.txt'
    cons = pins(ROOT / 'tools' / 'constraints.txt')
    for name, version in pins(req).items():
        assert cons.get(name) == version, f'{name}=={version} of requirements.txt is not the constraints pin'
    for path in re.findall(r'[\w./-]+\.(?:md|txt|py|sh|yaml)\b', req.read_text()):
        assert (ROOT / path).exists(), f'requirements.txt cites {path}, which does not exist'

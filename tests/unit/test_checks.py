"""The repository's static checks, as tests (issue 22, "Habits"): the lint, the format check
and the type check configured in ``pyproject.toml``, each run as a subprocess from the
repository root with the pinned tools of the venv. A finding fails the test with the tool's
own output (file, line, rule).

- ``ruff check .``: the lint rules of ``[tool.ruff.lint]`` on every Python file;
- ``ruff format --check .``: the format, on the paths ``[tool.ruff.format]`` does not exclude
  (auv_core, auv_bag, auv_recorder, tools);
- ``mypy``: strict on auv_core, auv_bag and auv_io, mypy's defaults on the other packages
  (``[tool.mypy]``).
"""
from __future__ import annotations

import os
import pathlib
import subprocess
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
BIN = pathlib.Path(sys.executable).parent


def _run(*cmd: str, timeout: float) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k not in ('PYTHONPATH', 'MYPYPATH')}
    return subprocess.run(list(cmd), cwd=REPO, capture_output=True, text=True, timeout=timeout, env=env)


def _check(proc: subprocess.CompletedProcess[str], what: str) -> None:
    if proc.returncode != 0:
        pytest.fail(f'{what} failed (exit {proc.returncode}):\n{proc.stdout}{proc.stderr}', pytrace=False)


def test_ruff_lint():
    _check(_run(str(BIN / 'ruff'), 'check', '--no-cache', '.', timeout=120), 'ruff check')


def test_ruff_format():
    _check(_run(str(BIN / 'ruff'), 'format', '--check', '--no-cache', '.', timeout=120), 'ruff format --check')


def test_mypy():
    # The cache (.mypy_cache, git-ignored) makes a second run take seconds; a fresh one about a minute.
    _check(_run(sys.executable, '-m', 'mypy', timeout=540), 'mypy')

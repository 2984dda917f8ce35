"""The ``sil`` command line: a thin layer over the library (argument parsing, one ``ERROR:``
line and an exit code per failure). ``main.py`` holds the commands, ``sweep.py`` the
``sil sweep`` sub-commands."""
from __future__ import annotations

from auv_sil.cli.commands import build_parser, main

__all__ = ['build_parser', 'main']

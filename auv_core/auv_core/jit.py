"""Numba set-up shared by the compiled cores (wave loads, plant, controller, engine loop).

- The JIT cache lives in the interpreter's environment, ``<sys.prefix>/numba-cache`` (the
  project venv; never the source tree), unless ``NUMBA_CACHE_DIR`` is already set. It has to
  be set before numba is first imported, so every compiled core imports numba through here.
- ``AUV_SIL_CORES=reference`` makes every core use its readable reference implementation
  (numpy / plain Python floats) instead of the compiled one, for debugging. It is read once,
  at import; the compiled and reference paths agree to the tolerances of
  ``tests/unit/test_compiled_cores.py`` (not bit for bit everywhere), so graph and engine must
  run with the same setting to stay bit-identical.

``njit`` is numba's, with ``cache=True`` and ``fastmath`` off (IEEE semantics: the NaN
checks of the cores and the bit-identity of the per-step and fused paths rely on it).
"""

from __future__ import annotations

import os
import sys
from typing import Any

__all__ = ['COMPILED', 'njit', 'reference_forced']

os.environ.setdefault('NUMBA_CACHE_DIR', os.path.join(sys.prefix, 'numba-cache'))

import numba  # noqa: E402  (after NUMBA_CACHE_DIR)


def reference_forced() -> bool:
    """True if ``AUV_SIL_CORES=reference`` asks for the reference implementations."""
    value = os.environ.get('AUV_SIL_CORES', 'compiled').strip().lower()
    if value not in ('compiled', 'reference', ''):
        raise ValueError(f"AUV_SIL_CORES = {value!r}; allowed: 'compiled' or 'reference'")
    return value == 'reference'


COMPILED = not reference_forced()


def njit(*args: Any, **kwargs: Any) -> Any:
    """``numba.njit`` with the project's defaults (cache on, no fastmath, no error model change)."""
    kwargs.setdefault('cache', True)
    kwargs.setdefault('fastmath', False)
    kwargs.setdefault('nogil', True)
    return numba.njit(*args, **kwargs)

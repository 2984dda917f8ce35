"""Reuse of the wave loads between the runs of one process (``engine.build_cores``).

Building ``HullWaveLoads`` (the hull quadrature and the fused wave map of one sea) is most
of what a run costs outside its loop: 50-70 ms on this machine against 0.35 s for the loop of
a 200 s realistic run. A sweep task runs the OFF, ROLL_ONLY and INTEGRATED runs of one
condition and seed one after another, and they share the sea: the same ``WaveParams`` and
control period give the same object, built once.

Reuse is exact: ``HullWaveLoads`` keeps no state between calls (``wrench`` and the kernel
write their scratch buffers in full on every call), so a reused object gives the bits a new
one gives (``tests/unit/test_engine_realistic.py``). The scratch buffers are not safe for
two runs at once, so the cache is per thread. ``AUV_SIL_WAVE_CACHE=0`` turns it off.
"""
from __future__ import annotations

import os
import threading
from collections import OrderedDict
from typing import Any

from auv_waves.loads import HullWaveLoads

__all__ = ['MAX_ENTRIES', 'clear', 'enabled', 'wave_loads']

MAX_ENTRIES = 4
_local = threading.local()


def enabled() -> bool:
    """False if ``AUV_SIL_WAVE_CACHE=0`` (read at every call)."""
    return os.environ.get('AUV_SIL_WAVE_CACHE', '1').strip() != '0'


def clear() -> None:
    """Forget this thread's cached wave loads."""
    _local.__dict__.pop('entries', None)


def wave_loads(params: Any, dt: float, **kw: Any) -> HullWaveLoads:
    """``HullWaveLoads(params, dt, **kw)``, or this thread's object of an earlier call with
    equal arguments (the last ``MAX_ENTRIES`` kept)."""
    if not enabled():
        return HullWaveLoads(params, dt, **kw)
    entries: OrderedDict = _local.__dict__.setdefault('entries', OrderedDict())
    # repr too: -0.0 == 0.0 (equal keys) but may round a product differently
    key = (params, repr(params), float(dt), tuple(sorted(kw.items())))
    hit = entries.get(key)
    if hit is not None:
        entries.move_to_end(key)
        return hit
    loads = HullWaveLoads(params, dt, **kw)
    entries[key] = loads
    while len(entries) > MAX_ENTRIES:
        entries.popitem(last=False)
    return loads

"""Reuse of the wave loads between runs (``engine.build_cores``): in memory, and on disk for
the sweeps.

Building ``HullWaveLoads`` (the hull quadrature and the fused wave map of one sea) is most
of what a run costs outside its loop: about 70 ms of CPU on this machine, against about
0.2 s of CPU for the whole loop of a 200 s realistic run (``bench/run_bench.py --only
realistic``). Two levels:

- **memory** (always, unless ``AUV_SIL_WAVE_CACHE=0``): the same ``WaveParams``, control
  period and options give this thread's object of an earlier call (the last
  ``MAX_ENTRIES``). A sweep task runs the OFF, ROLL_ONLY and INTEGRATED runs of one condition
  and seed one after another, and they share their sea.
- **disk** (inside :func:`disk_cache`, which the sweep's runs use): the object pickled to
  ``<dir>/<key>.pkl``, ``dir`` = ``AUV_SIL_WAVE_CACHE_DIR`` or ``<sys.prefix>/wave-cache``
  (the project venv, as numba's cache; never the source tree), at most ``MAX_DISK_BYTES``
  (the oldest files go first). The benchmark sweeps run the same seas for every law, so a
  sweep after the first loads its seas (about 1 ms each) instead of building them. The key
  is a SHA-256 of the parameters' repr, the period, the options, whether the cores are
  compiled, the Python and numpy versions and the source of every ``auv_waves`` module: a
  change to the wave model's code makes new keys (old files age out).

Reuse is exact: ``HullWaveLoads`` keeps no state between calls (``wrench`` and the kernel
write their scratch buffers in full on every call), and a pickle round trip of its arrays is
exact, so a reused or loaded object gives the bits a new one gives
(``tests/unit/test_engine_realistic.py``). The scratch buffers are not safe for two runs at
once, so the memory cache is per thread.
"""
from __future__ import annotations

import contextlib
import hashlib
import os
import pathlib
import pickle
import sys
import threading
from collections import OrderedDict
from collections.abc import Iterator
from typing import Any

import numpy as np

from auv_core.jit import COMPILED
from auv_waves import loads as _loads
from auv_waves.loads import HullWaveLoads

__all__ = ['MAX_DISK_BYTES', 'MAX_ENTRIES', 'clear', 'disk_cache', 'disk_dir', 'enabled', 'wave_loads']

MAX_ENTRIES = 4
MAX_DISK_BYTES = 512 * 2 ** 20
_local = threading.local()
_source_hash: str | None = None


def enabled() -> bool:
    """False if ``AUV_SIL_WAVE_CACHE=0`` (read at every call): no reuse at all."""
    return os.environ.get('AUV_SIL_WAVE_CACHE', '1').strip() != '0'


def disk_dir() -> pathlib.Path:
    """The folder of the disk cache."""
    env = os.environ.get('AUV_SIL_WAVE_CACHE_DIR', '').strip()
    return pathlib.Path(env) if env else pathlib.Path(sys.prefix) / 'wave-cache'


def clear() -> None:
    """Forget this thread's cached wave loads (memory; the disk cache stays)."""
    _local.__dict__.pop('entries', None)


@contextlib.contextmanager
def disk_cache(on: bool = True) -> Iterator[None]:
    """Within the block, this thread's :func:`wave_loads` also reads and writes the disk cache."""
    before = getattr(_local, 'disk', False)
    _local.disk = on
    try:
        yield
    finally:
        _local.disk = before


def _sources() -> str:
    global _source_hash
    if _source_hash is None:
        import auv_waves

        h = hashlib.sha256()
        folder = pathlib.Path(auv_waves.__file__).resolve().parent
        for path in sorted(folder.glob('*.py')):
            h.update(path.name.encode())
            h.update(path.read_bytes())
        _source_hash = h.hexdigest()
    return _source_hash


def _disk_key(params: Any, dt: float, kw: dict[str, Any]) -> str:
    compiled = bool(kw.get('compiled', COMPILED))
    text = '\n'.join((repr(params), repr(float(dt)), repr(sorted(kw.items())), repr(compiled),
                      sys.version, np.__version__, _sources()))
    return hashlib.sha256(text.encode()).hexdigest()


def _disk_load(path: pathlib.Path, params: Any, dt: float, compiled: bool) -> HullWaveLoads | None:
    try:
        with open(path, 'rb') as f:
            obj = pickle.load(f)
    except FileNotFoundError:
        return None
    except Exception:  # noqa: BLE001 - a damaged entry is rebuilt and overwritten
        return None
    if (not isinstance(obj, _loads.HullWaveLoads) or repr(obj.params) != repr(params) or obj.dt != float(dt)
            or obj.compiled != compiled):
        return None
    with contextlib.suppress(OSError):
        os.utime(path)  # recently used: evicted last
    return obj


def _disk_store(folder: pathlib.Path, path: pathlib.Path, obj: HullWaveLoads) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f'{path.name}.{os.getpid()}.{threading.get_ident()}.tmp')
        with open(tmp, 'wb') as f:
            pickle.dump(obj, f, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
        files = sorted((p.stat().st_mtime, p.stat().st_size, p) for p in folder.glob('*.pkl'))
        total = sum(size for _, size, _ in files)
        for _, size, p in files:
            if total <= MAX_DISK_BYTES:
                break
            with contextlib.suppress(OSError):
                p.unlink()
                total -= size
    except OSError:
        pass  # a read-only or full disk: the run goes on with the object it built


def wave_loads(params: Any, dt: float, **kw: Any) -> HullWaveLoads:
    """``HullWaveLoads(params, dt, **kw)``, or this thread's object of an earlier call with
    equal arguments, or (inside :func:`disk_cache`) the one stored on disk."""
    if not enabled():
        return HullWaveLoads(params, dt, **kw)
    entries: OrderedDict = _local.__dict__.setdefault('entries', OrderedDict())
    # repr too: -0.0 == 0.0 (equal keys) but may round a product differently
    key = (params, repr(params), float(dt), tuple(sorted(kw.items())))
    hit = entries.get(key)
    if hit is not None:
        entries.move_to_end(key)
        return hit
    loads = None
    if getattr(_local, 'disk', False):
        folder = disk_dir()
        path = folder / f'{_disk_key(params, dt, kw)}.pkl'
        loads = _disk_load(path, params, dt, bool(kw.get('compiled', COMPILED)))
        if loads is None:
            loads = HullWaveLoads(params, dt, **kw)
            _disk_store(folder, path, loads)
    if loads is None:
        loads = HullWaveLoads(params, dt, **kw)
    entries[key] = loads
    while len(entries) > MAX_ENTRIES:
        entries.popitem(last=False)
    return loads

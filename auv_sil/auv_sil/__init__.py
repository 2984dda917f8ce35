"""The AUV roll/pitch stabilisation SIL bench: scenarios, in-process runs, the paper's
experiment, sweeps, and recorded bags, from Python.

The public surface (everything else lives in the subpackages ``sim``, ``graph``, ``sweeps``,
``analysis`` and ``cli``)::

    import auv_sil

    s = auv_sil.Scenario(duration_s=20.0, encounter_deg=135.0)   # the paper preset's fields
    res = auv_sil.simulate(s)                                      # one run, in-process
    res.to_pandas()                     # index t_s (s); phi_rad, theta_rad, fin1_angle_rad, ...
    auv_sil.experiment(duration_s=20.0).to_pandas()                # the paper's 18-run grid
    auv_sil.sweep("auv_sil/config/sweeps/envelope_demo.yaml", "results/demo")  # on Dask
    auv_sil.load_bag("bags/run1").to_pandas()                     # a recorded run
    auv_sil.presets()                                              # {"paper": "...", ...}

- :class:`Scenario`: everything that defines one run (:mod:`auv_sil.sim.scenario`);
- :func:`simulate`: one run in-process (:func:`auv_sil.sim.engine.run`);
- :func:`experiment`: the paper's grid in-process (:mod:`auv_sil.sweeps.experiment`);
- :func:`sweep`, :func:`read_sweep`: a sweep spec on Dask, and its results as a DataFrame;
- :func:`load_bag`: a recorded run's time series (:func:`auv_bag.series.load_run`);
- :func:`presets`: the named scenario overlays;
- :class:`SilError`: the base of every error the bench raises (one-line messages).

Time series convert to pandas with ``to_pandas()`` (time as the index ``t_s`` in seconds,
SI units in the column names: ``_rad``, ``_rad_s``, ``_N_m``, ``_m_s``); results tables keep
the paper's degrees (``roll_var_deg2``). pandas and matplotlib are optional: imported only by
``to_pandas()`` and the plots. ``import auv_sil`` itself imports none of the cores: each
name is imported on first use.
"""
from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from auv_sil.api import ExperimentResult, experiment, load_bag, presets, read_sweep, simulate, sweep
    from auv_sil.errors import SilError
    from auv_sil.sim.scenario import Scenario

__all__ = ['ExperimentResult', 'Scenario', 'SilError', 'experiment', 'load_bag', 'presets', 'read_sweep',
           'simulate', 'sweep']

#: Public name -> the module that defines it (imported on first access).
_LAZY = {
    'Scenario': 'auv_sil.sim.scenario',
    'SilError': 'auv_sil.errors',
    'ExperimentResult': 'auv_sil.api',
    'experiment': 'auv_sil.api',
    'load_bag': 'auv_sil.api',
    'presets': 'auv_sil.api',
    'read_sweep': 'auv_sil.api',
    'simulate': 'auv_sil.api',
    'sweep': 'auv_sil.api',
}


def __getattr__(name: str) -> Any:
    """Import a public name on first use (PEP 562), so that ``import auv_sil`` stays cheap."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])

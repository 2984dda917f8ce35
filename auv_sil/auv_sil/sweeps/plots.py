"""Plots of a sweep's summary: matplotlib figures (headless Agg canvas, no pyplot state).

:func:`sweep_figures` draws them and returns (file name, :class:`~matplotlib.figure.Figure`)
pairs without writing anything; :func:`make_plots` saves them as PNG files (what ``sil
sweep`` does). The figures:

- **Operability polars** (when the grid varies ``encounter_deg``): roll and pitch rms (all
  modes) and roll and pitch efficiency (controlled modes) against the encounter angle, one
  curve per sea state (``H13``; else per ``speed``), one panel per combination of the other
  varied fields, one file per quantity and mode: ``polar_<quantity>_<mode>.png``.
- **Efficiency against H1/3** (when the grid varies ``H13``): the mean efficiency across
  seeds with its 95 % confidence band, one curve per encounter angle, one panel per
  combination of the other varied fields: ``efficiency_vs_hs_<roll|pitch>_<mode>.png``.

A spec with ``cases`` gets one panel per case (and combination of the other varied fields).

Quantities are the summary's (:func:`auv_sil.sweeps.sweep.summarise`): rms = sqrt(mean variance
over the seeds).
"""
from __future__ import annotations

import math
import pathlib
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from auv_sil.analysis.plots import new_figure, save_figure
from auv_sil.sweeps.spec import Plan

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ['make_plots', 'sweep_figures', 'POLAR_QUANTITIES', 'MAX_PANELS']

POLAR_QUANTITIES = {
    'roll_rms': ('roll_rms_deg', 'roll rms (deg)', False),
    'pitch_rms': ('pitch_rms_deg', 'pitch rms (deg)', False),
    'roll_efficiency': ('roll_efficiency_mean_pct', 'roll efficiency (%)', True),
    'pitch_efficiency': ('pitch_efficiency_mean_pct', 'pitch efficiency (%)', True),
}
#: Panels of one figure at most; further combinations go to ``..._2.png`` and on.
MAX_PANELS = 12
_UNITS = {'H13': 'm', 'T1': 's', 'speed': 'm/s', 'depth_m': 'm', 'encounter_deg': 'deg'}


def _label(name: str, value: Any) -> str:
    unit = _UNITS.get(name, '')
    return f'{name} {value:g} {unit}'.strip() if isinstance(value, float) else f'{name} {value}'


def _sort_key(v: Any) -> tuple:
    return (0, v, '') if isinstance(v, (int, float)) and v is not None else (1, 0, str(v))


def _finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and math.isfinite(v)


def _axis_mates(plan: Plan, name: str) -> set[str]:
    """``name`` and the fields zipped with it (one axis of the product)."""
    for names, _ in plan.spec.axes:
        if name in names:
            return set(names)
    return {name}


def _groups(records: Sequence[Mapping[str, Any]], fields: Sequence[str]) -> list[tuple[tuple, list]]:
    out: dict[tuple, list] = {}
    for r in records:
        out.setdefault(tuple(r[f] for f in fields), []).append(r)
    return sorted(out.items(), key=lambda kv: tuple(_sort_key(v) for v in kv[0]))


def _chunks(items: list, n: int) -> list[list]:
    return [items[i:i + n] for i in range(0, len(items), n)] or [[]]


def _grid(n: int) -> tuple[int, int]:
    cols = max(1, math.ceil(math.sqrt(n)))
    return math.ceil(n / cols), cols


def _name(base: str, part: int) -> str:
    return f'{base}.png' if part == 0 else f'{base}_{part + 1}.png'


def _varied(plan: Plan, records: Sequence[Mapping[str, Any]], name: str) -> bool:
    return name in plan.spec.varied and len({r[name] for r in records}) > 1


def make_plots(plan: Plan, summary: Sequence[Mapping[str, Any]], out_dir: pathlib.Path | str) -> list[pathlib.Path]:
    """Save the figures of :func:`sweep_figures` into ``out_dir`` as PNG files; return their paths."""
    out_dir = pathlib.Path(out_dir)
    return [save_figure(fig, out_dir / name) for name, fig in sweep_figures(plan, summary)]


def sweep_figures(plan: Plan, summary: Sequence[Mapping[str, Any]]) -> list[tuple[str, Figure]]:
    """The figures the spec's varied fields allow, each with its file name (``polar_roll_rms_off.png``,
    ``efficiency_vs_hs_roll_integrated.png``, ...); nothing is written. ``summary``: the
    records of :func:`auv_sil.sweeps.sweep.summarise` (``SweepResult.summary``)."""
    records = [r for r in summary if r.get('n_ok', 0) > 0]
    if not records:
        return []
    figures: list[tuple[str, Figure]] = []
    modes = sorted({str(r['mode']) for r in records})
    cases = ['case'] if plan.spec.cases else []  # one panel (at least) per case
    if _varied(plan, records, 'encounter_deg'):
        curve = 'H13' if _varied(plan, records, 'H13') else ('speed' if _varied(plan, records, 'speed') else None)
        skip = {'encounter_deg', 'mode'} | _axis_mates(plan, 'encounter_deg')
        if curve:
            skip |= _axis_mates(plan, curve)
        panel_fields = cases + [f for f in plan.spec.varied if f not in skip]
        for mode in modes:
            mine = [r for r in records if str(r['mode']) == mode]
            for qname, (column, label, controlled_only) in POLAR_QUANTITIES.items():
                if controlled_only and mode == 'off':
                    continue
                if not any(_finite(r[column]) for r in mine):
                    continue
                figures += _polar(mine, column, label, curve, panel_fields, f'polar_{qname}_{mode}',
                                title=f'{label}, mode {mode}\nagainst the encounter angle '
                                      f'(0 following, 90 beam, 180 head seas)')
    if _varied(plan, records, 'H13'):
        skip = {'H13', 'mode', 'encounter_deg'} | _axis_mates(plan, 'H13')
        panel_fields = cases + [f for f in plan.spec.varied if f not in skip]
        curve = 'encounter_deg' if _varied(plan, records, 'encounter_deg') else None
        for mode in modes:
            if mode == 'off':
                continue
            mine = [r for r in records if str(r['mode']) == mode]
            for axis in ('roll', 'pitch'):
                if not any(_finite(r[f'{axis}_efficiency_mean_pct']) for r in mine):
                    continue
                figures += _vs_hs(mine, axis, curve, panel_fields, f'efficiency_vs_hs_{axis}_{mode}',
                                title=f'{axis} efficiency against H1/3 (mean over seeds, 95 % CI), mode {mode}')
    return figures


def _colours(n: int) -> list:
    from matplotlib import colormaps

    cmap = colormaps['viridis']
    return [cmap(0.9 * i / max(n - 1, 1)) for i in range(n)]


def _polar(records, column, label, curve, panel_fields, base: str, *, title: str) -> list[tuple[str, Figure]]:
    panels = _groups(records, panel_fields)
    headings = sorted({r['encounter_deg'] for r in records})
    half = min(headings) >= 0.0 and max(headings) <= 180.0
    values = [r[column] for r in records if _finite(r[column])]
    lo = min(0.0, min(values))
    hi = max(values) if max(values) > lo else lo + 1.0
    figures: list[tuple[str, Figure]] = []
    for part, chunk in enumerate(_chunks(panels, MAX_PANELS)):
        rows, cols = _grid(len(chunk))
        fig = new_figure((360 * cols + 140, 330 * rows + 60))
        fig.suptitle(title, fontsize=9)
        for i, (key, members) in enumerate(chunk):
            ax: Any = fig.add_subplot(rows, cols, i + 1, projection='polar')  # a PolarAxes
            ax.set_theta_zero_location('N')
            ax.set_theta_direction(-1)
            if half:
                ax.set_thetamin(0.0)
                ax.set_thetamax(180.0)
            curves = _groups(members, [curve] if curve else [])
            for colour, (ckey, cm) in zip(_colours(len(curves)), curves):
                cm = sorted(cm, key=lambda r: r['encounter_deg'])
                pts = [(math.radians(r['encounter_deg']), r[column]) for r in cm if _finite(r[column])]
                if not pts:
                    continue
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker='o', ms=3, lw=1.2, color=colour,
                        label=_label(curve, ckey[0]) if curve else None)
            ax.set_ylim(lo, hi * 1.05)
            ax.tick_params(labelsize=7)
            if panel_fields:
                ax.set_title(', '.join(_label(f, v) for f, v in zip(panel_fields, key)), fontsize=8)
            if curve and i == 0:
                fig.legend(*ax.get_legend_handles_labels(), loc='lower left', fontsize=7, frameon=False)
        fig.subplots_adjust(left=0.06, right=0.97, bottom=0.06, top=0.80, hspace=0.45, wspace=0.35)
        figures.append((_name(base, part), fig))
    return figures


def _vs_hs(records, axis, curve, panel_fields, base: str, *, title: str) -> list[tuple[str, Figure]]:
    panels = _groups(records, panel_fields)
    mean, lo, hi = (f'{axis}_efficiency_mean_pct', f'{axis}_efficiency_lo_pct', f'{axis}_efficiency_hi_pct')
    figures: list[tuple[str, Figure]] = []
    for part, chunk in enumerate(_chunks(panels, MAX_PANELS)):
        rows, cols = _grid(len(chunk))
        fig = new_figure((420 * cols + 120, 300 * rows + 80))
        fig.suptitle(title, fontsize=10)
        for i, (key, members) in enumerate(chunk):
            ax = fig.add_subplot(rows, cols, i + 1)
            curves = _groups(members, [curve] if curve else [])
            for colour, (ckey, cm) in zip(_colours(len(curves)), curves):
                cm = sorted((r for r in cm if _finite(r[mean])), key=lambda r: r['H13'])
                if not cm:
                    continue
                x = [r['H13'] for r in cm]
                ax.plot(x, [r[mean] for r in cm], marker='o', ms=3, lw=1.2, color=colour,
                        label=_label(curve, ckey[0]) if curve else None)
                band = [(r['H13'], r[lo], r[hi]) for r in cm if _finite(r[lo]) and _finite(r[hi])]
                if band:
                    ax.fill_between([b[0] for b in band], [b[1] for b in band], [b[2] for b in band],
                                    color=colour, alpha=0.18, lw=0)
            ax.set_xlabel('H1/3 (m)', fontsize=8)
            ax.set_ylabel(f'{axis} efficiency (%)', fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
            ax.set_title(', '.join(_label(f, v) for f, v in zip(panel_fields, key)), fontsize=8)
            if curve and i == 0:
                ax.legend(fontsize=6, ncol=2)
        fig.subplots_adjust(left=0.08, right=0.98, bottom=0.1, top=0.88, hspace=0.5, wspace=0.3)
        figures.append((_name(base, part), fig))
    return figures

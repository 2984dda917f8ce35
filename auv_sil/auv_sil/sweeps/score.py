"""``sil score LAW``: a law's scorecard against the two bounds (issue 25, item 3).

Per condition (default: the paper's six, depth 5 / 10 m x encounter 45 / 90 / 135 deg) and
seed, the law's integrated (and roll-only) runs and their OFF partners run on the sweep's
Dask machinery (:func:`auv_sil.sweeps.sweep.run_sweep`: resumable ``runs.csv`` in the output
folder); the perfect-preview and causal bounds (:mod:`auv_sil.bounds`) of each condition and
seed run as Dask tasks too and are cached as JSON in the bounds folder (default
``OUT/bounds``; they do not depend on the law, so several scores may share one folder).

Per condition the scorecard (``score.csv``, ``score.md``) has: the roll and pitch efficiency
(mean and 95 % CI across seeds, Student t), the bounds (mean over the seeds) and the gap to
each in points (bound - law), fin wear (rms angle and rate, travel and reversals per minute,
time at the stops: ``auv_sil.sweeps.sweep.fin_wear``), the mean attitude (the mean over seeds
of each record's mean, and the largest in magnitude), the worst seed of each axis, whether
every seed beats OFF in both axes, and the roll-only run's pitch change against OFF. One
figure (``score.png``): the efficiency against both bounds per condition.

``law`` = ``off`` scores the OFF baseline (its efficiency is 0 by definition; the row carries
its variances and the bounds).
"""
from __future__ import annotations

import json
import math
import pathlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from auv_sil.sweeps.spec import parse_spec, plan as make_plan, run_id
from auv_sil.sweeps.sweep import Progress, mean_ci, run_sweep

__all__ = ['PAPER_CONDITIONS', 'ScoreSetup', 'score_plan', 'bound_key', 'compute_bounds', 'run_score',
           'scorecard', 'write_scorecard', 'SCORE_COLUMNS', 'leaderboard']

PAPER_CONDITIONS: tuple[tuple[float, float], ...] = tuple((d, g) for d in (5.0, 10.0) for g in (45.0, 90.0, 135.0))

SCORE_COLUMNS = [
    'law', 'preset', 'depth_m', 'encounter_deg', 'n_seeds', 'n_ok',
    'roll_var_off_deg2', 'pitch_var_off_deg2',
    'roll_eff_mean_pct', 'roll_eff_lo_pct', 'roll_eff_hi_pct',
    'pitch_eff_mean_pct', 'pitch_eff_lo_pct', 'pitch_eff_hi_pct',
    'preview_roll_pct', 'preview_pitch_pct', 'causal_roll_pct', 'causal_pitch_pct',
    'gap_preview_roll_pts', 'gap_preview_pitch_pts', 'gap_causal_roll_pts', 'gap_causal_pitch_pts',
    'fin_angle_rms_deg', 'fin_rate_rms_deg_s', 'fin_travel_deg_per_min', 'fin_reversals_per_min',
    'fin_time_at_stops_pct', 'roll_mean_deg', 'pitch_mean_deg', 'roll_mean_max_abs_deg', 'pitch_mean_max_abs_deg',
    'worst_roll_seed', 'worst_roll_eff_pct', 'worst_pitch_seed', 'worst_pitch_eff_pct', 'beats_off_every_seed',
    'roll_only_roll_eff_pct', 'roll_only_pitch_change_pct', 'bounds_seeds']


@dataclass(frozen=True)
class ScoreSetup:
    """What a score runs."""

    law: str
    preset: str = 'realistic'
    seeds: int = 10
    duration_s: float = 200.0
    transient_s: float = 50.0
    conditions: tuple[tuple[float, float], ...] = PAPER_CONDITIONS
    roll_only: bool = True
    bounds: tuple[str, ...] = ('preview', 'causal')
    law_params: Mapping[str, Any] | None = None
    bound_seeds: int | None = None  #: the bounds on the first N seeds only (None: every seed)


def score_plan(setup: ScoreSetup):
    """The sweep plan of a score: OFF, integrated (and roll-only) per condition and seed."""
    base: dict[str, Any] = {'preset': setup.preset, 'duration_s': setup.duration_s,
                            'transient_s': setup.transient_s}
    if setup.law != 'off':
        base['law'] = setup.law
        for k, v in (setup.law_params or {}).items():
            base[f'law_params.{k}'] = v
    modes = ['off'] if setup.law == 'off' else (['off', 'integrated'] + (['roll_only'] if setup.roll_only else []))
    spec = parse_spec({'description': f'score of {setup.law}', 'base': base,
                       **_condition_axes(setup.conditions, modes), 'seeds': setup.seeds}, source='score')
    return make_plan(spec, max_runs=None)


def _condition_axes(conditions: Sequence[tuple[float, float]], modes: list[str]) -> dict[str, Any]:
    """The spec's axes: a grid when the conditions are the full depth x heading product, else a zip."""
    depths = list(dict.fromkeys(c[0] for c in conditions))
    angles = list(dict.fromkeys(c[1] for c in conditions))
    if len(set(conditions)) == len(depths) * len(angles) == len(conditions):
        return {'grid': {'depth_m': depths, 'encounter_deg': angles, 'mode': modes}}
    return {'zip': {'depth_m': [c[0] for c in conditions], 'encounter_deg': [c[1] for c in conditions]},
            'grid': {'mode': modes}}


def bound_key(s) -> str:
    """The cache key of a scenario's bounds: its OFF run without the law (law-independent)."""
    from auv_sil.sim.scenario import Scenario

    m = dict(s.to_mapping())
    m.update({'mode': 'off'})
    for k in ('law', 'law_params'):
        m.pop(k, None)
    return f'd{s.depth_m:g}-g{s.encounter_deg:g}-s{s.seed}-' + run_id(Scenario.from_mapping(m))[:12]


def compute_bounds(mapping: Mapping[str, Any], kinds: Sequence[str]) -> dict[str, Any]:
    """The bounds of one condition and seed (a Dask task): one OFF run shared by both bounds.
    Returns {'preview_roll_pct': ..., 'causal_pitch_pct': ..., 'error': ...}; a bound that cannot
    be computed (e.g. the ideal actuator's causal bound) is NaN with its reason."""
    from auv_sil.bounds import causal_bound, preview_bound
    from auv_sil.bounds.disturbance import off_run
    from auv_sil.sim.scenario import Scenario

    s = Scenario.from_mapping(dict(mapping))
    out: dict[str, Any] = {}
    try:
        off = off_run(s)
    except Exception as err:  # noqa: BLE001 - a failed bound is a NaN with its reason
        return {f'{k}_{a}_pct': math.nan for k in kinds for a in ('roll', 'pitch')} | {'error': repr(err)[:300]}
    for kind in kinds:
        fn = preview_bound if kind == 'preview' else causal_bound
        try:
            r = fn(s, off=off)
            out[f'{kind}_roll_pct'], out[f'{kind}_pitch_pct'] = float(r.roll_eff_pct), float(r.pitch_eff_pct)
        except Exception as err:  # noqa: BLE001
            out[f'{kind}_roll_pct'] = out[f'{kind}_pitch_pct'] = math.nan
            out[f'{kind}_error'] = f'{type(err).__name__}: {err}'[:300]
    return out


def _bounds(setup: ScoreSetup, plan, folder: pathlib.Path, client: Any) -> dict[tuple[float, float, int], dict]:
    """The bounds of every condition and seed of the plan: from the cache, the rest on the client."""
    folder.mkdir(parents=True, exist_ok=True)
    got: dict[tuple[float, float, int], dict] = {}
    todo = []
    seen = set()
    for r in plan.runs:
        s = r.scenario
        key = (s.depth_m, s.encounter_deg, s.seed)
        if key in seen or not setup.bounds:
            continue
        if setup.bound_seeds is not None and s.seed > min(plan.spec.seeds) + setup.bound_seeds - 1:
            continue
        seen.add(key)
        path = folder / f'{bound_key(s)}.json'
        if path.exists():
            data = json.loads(path.read_text())
            if all(f'{k}_roll_pct' in data for k in setup.bounds):
                got[key] = data
                continue
        todo.append((key, path, s))
    if todo:
        futs = {client.submit(compute_bounds, s.to_mapping(), list(setup.bounds), pure=False): (key, path)
                for key, path, s in todo}
        from distributed import as_completed

        for fut in as_completed(list(futs), loop=client.loop):
            key, path = futs[fut]
            try:
                data = fut.result()
            except Exception as err:  # noqa: BLE001
                data = {f'{k}_{a}_pct': math.nan for k in setup.bounds for a in ('roll', 'pitch')}
                data['error'] = repr(err)[:300]
            tmp = path.with_suffix('.tmp')
            tmp.write_text(json.dumps(data, indent=1))
            tmp.replace(path)
            got[key] = data
    return got


def _f(row: Mapping[str, str], key: str) -> float:
    try:
        return float(row.get(key, '') or 'nan')
    except ValueError:
        return math.nan


def _mean(vals: Sequence[float]) -> float:
    v = [x for x in vals if x == x]
    return math.fsum(v) / len(v) if v else math.nan


def scorecard(setup: ScoreSetup, plan, rows: Mapping[str, Mapping[str, str]],
              bounds: Mapping[tuple[float, float, int], Mapping[str, Any]]) -> list[dict[str, Any]]:
    """One record per condition (columns :data:`SCORE_COLUMNS`)."""
    out = []
    for depth, gam in setup.conditions:
        runs = [r for r in plan.runs if r.scenario.depth_m == depth and r.scenario.encounter_deg == gam]
        by_mode: dict[str, list[Mapping[str, str]]] = {}
        seeds_of: dict[str, list[int]] = {}
        for r in runs:
            row = rows.get(r.run_id)
            if row is None or row.get('status') != 'ok':
                continue
            m = r.scenario.mode.name.lower()
            by_mode.setdefault(m, []).append(row)
            seeds_of.setdefault(m, []).append(r.scenario.seed)
        main = 'off' if setup.law == 'off' else 'integrated'
        ctl = by_mode.get(main, [])
        off = by_mode.get('off', [])
        rec: dict[str, Any] = {'law': setup.law, 'preset': setup.preset, 'depth_m': depth, 'encounter_deg': gam,
                               'n_seeds': setup.seeds, 'n_ok': len(ctl),
                               'roll_var_off_deg2': _mean([_f(r, 'roll_var_deg2') for r in off]),
                               'pitch_var_off_deg2': _mean([_f(r, 'pitch_var_deg2') for r in off])}
        for axis in ('roll', 'pitch'):
            eff = [_f(r, f'{axis}_efficiency_pct') for r in ctl]
            m, lo, hi, _ = mean_ci(eff)
            rec[f'{axis}_eff_mean_pct'], rec[f'{axis}_eff_lo_pct'], rec[f'{axis}_eff_hi_pct'] = m, lo, hi
            if eff:
                i = min(range(len(eff)), key=lambda j: eff[j] if eff[j] == eff[j] else -math.inf)
                rec[f'worst_{axis}_seed'], rec[f'worst_{axis}_eff_pct'] = seeds_of[main][i], eff[i]
            else:
                rec[f'worst_{axis}_seed'], rec[f'worst_{axis}_eff_pct'] = '', math.nan
        bsel = [bounds[(depth, gam, s)] for s in sorted(set(seeds_of.get(main, []))) if (depth, gam, s) in bounds]
        rec['bounds_seeds'] = len(bsel)
        for kind in ('preview', 'causal'):
            for axis in ('roll', 'pitch'):
                b = _mean([float(x.get(f'{kind}_{axis}_pct', math.nan)) for x in bsel])
                rec[f'{kind}_{axis}_pct'] = b
                rec[f'gap_{kind}_{axis}_pts'] = b - rec[f'{axis}_eff_mean_pct']
        for col in ('fin_angle_rms_deg', 'fin_rate_rms_deg_s', 'fin_travel_deg_per_min', 'fin_reversals_per_min',
                    'fin_time_at_stops_pct'):
            rec[col] = _mean([_f(r, col) for r in ctl])
        for axis in ('roll', 'pitch'):
            means = [_f(r, f'{axis}_mean_deg') for r in ctl]
            rec[f'{axis}_mean_deg'] = _mean(means)
            good = [x for x in means if x == x]
            rec[f'{axis}_mean_max_abs_deg'] = max((abs(x) for x in good), default=math.nan)
        rec['beats_off_every_seed'] = (bool(ctl) and setup.law != 'off'
                                       and all(_f(r, 'roll_efficiency_pct') > 0 and _f(r, 'pitch_efficiency_pct') > 0
                                               for r in ctl))
        ro = by_mode.get('roll_only', [])
        rec['roll_only_roll_eff_pct'] = _mean([_f(r, 'roll_efficiency_pct') for r in ro])
        rec['roll_only_pitch_change_pct'] = -_mean([_f(r, 'pitch_efficiency_pct') for r in ro])
        out.append({c: rec.get(c, math.nan) for c in SCORE_COLUMNS})
    return out


def _cell(v: Any, fmt: str = '.1f') -> str:
    if isinstance(v, bool):
        return 'yes' if v else 'no'
    if isinstance(v, float):
        return '-' if v != v else format(v, fmt)
    return str(v)


def markdown(records: Sequence[Mapping[str, Any]]) -> str:
    """The scorecard as Markdown tables (efficiency and bounds; fin wear and attitude)."""
    if not records:
        return ''
    r0 = records[0]
    lines = [f'# Score: {r0["law"]} ({r0["preset"]} preset, {r0["n_seeds"]} seeds)', '',
             'Efficiency: mean [95 % CI] across seeds; bounds: mean over the seeds; gap = bound - law (points).', '',
             '| depth (m) | gamma (deg) | n | roll % | pitch % | preview roll / pitch % | causal roll / pitch % '
             '| gap preview roll / pitch | gap causal roll / pitch | worst seed roll / pitch | beats OFF every seed '
             '| roll-only: roll %, pitch change % |',
             '|---:|---:|---:|---|---|---|---|---|---|---|---|---|']
    for r in records:
        lines.append(
            f'| {r["depth_m"]:g} | {r["encounter_deg"]:g} | {r["n_ok"]} '
            f'| {_cell(r["roll_eff_mean_pct"])} [{_cell(r["roll_eff_lo_pct"])}, {_cell(r["roll_eff_hi_pct"])}] '
            f'| {_cell(r["pitch_eff_mean_pct"])} [{_cell(r["pitch_eff_lo_pct"])}, {_cell(r["pitch_eff_hi_pct"])}] '
            f'| {_cell(r["preview_roll_pct"])} / {_cell(r["preview_pitch_pct"])} '
            f'| {_cell(r["causal_roll_pct"])} / {_cell(r["causal_pitch_pct"])} '
            f'| {_cell(r["gap_preview_roll_pts"])} / {_cell(r["gap_preview_pitch_pts"])} '
            f'| {_cell(r["gap_causal_roll_pts"])} / {_cell(r["gap_causal_pitch_pts"])} '
            f'| {r["worst_roll_seed"]}: {_cell(r["worst_roll_eff_pct"])} / {r["worst_pitch_seed"]}: '
            f'{_cell(r["worst_pitch_eff_pct"])} | {_cell(r["beats_off_every_seed"])} '
            f'| {_cell(r["roll_only_roll_eff_pct"])}, {_cell(r["roll_only_pitch_change_pct"])} |')
    lines += ['', '| depth (m) | gamma (deg) | OFF var roll / pitch (deg^2) | fin angle rms (deg) | fin rate rms (deg/s) '
              '| travel (deg/min) | reversals (/min) | at the stops (%) | mean roll / pitch (deg) '
              '| largest abs mean roll / pitch (deg) |',
              '|---:|---:|---|---:|---:|---:|---:|---:|---|---|']
    for r in records:
        lines.append(
            f'| {r["depth_m"]:g} | {r["encounter_deg"]:g} | {_cell(r["roll_var_off_deg2"], ".4f")} / '
            f'{_cell(r["pitch_var_off_deg2"], ".4f")} | {_cell(r["fin_angle_rms_deg"], ".2f")} '
            f'| {_cell(r["fin_rate_rms_deg_s"])} | {_cell(r["fin_travel_deg_per_min"], ".0f")} '
            f'| {_cell(r["fin_reversals_per_min"], ".0f")} | {_cell(r["fin_time_at_stops_pct"], ".2f")} '
            f'| {_cell(r["roll_mean_deg"], ".3f")} / {_cell(r["pitch_mean_deg"], ".3f")} '
            f'| {_cell(r["roll_mean_max_abs_deg"], ".3f")} / {_cell(r["pitch_mean_max_abs_deg"], ".3f")} |')
    return '\n'.join(lines) + '\n'


def figure(records: Sequence[Mapping[str, Any]], path: pathlib.Path) -> pathlib.Path:
    """``score.png``: per condition the law's efficiency (95 % CI) against both bounds, roll and pitch."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    labels = [f'{r["depth_m"]:g} m\n{r["encounter_deg"]:g} deg' for r in records]
    x = list(range(len(records)))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, axis in zip(axes, ('roll', 'pitch')):
        m = [r[f'{axis}_eff_mean_pct'] for r in records]
        lo = [r[f'{axis}_eff_mean_pct'] - r[f'{axis}_eff_lo_pct'] if r[f'{axis}_eff_lo_pct'] == r[f'{axis}_eff_lo_pct']
              else 0.0 for r in records]
        hi = [r[f'{axis}_eff_hi_pct'] - r[f'{axis}_eff_mean_pct'] if r[f'{axis}_eff_hi_pct'] == r[f'{axis}_eff_hi_pct']
              else 0.0 for r in records]
        ax.bar(x, m, yerr=[lo, hi], color='tab:blue', alpha=0.7, capsize=3, label=f'{records[0]["law"]} (95 % CI)')
        ax.plot(x, [r[f'preview_{axis}_pct'] for r in records], 'v', color='tab:red', ms=9, label='preview bound')
        ax.plot(x, [r[f'causal_{axis}_pct'] for r in records], '^', color='tab:green', ms=9, label='causal bound')
        ax.set_xticks(x)
        ax.set_xticklabels(labels, fontsize=8)
        ax.set_title(f'{axis} efficiency')
        ax.set_ylim(min(-10.0, min((v for v in m if v == v), default=0.0) - 5.0), 105.0)
        ax.axhline(0.0, color='k', lw=0.5)
        ax.grid(axis='y', alpha=0.3)
    axes[0].set_ylabel('variance reduction (%)')
    axes[1].legend(fontsize=8, loc='lower left')
    fig.suptitle(f'{records[0]["law"]}, {records[0]["preset"]} preset, {records[0]["n_seeds"]} seeds')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_scorecard(records: Sequence[Mapping[str, Any]], out: pathlib.Path | str, *, plot: bool = True
                    ) -> list[pathlib.Path]:
    """Write ``score.csv``, ``score.md`` and (``plot``) ``score.png`` in ``out``."""
    import csv

    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with (out / 'score.csv').open('w', newline='') as fh:
        w = csv.DictWriter(fh, fieldnames=SCORE_COLUMNS, lineterminator='\n')
        w.writeheader()
        for r in records:
            w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})
    (out / 'score.md').write_text(markdown(records))
    paths = [out / 'score.csv', out / 'score.md']
    if plot and records:
        paths.append(figure(records, out / 'score.png'))
    return paths


def run_score(setup: ScoreSetup, out: pathlib.Path | str, client: Any, *, bounds_dir: pathlib.Path | str | None = None,
              progress: Callable[[Progress], None] | None = None, plot: bool = True) -> list[dict[str, Any]]:
    """Run (or resume) a score in ``out`` on the Dask ``client``; write and return the scorecard."""
    out = pathlib.Path(out)
    p = score_plan(setup)
    result = run_sweep(p, out, client, progress=progress)
    bounds = _bounds(setup, p, pathlib.Path(bounds_dir) if bounds_dir else out / 'bounds', client)
    records = scorecard(setup, p, result.rows, bounds)
    write_scorecard(records, out, plot=plot)
    return records


def leaderboard(dirs: Sequence[pathlib.Path | str]) -> str:
    """A Markdown leaderboard from several scores' ``score.csv`` (``DIR`` or ``DIR=LABEL``): per
    condition, each law's roll and pitch efficiency (mean [CI]), fin-rate rms, and the bounds."""
    import csv

    recs: list[dict[str, str]] = []
    for d in dirs:
        where, _, label = str(d).partition('=')  # DIR=LABEL names the row (e.g. a law's variant)
        path = pathlib.Path(where) / 'score.csv' if pathlib.Path(where).is_dir() else pathlib.Path(where)
        with path.open() as fh:
            rows = list(csv.DictReader(fh))
        for r in rows:
            if label:
                r['law'] = label
        recs += rows
    if not recs:
        return ''
    conds = list(dict.fromkeys((r['depth_m'], r['encounter_deg']) for r in recs))

    def num(r: Mapping[str, str], k: str, fmt: str = '.1f') -> str:
        try:
            v = float(r.get(k, 'nan'))
        except ValueError:
            return r.get(k, '')
        return '-' if v != v else format(v, fmt)

    lines = ['| depth (m) | gamma (deg) | law | seeds | roll % [95 % CI] | pitch % [95 % CI] | fin rate rms (deg/s) '
             '| at stops (%) | roll-only pitch change % | beats OFF every seed | preview roll / pitch % '
             '| causal roll / pitch % | OFF var roll / pitch (deg^2) |',
             '|---:|---:|---|---:|---|---|---:|---:|---:|---|---|---|---|']
    for c in conds:
        for r in (x for x in recs if (x['depth_m'], x['encounter_deg']) == c):
            lines.append(
                f'| {float(c[0]):g} | {float(c[1]):g} | {r["law"]} | {r["n_ok"]} '
                f'| {num(r, "roll_eff_mean_pct")} [{num(r, "roll_eff_lo_pct")}, {num(r, "roll_eff_hi_pct")}] '
                f'| {num(r, "pitch_eff_mean_pct")} [{num(r, "pitch_eff_lo_pct")}, {num(r, "pitch_eff_hi_pct")}] '
                f'| {num(r, "fin_rate_rms_deg_s")} | {num(r, "fin_time_at_stops_pct", ".2f")} '
                f'| {num(r, "roll_only_pitch_change_pct")} '
                f'| {"yes" if r.get("beats_off_every_seed") == "True" else ("-" if r["law"] == "off" else "no")} '
                f'| {num(r, "preview_roll_pct")} / {num(r, "preview_pitch_pct")} '
                f'| {num(r, "causal_roll_pct")} / {num(r, "causal_pitch_pct")} '
                f'| {num(r, "roll_var_off_deg2", ".4f")} / {num(r, "pitch_var_off_deg2", ".4f")} |')
    return '\n'.join(lines) + '\n'

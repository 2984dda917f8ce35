"""Report on recorded runs: roll/pitch statistics, efficiency, Tables II and III with 95 % CIs.

The report reads the bags the recorder writes (``docs/reference/bags.md``), complete or cut short,
and gives for each run the roll and pitch variance, standard deviation and significant
amplitude, the stabilisation efficiency against the uncontrolled (OFF) run of the same
condition and sea, and for a campaign the paper's Tables II and III, every number with a
95 % confidence interval. ``docs/explanation/analysis.md`` describes the method. The parts:

- the series of a bag: :mod:`auv_bag.series` (decoded with :mod:`auv_bag.cdr`);
- the scenario of a bag and its sources: :mod:`auv_sil.analysis.provenance`;
- statistics and confidence intervals: :mod:`auv_sil.sim.stats`;
- here: pairing runs with their OFF runs, the text tables and the report CSV.

The library never prints; errors are :class:`auv_sil.errors.ReportError` or
:class:`auv_sil.errors.BagError` with a one-line message naming the bag.
"""
from __future__ import annotations

import csv
import dataclasses
import math
import pathlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from auv_bag.series import RunData, load_run
from auv_bag.errors import BagError, NotABagError
from auv_sil.errors import ReportError
from auv_sil.analysis.provenance import bag_root, bag_scenario
from auv_sil.analysis.results import PAPER_TABLE_II, PAPER_TABLE_III
from auv_sil.sim.scenario import PAPER_DEPTHS_M, PAPER_ENCOUNTER_DEG, ControlMode, Scenario
from auv_sil.sim.stats import RunStats, VarianceCI, efficiency_ci, run_stats, variance_ci

__all__ = ['RunReport', 'analyse_run', 'CampaignReport', 'find_bags', 'build_report', 'format_runs',
           'format_tables_ci', 'write_report_csv', 'condition_key', 'condition_label', 'REPORT_COLUMNS']


# ---------------------------------------------------------------------- per run
@dataclass
class RunReport:
    """The report of one bag."""

    bag: pathlib.Path
    scenario: Scenario | None
    scenario_sources: list[str]
    transient_s: float
    stats: RunStats
    roll_var: VarianceCI  # deg^2
    pitch_var: VarianceCI  # deg^2
    truncated: bool
    lost_bytes: int
    t_end: float
    data: RunData
    notes: list[str] = field(default_factory=list)
    baseline: RunReport | None = None  # the matching OFF run
    roll_eff: tuple[float, float, float] | None = None  # (%, lo, hi)
    pitch_eff: tuple[float, float, float] | None = None

    @property
    def name(self) -> str:
        return bag_root(self.bag).name

    @property
    def mode(self) -> str:
        return self.scenario.mode.name if self.scenario is not None else '?'

    @property
    def ci_reliable(self) -> bool:
        return self.roll_var.reliable and self.pitch_var.reliable


def analyse_run(bag: pathlib.Path | str, *, transient_s: float | None = None,
                optional_topics: Iterable[str] = ()) -> RunReport:
    """Statistics and variance intervals of one bag (efficiency is set by :func:`build_report`).

    Raises BagError subclasses and ReportError (one line each).
    """
    path = pathlib.Path(bag)
    data = load_run(path, optional=optional_topics)
    info = bag_scenario(path, metadata=data.metadata, transient_s=transient_s)
    notes: list[str] = []
    if info.scenario is not None:
        transient = info.scenario.statistics_from_s
        if not info.transient_known:
            notes.append('statistics window start unknown (no results CSV or stored scenario): t >= 0 s used; '
                         'pass --transient')
    else:
        transient = 0.0 if transient_s is None else transient_s
        notes.append('scenario unknown (no .run/ parameters, results CSV or custom_data): no efficiency'
                     + ('' if transient_s is not None else '; statistics over t >= 0 s (pass --transient)'))
    if data.truncated:
        notes.append(f'bag truncated (not closed by the recorder; {data.lost_bytes} B lost at the cut): '
                     f'statistics cover t = {transient:g} .. {data.t_end:.3f} s only')
    if info.scenario is not None and not data.truncated and data.t_end + 1e-9 < info.scenario.duration_s:
        notes.append(f'record ends at t = {data.t_end:.3f} s, before the scenario duration '
                     f'{info.scenario.duration_s:g} s (run failed?)')
    if data.t_end < transient - 1e-12:
        what = 'is cut short at' if data.truncated else 'ends at'
        raise ReportError(f'{path}: the record {what} t = {data.t_end:.3f} s, before the statistics window '
                          f'(t >= {transient:g} s) starts')
    stats = run_stats(data.t, data.phi, data.theta, transient)
    mask = data.t >= transient - 1e-12
    deg2 = math.degrees(1.0) ** 2
    roll_ci = variance_ci(data.phi[mask], scale=deg2)
    pitch_ci = variance_ci(data.theta[mask], scale=deg2)
    if not (roll_ci.reliable and pitch_ci.reliable):
        notes.append('record short for its correlation time: the autocorrelation window reached its end, '
                     'the 95 % intervals are indicative only')
    return RunReport(bag=path, scenario=info.scenario, scenario_sources=info.sources, transient_s=transient,
                     stats=stats, roll_var=roll_ci, pitch_var=pitch_ci, truncated=data.truncated,
                     lost_bytes=data.lost_bytes, t_end=data.t_end, data=data, notes=notes)


# ---------------------------------------------------------------------- campaign
def _is_bag_dir(path: pathlib.Path) -> bool:
    return path.is_dir() and not path.name.endswith('.run') and (
        (path / 'metadata.yaml').is_file() or any(path.glob('*.mcap')))


def find_bags(paths: Sequence[pathlib.Path | str]) -> list[pathlib.Path]:
    """Bags named by ``paths``: a bag directory, an .mcap file, or a folder of bags (a campaign).

    Raises NotABagError for a path that does not exist or a folder with no bag.
    """
    out: list[pathlib.Path] = []
    for p in map(pathlib.Path, paths):
        if not p.exists():
            raise NotABagError(f'{p}: no such file or directory')
        if p.is_file() or _is_bag_dir(p):
            out.append(p)
            continue
        inner = sorted(q for q in p.iterdir() if _is_bag_dir(q))
        if not inner:
            raise NotABagError(f'{p}: folder holds no bag (no sub-folder with metadata.yaml or .mcap, no .mcap)')
        out.extend(inner)
    return out


def condition_key(s: Scenario) -> Scenario:
    """Runs with equal keys are the same condition and sea, differing only in the mode."""
    return dataclasses.replace(s, mode=ControlMode.OFF)


def condition_label(s: Scenario) -> str:
    """File-name-safe label of a condition without its mode, e.g. ``d05_g090_ff_s1``."""
    label = s.label.replace(f'_{s.mode.name.lower()}', '')
    return label


@dataclass
class CampaignReport:
    """Reports of several bags with efficiencies filled, and the problems met."""

    runs: list[RunReport]
    errors: list[str]  # one line per bag that could not be reported
    truncated: list[RunReport]

    @property
    def ok(self) -> bool:
        return not self.errors and not self.truncated


def build_report(paths: Sequence[pathlib.Path | str], *, transient_s: float | None = None,
                 optional_topics: Iterable[str] = ()) -> CampaignReport:
    """Analyse every bag of ``paths`` and pair each run with its OFF run.

    A bag that cannot be read gives one line in ``errors`` (the others are reported);
    a truncated bag is reported up to its cut and listed in ``truncated``. Raises
    NotABagError only if ``paths`` names no bag at all.
    """
    bags = find_bags(paths)
    runs: list[RunReport] = []
    errors: list[str] = []
    optional_topics = list(optional_topics)
    for bag in bags:
        try:
            runs.append(analyse_run(bag, transient_s=transient_s, optional_topics=optional_topics))
        except (BagError, ReportError) as err:
            errors.append(str(err))
    offs: dict[Scenario, list[RunReport]] = {}
    for r in runs:
        if r.scenario is not None and r.scenario.mode is ControlMode.OFF:
            offs.setdefault(condition_key(r.scenario), []).append(r)
    for r in runs:
        if r.scenario is None:
            continue
        cands = offs.get(condition_key(r.scenario), [])
        if not cands:
            if r.scenario.mode is not ControlMode.OFF:
                r.notes.append('no OFF run of the same condition and sea among the bags: no efficiency')
            continue
        same_folder = [c for c in cands if bag_root(c.bag).parent == bag_root(r.bag).parent]
        base = (same_folder or cands)[0]
        if len(cands) > 1 and r.scenario.mode is not ControlMode.OFF:
            r.notes.append(f'{len(cands)} OFF runs match; efficiency against {base.name}')
        r.baseline = base
        r.roll_eff = efficiency_ci(r.roll_var, base.roll_var)
        r.pitch_eff = efficiency_ci(r.pitch_var, base.pitch_var)
        if base.truncated and base is not r:
            r.notes.append(f'its OFF run {base.name} is truncated')
    return CampaignReport(runs=runs, errors=errors, truncated=[r for r in runs if r.truncated])


# ---------------------------------------------------------------------- text and CSV
def _ci(v: float, lo: float, hi: float, fmt: str) -> str:
    if v is None or not math.isfinite(v):
        return '-'
    return f'{v:{fmt}} [{lo:{fmt}}, {hi:{fmt}}]'


def format_runs(rep: CampaignReport) -> str:
    """Per-run lines: variance [95 % CI], std, significant amplitude, efficiency [95 % CI]."""
    lines = ['Runs: variance (deg^2) [95 % CI], std (deg), significant amplitude 2 sigma (deg), '
             'efficiency against the OFF run (%) [95 % CI]']
    for r in rep.runs:
        s = r.stats
        head = (f'{r.name}: mode {r.mode.lower()}, t >= {r.transient_s:g} s, {s.n_samples} samples '
                f'over {s.window_s:.3f} s' + (' [TRUNCATED]' if r.truncated else ''))
        if r.scenario_sources:
            head += f'; scenario from {", ".join(r.scenario_sources)}'
        lines.append(head)
        for axis, var, std, amp, eff in (('roll ', r.roll_var, s.roll_std_deg, s.roll_sig_amp_deg, r.roll_eff),
                                         ('pitch', r.pitch_var, s.pitch_std_deg, s.pitch_sig_amp_deg, r.pitch_eff)):
            text = (f'  {axis}: var {_ci(var.value, var.lo, var.hi, ".5g")}  std {std:.5g}  sig.amp {amp:.5g}'
                    f'  n_eff {var.nu:.1f}')
            if eff is not None and r.baseline is not r:
                text += f'  eff {_ci(*eff, ".2f")} vs {r.baseline.name}'
            lines.append(text)
        for note in r.notes:
            lines.append(f'  note: {note}')
    return '\n'.join(lines)


def _sea_groups(runs: Sequence[RunReport]) -> dict[tuple, list[RunReport]]:
    """Runs grouped by everything but depth, encounter angle and mode (one table set each)."""
    groups: dict[tuple, list[RunReport]] = {}
    for r in runs:
        if r.scenario is None:
            continue
        s = r.scenario
        key = (s.disturbance.name.lower(), s.seed, s.H13, s.T1, s.n_components, s.duration_s, s.statistics_from_s,
               s.control_rate_hz, s.actuator.name.lower(), s.moment_arms.name.lower(), s.speed)
        groups.setdefault(key, []).append(r)
    return groups


def format_tables_ci(rep: CampaignReport) -> str:
    """Tables II (roll) and III (pitch), ours with 95 % CIs beside the paper's, per sea group."""
    lines: list[str] = []
    for key, runs in _sea_groups(rep.runs).items():
        by = {(r.scenario.encounter_deg, r.scenario.depth_m, r.scenario.mode.name): r for r in runs}
        dist, seed, h13, _, _, dur, tr = key[:7]
        for table, axis, paper in (('TABLE II  ROLL STABILIZATION EFFECT', 'roll', PAPER_TABLE_II),
                                   ('TABLE III  PITCH STABILIZATION EFFECT', 'pitch', PAPER_TABLE_III)):
            lines.append('')
            lines.append(f'{table}  (ours [95 % CI] | paper; variance deg^2, efficiency %)  disturbance {dist}, '
                         f'seed {seed}, H1/3 {h13:g} m, record {dur:g} s, statistics from {tr:g} s')
            lines.append(f'{"gamma":>5} {"depth":>5} | {"var off":>24} {"paper":>6} | {"var roll-only":>24} '
                         f'{"paper":>6} {"eff roll-only":>22} {"paper":>6} | {"var integrated":>24} {"paper":>6} '
                         f'{"eff integrated":>22} {"paper":>6}')
            for g in PAPER_ENCOUNTER_DEG:
                for d in PAPER_DEPTHS_M:
                    cells = [by.get((g, d, m)) for m in ('OFF', 'ROLL_ONLY', 'INTEGRATED')]
                    if not any(cells):
                        continue
                    p = paper.get((g, d), (None,) * 5)

                    def var(r: RunReport | None) -> str:
                        if r is None:
                            return '-'.rjust(24)
                        v = getattr(r, f'{axis}_var')
                        return f'{v.value:.4g} [{v.lo:.3g}, {v.hi:.3g}]'.rjust(24)

                    def eff(r: RunReport | None) -> str:
                        e = getattr(r, f'{axis}_eff') if r is not None else None
                        return (_ci(*e, '.2f') if e is not None else '-').rjust(22)

                    def pv(v: float | None) -> str:
                        return ('-' if v is None else f'{v:.2f}').rjust(6)

                    off, ro, it = cells
                    lines.append(f'{g:5.0f} {d:4.0f}m | {var(off)} {pv(p[0])} | {var(ro)} {pv(p[1])} {eff(ro)} '
                                 f'{pv(p[2])} | {var(it)} {pv(p[3])} {eff(it)} {pv(p[4])}')
    return '\n'.join(lines)


REPORT_COLUMNS = ['bag', 'depth_m', 'encounter_deg', 'mode', 'disturbance', 'seed', 'transient_s', 't_end_s',
                  'truncated', 'n_samples', 'roll_var_deg2', 'roll_var_lo', 'roll_var_hi', 'roll_nu',
                  'pitch_var_deg2', 'pitch_var_lo', 'pitch_var_hi', 'pitch_nu', 'roll_std_deg', 'pitch_std_deg',
                  'roll_sig_amp_deg', 'pitch_sig_amp_deg', 'roll_efficiency_pct', 'roll_eff_lo', 'roll_eff_hi',
                  'pitch_efficiency_pct', 'pitch_eff_lo', 'pitch_eff_hi', 'baseline', 'ci_reliable', 'notes']


def write_report_csv(path: pathlib.Path, rep: CampaignReport) -> None:
    """One row per run with every number of the report (CSV, atomically replaced)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + '.tmp')
    nan = float('nan')
    with tmp.open('w', newline='') as fh:
        w = csv.DictWriter(fh, fieldnames=REPORT_COLUMNS)
        w.writeheader()
        for r in rep.runs:
            s = r.scenario
            re_, pe_ = r.roll_eff or (nan,) * 3, r.pitch_eff or (nan,) * 3
            w.writerow({
                'bag': str(r.bag), 'depth_m': s.depth_m if s else '', 'encounter_deg': s.encounter_deg if s else '',
                'mode': s.mode.name.lower() if s else '', 'disturbance': s.disturbance.name.lower() if s else '',
                'seed': s.seed if s else '', 'transient_s': r.transient_s, 't_end_s': r.t_end,
                'truncated': r.truncated, 'n_samples': r.stats.n_samples,
                'roll_var_deg2': repr(r.roll_var.value), 'roll_var_lo': repr(r.roll_var.lo),
                'roll_var_hi': repr(r.roll_var.hi), 'roll_nu': repr(r.roll_var.nu),
                'pitch_var_deg2': repr(r.pitch_var.value), 'pitch_var_lo': repr(r.pitch_var.lo),
                'pitch_var_hi': repr(r.pitch_var.hi), 'pitch_nu': repr(r.pitch_var.nu),
                'roll_std_deg': repr(r.stats.roll_std_deg), 'pitch_std_deg': repr(r.stats.pitch_std_deg),
                'roll_sig_amp_deg': repr(r.stats.roll_sig_amp_deg),
                'pitch_sig_amp_deg': repr(r.stats.pitch_sig_amp_deg),
                'roll_efficiency_pct': repr(re_[0]), 'roll_eff_lo': repr(re_[1]), 'roll_eff_hi': repr(re_[2]),
                'pitch_efficiency_pct': repr(pe_[0]), 'pitch_eff_lo': repr(pe_[1]), 'pitch_eff_hi': repr(pe_[2]),
                'baseline': r.baseline.name if r.baseline is not None else '', 'ci_reliable': r.ci_reliable,
                'notes': ' | '.join(r.notes)})
    tmp.replace(path)

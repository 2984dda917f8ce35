"""Made-up rows of a sweep's runs.csv, for tests of the summary and the table (no engine)."""
from __future__ import annotations


def synthetic_rows(p, seed_spread: float = 0.1) -> dict[str, dict[str, str]]:
    """Made-up ok rows: OFF variance 10 + case index + heading/100 + seed spread; the
    controlled variance a case-dependent fraction of it; efficiencies against the OFF row."""
    cases = [c.name for c in p.spec.case_list()]
    rows: dict[str, dict[str, str]] = {}
    for b in p.batches:
        for r in b.runs:
            s = r.scenario
            off_var = 10.0 + cases.index(r.case) + s.encounter_deg / 100.0 + seed_spread * s.seed
            frac = 1.0 if r is b.off else 0.1 * (1 + cases.index(r.case))
            rec = {'status': 'ok', 'roll_var_deg2': repr(frac * off_var), 'pitch_var_deg2': repr(frac * off_var / 2),
                   'wall_s': '1.0'}
            eff = 100.0 * (1.0 - frac)
            rec['roll_efficiency_pct'] = rec['pitch_efficiency_pct'] = repr(eff + s.seed)
            rows[r.run_id] = rec
    return rows

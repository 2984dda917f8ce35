"""The paper's experiment in-process: what the grid must show, and that it is deterministic.

One module-scoped run of the 18-run grid (2 depths x 3 encounter angles x 3 modes) in the
paper's feedforward mode, with the Scenario defaults (``model_terms = full``,
``depth_reference = nominal``: the paper's inversion with the v, w terms and its fixed
depth), feeds the assertions. The documented full-length figures (200 s, statistics from
50 s) are in docs/explanation/results.md section 12.2.

Record length. The grid here is shortened to 30 s with statistics from 10 s (about 25 s
of both cores instead of 170-200 s for the full length). A run of T seconds is exactly the
first T seconds of a longer run (same sea, deterministic loop), so every window was checked
on the records of one 200 s grid (seed 1). Smallest INTEGRATED roll / pitch efficiency over
the six conditions and largest ROLL_ONLY pitch change:

    record, statistics from   20 s, 5 s   30 s, 10 s   40 s, 10 s   60 s, 20 s   100 s, 30 s   200 s, 50 s
    INTEGRATED roll eff.       97.5 %      94.3 %       95.8 %       93.2 %       94.7 %        94.2 %
    INTEGRATED pitch eff.      99.4 %      99.6 %       99.6 %       99.7 %       99.6 %        99.6 %
    |ROLL_ONLY pitch change|   1.5 %       1.4 %        0.8 %        0.2 %        0.04 %        0.8 %

The assertions (efficiency > 0, change within 10 %) hold with wide margins at every length;
30 s from 10 s is the shortest whose window starts after the roll has forgotten its start
(10-20 s, docs/explanation/results.md 11.1) and the closed loop has settled (poles 1.3-3.3 s).
"""
from __future__ import annotations

import dataclasses

import pytest

from auv_sil.sim import engine
from auv_sil.sweeps.experiment import paper_scenarios, run_experiment
from auv_sil.analysis.results import format_tables
from auv_sil.sim.scenario import DepthReference, Disturbance, ModelTerms, Scenario, core_params

BASE = Scenario.from_mapping({'duration_s': 30.0, 'transient_s': 10.0, 'seed': 1})
CONDITIONS = [(d, g) for d in (5.0, 10.0) for g in (45.0, 90.0, 135.0)]


@pytest.fixture(scope='module')
def grid():
    assert BASE.model_terms is ModelTerms.FULL and BASE.depth_reference is DepthReference.NOMINAL
    rows, _ = run_experiment(paper_scenarios(BASE, [Disturbance.FEEDFORWARD]), jobs=2)
    by = {(r.scenario.depth_m, r.scenario.encounter_deg, r.scenario.mode.name): r for r in rows}
    assert len(by) == 18
    return rows, by


def test_scenario_defaults_are_the_papers_experiment_and_reach_the_cores():
    s = Scenario()
    assert s.model_terms is ModelTerms.FULL and s.depth_reference is DepthReference.NOMINAL
    for depth in (5.0, 10.0):
        p = core_params(dataclasses.replace(s, depth_m=depth))
        assert p.controller.model_terms is ModelTerms.FULL
        assert p.waves.depth_reference is DepthReference.NOMINAL and p.waves.nominal_depth == depth
    other = Scenario.from_mapping({'model_terms': 'measured', 'depth_reference': 'actual'})
    p = core_params(other)
    assert p.controller.model_terms is ModelTerms.MEASURED
    assert p.waves.depth_reference is DepthReference.ACTUAL
    # the paper's configuration has no suffix; other options name themselves (distinct bag names)
    assert other.label == s.label + '_measured_actual'


def test_integrated_reduces_both_roll_and_pitch_in_all_six_conditions(grid, record_property):
    _, by = grid
    msg = 'INTEGRATED (roll, pitch) efficiency %: ' + ', '.join(
        f'{d:g} m {g:g} deg: ({by[(d, g, "INTEGRATED")].roll_efficiency_pct:.2f}, '
        f'{by[(d, g, "INTEGRATED")].pitch_efficiency_pct:.2f})' for d, g in CONDITIONS)
    record_property('integrated_efficiencies', msg)
    for d, g in CONDITIONS:
        off, it = by[(d, g, 'OFF')].stats, by[(d, g, 'INTEGRATED')].stats
        assert it.roll_var_deg2 < off.roll_var_deg2, (d, g, msg)
        assert it.pitch_var_deg2 < off.pitch_var_deg2, (d, g, msg)
    print(msg)


def test_roll_only_leaves_pitch_within_10_percent(grid):
    _, by = grid
    for d, g in CONDITIONS:
        off = by[(d, g, 'OFF')].stats.pitch_var_deg2
        ro = by[(d, g, 'ROLL_ONLY')].stats.pitch_var_deg2
        assert abs(ro / off - 1.0) <= 0.10, (d, g, ro, off)


def test_measured_terms_are_still_selectable_and_fail_as_documented(grid):
    """MEASURED (IMU inputs only) runs and gives the documented result on the coupled plant:
    roll worse than uncontrolled (docs/explanation/controller_findings.md), where FULL removes most of it."""
    _, by = grid
    key = (5.0, 90.0, 'INTEGRATED')
    full = by[key]
    measured = engine.run(full.scenario.replace(model_terms='measured'))
    assert measured.scenario.model_terms is ModelTerms.MEASURED
    off = by[(5.0, 90.0, 'OFF')].stats.roll_var_deg2
    assert measured.stats.roll_var_deg2 != full.stats.roll_var_deg2
    assert measured.stats.roll_var_deg2 > 2.0 * off, (measured.stats.roll_var_deg2, off)
    assert full.stats.roll_var_deg2 < 0.1 * off, (full.stats.roll_var_deg2, off)


def test_actual_depth_reference_is_selectable_and_changes_the_loads(grid):
    _, by = grid
    nominal = by[(5.0, 90.0, 'OFF')]
    actual = engine.run(nominal.scenario.replace(depth_reference='actual'))
    assert actual.scenario.depth_reference is DepthReference.ACTUAL
    assert actual.stats.roll_var_deg2 != nominal.stats.roll_var_deg2


def test_efficiencies_are_filled_against_the_matching_off_run(grid):
    rows, by = grid
    for r in rows:
        off = by[(r.scenario.depth_m, r.scenario.encounter_deg, 'OFF')]
        expected = 100.0 * (off.stats.roll_var_deg2 - r.stats.roll_var_deg2) / off.stats.roll_var_deg2
        assert r.roll_efficiency_pct == pytest.approx(expected, rel=1e-12)
    text = format_tables(rows)
    assert 'TABLE II' in text and 'TABLE III' in text and '98.94' in text  # the paper's column


def test_same_seed_gives_bit_identical_results(grid):
    """Re-running a scenario, alone and in another worker layout, reproduces every number."""
    _, by = grid
    for key in ((5.0, 90.0, 'INTEGRATED'), (10.0, 45.0, 'ROLL_ONLY')):
        first = by[key]
        again = engine.run(first.scenario)
        assert again.stats == first.stats  # dataclass equality: every float bit-identical
    rows1, _ = run_experiment([by[(5.0, 135.0, 'OFF')].scenario, by[(5.0, 135.0, 'INTEGRATED')].scenario], jobs=1)
    assert [r.stats for r in rows1] == [by[(5.0, 135.0, 'OFF')].stats, by[(5.0, 135.0, 'INTEGRATED')].stats]


def test_different_seeds_give_different_seas():
    a = engine.run(dataclasses.replace(BASE, duration_s=20.0, transient_s=5.0, mode=BASE.mode.OFF))
    b = engine.run(dataclasses.replace(BASE, duration_s=20.0, transient_s=5.0, mode=BASE.mode.OFF, seed=2))
    assert a.stats.roll_var_deg2 != b.stats.roll_var_deg2

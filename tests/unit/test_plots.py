"""Tests of the plots (auv_sil.analysis.plots): figures, PNGs of the stated size, the data behind each plot.

Each ``*_data`` function computes the arrays a plot draws; they are asserted against the
input (degrees, thinning) and against analytic values (ITTC spectrum moment m0 = H13^2/16 at
any encounter angle, Welch integral = record variance). Each ``plot_*`` function returns a
matplotlib Figure (nothing written) whose lines are those arrays; ``save_figure`` writes it,
and the PNG header gives the size.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from matplotlib.figure import Figure

from auv_sil.analysis.plots import (DEFAULT_SIZE_PX, attitude_data, controller_data, efficiency_data,
                                    encounter_spectrum, fins_data, plot_attitude_condition, plot_controller,
                                    plot_efficiency, plot_fins, plot_waves, png_size, report_plots, save_figure,
                                    waves_data, welch_spectrum)


def _is_png(path, size=DEFAULT_SIZE_PX):
    assert path.is_file() and path.stat().st_size > 10_000
    assert png_size(path) == size


def _saved(fig, path, size=DEFAULT_SIZE_PX):
    """A plot function's result is a Figure that has written nothing; saved, it is a PNG of ``size``."""
    assert isinstance(fig, Figure)
    assert not path.exists()
    assert save_figure(fig, path) == path
    _is_png(path, size)


def test_attitude_plot_overlays_the_modes(tmp_path):
    t = np.arange(0.0, 10.0, 0.001)
    runs = {m: (t, math.radians(a) * np.sin(t), math.radians(a / 2) * np.cos(t))
            for m, a in (('OFF', 10.0), ('ROLL_ONLY', 2.0), ('INTEGRATED', 1.0))}
    fig = plot_attitude_condition(runs, max_points=2000)
    _saved(fig, tmp_path / 'att.png')
    data = attitude_data(runs, max_points=2000)
    ax_r, ax_p = fig.axes
    assert [line.get_label() for line in ax_r.lines] == ['off', 'roll-only', 'integrated']
    for i, (m, a) in enumerate((('OFF', 10.0), ('ROLL_ONLY', 2.0), ('INTEGRATED', 1.0))):
        assert data[f't_{m}'].size == 2000  # 10000 samples thinned by 5
        np.testing.assert_allclose(data[f'roll_deg_{m}'], a * np.sin(t[::5]), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(data[f'pitch_deg_{m}'], a / 2 * np.cos(t[::5]), rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(ax_r.lines[i].get_ydata(), data[f'roll_deg_{m}'])
        np.testing.assert_array_equal(ax_p.lines[i].get_xydata()[:, 0], data[f't_{m}'])


def test_fin_plot_against_limits(tmp_path):
    t = np.arange(0.0, 2.0, 0.01)
    alpha = np.outer(np.sin(np.pi * t), [0.1, 0.2, 0.3, 0.4])
    omega = np.outer(np.pi * np.cos(np.pi * t), [0.1, 0.2, 0.3, 0.4])
    kw = dict(angle_max=math.radians(20.0), rate_max=math.radians(60.0), rate_cmd=(t, omega))
    fig = plot_fins(t, alpha, omega, size_px=(800, 600), **kw)
    _saved(fig, tmp_path / 'fins.png', (800, 600))
    data = fins_data(t, alpha, omega, **kw)
    assert data['angle_limit_deg'] == pytest.approx(20.0) and data['rate_limit_deg_s'] == pytest.approx(60.0)
    np.testing.assert_allclose(data['max_abs_angle_deg'], np.degrees([0.1, 0.2, 0.3, 0.4]), rtol=1e-3)
    np.testing.assert_allclose(data['max_abs_rate_deg_s'], np.degrees(np.pi * np.array([0.1, 0.2, 0.3, 0.4])),
                               rtol=1e-12)
    np.testing.assert_allclose(data['rate_cmd_deg_s'], np.degrees(omega))
    assert data['angle_deg'].shape == (200, 4)
    ax_a, ax_w = fig.axes
    for i in range(4):  # the first four lines of each axes are the fins
        np.testing.assert_array_equal(ax_a.lines[i].get_ydata(), data['angle_deg'][:, i])
        np.testing.assert_array_equal(ax_w.lines[i].get_ydata(), data['rate_deg_s'][:, i])


def test_controller_plot(tmp_path):
    t = np.linspace(0.0, 1.0, 101)
    fig = plot_controller(t, np.sin(t), -np.sin(t), 0.04 + t, 0.01 + 2 * t)
    _saved(fig, tmp_path / 'ctl.png')
    data = controller_data(t, np.sin(t), -np.sin(t), 0.04 + t, 0.01 + 2 * t)
    np.testing.assert_array_equal(data['eps2'], 0.01 + 2 * t)
    np.testing.assert_array_equal(data['s2'], -np.sin(t))
    np.testing.assert_array_equal(fig.axes[1].lines[1].get_ydata(), 0.01 + 2 * t)


@pytest.mark.parametrize('gamma', [45.0, 90.0, 135.0, 0.0])
def test_encounter_spectrum_keeps_the_energy(gamma):
    """The ITTC spectrum mapped to encounter frequency keeps m0 = H13^2/16 (folded or not)."""
    from auv_waves.spectrum import ittc_spectrum
    H, T1 = 1.0, 3.86
    edges = np.linspace(0.0, 40.0, 4001)
    s_e = encounter_spectrum(edges, H, T1, 1.832, gamma)
    assert np.sum(s_e * np.diff(edges)) == pytest.approx(H ** 2 / 16.0, rel=2e-3)
    if gamma == 90.0:  # no Doppler shift: the spectrum itself
        c = 0.5 * (edges[1:] + edges[:-1])
        peak = ittc_spectrum(c, H, T1).max()
        np.testing.assert_allclose(s_e, ittc_spectrum(c, H, T1), atol=5e-3 * peak)


def test_wave_plot_welch_against_ittc(tmp_path):
    """A 1200 s record of the bench's seeded ITTC sea at a fixed point (beam seas, so no
    Doppler shift): the Welch integral is the record's variance, near m0 = H13^2/16, and
    the spectra peak at the same frequency."""
    from auv_waves.sea import irregular_sea
    from auv_waves.spectrum import energy_band
    H, T1 = 1.0, 3.86
    lo, hi = energy_band(T1)
    sea = irregular_sea(H, T1, 100, lo, hi, seed=1)
    t = np.arange(0.0, 1200.0, 0.1)
    zeta = sea.amplitude @ np.cos(np.outer(sea.omega, t) + sea.phase[:, None])
    kw = dict(H13=H, T1=T1, speed=1.832, encounter_deg=90.0)
    fig = plot_waves(t, zeta, **kw)
    _saved(fig, tmp_path / 'waves.png')
    d = waves_data(t, zeta, **kw)
    np.testing.assert_array_equal(fig.axes[1].lines[0].get_ydata(), d['S_welch'])
    np.testing.assert_array_equal(fig.axes[1].lines[1].get_ydata(), d['S_ittc_encounter'])
    assert d['m0_welch'] == pytest.approx(d['var_elevation'], rel=0.02)
    assert d['var_elevation'] == pytest.approx(H ** 2 / 16.0, rel=0.15)
    assert d['m0_ittc'] == pytest.approx(1.0 / 16.0)
    w_peak = d['omega'][np.argmax(d['S_welch'])]
    w_peak_ittc = d['omega_ittc'][np.argmax(d['S_ittc_encounter'])]
    assert w_peak == pytest.approx(w_peak_ittc, abs=0.2)
    omega, s = welch_spectrum(t, zeta)
    np.testing.assert_array_equal(omega, d['omega'])
    np.testing.assert_array_equal(s, d['S_welch'])


def test_efficiency_bars_with_error_bars(tmp_path):
    labels = ['g45 d5', 'g90 d5']
    ours = {'roll, integrated': [(98.0, 97.0, 98.5), None],
            'pitch, integrated': [(90.0, 85.0, 93.0), (80.0, 70.0, 88.0)]}
    paper = {'roll, integrated': [98.67, 98.04], 'pitch, integrated': [90.57, None]}
    fig = plot_efficiency(labels, ours, paper)
    _saved(fig, tmp_path / 'eff.png')
    data = efficiency_data(labels, ours, paper)
    np.testing.assert_array_equal(data['roll, integrated/ours'], [98.0, np.nan])
    np.testing.assert_array_equal(data['pitch, integrated/lo'], [85.0, 70.0])
    np.testing.assert_array_equal(data['pitch, integrated/paper'], [90.57, np.nan])
    assert data['labels'] == labels
    assert len(fig.axes) == 2
    from matplotlib.container import BarContainer
    bars = [c for c in fig.axes[1].containers if isinstance(c, BarContainer)]
    assert [r.get_height() for r in bars[0]] == [90.0, 80.0]  # ours, pitch
    assert [r.get_height() for r in bars[1]] == [90.57, 0.0]  # the paper's (NaN drawn as 0)


def test_report_plots_beside_the_bags(tmp_path):
    """The report's plots of a three-mode sinusoid campaign land beside its bags."""
    from support.sine_bags import AMPS, sine_scenario, write_sine_bag

    from auv_sil.analysis.plots import PLOT_TOPICS
    from auv_sil.analysis.report import build_report

    for mode, (ra, pa) in AMPS.items():
        s = sine_scenario(mode)
        write_sine_bag(tmp_path / s.label, roll_amp_deg=ra, pitch_amp_deg=pa, scenario=s, extra_topics=True,
                       duration=4.0, dt=0.02)
    rep = build_report([tmp_path], optional_topics=PLOT_TOPICS)
    plots, notes = report_plots(rep, size_px=(600, 400))
    assert notes == []
    names = sorted(p.path.name for p in plots)
    assert 'attitude_d05_g090_ff_s1.png' in names and 'efficiency_feedforward_s1.png' in names
    assert sum(n.endswith('.fins.png') for n in names) == 3
    for p in plots:
        assert p.path.parent == tmp_path
        assert p.path.stat().st_size > 5_000 and png_size(p.path) == (600, 400)
    att = next(p for p in plots if p.path.name.startswith('attitude_'))
    t = att.data['t_OFF']
    np.testing.assert_allclose(att.data['roll_deg_OFF'], 10.0 * np.sin(np.pi * t), atol=1e-9)
    eff = next(p for p in plots if p.path.name.startswith('efficiency_'))
    assert eff.data['roll, integrated/ours'][0] == pytest.approx(99.0, rel=1e-6)  # 1 - 1^2/10^2
    assert eff.data['roll, integrated/paper'][0] == pytest.approx(98.04)  # gamma 90, depth 5

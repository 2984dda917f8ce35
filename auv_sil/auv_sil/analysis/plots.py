"""Plots of recorded runs: matplotlib figures (headless Agg canvas, no pyplot state).

Computing is separate from drawing. Each ``*_data`` function computes the arrays a plot
shows (a dict; tests assert on it); each ``plot_*`` function draws one
:class:`matplotlib.figure.Figure` of ``size_px`` (width, height) pixels from them and
returns it, without writing anything. :func:`save_figure` writes a figure as a PNG of
exactly that size (the CLI and :func:`report_plots` do). Long records are thinned by a
whole stride to at most ``max_points`` samples per line before drawing (the data holds the
thinned arrays). Angles in degrees, rates in deg/s, time in s (sim time).

- :func:`plot_attitude_condition`: roll and pitch of one condition, off / roll-only /
  integrated overlaid (the paper's Figs 7-30 on one sheet);
- :func:`plot_fins`: fin angles and rates against the actuator's limits;
- :func:`plot_controller`: sliding surfaces s1, s2 [36], [43] and adaptive gains eps1, eps2 [30-33];
- :func:`plot_waves`: wave elevation at the vehicle and its Welch spectrum against the ITTC
  spectrum [8] mapped to encounter frequency;
- :func:`plot_efficiency`: efficiencies with their 95 % intervals beside the paper's Tables II, III;
- :func:`report_plots`: all of the above for a :class:`auv_sil.analysis.report.CampaignReport`,
  saved beside the bags (each a :class:`Plot`: the file and its data).
"""
from __future__ import annotations

import math
import pathlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ['Plot', 'DEFAULT_SIZE_PX', 'plot_attitude_condition', 'plot_fins', 'plot_controller', 'plot_waves',
           'plot_efficiency', 'attitude_data', 'fins_data', 'controller_data', 'waves_data', 'efficiency_data',
           'new_figure', 'save_figure', 'encounter_spectrum', 'welch_spectrum', 'png_size', 'report_plots',
           'PLOT_TOPICS']

DEFAULT_SIZE_PX = (1200, 800)  # (width, height) of every PNG (px)
_DPI = 100
MODE_STYLE = {'OFF': ('off', 'tab:gray'), 'ROLL_ONLY': ('roll-only', 'tab:orange'),
              'INTEGRATED': ('integrated', 'tab:blue')}


@dataclass
class Plot:
    """A PNG written by :func:`report_plots` and the arrays drawn on it (the ``*_data`` dict)."""

    path: pathlib.Path
    data: dict[str, Any] = field(default_factory=dict)


def png_size(path: pathlib.Path | str) -> tuple[int, int]:
    """(width, height) in px from a PNG's IHDR chunk; ValueError if not a PNG."""
    head = pathlib.Path(path).read_bytes()[:24]
    if head[:8] != b'\x89PNG\r\n\x1a\n' or head[12:16] != b'IHDR':
        raise ValueError(f'{path}: not a PNG file')
    return int.from_bytes(head[16:20], 'big'), int.from_bytes(head[20:24], 'big')


def new_figure(size_px: tuple[int, int]) -> Figure:
    """An empty figure of ``size_px`` (width, height) px on a headless Agg canvas (no pyplot)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(size_px[0] / _DPI, size_px[1] / _DPI), dpi=_DPI)
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig: Figure, path: pathlib.Path | str) -> pathlib.Path:
    """Write ``fig`` to ``path`` as a PNG of the figure's own size in px (the folder is made;
    written to a temporary file, then renamed). Returns the path."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + '.tmp')
    fig.savefig(tmp, format='png', dpi=_DPI)  # no bbox_inches: the size stays as stated
    tmp.replace(path)
    return path


def _layout(fig: Figure) -> None:
    """Fixed margins (tight_layout costs more than the drawing itself)."""
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.08, top=0.94, hspace=0.28)


def _stride(n: int, max_points: int) -> int:
    return max(1, math.ceil(n / max_points))


def _modes(runs: Mapping[str, Any]) -> list[str]:
    """The modes of ``runs``, the paper's three first, in their order."""
    return [m for m in MODE_STYLE if m in runs] + [m for m in runs if m not in MODE_STYLE]


def attitude_data(runs: Mapping[str, tuple[ArrayLike, ArrayLike, ArrayLike]], *,
                  max_points: int = 20000) -> dict[str, Any]:
    """What :func:`plot_attitude_condition` draws: per mode ``t_<MODE>`` (s), ``roll_deg_<MODE>``,
    ``pitch_deg_<MODE>`` (deg), thinned to at most ``max_points`` samples.

    ``runs``: mode name (``OFF``, ``ROLL_ONLY``, ``INTEGRATED``) -> (t (n,) s, phi (n,) rad,
    theta (n,) rad).
    """
    data: dict[str, Any] = {}
    for mode in _modes(runs):
        t, phi, theta = (np.asarray(a, dtype=float) for a in runs[mode])
        k = _stride(t.size, max_points)
        data[f't_{mode}'], data[f'roll_deg_{mode}'], data[f'pitch_deg_{mode}'] = (
            t[::k], np.degrees(phi[::k]), np.degrees(theta[::k]))
    return data


def _draw_attitude(data: Mapping[str, Any], *, title: str, size_px: tuple[int, int]) -> Figure:
    fig = new_figure(size_px)
    ax_r, ax_p = fig.subplots(2, 1, sharex=True)
    for mode in _modes({k[2:]: None for k in data if k.startswith('t_')}):
        label, colour = MODE_STYLE.get(mode, (mode.lower(), None))
        ax_r.plot(data[f't_{mode}'], data[f'roll_deg_{mode}'], label=label, color=colour, lw=0.8)
        ax_p.plot(data[f't_{mode}'], data[f'pitch_deg_{mode}'], label=label, color=colour, lw=0.8)
    ax_r.set_ylabel('roll phi (deg)')
    ax_p.set_ylabel('pitch theta (deg)')
    ax_p.set_xlabel('t (s)')
    for ax in (ax_r, ax_p):
        ax.grid(True, alpha=0.3)
        ax.legend(loc='upper right')
    ax_r.set_title(title or 'roll and pitch')
    _layout(fig)
    return fig


def plot_attitude_condition(runs: Mapping[str, tuple[ArrayLike, ArrayLike, ArrayLike]], *, title: str = '',
                            size_px: tuple[int, int] = DEFAULT_SIZE_PX, max_points: int = 20000) -> Figure:
    """Roll and pitch of one condition, the control modes overlaid: two axes (roll, pitch in
    deg against t in s), one line per mode. ``runs`` as for :func:`attitude_data`."""
    return _draw_attitude(attitude_data(runs, max_points=max_points), title=title, size_px=size_px)


def fins_data(t: ArrayLike, alpha: ArrayLike, omega: ArrayLike, *, angle_max: float, rate_max: float,
              rate_cmd: tuple[ArrayLike, ArrayLike] | None = None, max_points: int = 20000) -> dict[str, Any]:
    """What :func:`plot_fins` draws, from fin angles alpha (n, 4) rad and rates omega (n, 4)
    rad/s at t (n,) s, the limits +-angle_max (rad) and +-rate_max (rad/s) and optionally the
    commanded rates (t_cmd (m,) s, (m, 4) rad/s).

    Returns ``t``, ``angle_deg`` (n', 4), ``rate_deg_s`` (n', 4), ``angle_limit_deg``,
    ``rate_limit_deg_s``, ``max_abs_angle_deg`` (4,), ``max_abs_rate_deg_s`` (4,) (over the
    whole record, not thinned) and, with ``rate_cmd``, ``t_cmd`` and ``rate_cmd_deg_s``.
    """
    t = np.asarray(t, dtype=float)
    a = np.degrees(np.asarray(alpha, dtype=float).reshape(t.size, -1))
    w = np.degrees(np.asarray(omega, dtype=float).reshape(t.size, -1))
    k = _stride(t.size, max_points)
    data: dict[str, Any] = {'t': t[::k], 'angle_deg': a[::k], 'rate_deg_s': w[::k],
                            'angle_limit_deg': math.degrees(angle_max), 'rate_limit_deg_s': math.degrees(rate_max),
                            'max_abs_angle_deg': np.abs(a).max(axis=0) if t.size else np.zeros(a.shape[1]),
                            'max_abs_rate_deg_s': np.abs(w).max(axis=0) if t.size else np.zeros(w.shape[1])}
    if rate_cmd is not None:
        tc = np.asarray(rate_cmd[0], dtype=float)
        wc = np.degrees(np.asarray(rate_cmd[1], dtype=float).reshape(tc.size, -1))
        kc = _stride(tc.size, max_points)
        data['t_cmd'], data['rate_cmd_deg_s'] = tc[::kc], wc[::kc]
    return data


def _draw_fins(data: Mapping[str, Any], *, title: str, size_px: tuple[int, int]) -> Figure:
    fig = new_figure(size_px)
    ax_a, ax_w = fig.subplots(2, 1, sharex=True)
    t, a, w = data['t'], data['angle_deg'], data['rate_deg_s']
    for i in range(a.shape[1]):
        ax_a.plot(t, a[:, i], lw=0.8, label=f'fin {i + 1}')
        ax_w.plot(t, w[:, i], lw=0.8, label=f'fin {i + 1}')
    if 't_cmd' in data:
        ax_w.plot(data['t_cmd'], data['rate_cmd_deg_s'][:, 0], 'k:', lw=0.8, label='command fin 1')
    for ax, lim, unit in ((ax_a, data['angle_limit_deg'], 'deg'), (ax_w, data['rate_limit_deg_s'], 'deg/s')):
        ax.axhline(lim, color='r', ls='--', lw=1.0, label=f'limit +-{lim:g} {unit}')
        ax.axhline(-lim, color='r', ls='--', lw=1.0)
        ax.grid(True, alpha=0.3)
        ax.legend(loc='upper right', ncol=3, fontsize='small')
    ax_a.set_ylabel('fin angle alpha (deg)')
    ax_w.set_ylabel('fin rate omega (deg/s)')
    ax_w.set_xlabel('t (s)')
    ax_a.set_title(title or 'fins')
    _layout(fig)
    return fig


def plot_fins(t: ArrayLike, alpha: ArrayLike, omega: ArrayLike, *, angle_max: float, rate_max: float,
              rate_cmd: tuple[ArrayLike, ArrayLike] | None = None, title: str = '',
              size_px: tuple[int, int] = DEFAULT_SIZE_PX, max_points: int = 20000) -> Figure:
    """Fin angles (deg) and rates (deg/s) against the actuator's limits, one line per fin
    (and the fin-1 command, dotted). Arguments as for :func:`fins_data`."""
    data = fins_data(t, alpha, omega, angle_max=angle_max, rate_max=rate_max, rate_cmd=rate_cmd,
                     max_points=max_points)
    return _draw_fins(data, title=title, size_px=size_px)


def controller_data(t: ArrayLike, s1: ArrayLike, s2: ArrayLike, eps1: ArrayLike, eps2: ArrayLike, *,
                    max_points: int = 20000) -> dict[str, Any]:
    """What :func:`plot_controller` draws: ``t`` (s), ``s1``, ``s2`` (rad/s), ``eps1``,
    ``eps2`` (rad/s^2), thinned to at most ``max_points`` samples."""
    t = np.asarray(t, dtype=float)
    k = _stride(t.size, max_points)
    arrays = {name: np.asarray(v, dtype=float)[::k] for name, v in
              (('s1', s1), ('s2', s2), ('eps1', eps1), ('eps2', eps2))}
    return {'t': t[::k], **arrays}


def _draw_controller(data: Mapping[str, Any], *, title: str, size_px: tuple[int, int]) -> Figure:
    fig = new_figure(size_px)
    ax_s, ax_e = fig.subplots(2, 1, sharex=True)
    t = data['t']
    ax_s.plot(t, data['s1'], lw=0.8, label='s1 roll [36]')
    ax_s.plot(t, data['s2'], lw=0.8, label='s2 pitch [43]')
    ax_e.plot(t, data['eps1'], lw=0.8, label='eps1 roll')
    ax_e.plot(t, data['eps2'], lw=0.8, label='eps2 pitch')
    ax_s.set_ylabel('sliding surface (rad/s)')
    ax_e.set_ylabel('adaptive reaching gain')
    ax_e.set_xlabel('t (s)')
    for ax in (ax_s, ax_e):
        ax.grid(True, alpha=0.3)
        ax.legend(loc='upper right')
    ax_s.set_title(title or 'controller state')
    _layout(fig)
    return fig


def plot_controller(t: ArrayLike, s1: ArrayLike, s2: ArrayLike, eps1: ArrayLike, eps2: ArrayLike, *,
                    title: str = '', size_px: tuple[int, int] = DEFAULT_SIZE_PX, max_points: int = 20000) -> Figure:
    """Sliding surfaces s1 [36], s2 [43] (rad/s) and adaptive reaching gains eps1, eps2
    [30-33] at t (n,) s, from /controller/state: two axes against t (s)."""
    return _draw_controller(controller_data(t, s1, s2, eps1, eps2, max_points=max_points),
                            title=title, size_px=size_px)


def welch_spectrum(t: ArrayLike, x: ArrayLike, *,
                   segment_s: float = 64.0) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """One-sided Welch spectral density of x(t) (uniform t, s) in rad/s: (omega (rad/s),
    S(omega) (units^2 s/rad)); Hann segments of ``segment_s`` (or the whole record), 50 %
    overlap. Its integral over omega is the variance of x."""
    from scipy.signal import welch

    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.size < 8:
        return np.zeros(0), np.zeros(0)
    dt = float(np.median(np.diff(t)))
    fs = 1.0 / dt
    nper = int(min(x.size, max(8, round(segment_s * fs))))
    f, pxx = welch(x, fs=fs, window='hann', nperseg=nper, detrend='constant', scaling='density')
    return 2.0 * math.pi * f, pxx / (2.0 * math.pi)


def encounter_spectrum(omega_e_edges: ArrayLike, H13: float, T1: float, speed: float, encounter_deg: float,
                       *, n_fine: int = 100_000) -> NDArray[np.float64]:
    """The ITTC spectrum [8] as seen from a vehicle at ``speed`` (m/s) and encounter angle
    gamma (deg): S_e(w_e) on the bins ``omega_e_edges`` (rad/s), (m+1,) -> (m,).

    Energy is carried from each wave frequency w to |w_e| = |w - w^2 U cos(gamma)/g|
    (auv_waves.sea.encounter_frequency). The map is cut into its monotonic branches (for
    following seas it folds at w = g/(2 U cos gamma) and crosses zero at g/(U cos gamma));
    on each the energy below w is the closed form m0 exp(-B w^-4)
    (auv_waves.spectrum.energy_fraction_below), interpolated at the bin edges. So
    S_e = (energy in the bin) / (bin width), and its integral is m0 = H13^2/16 when the
    bins cover the band.
    """
    from auv_waves.params import G
    from auv_waves.sea import encounter_frequency
    from auv_waves.spectrum import energy_fraction_below, spectral_moment

    edges = np.asarray(omega_e_edges, dtype=float)
    m0 = spectral_moment(0, H13, T1)
    c = speed * math.cos(math.radians(encounter_deg))
    w_max = 60.0 * 2.0 * math.pi / T1  # the energy above is below 1e-9 m0
    cuts = [0.0]
    if c > 0.0:
        cuts += [w for w in (G / (2.0 * c), G / c) if w < w_max]
    cuts.append(w_max)
    energy = np.zeros(edges.size)
    for lo, hi in zip(cuts[:-1], cuts[1:]):
        w = np.linspace(lo, hi, n_fine)
        cum = m0 * energy_fraction_below(w, T1)
        we = np.abs(encounter_frequency(w, speed, math.radians(encounter_deg), G))
        if we[-1] < we[0]:  # a decreasing branch: the energy above w_e is what lies below w
            we, cum = we[::-1], cum[-1] - cum[::-1] + cum[0]
        cum = cum - cum[0]
        energy += np.interp(edges, we, cum, left=0.0, right=float(cum[-1]))
    return np.diff(energy) / np.diff(edges)


def waves_data(t: ArrayLike, elevation: ArrayLike, *, H13: float | None = None, T1: float | None = None,
               speed: float = 0.0, encounter_deg: float = 90.0, transient_s: float = 0.0, segment_s: float = 64.0,
               max_points: int = 20000) -> dict[str, Any]:
    """What :func:`plot_waves` draws: the wave elevation zeta (m, up) at the vehicle at t (n,)
    s and its Welch spectrum over t >= ``transient_s``, and with (H13 m, T1 s) the ITTC
    spectrum at encounter frequency (``speed`` m/s, ``encounter_deg``).

    Returns ``t``, ``elevation`` (thinned), ``omega`` and ``S_welch`` (rad/s, m^2 s/rad),
    ``m0_welch`` (integral of the Welch spectrum, m^2), ``var_elevation`` (m^2, same window),
    and with H13 and T1 ``omega_ittc`` (bin centres), ``S_ittc_encounter`` and ``m0_ittc`` =
    H13^2/16; and the arguments the drawing names (``segment_s``, ``H13``, ``T1``,
    ``speed``, ``encounter_deg``).
    """
    t = np.asarray(t, dtype=float)
    z = np.asarray(elevation, dtype=float)
    k = _stride(t.size, max_points)
    mask = t >= transient_s - 1e-12
    omega, s_w = welch_spectrum(t[mask], z[mask], segment_s=segment_s)
    dw = float(omega[1] - omega[0]) if omega.size > 1 else 0.0
    data: dict[str, Any] = {'t': t[::k], 'elevation': z[::k], 'omega': omega, 'S_welch': s_w,
                            'm0_welch': float(np.sum(s_w) * dw), 'var_elevation': float(np.var(z[mask])),
                            'segment_s': segment_s, 'H13': H13, 'T1': T1, 'speed': speed,
                            'encounter_deg': encounter_deg}
    if H13 is not None and T1 is not None:
        edges = np.linspace(0.0, 6.0 * 2.0 * math.pi / T1, 601)
        s_e = encounter_spectrum(edges, H13, T1, speed, encounter_deg)
        data.update(omega_ittc=0.5 * (edges[1:] + edges[:-1]), S_ittc_encounter=s_e, m0_ittc=H13 ** 2 / 16.0)
    return data


def _draw_waves(data: Mapping[str, Any], *, title: str, size_px: tuple[int, int]) -> Figure:
    fig = new_figure(size_px)
    ax_t, ax_s = fig.subplots(2, 1)
    ax_t.plot(data['t'], data['elevation'], lw=0.8, color='tab:blue')
    ax_t.set_xlabel('t (s)')
    ax_t.set_ylabel('elevation zeta (m)')
    ax_t.grid(True, alpha=0.3)
    ax_t.set_title(title or 'wave elevation at the vehicle')
    ax_s.plot(data['omega'], data['S_welch'], lw=1.2, label=f'Welch, recorded ({data["segment_s"]:g} s segments)')
    if 'omega_ittc' in data:
        centres = data['omega_ittc']
        ax_s.plot(centres, data['S_ittc_encounter'], 'k--', lw=1.2,
                  label=f'ITTC [8], H1/3 {data["H13"]:g} m, T1 {data["T1"]:.3g} s, at encounter '
                        f'(U {data["speed"]:g} m/s, gamma {data["encounter_deg"]:g} deg)')
        ax_s.set_xlim(0.0, centres[-1])
    ax_s.set_xlabel('encounter frequency omega_e (rad/s)')
    ax_s.set_ylabel('S (m^2 s/rad)')
    ax_s.grid(True, alpha=0.3)
    ax_s.legend(loc='upper right')
    _layout(fig)
    return fig


def plot_waves(t: ArrayLike, elevation: ArrayLike, *, H13: float | None = None, T1: float | None = None,
               speed: float = 0.0, encounter_deg: float = 90.0, transient_s: float = 0.0, segment_s: float = 64.0,
               title: str = '', size_px: tuple[int, int] = DEFAULT_SIZE_PX, max_points: int = 20000) -> Figure:
    """Wave elevation (m) against t (s), and its Welch spectrum against the ITTC spectrum at
    encounter frequency (rad/s). Arguments as for :func:`waves_data`."""
    data = waves_data(t, elevation, H13=H13, T1=T1, speed=speed, encounter_deg=encounter_deg,
                      transient_s=transient_s, segment_s=segment_s, max_points=max_points)
    return _draw_waves(data, title=title, size_px=size_px)


def efficiency_data(labels: Sequence[str], ours: Mapping[str, Sequence[tuple[float, float, float] | None]],
                    paper: Mapping[str, Sequence[float | None]]) -> dict[str, Any]:
    """What :func:`plot_efficiency` draws: per series ``<series>/ours``, ``<series>/lo``,
    ``<series>/hi``, ``<series>/paper`` (%, NaN where absent) and ``labels``.

    ``labels``: one per condition (e.g. ``g45 d5``). ``ours[series]``: per condition
    (value, lo, hi) or None; ``paper[series]``: per condition value or None. Series are e.g.
    ``roll, roll-only``, ``roll, integrated``, ``pitch, integrated``.
    """
    n = len(labels)
    nan = float('nan')
    data: dict[str, Any] = {'labels': list(labels)}
    for name in ours:
        vals = [v if v is not None else (nan, nan, nan) for v in ours[name]]
        data[f'{name}/ours'] = np.array([v[0] for v in vals])
        data[f'{name}/lo'] = np.array([v[1] for v in vals])
        data[f'{name}/hi'] = np.array([v[2] for v in vals])
        data[f'{name}/paper'] = np.array([nan if p is None else p for p in paper.get(name, [None] * n)], dtype=float)
    return data


def _draw_efficiency(data: Mapping[str, Any], *, title: str, size_px: tuple[int, int]) -> Figure:
    labels = data['labels']
    names = [k[:-len('/ours')] for k in data if k.endswith('/ours')]
    fig = new_figure(size_px)
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    x = np.arange(len(labels))
    width = 0.38
    for ax, name in zip(axes, names):
        val, lo, hi, pap = (data[f'{name}/{part}'] for part in ('ours', 'lo', 'hi', 'paper'))
        yerr = np.vstack([np.where(np.isfinite(lo), val - lo, 0.0), np.where(np.isfinite(hi), hi - val, 0.0)])
        ax.bar(x - width / 2, np.nan_to_num(val), width, yerr=yerr, capsize=4, color='tab:blue', label='ours (95 % CI)')
        ax.bar(x + width / 2, np.nan_to_num(pap), width, color='tab:gray', label='paper')
        ax.set_ylabel(f'{name} (%)')
        finite = np.concatenate([val[np.isfinite(val)], pap[np.isfinite(pap)]])
        low = float(np.min(finite)) if finite.size else 0.0
        ax.set_ylim(min(0.0, low - 5.0), 105.0)  # the bars; a wide interval may leave the axes
        ax.grid(True, axis='y', alpha=0.3)
        ax.legend(loc='lower right')
    axes[-1].set_xticks(x, list(labels))
    axes[0].set_title(title or 'stabilisation efficiency')
    _layout(fig)
    return fig


def plot_efficiency(labels: Sequence[str], ours: Mapping[str, Sequence[tuple[float, float, float] | None]],
                    paper: Mapping[str, Sequence[float | None]], *, title: str = '',
                    size_px: tuple[int, int] = DEFAULT_SIZE_PX) -> Figure:
    """Bar chart of efficiencies (%) per condition, ours with 95 % error bars beside the
    paper's, one axes per series. Arguments as for :func:`efficiency_data`."""
    return _draw_efficiency(efficiency_data(labels, ours, paper), title=title, size_px=size_px)


# ---------------------------------------------------------------------- the report's plots
PLOT_TOPICS = ('/auv/fins/state', '/auv/fins/cmd', '/controller/state', '/waves/elevation')


def report_plots(rep: Any, out_dir: pathlib.Path | str | None = None, *,
                 size_px: tuple[int, int] = DEFAULT_SIZE_PX) -> tuple[list[Plot], list[str]]:
    """Every plot of a :class:`auv_sil.analysis.report.CampaignReport`, beside the bags (or in ``out_dir``).

    Per run ``<bag>.fins.png``, ``<bag>.controller.png``, ``<bag>.waves.png``; per condition
    ``attitude_<condition>.png``; per sea ``efficiency_<sea>.png``. Returns the plots and one
    note per plot that could not be drawn (a topic the bag does not hold).
    """
    from auv_core.actuator import ActuatorParams
    from auv_waves.spectrum import default_mean_period

    from auv_sil.analysis.provenance import bag_root
    from auv_sil.analysis.report import condition_key, condition_label
    from auv_sil.sim.scenario import PAPER_DEPTHS_M, PAPER_ENCOUNTER_DEG, core_params

    plots: list[Plot] = []
    notes: list[str] = []

    def where(run: Any, name: str) -> pathlib.Path:
        folder = pathlib.Path(out_dir) if out_dir is not None else bag_root(run.bag).parent
        return folder / name

    def written(draw: Any, data: dict[str, Any], path: pathlib.Path, title: str) -> Plot:
        """Draw the figure of ``data``, save it as ``path``, keep the file and the data."""
        return Plot(save_figure(draw(data, title=title, size_px=size_px), path), data)

    for r in rep.runs:
        d, s = r.data, r.scenario
        series = d.series
        act = core_params(s).plant.actuator if s is not None else ActuatorParams()
        fins = series.get('/auv/fins/state')
        if fins is not None and len(fins) and 'position' in fins.fields:
            cmd = series.get('/auv/fins/cmd')
            data = fins_data(fins.t, fins.fields['position'], fins.fields['velocity'], angle_max=act.angle_max,
                             rate_max=act.rate_max,
                             rate_cmd=(cmd.t, cmd.fields['rate']) if cmd is not None and len(cmd) else None)
            plots.append(written(_draw_fins, data, where(r, f'{r.name}.fins.png'),
                                 f'{r.name}: fin angles and rates ({act.mode.value} actuator)'))
        else:
            notes.append(f'{r.name}: no /auv/fins/state in the bag: no fin plot')
        st = series.get('/controller/state')
        if st is not None and len(st):
            f = st.fields
            data = controller_data(st.t, f['sliding_surface_roll'], f['sliding_surface_pitch'],
                                   f['reaching_gain_roll'], f['reaching_gain_pitch'])
            plots.append(written(_draw_controller, data, where(r, f'{r.name}.controller.png'),
                                 f'{r.name}: sliding surfaces and adaptive gains'))
        else:
            notes.append(f'{r.name}: no /controller/state in the bag: no controller plot')
        el = series.get('/waves/elevation')
        if el is not None and len(el):
            kw: dict[str, Any] = {}
            if s is not None:
                kw = dict(H13=s.H13, T1=s.T1 if s.T1 is not None else default_mean_period(s.H13), speed=s.speed,
                          encounter_deg=s.encounter_deg)
            data = waves_data(el.t, el.fields['elevation'], transient_s=r.transient_s, **kw)
            plots.append(written(_draw_waves, data, where(r, f'{r.name}.waves.png'),
                                 f'{r.name}: wave elevation at the vehicle'))
        else:
            notes.append(f'{r.name}: no /waves/elevation in the bag: no wave plot')

    conditions: dict[Any, dict[str, Any]] = {}
    for r in rep.runs:
        if r.scenario is not None:
            conditions.setdefault(condition_key(r.scenario), {}).setdefault(r.scenario.mode.name, r)
    for key, by_mode in conditions.items():
        first = next(iter(by_mode.values()))
        runs = {m: (r.data.t, r.data.phi, r.data.theta) for m, r in by_mode.items()}
        plots.append(written(_draw_attitude, attitude_data(runs), where(first, f'attitude_{condition_label(key)}.png'),
                             f'depth {key.depth_m:g} m, gamma {key.encounter_deg:g} deg, '
                             f'{key.disturbance.name.lower()}, seed {key.seed}: roll and pitch'))

    from auv_sil.analysis.results import PAPER_TABLE_II, PAPER_TABLE_III
    groups: dict[tuple, dict[tuple[float, float, str], Any]] = {}
    for r in rep.runs:
        if r.scenario is None or r.baseline is None:
            continue
        s = r.scenario
        gkey = (s.disturbance.name.lower(), s.seed, s.H13, s.duration_s, s.statistics_from_s)
        groups.setdefault(gkey, {})[(s.encounter_deg, s.depth_m, s.mode.name)] = r
    for gkey, by in groups.items():
        cells = sorted({(g, d) for g, d, _ in by})
        grid = [(g, d) for g in PAPER_ENCOUNTER_DEG for d in PAPER_DEPTHS_M if (g, d) in cells] + \
               [c for c in cells if c not in {(g, d) for g in PAPER_ENCOUNTER_DEG for d in PAPER_DEPTHS_M}]
        if not any(m != 'OFF' for _, _, m in by):
            continue
        labels = [f'g{g:g} d{d:g}' for g, d in grid]

        def eff(mode: str, axis: str) -> list[tuple[float, float, float] | None]:
            out = []
            for g, d in grid:
                r = by.get((g, d, mode))
                out.append(getattr(r, f'{axis}_eff') if r is not None else None)
            return out

        ours = {'roll, roll-only': eff('ROLL_ONLY', 'roll'), 'roll, integrated': eff('INTEGRATED', 'roll'),
                'pitch, integrated': eff('INTEGRATED', 'pitch')}
        paper = {'roll, roll-only': [PAPER_TABLE_II.get(c, (None,) * 5)[2] for c in grid],
                 'roll, integrated': [PAPER_TABLE_II.get(c, (None,) * 5)[4] for c in grid],
                 'pitch, integrated': [PAPER_TABLE_III.get(c, (None,) * 5)[4] for c in grid]}
        first = next(iter(by.values()))
        dist, seed = gkey[0], gkey[1]
        plots.append(written(_draw_efficiency, efficiency_data(labels, ours, paper),
                             where(first, f'efficiency_{dist}_s{seed}.png'),
                             f'stabilisation efficiency, {dist}, seed {seed} (ours with 95 % CI, '
                             f'paper Tables II and III)'))
    return plots, notes

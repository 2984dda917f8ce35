"""The bounds over a grid of conditions and seeds, as a Markdown table (docs/explanation/bounds.md).

    python -m auv_sil.bounds.study --preset realistic --depths 5 10 --encounters 45 90 135 \
        --seeds 1 2 --bounds preview causal --out bounds.md

Long: every case makes an OFF run, the QP and the replay (about a minute per 200 s case on
this machine); a study, not a test.
"""
from __future__ import annotations

import argparse
import sys
import time

from auv_sil.bounds.disturbance import off_run
from auv_sil.bounds.preview import PreviewParams, preview_bound
from auv_sil.sim.scenario import Scenario


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--preset', default='realistic')
    ap.add_argument('--depths', type=float, nargs='+', default=[5.0, 10.0])
    ap.add_argument('--encounters', type=float, nargs='+', default=[45.0, 90.0, 135.0])
    ap.add_argument('--seeds', type=int, nargs='+', default=[1, 2])
    ap.add_argument('--duration', type=float, default=200.0)
    ap.add_argument('--transient', type=float, default=50.0)
    ap.add_argument('--bounds', nargs='+', default=['preview', 'causal'], choices=['preview', 'causal'])
    ap.add_argument('--allocation', default='shared', choices=['shared', 'per_axis'])
    ap.add_argument('--out', default=None)
    a = ap.parse_args(argv)
    head = ('| depth | gamma | seed | OFF roll / pitch var (deg^2) | model check roll / pitch | '
            'preview roll % | preview pitch % | replay roll % | replay pitch % | causal roll % | '
            'causal pitch % | causal fin rate rms (deg/s) | s |')
    lines = [head, '|' + '---:|' * (head.count('|') - 1)]
    print(lines[0], flush=True)
    for h in a.depths:
        for g in a.encounters:
            for seed in a.seeds:
                t0 = time.perf_counter()
                s = Scenario.from_mapping({'preset': a.preset, 'depth_m': h, 'encounter_deg': g, 'seed': seed,
                                           'duration_s': a.duration, 'transient_s': a.transient})
                off = off_run(s)
                cells: dict[str, str] = {}
                if 'preview' in a.bounds:
                    r = preview_bound(s, PreviewParams(allocation=a.allocation), off=off,
                                      do_replay=a.allocation == 'shared')
                    e = r.extra
                    cells.update(chk=f"{e['model_check_roll']:.3f} / {e['model_check_pitch']:.3f}",
                                 pr=f'{r.roll_eff_pct:.1f}', pp=f'{r.pitch_eff_pct:.1f}',
                                 rr=f"{e.get('replay_roll_eff_pct', float('nan')):.1f}",
                                 rp=f"{e.get('replay_pitch_eff_pct', float('nan')):.1f}")
                if 'causal' in a.bounds:
                    from auv_sil.bounds.causal import CausalParams, causal_bound

                    c = causal_bound(s, CausalParams(), off=off)
                    cells.update(cr=f'{c.roll_eff_pct:.1f}', cp=f'{c.pitch_eff_pct:.1f}',
                                 cf=f"{c.extra['fin_rate_rms_deg_s']:.1f}")
                row = (f"| {h:g} | {g:g} | {seed} | {off.roll_var * 3282.806:.4f} / {off.pitch_var * 3282.806:.4f} | "
                       f"{cells.get('chk', '-')} | {cells.get('pr', '-')} | {cells.get('pp', '-')} | "
                       f"{cells.get('rr', '-')} | {cells.get('rp', '-')} | {cells.get('cr', '-')} | "
                       f"{cells.get('cp', '-')} | {cells.get('cf', '-')} | {time.perf_counter() - t0:.0f} |")
                lines.append(row)
                print(row, flush=True)
    if a.out:
        with open(a.out, 'w') as fh:
            fh.write('\n'.join(lines) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())

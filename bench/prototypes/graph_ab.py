"""A/B runs of the real node graph with the proposals of docs/performance.md, as prototypes.

No node file is changed. A change of code is a wrapper executable, put first on
AMENT_PREFIX_PATH, that runs the node's own class: ``raw`` (raw_nodes.py: raw takes decoded
with ``struct`` into light objects, the node's own callbacks) and ``batchrec``
(batch_recorder.py: the recorder wakes once per 5 ms batch). A change of parameters goes
through GraphOptions.extra_params: ``noclock`` (``use_sim_time: false`` in the wave node,
controller and recorder). Configurations combine with ``+``. Every run's roll and pitch
record is compared with the first base run's (they must be bit-identical).

    tools/with-env.sh python bench/prototypes/graph_ab.py --rounds 3 --duration 12 \
        base raw noclock raw+noclock raw+noclock+batchrec
"""
from __future__ import annotations

import argparse
import functools
import json
import os
import pathlib
import statistics
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

import numpy as np  # noqa: E402

import run_bench  # noqa: E402

NOCLOCK = {'waves': {'use_sim_time': False}, 'controller': {'use_sim_time': False},
           'recorder': {'use_sim_time': False},
           'plant': {'required_subscribers': ['/auv/odom=2', '/auv/imu=2', '/auv/fins/state=2', '/clock=1']}}
WRAPPERS = {'raw': [('auv_waves', 'wave_node', 'raw_nodes', 'main("waves")'),
                    ('auv_controller', 'controller_node', 'raw_nodes', 'main("controller")'),
                    ('auv_plant', 'plant_node', 'raw_nodes', 'main("plant")')],
            'batchrec': [('auv_sil', 'recorder_node', 'batch_recorder', 'main()')]}


def make_prefix(root: pathlib.Path, kind: str) -> pathlib.Path:
    prefix = root / f'prefix_{kind}'
    for pkg, exe, module, call in WRAPPERS[kind]:
        path = prefix / 'lib' / pkg / exe
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(f'#!{sys.executable}\nimport sys\nsys.path.insert(0, {str(HERE)!r})\n'
                        f'import {module}\nsys.exit({module}.{call})\n')
        path.chmod(0o755)
    return prefix


def main() -> int:
    import auv_sil.runner as runner
    from auv_sil.bagdata import read_attitude
    ap = argparse.ArgumentParser()
    ap.add_argument('configs', nargs='+')
    ap.add_argument('--rounds', type=int, default=3)
    ap.add_argument('--duration', type=float, default=12.0)
    ap.add_argument('--rate', type=float, default=1000.0)
    args = ap.parse_args()
    work = pathlib.Path(tempfile.mkdtemp(prefix='graph-ab-'))
    prefixes = {k: make_prefix(work, k) for k in WRAPPERS}
    ament, options = os.environ['AMENT_PREFIX_PATH'], runner.GraphOptions
    out: dict[str, list[dict]] = {c: [] for c in args.configs}
    ref = None
    try:
        for i in range(args.rounds):
            for cfg in args.configs:
                parts = set(cfg.split('+')) - {'base'}
                os.environ['AMENT_PREFIX_PATH'] = ':'.join([str(prefixes[k]) for k in WRAPPERS if k in parts] + [ament])
                runner.GraphOptions = functools.partial(options, extra_params=NOCLOCK) if 'noclock' in parts else options
                name = f'{cfg.replace("+", "_")}_{i}'
                r = run_bench.graph_run(args.rate, args.duration, work, name)
                att = read_attitude(work / name)
                ref = ref or att
                r['identical_to_first'] = bool(np.array_equal(att.phi, ref.phi) and np.array_equal(att.theta, ref.theta))
                out[cfg].append(r)
                print(f'{cfg:28s} {r["status"]} RTF {r["rtf"]:.3f} CPU {r.get("cpu_us_per_step")} identical '
                      f'{r["identical_to_first"]} load {r["load_start"][0]:.2f}', flush=True)
    finally:
        os.environ['AMENT_PREFIX_PATH'], runner.GraphOptions = ament, options
    summary = {c: {'rtf': statistics.median(r['rtf'] for r in v),
                   'cpu_us_per_step': {k: statistics.median(r['cpu_us_per_step'][k] for r in v)
                                       for k in v[0].get('cpu_us_per_step', {})}} for c, v in out.items()}
    print(json.dumps(summary, indent=1))
    return 0


if __name__ == '__main__':
    sys.exit(main())

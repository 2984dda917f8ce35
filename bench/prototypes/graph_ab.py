"""A/B runs of the real node graph: the optimisations of docs/explanation/performance.md switched off
one at a time, through the runner's own options.

Configurations (combine with ``+``):

- ``base``: the graph as ``make run`` runs it;
- ``topicclock``: ``GraphOptions.clock_source = 'topic'`` (every sim-time node reads /clock);
- ``nobatch``: ``GraphOptions.recorder_batch_ms = 0`` (the recorder wakes per message);
- ``measured``: scenario ``model_terms = measured`` (the controller does not read /auv/odom).

The serialized-CDR takes and publishes (``auv_bag.cdr``) are not switchable: the typed
path they replaced is measured by the ``dds`` section of ``make bench`` and by the
``graph`` skeleton variant. Every run's roll and pitch record is compared with the first
run of the same model terms (they must be bit-identical: none of these options changes a
number).

    tools/with-env.sh python bench/prototypes/graph_ab.py --rounds 3 --duration 12 \\
        base topicclock nobatch topicclock+nobatch measured
"""
from __future__ import annotations

import argparse
import functools
import json
import pathlib
import statistics
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

import numpy as np  # noqa: E402

import run_bench  # noqa: E402

OPTIONS = {'topicclock': {'clock_source': 'topic'}, 'nobatch': {'recorder_batch_ms': 0.0}}
SCENARIO = {'measured': {'model_terms': 'measured'}}


def main() -> int:
    import auv_sil.graph.runner as runner
    from auv_bag.series import read_attitude
    ap = argparse.ArgumentParser()
    ap.add_argument('configs', nargs='+')
    ap.add_argument('--rounds', type=int, default=3)
    ap.add_argument('--duration', type=float, default=12.0)
    ap.add_argument('--rate', type=float, default=1000.0)
    args = ap.parse_args()
    known = {'base', *OPTIONS, *SCENARIO}
    for cfg in args.configs:
        bad = set(cfg.split('+')) - known
        if bad:
            ap.error(f'unknown configuration {", ".join(sorted(bad))}; allowed: {", ".join(sorted(known))}')
    work = pathlib.Path(tempfile.mkdtemp(prefix='graph-ab-'))
    options = runner.GraphOptions
    out: dict[str, list[dict]] = {c: [] for c in args.configs}
    refs: dict[str, object] = {}
    try:
        for i in range(args.rounds):
            for cfg in args.configs:
                parts = set(cfg.split('+')) - {'base'}
                opts = {k: v for part in parts for k, v in OPTIONS.get(part, {}).items()}
                overrides = {k: v for part in parts for k, v in SCENARIO.get(part, {}).items()}
                runner.GraphOptions = functools.partial(options, **opts) if opts else options
                name = f'{cfg.replace("+", "_")}_{i}'
                r = run_bench.graph_run(args.rate, args.duration, work, name, overrides=overrides)
                att = read_attitude(work / name)
                ref = refs.setdefault(r['model_terms'], att)
                r['identical_to_first'] = bool(np.array_equal(att.phi, ref.phi) and np.array_equal(att.theta, ref.theta))
                out[cfg].append(r)
                print(f'{cfg:28s} {r["status"]} RTF {r["rtf"]:.3f} CPU {r.get("cpu_us_per_step")} identical '
                      f"{r['identical_to_first']} load {r['load_start'][0]:.2f} {r['reason']}", flush=True)
    finally:
        runner.GraphOptions = options
    summary = {c: {'rtf': statistics.median(r['rtf'] for r in v),
                   'cpu_us_per_step': {k: statistics.median(r['cpu_us_per_step'][k] for r in v)
                                       for k in v[0].get('cpu_us_per_step', {})}} for c, v in out.items()}
    print(json.dumps(summary, indent=1))
    return 0


if __name__ == '__main__':
    sys.exit(main())

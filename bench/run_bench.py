"""`make bench`: how fast the SIL bench runs, and where the graph's time goes.

Writes bench/results.json (git-ignored) and prints a table. Not a test: every figure here
depends on the machine and on what else runs on it, so each noisy figure is repeated and
its median reported, next to the machine, its core count and the load average at the start
and the end. CPU time per step (utime + stime from /proc/<pid>/stat) is reported beside
wall-clock real-time factors: it is the figure least disturbed by other load.

Sections (``--only`` picks some; default all):

- ``dds``: bare publish-and-reply round trip (two processes, std_msgs/Float64, the graph's
  QoS ``QOS_LOCKSTEP`` and spinner), and publish / take / deserialise costs per message type;
- ``skeleton``: the graph's lockstep message pattern with no cores (transport ceiling);
- ``graph``: the node graph, 60 s at 1 kHz control and at 100 Hz control (1 ms plant step):
  RTF, wall time, CPU per step and context switches per node, peak memory (VmHWM) per
  node, bag bytes per simulated second;
- ``composed``: the same graph runs in the composed layout (``--layout composed``: the same
  nodes in one process, ``auv_sil graph_container``): RTF, CPU per step, peak memory, bag;
- ``live``: the cost of the live view (``sil run --live``) on the RTF, 1 kHz, both layouts:
  runs without it, with it and no client, and with a Foxglove protocol client subscribed
  to every topic (tests/foxglove_client.py), interleaved;
- ``profile``: one profiled run of each (``AUV_SIL_PROFILE``), split per node into DDS
  transport, callbacks and cores (bench/profile_split.py);
- ``engine``: the in-process engine's microseconds per step and per core;
- ``plant``: ``Plant.step`` microseconds per call, compiled against its reference, per
  actuator mode (SERVO at the realistic preset's 100 Hz: 10 sub-steps), and the realistic
  preset's in-process run with the plant compiled and with its reference path;
- ``experiment``: wall time of the full paper experiment (``python -m auv_sil.cli experiment
  --disturbance feedforward``, its defaults: 18 runs at the documented record length, all cores);
- ``waves``: HullWaveLoads.wrench microseconds per call at the default N and hull grid, and
  its error against the brute-force integral of tests/unit/test_hull_loads.py;
- ``sweep``: ``sil sweep`` on a LocalCluster of 1 and of 2 worker processes: throughput in
  simulated seconds per wall second per worker (the paper's grid x 2 seeds at 1 kHz) and the
  scaling ratio, and the Dask overhead per task (tasks of one 1-step run each);
- ``realistic``: the realistic preset in-process, us per 1 ms plant step for each law: the
  fused loop (the default), the classes stepped from Python, the law's reference, all
  references (interleaved); the cost of building the cores;
- ``sweep_realistic``: ``sil sweep`` of the realistic 10-seed grids (180 x 200 s) on the two
  cores: wall time, each run's cost outside its loop and the scheduling per run.

Usage: ``make bench`` (full, < 15 min on the 2-core machine), ``make bench BENCH_ARGS=--quick``
(10 s graph runs, shortened experiment: a smoke test of a few minutes), or
``tools/with-env.sh python bench/run_bench.py --only graph --repeats 5``.
"""
from __future__ import annotations

import argparse
import contextlib
import dataclasses
import datetime
import importlib.util
import json
import os
import pathlib
import platform
import re
import resource
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import profile_split  # noqa: E402

SECTIONS = ('dds', 'skeleton', 'graph', 'composed', 'intra', 'live', 'profile', 'engine', 'plant', 'experiment',
            'waves', 'sweep', 'realistic', 'sweep_realistic')
ROLES = {'plant_node': 'plant', 'wave_node': 'waves', 'controller_node': 'controller',
         'recorder_node': 'recorder', 'wave_replay_node': 'waves', 'graph_container': 'graph'}
CLK = os.sysconf('SC_CLK_TCK')


# ---------------------------------------------------------------------- machine and /proc
def loadavg() -> list[float]:
    return [float(x) for x in pathlib.Path('/proc/loadavg').read_text().split()[:3]]


_SPIN = ('import time\nt0 = time.perf_counter(); c0 = time.process_time()\n'
         'while time.perf_counter() - t0 < {s}: pass\n'
         'print((time.process_time() - c0) / (time.perf_counter() - t0))')


def cpu_available(seconds: float = 1.0) -> list[float]:
    """CPU share each of ``nproc`` busy-looping processes gets over ``seconds`` (1.0 = a
    whole core each). On a shared VM the host may give less than the nominal cores; the
    graph's RTF follows it, so the bench records it at the start and at the end."""
    procs = [subprocess.Popen([sys.executable, '-c', _SPIN.format(s=seconds)], stdout=subprocess.PIPE, text=True)
             for _ in range(os.cpu_count() or 1)]
    out = []
    for p in procs:
        text, _ = p.communicate(timeout=seconds + 30.0)
        with contextlib.suppress(ValueError):
            out.append(round(float(text.strip()), 2))
    return out


def machine() -> dict:
    model = ''
    for line in pathlib.Path('/proc/cpuinfo').read_text().splitlines():
        if line.startswith('model name'):
            model = line.split(':', 1)[1].strip()
            break
    mem_kb = 0
    for line in pathlib.Path('/proc/meminfo').read_text().splitlines():
        if line.startswith('MemTotal:'):
            mem_kb = int(line.split()[1])
    try:
        from importlib.metadata import version
        rclpy_v = version('ros-jazzy-rclpy')
    except Exception:  # noqa: BLE001
        rclpy_v = 'unknown'
    git = {}
    with contextlib.suppress(Exception):  # read-only queries
        git['commit'] = subprocess.run(['git', '-C', str(ROOT), 'rev-parse', '--short', 'HEAD'],
                                       capture_output=True, text=True, timeout=10).stdout.strip()
        git['modified_files'] = len(subprocess.run(['git', '-C', str(ROOT), 'status', '--porcelain'],
                                                   capture_output=True, text=True, timeout=10).stdout.splitlines())
    return {'nproc': os.cpu_count(), 'cpu_model': model, 'mem_gib': round(mem_kb / 2**20, 1),
            'kernel': platform.release(), 'python': platform.python_version(), 'rclpy': rclpy_v,
            'rmw': os.environ.get('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp (default)'), **git}


def proc_stat(pid: int) -> dict | None:
    """utime+stime (s), VmHWM/VmRSS (kB) and context switches of a live process, or None."""
    try:
        with open(f'/proc/{pid}/stat') as fh:
            f = fh.read().rsplit(')', 1)[1].split()
        status = pathlib.Path(f'/proc/{pid}/status').read_text()
    except OSError:
        return None
    out = {'cpu_s': (int(f[11]) + int(f[12])) / CLK}
    for key in ('VmHWM', 'VmRSS', 'Threads'):
        m = re.search(rf'^{key}:\s+(\d+)', status, re.M)
        out[key] = int(m.group(1)) if m else 0
    # context switches of every thread (the main thread's alone are in /proc/<pid>/status)
    vol = invol = 0
    other_cpu = 0
    with contextlib.suppress(OSError):
        for task in os.scandir(f'/proc/{pid}/task'):
            with contextlib.suppress(OSError):
                if task.name != str(pid):  # DDS and rclpy threads (the main thread runs the node's Python)
                    tf = pathlib.Path(task.path, 'stat').read_text().rsplit(')', 1)[1].split()
                    other_cpu += int(tf[11]) + int(tf[12])
                text = pathlib.Path(task.path, 'status').read_text()
                vol += int(re.search(r'^voluntary_ctxt_switches:\s+(\d+)', text, re.M).group(1))
                invol += int(re.search(r'^nonvoluntary_ctxt_switches:\s+(\d+)', text, re.M).group(1))
    out['voluntary_ctxt_switches'], out['nonvoluntary_ctxt_switches'] = vol, invol
    out['cpu_other_threads_s'] = other_cpu / CLK
    return out


def children_by_role() -> dict[str, int]:
    """The node processes among this process's children, by role (from their command lines)."""
    me = os.getpid()
    out: dict[str, int] = {}
    for d in pathlib.Path('/proc').iterdir():
        if not d.name.isdigit():
            continue
        try:
            ppid = int((d / 'stat').read_text().rsplit(')', 1)[1].split()[1])
            if ppid != me:
                continue
            argv = (d / 'cmdline').read_bytes().split(b'\0')
        except (OSError, IndexError, ValueError):
            continue
        for a in argv[:3]:
            role = ROLES.get(os.path.basename(a.decode(errors='replace')))
            if role:
                out[role] = int(d.name)
    return out


class Sampler:
    """Polls the node processes (CPU, memory, context switches) while a graph run goes on."""

    def __init__(self, period_s: float = 0.2) -> None:
        self.period = period_s
        self.pids: dict[str, int] = {}
        self.last: dict[str, dict] = {}
        self.hwm: dict[str, int] = {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)

    def __enter__(self) -> Sampler:
        self._thread.start()
        return self

    def __exit__(self, *_exc) -> None:
        self._stop.set()
        self._thread.join(timeout=5.0)

    def snapshot(self) -> dict[str, dict]:
        if len(self.pids) < 4:
            self.pids.update(children_by_role())
        snap = {}
        for role, pid in self.pids.items():
            st = proc_stat(pid)
            if st is not None:
                snap[role] = st
                self.last[role] = st
                self.hwm[role] = max(self.hwm.get(role, 0), st['VmHWM'])
        return snap

    def _loop(self) -> None:
        while not self._stop.is_set():
            self.snapshot()
            self._stop.wait(self.period)


def median(values: list[float]) -> float | None:
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def spread(values: list[float]) -> dict:
    values = [v for v in values if v is not None]
    if not values:
        return {'median': None}
    return {'median': round(statistics.median(values), 4), 'min': round(min(values), 4),
            'max': round(max(values), 4), 'n': len(values)}


# ---------------------------------------------------------------------- DDS reference
def _env_domain(stack: contextlib.ExitStack) -> dict[str, str]:
    from auv_sil.graph.runner import claim_domain, graph_env
    dom = stack.enter_context(claim_domain(None))
    return graph_env(dom, network=False)


def _start(args: list[str], env: dict[str, str], wait_ready: bool = True) -> subprocess.Popen:
    p = subprocess.Popen([sys.executable, str(HERE / 'dds_micro.py'), *args], env=env, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, stdin=subprocess.DEVNULL)
    if wait_ready:
        deadline = time.monotonic() + 60
        assert p.stdout is not None
        while time.monotonic() < deadline:
            line = p.stdout.readline()
            if not line:
                raise RuntimeError(f'dds_micro {args[0]} exited before READY')
            if line.startswith('READY'):
                break
    return p


def _result(p: subprocess.Popen, timeout: float = 300.0) -> dict:
    out, _ = p.communicate(timeout=timeout)
    for line in out.splitlines():
        if line.startswith('RESULT '):
            return json.loads(line[7:])
    raise RuntimeError(f'dds_micro gave no result (exit {p.returncode}): {out[-2000:]}')


def _stop_all(procs: list[subprocess.Popen]) -> list[dict]:
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    return [_result(p, 30.0) for p in procs]


def bench_dds(repeats: int, n: int, k: int) -> dict:
    runs = []
    for _ in range(repeats):
        with contextlib.ExitStack() as stack:
            env = _env_domain(stack)
            e1 = _start(['echo', '--sinks', 'r1,r2'], env)
            e2 = _start(['echo', '--sinks', 'r2'], env)
            try:
                ping = _start(['ping', '--peers', f'{e1.pid},{e2.pid}', '--n', str(n), '--k', str(k)], env,
                              wait_ready=False)
                res = _result(ping, 600.0)
            finally:
                echoes = _stop_all([e1, e2])
            res['echo'] = echoes
            runs.append(res)
    rt = [r['round_trip'] for r in runs]
    out = {'runs': runs, 'round_trip': {
        key: spread([r[key] for r in rt]) for key in ('median_us', 'p90_us', 'mean_us', 'wall_us_per_trip',
                                                       'cpu_us_per_trip_ping', 'cpu_us_per_trip_echo',
                                                       'rtf_ceiling_1khz_one_trip')}}
    out['round_trip']['publish_median_us'] = spread([r['publish']['median_us'] for r in rt])
    pub: dict = {}
    for name in runs[0]['publish']:
        pub[name] = {key: round(median([r['publish'][name][key] for r in runs]), 2)
                     for key in runs[0]['publish'][name]}
    out['publish'] = pub
    out['deserialize'] = {name: {key: round(median([r['deserialize'][name][key] for r in runs]), 2)
                                 for key in runs[0]['deserialize'][name]} for name in runs[0]['deserialize']}
    out['idle_spin_once_us'] = round(median([r['idle_spin_once_us'] for r in runs]), 2)
    out['empty_take_us'] = round(median([r['empty_take_us'] for r in runs]), 2)
    return out


def bench_skeleton(variants: list[str], repeats: int, steps: int) -> dict:
    from dds_micro import variant_topics
    out: dict = {}
    for variant in variants:
        runs = []
        for _ in range(repeats):
            with contextlib.ExitStack() as stack:
                env = _env_domain(stack)
                v = variant_topics(variant)
                procs = []
                try:
                    if v['rec']:
                        procs.append(_start(['sk_rec', '--variant', variant], env))
                    procs.append(_start(['sk_waves', '--variant', variant], env))
                    procs.append(_start(['sk_ctrl', '--variant', variant], env))
                    plant = _start(['sk_plant', '--variant', variant, '--steps', str(steps)], env, wait_ready=False)
                    res = _result(plant, 600.0)
                finally:
                    others = _stop_all(procs)
                res['others'] = others
                res['cpu_us_per_step_all'] = res['cpu_us_per_step'] + sum(o['cpu_us_per_step'] for o in others)
                runs.append(res)
        out[variant] = {'runs': runs, 'rtf_at_1ms': spread([r['rtf_at_1ms'] for r in runs]),
                        'step_median_us': spread([r['step']['median_us'] for r in runs]),
                        'cpu_us_per_step_all': spread([r['cpu_us_per_step_all'] for r in runs]),
                        'cpu_us_per_step': {r2: round(median(
                            [r['cpu_us_per_step'] if r2 == 'sk_plant' else
                             next(o['cpu_us_per_step'] for o in r['others'] if o['role'] == r2) for r in runs]), 1)
                            for r2 in ['sk_plant'] + [o['role'] for o in runs[0]['others']]}}
        print(f'  skeleton {variant:8s} RTF {out[variant]["rtf_at_1ms"]["median"]:.2f}  '
              f'CPU {out[variant]["cpu_us_per_step_all"]["median"]:.0f} us/step (all processes)', flush=True)
    return out


# ---------------------------------------------------------------------- the node graph
def dir_bytes(path: pathlib.Path) -> int:
    return sum(f.stat().st_size for f in path.rglob('*') if f.is_file())


def graph_run(rate_hz: float, duration_s: float, work: pathlib.Path, name: str,
              profile_dir: pathlib.Path | None = None, overrides: dict | None = None,
              layout: str = 'processes', live_port: int = 0, intra_process: bool = True) -> dict:
    from auv_sil.graph.runner import GraphOptions, run_graph
    from auv_sil.sim.scenario import ModelTerms, Scenario
    # Below 200 Hz the FULL inversion's backward-difference v_dot term is unstable
    # (docs/explanation/controller_findings.md); PAPER has the same message pattern (the controller also
    # reads /auv/odom), so the transport measured is the same.
    terms = ModelTerms.FULL if rate_hz >= 200.0 else ModelTerms.PAPER
    s = Scenario(duration_s=duration_s, transient_s=min(50.0, 0.5 * duration_s), control_rate_hz=rate_hz,
                 model_terms=terms)
    if overrides:
        s = s.replace(**overrides)
        terms = s.model_terms
    bag = work / name
    marks: list[tuple[float, float, dict]] = []
    old = os.environ.get('AUV_SIL_PROFILE')
    if profile_dir is not None:
        profile_dir.mkdir(parents=True, exist_ok=True)
        os.environ['AUV_SIL_PROFILE'] = str(profile_dir)
    else:
        os.environ.pop('AUV_SIL_PROFILE', None)
    load0 = loadavg()
    try:
        with Sampler() as sampler:
            def progress(sim: float, wall: float, _rtf: float) -> None:
                marks.append((sim, wall, sampler.snapshot()))
            run = run_graph(s, bag, GraphOptions(progress_interval_s=1.0, layout=layout, live_port=live_port,
                                                 intra_process=intra_process), progress=progress)
    finally:
        if old is None:
            os.environ.pop('AUV_SIL_PROFILE', None)
        else:
            os.environ['AUV_SIL_PROFILE'] = old
    res: dict = {'rate_hz': rate_hz, 'layout': layout, 'model_terms': terms.name.lower(), 'duration_s': duration_s,
                 'status': run.status, 'reason': run.reason,
                 'rtf': run.rtf, 'wall_s': round(run.wall_s, 3), 'sim_s': run.sim_s,
                 'lockstep_wall_s': round(run.sim_s / run.rtf, 3) if run.rtf else None,
                 'load_start': load0, 'load_end': loadavg(),
                 'peak_rss_mb': {r: round(v / 1024, 1) for r, v in sampler.hwm.items()},
                 'threads': {r: v.get('Threads') for r, v in sampler.last.items()}}
    res['overhead_s'] = round(run.wall_s - res['lockstep_wall_s'], 3) if res['lockstep_wall_s'] else None
    # CPU and context switches per step between the first and the last progress report
    full = [m for m in marks if len(m[2]) >= (1 if layout == 'composed' else 4)]
    if len(full) >= 2:
        (s1, w1, a), (s2, w2, b) = full[0], full[-1]
        steps = (s2 - s1) * rate_hz
        if steps > 0:
            res['steady'] = {'sim_s': round(s2 - s1, 3), 'rtf': round((s2 - s1) / max(w2 - w1, 1e-9), 4)}
            res['cpu_us_per_step'] = {r: round(1e6 * (b[r]['cpu_s'] - a[r]['cpu_s']) / steps, 1) for r in a if r in b}
            res['cpu_us_per_step']['total'] = round(sum(res['cpu_us_per_step'].values()), 1)
            res['cpu_us_per_step_dds_threads'] = {
                r: round(1e6 * max(0.0, b[r]['cpu_other_threads_s'] - a[r]['cpu_other_threads_s']) / steps, 1)
                for r in a if r in b}  # a lower bound: a thread that ended in between takes its CPU with it
            res['ctx_per_step'] = {r: round((b[r]['voluntary_ctxt_switches'] - a[r]['voluntary_ctxt_switches']
                                             + b[r]['nonvoluntary_ctxt_switches']
                                             - a[r]['nonvoluntary_ctxt_switches']) / steps, 2) for r in a if r in b}
            res['involuntary_ctx_per_step'] = {
                r: round((b[r]['nonvoluntary_ctxt_switches'] - a[r]['nonvoluntary_ctxt_switches']) / steps, 2)
                for r in a if r in b}
    if bag.exists():
        size = dir_bytes(bag)
        res['bag_bytes'] = size
        res['bag_bytes_per_sim_s'] = round(size / max(run.sim_s, 1e-9))
    rec_log = bag.with_name(bag.name + '.run') / ('graph.log' if layout == 'composed' else 'recorder.log')
    m = re.search(r'CLOSED recorder messages=(\d+)', rec_log.read_text() if rec_log.exists() else '')
    if m:
        res['messages'] = int(m.group(1))
    return res


def bench_graph(rates: list[float], duration_s: float, repeats: int, work: pathlib.Path,
                layout: str = 'processes') -> dict:
    out: dict = {}
    for rate in rates:
        key = f'{rate:g}hz'
        runs = []
        for i in range(repeats):
            name = f'{"graph" if layout == "processes" else layout}_{key}_{i}'
            r = graph_run(rate, duration_s, work, name, layout=layout)
            runs.append(r)
            print(f'  graph {layout} {key:7s} run {i + 1}/{repeats}: {r["status"]} RTF {r["rtf"]:.3f}  wall {r["wall_s"]:.1f} s  '
                  f'CPU {r.get("cpu_us_per_step", {}).get("total", float("nan")):.0f} us/step  '
                  f'load {r["load_start"][0]:.2f}->{r["load_end"][0]:.2f}', flush=True)
            _drop_run(work, name)
        ok = [r for r in runs if r['status'] == 'ok']
        roles = sorted({k for r in ok for k in r.get('cpu_us_per_step', {})})
        out[key] = {
            'runs': runs,
            'rtf': spread([r['rtf'] for r in ok]),
            'wall_s': spread([r['wall_s'] for r in ok]),
            'overhead_s': spread([r['overhead_s'] for r in ok]),
            'cpu_us_per_step': {ro: median([r['cpu_us_per_step'].get(ro) for r in ok if 'cpu_us_per_step' in r])
                                for ro in roles},
            'ctx_per_step': {ro: median([r['ctx_per_step'].get(ro) for r in ok if 'ctx_per_step' in r])
                             for ro in roles if ro != 'total'},
            'cpu_us_per_step_dds_threads': {
                ro: median([r['cpu_us_per_step_dds_threads'].get(ro) for r in ok if 'cpu_us_per_step_dds_threads' in r])
                for ro in roles if ro != 'total'},
            'peak_rss_mb': {ro: max(r['peak_rss_mb'].get(ro, 0) for r in ok) for ro in
                            sorted({k for r in ok for k in r['peak_rss_mb']})} if ok else {},
            'bag_bytes_per_sim_s': median([r.get('bag_bytes_per_sim_s') for r in ok]),
            'messages_per_sim_s': median([r['messages'] / r['sim_s'] for r in ok if 'messages' in r and r['sim_s']]),
        }
        if ok:
            # one run of the documented record length through the graph, start-up included
            from auv_sil.sim.scenario import Scenario
            record = Scenario().duration_s
            rtf, over = out[key]['rtf']['median'], out[key]['overhead_s']['median']
            out[key]['record_s'] = record
            out[key]['runs_per_hour'] = round(3600.0 / (record / rtf + over), 1)
    return out


def _drop_run(work: pathlib.Path, name: str) -> None:
    """Remove a benchmark run's bag and its side folder."""
    shutil.rmtree(work / name, ignore_errors=True)
    shutil.rmtree(work / f'{name}.run', ignore_errors=True)


def _variant_summary(rs: list[dict]) -> dict:
    """RTF spread and median CPU per step of one variant's runs (the ok ones), with the runs."""
    ok = [r for r in rs if r['status'] == 'ok']
    return {'rtf': spread([r['rtf'] for r in ok]),
            'cpu_us_per_step': median([r.get('cpu_us_per_step', {}).get('total') for r in ok]),
            'runs': rs}


def bench_intra(duration_s: float, repeats: int, work: pathlib.Path) -> dict:
    """The composed layout at 1 kHz with its intra-process delivery (the default) and with every
    message through DDS (``intra_process=False``): ``repeats`` pairs, the order alternated."""
    runs: dict[str, list[dict]] = {'intra': [], 'dds': []}
    for i in range(repeats):
        for variant in (('intra', 'dds') if i % 2 == 0 else ('dds', 'intra')):
            name = f'intra_{variant}_{i}'
            r = graph_run(1000.0, duration_s, work, name, layout='composed', intra_process=variant == 'intra')
            runs[variant].append(r)
            print(f'  composed 1khz {variant:5s} run {i + 1}/{repeats}: {r["status"]} RTF {r["rtf"]:.3f}  '
                  f'CPU {r.get("cpu_us_per_step", {}).get("total", float("nan")):.0f} us/step  '
                  f'load {r["load_start"][0]:.2f}->{r["load_end"][0]:.2f}', flush=True)
            _drop_run(work, name)
    out: dict = {variant: _variant_summary(rs) for variant, rs in runs.items()}
    a, b = out['intra']['rtf'].get('median'), out['dds']['rtf'].get('median')
    out['rtf_ratio'] = round(a / b, 3) if a and b else None
    return out


def bench_live(duration_s: float, repeats: int, work: pathlib.Path) -> dict:
    """RTF at 1 kHz without the live view, with it and no client, and with a client that
    subscribes to every topic; the three interleaved per repeat, both layouts."""
    import socket

    sys.path.insert(0, str(ROOT / 'tests'))
    from support.foxglove_client import FoxgloveClient

    from auv_io.contract import TOPIC_TYPES

    out: dict = {}
    for layout in ('processes', 'composed'):
        runs: dict[str, list[dict]] = {'off': [], 'live_no_client': [], 'live_client': []}
        for i in range(repeats):
            for variant in runs:
                port = 0
                client = None
                if variant != 'off':
                    with socket.socket() as sock:
                        sock.bind(('127.0.0.1', 0))
                        port = sock.getsockname()[1]
                if variant == 'live_client':
                    client = FoxgloveClient(f'ws://127.0.0.1:{port}', subscribe=list(TOPIC_TYPES),
                                            connect_timeout_s=60.0).start()
                name = f'live_{layout}_{variant}_{i}'
                r = graph_run(1000.0, duration_s, work, name, layout=layout, live_port=port)
                if client is not None:
                    client.join(10.0)
                    client.stop()
                    r['client_messages'] = sum(len(v) for v in client.messages.values())
                runs[variant].append(r)
                print(f'  live {layout} {variant:15s} run {i + 1}/{repeats}: {r["status"]} RTF {r["rtf"]:.3f}  '
                      f'CPU {r.get("cpu_us_per_step", {}).get("total", float("nan")):.0f} us/step'
                      + (f'  client got {r["client_messages"]} messages' if client is not None else ''), flush=True)
                _drop_run(work, name)
        e: dict = {variant: _variant_summary(rs) for variant, rs in runs.items()}
        e['live_client']['client_messages'] = [r.get('client_messages') for r in runs['live_client']]
        base = e['off']['rtf'].get('median')
        for variant in ('live_no_client', 'live_client'):
            med = e[variant]['rtf'].get('median')
            e[variant]['rtf_change_pct'] = round(100.0 * (med / base - 1.0), 1) if base and med else None
        out[layout] = e
    return out


def bench_profile(rates: list[float], durations: dict[float, float], work: pathlib.Path,
                  layouts: tuple[str, ...] = ('processes', 'composed')) -> dict:
    out: dict = {}
    for layout in layouts:
        for key, entry in _bench_profile(rates, durations, work, layout).items():
            out[key if layout == 'processes' else f'{key} composed'] = entry
    return out


def _bench_profile(rates: list[float], durations: dict[float, float], work: pathlib.Path, layout: str) -> dict:
    out: dict = {}
    for rate in rates:
        key = f'{rate:g}hz'
        pdir = work / f'profdata_{key}_{layout}'
        r = graph_run(rate, durations[rate], work, f'prof_{key}_{layout}', profile_dir=pdir, layout=layout)
        entry: dict = {'rtf_profiled': r['rtf'], 'duration_s': durations[rate], 'status': r['status'],
                       'cpu_us_per_step_profiled': r.get('cpu_us_per_step'), 'nodes': {}}
        steps = int(round(r['sim_s'] * rate))
        period = r['lockstep_wall_s'] / max(steps, 1) if r['lockstep_wall_s'] else 0.0
        for node in ('plant', 'waves', 'controller', 'recorder', 'graph'):  # graph: the composed layout's one process
            f = pdir / f'{node}.prof'
            if f.exists():
                entry['nodes'][node] = profile_split.per_step(str(f), steps, period)
        out[key] = entry
        shutil.rmtree(work / f'prof_{key}_{layout}', ignore_errors=True)
        shutil.rmtree(work / f'prof_{key}_{layout}.run', ignore_errors=True)
        print(f'  profile {layout} {key}: RTF {r["rtf"]:.3f} (profiled)', flush=True)
    return out


# ---------------------------------------------------------------------- in-process
def bench_engine(repeats: int, duration_s: float) -> dict:
    import numpy as np  # noqa: F401
    from auv_sil.sim import engine
    from auv_core.frames import roll_pitch_via_rep103 as roll_pitch
    from auv_sil.sim.engine import build_cores
    from auv_sil.sim.scenario import Scenario
    s = Scenario(duration_s=duration_s, transient_s=0.0)
    engine.run(dataclasses.replace(s, duration_s=0.01))  # compile / load the JIT cache first
    wall, cpu = [], []
    for _ in range(repeats):
        c0 = time.process_time()
        r = engine.run(s)  # compiled cores: the fused loop (engine_jit.run_loop)
        cpu.append(1e6 * (time.process_time() - c0) / r.steps)
        wall.append(r.us_per_step)
    # the same run stepped through the compiled classes (the nodes' calls), and all-reference
    s_short = dataclasses.replace(s, duration_s=min(duration_s, 5.0))
    stepwise = [engine.run(s_short, fused=False).us_per_step for _ in range(repeats)]
    reference = [engine.run(s_short, compiled=False).us_per_step for _ in range(repeats)]
    startup = {}
    code = ('import time; t0 = time.perf_counter(); from auv_sil.sim import engine; '
            'from auv_sil.sim.scenario import Scenario; '
            's = Scenario(duration_s=0.001, transient_s=0.0); c = engine.build_cores(s); '
            'x = c.plant.state_list(); w = c.waves.wrench(0.0, x[0:6], x[6:12], [0.0] * 6); '
            'o = c.controller.step(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, x[12:16], x[16:20], [0.0] * 6, '
            'v=0.0, w=0.0, vdot=0.0, wdot=0.0, rdot=0.0); c.plant.step(o.omega_cmd, w, 1e-3); '
            't1 = time.perf_counter(); engine.run(s); print(t1 - t0, time.perf_counter() - t0)')
    for label, env_cores in (('compiled', 'compiled'), ('reference', 'reference')):
        runs = []
        for _ in range(3):
            out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                                 env=dict(os.environ, AUV_SIL_CORES=env_cores), timeout=600)
            if out.returncode == 0:
                runs.append([float(v) for v in out.stdout.split()])
        if runs:
            startup[label] = {'import_build_first_step_s': spread([r[0] for r in runs]),
                              'plus_first_engine_run_s': spread([r[1] for r in runs])}
    # the engine's loop (auv_sil.sim.engine.run), each core timed on its own (perf_counter around
    # each call); keep it in step with engine.run
    cores = build_cores(s)
    plant, waves, controller, motion = cores.plant, cores.waves, cores.controller, cores.motion
    n, tc = min(s.n_steps, 5000), s.control_period
    acc = dict.fromkeys(('state_list', 'motion_update', 'wave_wrench', 'imu_attitude', 'controller_step',
                         'plant_step'), 0.0)
    pc = time.perf_counter
    wave_prev = [0.0] * 6
    from auv_sil.sim.scenario import ModelTerms
    coupled = controller.params.model_terms is not ModelTerms.MEASURED
    loop_c0, loop_w0 = time.process_time(), pc()
    for k in range(n):
        t = k * tc
        t0 = pc()
        x = plant.state_list()
        t1 = pc()
        eta, nu, alpha, omega = x[0:6], x[6:12], x[12:16], x[16:20]
        nd = motion.update(nu)
        t2 = pc()
        wave = waves.wrench(t, eta, nu, nd)
        t3 = pc()
        phi, theta = roll_pitch(eta[3], eta[4], eta[5])
        t4 = pc()
        if coupled:  # as auv_sil.sim.engine.run does
            out = controller.step(t, phi, theta, nu[3], nu[4], nu[5], alpha, omega, wave_prev,
                                  v=nu[1], w=nu[2], vdot=nd[1], wdot=nd[2], rdot=nd[5])
        else:
            out = controller.step(t, phi, theta, nu[3], nu[4], nu[5], alpha, omega, wave_prev)
        t5 = pc()
        plant.step(out.omega_cmd, wave, tc)
        t6 = pc()
        wave_prev = wave
        for key, dt in zip(acc, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4, t6 - t5)):
            acc[key] += dt
    cpu_share = (time.process_time() - loop_c0) / max(pc() - loop_w0, 1e-9)  # < 1 when the machine is oversubscribed
    return {'us_per_step_wall': spread(wall), 'us_per_step_cpu': spread(cpu), 'duration_s': duration_s,
            'stepwise_compiled_us_per_step_wall': spread(stepwise),
            'reference_us_per_step_wall': spread(reference), 'startup_warm_cache': startup,
            'breakdown_us_per_step': {k: round(1e6 * v / n, 2) for k, v in acc.items()},
            'breakdown_cpu_share': round(cpu_share, 3),
            'breakdown_cpu_us_per_step': {k: round(1e6 * v / n * min(cpu_share, 1.0), 2) for k, v in acc.items()}}


def bench_plant(repeats: int, quick: bool) -> dict:
    """``Plant.step`` us per call, compiled (plant_jit) against its plain-float reference
    (``compiled=False``; SERVO: FinServo), per actuator mode at its bench rate: IDEAL and
    LIMITED at Tc = 1 ms (one RK4 sub-step), SERVO (the realistic preset's plant, fin lift
    on) at Tc = 10 ms (10 sub-steps). Repeats interleave the variants (one sitting). Then the
    realistic preset in-process (servo plant, realistic sensors: the classes stepped from
    Python), with the plant compiled and with its reference path, in s per 200 s record."""
    import functools
    from unittest import mock

    import numpy as np

    from auv_core.actuator import ActuatorMode, ActuatorParams
    from auv_plant.model import Plant
    from auv_sil.sim import engine
    from auv_sil.sim.scenario import Scenario, core_params
    paper = core_params(Scenario()).plant
    cases = {
        'ideal_1ms': (paper, 1e-3, 2000 if quick else 5000),
        'limited_1ms': (dataclasses.replace(paper, actuator=ActuatorParams(mode=ActuatorMode.LIMITED)), 1e-3,
                        2000 if quick else 5000),
        'servo_10ms': (core_params(Scenario.from_mapping({'preset': 'realistic'})).plant, 1e-2,
                       300 if quick else 1000),
    }
    rng = np.random.default_rng(0)

    def inputs(tc: float, n: int) -> tuple[list, list]:
        # a 0.5 Hz, 0.8 rad/s fin-rate command flaps the fins +-0.25 rad (inside the stops),
        # the fin pairs paired as the controller sends them; numpy arrays, as the engine passes
        cmds = [np.array([1.0, -1.0, 1.0, -1.0]) * 0.8 * np.cos(np.pi * k * tc) for k in range(n)]
        taus = [rng.normal(size=6) * [50, 500, 500, 80, 300, 100] for _ in range(n)]
        return cmds, taus

    data = {name: inputs(tc, n) for name, (_, tc, n) in cases.items()}
    wall: dict = {f'{name}_{v}': [] for name in cases for v in ('compiled', 'reference')}
    cpu: dict = {key: [] for key in wall}
    for name, (pp, tc, _) in cases.items():  # compile / load the JIT cache first
        Plant(pp).step(data[name][0][0], data[name][1][0], tc)
    for _ in range(repeats):
        for name, (pp, tc, n) in cases.items():
            cmds, taus = data[name]
            for variant in ('compiled', 'reference'):
                plant = Plant(pp, eta0=[0.0, 0.0, 5.0, 0.0, 0.0, 0.0], compiled=variant == 'compiled')
                assert plant.compiled == (variant == 'compiled')
                step = plant.step
                c0, t0 = time.process_time(), time.perf_counter()
                for k in range(n):
                    step(cmds[k], taus[k], tc)
                wall[f'{name}_{variant}'].append(1e6 * (time.perf_counter() - t0) / n)
                cpu[f'{name}_{variant}'].append(1e6 * (time.process_time() - c0) / n)
    out: dict = {'us_per_step_wall': {k: spread(v) for k, v in wall.items()},
                 'us_per_step_cpu': {k: spread(v) for k, v in cpu.items()},
                 'steps': {name: n for name, (_, _, n) in cases.items()},
                 'tc_s': {name: tc for name, (_, tc, _) in cases.items()},
                 'sub_steps': {name: round(tc / pp.h) for name, (pp, tc, _) in cases.items()}}
    out['reference_over_compiled_wall'] = {
        name: round(median(wall[f'{name}_reference']) / median(wall[f'{name}_compiled']), 1) for name in cases}
    # the realistic preset in-process: what the servo plant's compilation buys a run
    rec_s = 5.0 if quick else 20.0
    s = Scenario.from_mapping({'preset': 'realistic', 'duration_s': rec_s, 'transient_s': 0.0})
    engine.run(dataclasses.replace(s, duration_s=0.1))
    real: dict = {'compiled': [], 'reference_plant': []}
    for _ in range(repeats):
        real['compiled'].append(engine.run(s, fused=False).wall_s * 200.0 / rec_s)
        with mock.patch.object(engine, 'Plant', functools.partial(Plant, compiled=False)):
            real['reference_plant'].append(engine.run(s, fused=False).wall_s * 200.0 / rec_s)
    out['realistic_engine'] = {'record_s': rec_s, 's_per_200s_record': {k: spread(v) for k, v in real.items()}}
    for name in cases:
        print(f'  plant {name}: compiled {median(wall[name + "_compiled"]):.1f} us, reference '
              f'{median(wall[name + "_reference"]):.1f} us per step (wall)', flush=True)
    return out


def bench_experiment(quick: bool, work: pathlib.Path) -> dict:
    out_dir = work / 'experiment'
    cmd = [sys.executable, '-m', 'auv_sil.cli', 'experiment', '--disturbance', 'feedforward', '--out', str(out_dir)]
    if quick:
        cmd += ['--duration', '20', '--transient', '5']
    from auv_sil.sim.scenario import Scenario
    record_s = 20.0 if quick else Scenario().duration_s  # the documented record length (Scenario default)
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    load0 = loadavg()
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=str(ROOT), timeout=3000)
    wall = time.monotonic() - t0
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    res = {'command': ' '.join(['python'] + cmd[1:-2]), 'exit': p.returncode, 'wall_s_total': round(wall, 2),
           'cpu_s_children': round(ru1.ru_utime + ru1.ru_stime - ru0.ru_utime - ru0.ru_stime, 2),
           'record_s': record_s, 'load_start': load0, 'load_end': loadavg()}
    m = re.search(r'(\d+) runs, (\d+) control steps in ([\d.]+) s wall \(([\d.]+) us per step per worker\)', p.stdout)
    if m:
        res.update(runs=int(m.group(1)), steps=int(m.group(2)), wall_s=float(m.group(3)),
                   us_per_step_per_worker=float(m.group(4)))
    if res.get('steps'):
        res['cpu_us_per_step'] = round(1e6 * res['cpu_s_children'] / res['steps'], 1)
    per_run = [float(x) for x in re.findall(r'([\d.]+) us/step', p.stdout)]
    if per_run:
        res['us_per_step_runs'] = spread(per_run)
    if p.returncode != 0:
        res['stderr'] = p.stderr[-2000:]
    shutil.rmtree(out_dir, ignore_errors=True)
    return res


def bench_waves(repeats: int, calls: int, brute: bool) -> dict:
    import numpy as np
    from auv_sil.sim.scenario import Scenario, core_params
    from auv_waves.loads import HullWaveLoads
    p = core_params(Scenario()).waves
    model = HullWaveLoads(p, Scenario().control_period)
    eta, nu, nd = [0.3, 0.1, 5.0, 0.01, 0.02, 0.0], [1.832, 0.01, -0.02, 0.01, 0.02, 0.0], [0.0] * 6
    for _ in range(2000):
        model.wrench(0.5, eta, nu, nd)
    per_call, per_call_cpu = [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        for i in range(calls):
            model.wrench(i * 1e-3, eta, nu, nd)
        per_call.append(1e6 * (time.perf_counter() - t0) / calls)
        per_call_cpu.append(1e6 * (time.process_time() - c0) / calls)
    ref_model = HullWaveLoads(p, Scenario().control_period, compiled=False)
    ref_call = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for i in range(calls):
            ref_model.wrench(i * 1e-3, eta, nu, nd)
        ref_call.append(1e6 * (time.perf_counter() - t0) / calls)
    # the kernel alone, in a compiled loop (as the engine's fused loop calls it)
    import numba

    from auv_waves import loads_jit

    @numba.njit
    def _loop(n, e, v, a, sc, ph, amp, vtt, ust, nub, b0, tm, xb, yb, out):
        z = 0.0
        for i in range(n):
            z += loads_jit.wrench_into(i * 1e-3, e, v, a, sc, ph, amp, vtt, ust, nub, b0, tm, xb, yb, out)
        return z
    ka = model.kernel_args
    e_, v_, a_, o_ = np.array(eta), np.array(nu), np.array(nd), np.empty(6)
    _loop(10, e_, v_, a_, *ka, o_)
    kernel = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        _loop(calls, e_, v_, a_, *ka, o_)
        kernel.append(1e6 * (time.perf_counter() - t0) / calls)
    res: dict = {'n_components': model.sea.n_components, 'drag_columns': model.n_points,
                 'reference_us_per_call': spread(ref_call), 'kernel_in_compiled_loop_us': spread(kernel),
                 'kernel_rank': int(ka[3].shape[1]),
                 'fused_map_shape': list(model._W.shape), 'us_per_call': spread(per_call),
                 'cpu_us_per_call': spread(per_call_cpu),
                 'moment_arms': p.moment_arms.name.lower()}
    with contextlib.suppress(Exception):
        import threadpoolctl
        res['blas'] = [{k: i.get(k) for k in ('internal_api', 'version', 'architecture', 'num_threads')}
                       for i in threadpoolctl.threadpool_info()]
    if brute:
        if str(ROOT / 'tests') not in sys.path:  # the test module imports the tests' support package
            sys.path.insert(0, str(ROOT / 'tests'))
        spec = importlib.util.spec_from_file_location('_thl', ROOT / 'tests' / 'unit' / 'test_hull_loads.py')
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)  # type: ignore[union-attr]
        states = [('test_state_t2', 2.0, mod.ETA, mod.NU, mod.NU_DOT),
                  ('paper_5m_beam_t37', 37.1, np.array([68.0, 0.0, 5.0, 0.0, 0.0, 0.0]),
                   np.array([1.832, 0.02, -0.01, 0.01, 0.005, 0.0]), np.array([0.0, 0.01, 0.02, 0.03, -0.01, 0.0]))]
        # The brute force follows the state's own depth, so compare the production path in
        # the same mode (ACTUAL); the default NOMINAL attenuates at 5 m whatever eta[2] says.
        import dataclasses

        from auv_waves.params import DepthReference
        model = HullWaveLoads(dataclasses.replace(p, depth_reference=DepthReference.ACTUAL),
                              Scenario().control_period)
        errs = {}
        for name, t, e, v, a in states:
            t0 = time.perf_counter()
            ref = mod.brute_force(p, model.sea, t, e, v, a)
            bf_s = time.perf_counter() - t0
            parts = model.wrench_parts(t, e, v, a)
            got = model.wrench(t, e, v, a)
            total = sum(ref)
            scale = float(np.max(np.abs(total)))
            row = {'max_abs_err_over_max_abs': float(np.max(np.abs(got - total)) / scale),
                   'roll_K_rel_err': float(abs(got[3] - total[3]) / max(abs(total[3]), 1e-12)),
                   'pitch_M_rel_err': float(abs(got[4] - total[4]) / max(abs(total[4]), 1e-12)),
                   'brute_force_s': round(bf_s, 2)}
            for pname, g, r in zip(('drag', 'inertia_wave', 'inertia_body'),
                                   (parts.drag, parts.inertia_wave, parts.inertia_body), ref):
                row[f'{pname}_err_over_max'] = float(np.max(np.abs(g - r)) / max(float(np.max(np.abs(r))), 1e-12))
            errs[name] = row
        res['error_vs_brute_force'] = errs
    return res


# ---------------------------------------------------------------------- table
def bench_sweep(repeats: int, quick: bool, work: pathlib.Path) -> dict:
    """Sweep throughput on LocalClusters of 1 and 2 workers, and the overhead per task."""
    from auv_sil.sweeps.sweep import connect, run_sweep
    from auv_sil.sweeps.spec import parse_spec, plan

    record_s = 3.0 if quick else 10.0
    grid = {'depth_m': [5.0, 10.0], 'encounter_deg': [45.0, 90.0, 135.0], 'mode': ['off', 'roll_only', 'integrated']}
    busy = plan(parse_spec({'base': {'duration_s': record_s, 'transient_s': 1.0}, 'grid': grid, 'seeds': 2}))
    n_tiny = 40 if quick else 100
    # one 1-step run per task (the OFF mode only, so that each batch is one run)
    tiny = plan(parse_spec({'base': {'duration_s': 0.001, 'transient_s': 0.0}, 'grid': {'mode': ['off']},
                            'seeds': n_tiny}))
    out: dict = {'record_s': record_s, 'runs': len(busy.runs), 'tasks': len(busy.batches),
                 'tiny_tasks': len(tiny.batches)}
    counter = iter(range(10 ** 6))
    for n in (1, 2):
        t0 = time.monotonic()
        with connect(n_workers=n) as client:
            start_s = time.monotonic() - t0
            rate, eff, over = [], [], []
            run_sweep(tiny, work / f'sweep-warm-{n}', client)  # workers import the engine once
            for _ in range(repeats):
                res = run_sweep(busy, work / f'sweep-{n}-{next(counter)}', client)
                assert res.ran == len(busy.runs) and res.failed == 0, (res.ran, res.failed)
                rate.append(res.sim_s / res.wall_s / n)
                compute = sum(float(r['wall_s']) for r in res.rows.values())
                eff.append(compute / (res.wall_s * n))
                res = run_sweep(tiny, work / f'sweep-tiny-{n}-{next(counter)}', client)
                compute = sum(float(r['wall_s']) for r in res.rows.values())
                over.append(1e3 * (res.wall_s * n - compute) / len(tiny.batches))
        out[f'workers_{n}'] = {'sim_s_per_wall_s_per_worker': spread(rate), 'busy_share': spread(eff),
                               'overhead_ms_per_task': spread(over), 'cluster_start_s': round(start_s, 2)}
    one, two = out['workers_1'], out['workers_2']
    r1, r2 = one['sim_s_per_wall_s_per_worker']['median'], two['sim_s_per_wall_s_per_worker']['median']
    out['scaling_2_over_1'] = round(2 * r2 / r1, 3) if r1 and r2 else None
    return out


def bench_realistic(repeats: int, quick: bool) -> dict:
    """The realistic preset in-process (realistic sensors, servo plant, 100 Hz control), us
    per 1 ms plant step, for each law: the fused loop (``engine_realistic_jit``, the engine's
    default), the classes stepped from Python with their compiled kernels (``fused=False``:
    the nodes' path), the same with the law's plain-float reference (for observer_smc: the
    engine before issue 26), and every core's reference (``compiled=False``). The variants
    are interleaved in each repeat (one sitting). Then the cost of building the cores, with
    a new sea and with the sea of the previous run (``core_cache``)."""
    from unittest import mock

    from auv_sil.sim import core_cache, engine
    from auv_sil.sim.scenario import Scenario

    rec_s = 5.0 if quick else 20.0
    laws = ('observer_smc', 'paper_smc')
    scen = {law: Scenario.from_mapping({'preset': 'realistic', 'law': law, 'duration_s': rec_s,
                                        'transient_s': 0.0}) for law in laws}
    short = {law: dataclasses.replace(s, duration_s=min(rec_s, 5.0)) for law, s in scen.items()}
    n_sub = {law: round(s.control_period / s.plant_step_s) for law, s in scen.items()}
    real_build_law = engine.build_law

    def law_ref(s, compiled=None):  # the law alone as its plain-float reference
        return real_build_law(s, compiled=False)

    def run(law: str, variant: str):
        s = scen[law]
        if variant == 'fused':
            return engine.run(s)
        if variant == 'per_step':
            return engine.run(s, fused=False)
        if variant == 'per_step_reference_law':
            with mock.patch.object(engine, 'build_law', law_ref):
                return engine.run(s, fused=False)
        return engine.run(short[law], compiled=False)  # 'reference': every core's reference

    variants = {'observer_smc': ('fused', 'per_step', 'per_step_reference_law', 'reference'),
                'paper_smc': ('fused', 'per_step', 'reference')}
    for law in laws:  # compile / load the JIT cache first
        for v in variants[law]:
            engine.run(dataclasses.replace(short[law], duration_s=0.1), **(
                {'fused': False} if v.startswith('per_step') else {'compiled': False} if v == 'reference' else {}))
    wall: dict = {f'{law}_{v}': [] for law in laws for v in variants[law]}
    cpu: dict = {k: [] for k in wall}
    for i in range(repeats):
        order = [(law, v) for law in laws for v in variants[law]]
        if i % 2:
            order.reverse()
        for law, v in order:
            c0 = time.process_time()
            r = run(law, v)
            plant_steps = r.steps * n_sub[law]
            wall[f'{law}_{v}'].append(1e6 * r.wall_s / plant_steps)
            cpu[f'{law}_{v}'].append(1e6 * (time.process_time() - c0) / plant_steps)  # incl. the build
    # building the cores (CPU ms: robust on a shared machine): a new sea, the sea of the run
    # before (memory), the sea of an earlier sweep (disk); and a run's statistics
    build: dict = {'new_sea': [], 'reused_sea': [], 'sea_from_disk': [], 'run_statistics': []}
    s = scen['observer_smc']
    pt = time.process_time
    with tempfile.TemporaryDirectory() as tmp, mock.patch.dict(os.environ, {'AUV_SIL_WAVE_CACHE_DIR': tmp}):
        for i in range(repeats + 2):
            si = dataclasses.replace(s, seed=1000 + i)
            core_cache.clear()
            t0 = pt()
            engine.build_cores(si)
            build['new_sea'].append(1e3 * (pt() - t0))
            t0 = pt()
            engine.build_cores(si)
            build['reused_sea'].append(1e3 * (pt() - t0))
            with core_cache.disk_cache():
                core_cache.clear()
                engine.build_cores(si)  # builds and stores
                core_cache.clear()
                t0 = pt()
                engine.build_cores(si)
                build['sea_from_disk'].append(1e3 * (pt() - t0))
            r = engine.run(dataclasses.replace(si, duration_s=200.0, transient_s=50.0), record=True)
            t0 = pt()
            engine._result(r.scenario, r.record.phi, r.record.theta, (r.record.wave_roll_moment,
                           r.record.wave_pitch_moment, r.record.fin_angle, r.record.fin_rate,
                           r.record.rate_cmd, r.record.nu), 0.0)
            build['run_statistics'].append(1e3 * (pt() - t0))
    core_cache.clear()
    out: dict = {'record_s': rec_s, 'control_rate_hz': scen['observer_smc'].control_rate_hz,
                 'plant_steps_per_control_step': n_sub['observer_smc'], 'target_us_per_plant_step': 5.0,
                 'us_per_plant_step_wall': {k: spread(v) for k, v in wall.items()},
                 'cpu_us_per_plant_step_incl_build': {k: spread(v) for k, v in cpu.items()},
                 'cpu_ms_outside_the_loop': {k: spread(v) for k, v in build.items()}}
    fo = median(wall['observer_smc_fused'])
    out['s_per_200s_record_fused_observer_smc'] = round(fo * 2e5 * 1e-6, 3) if fo else None
    out['speedup_over_before_observer_smc'] = round(median(wall['observer_smc_per_step_reference_law']) / fo, 1) if fo else None
    for k in wall:
        print(f'  realistic {k}: {median(wall[k]):.2f} us per plant step (wall)', flush=True)
    return out


def bench_sweep_realistic(quick: bool, work: pathlib.Path) -> dict:
    """``sil sweep`` of the realistic 10-seed grids (180 runs x 200 s each; quick: 2 seeds x
    20 s) on a LocalCluster of the 2 cores, as a user runs it (``python -m auv_sil.cli sweep
    SPEC --out DIR --workers 2 --yes --no-plots``): the process wall time and the sweep's own;
    from runs.csv, each run's time outside its loop (building the cores, the statistics,
    the fin figures) and the scheduling, transfer and row writes per run, against a run."""
    import yaml

    from auv_sil.sweeps.sweep import read_rows
    # the sweeps' disk cache of the seas (auv_sil/core_cache.py) in a fresh folder: the first
    # sweep builds its 60 seas (cold), the next ones load them (warm; both grids have the same seas)
    env = dict(os.environ, AUV_SIL_WAVE_CACHE_DIR=str(work / 'wave-cache'))
    shutil.rmtree(work / 'wave-cache', ignore_errors=True)
    runs = [('observer_grid_10seeds', 'cold'), ('observer_grid_10seeds', 'warm')]
    if not quick:
        runs.append(('realistic_grid_10seeds', 'warm'))
    out: dict = {'target_wall_s': 120.0, 'target_outside_share': 0.05}
    for name, cache in runs:
        spec_path = ROOT / 'auv_sil' / 'config' / 'sweeps' / f'{name}.yaml'
        if quick:
            text = spec_path.read_text()  # edited as text: a YAML dump would write the mode off as a bool
            text = re.sub(r'duration_s: [\d.]+', 'duration_s: 20.0', text)
            text = re.sub(r'transient_s: [\d.]+', 'transient_s: 5.0', text)
            text = re.sub(r'^seeds: \d+', 'seeds: 2', text, flags=re.M)
            spec_path = work / f'{name}-quick.yaml'
            spec_path.write_text(text)
        out_dir = work / f'sweep-{name}-{cache}'
        cmd = [sys.executable, '-m', 'auv_sil.cli', 'sweep', str(spec_path), '--out', str(out_dir), '--workers', '2',
               '--yes', '--no-plots']
        load0 = loadavg()
        ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.monotonic()
        p = subprocess.run(cmd, capture_output=True, text=True, cwd=str(ROOT), timeout=3000, env=env)
        wall = time.monotonic() - t0
        ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        # CPU of the CLI and of its (reaped) Dask nannies and workers: on a shared machine
        # cpu / 2 is what the sweep would take on two free cores with perfect overlap
        cpu = ru1.ru_utime + ru1.ru_stime - ru0.ru_utime - ru0.ru_stime
        res: dict = {'exit': p.returncode, 'wave_cache': cache, 'process_wall_s': round(wall, 1),
                     'cpu_s_all_processes': round(cpu, 1), 'load_start': load0,
                     'load_end': loadavg(), 'cpu_available_end': cpu_available(0.5)}
        m = re.search(r'sweep: (\d+) runs in ([\d.]+) s wall', p.stdout)
        if m:
            res.update(runs=int(m.group(1)), sweep_wall_s=float(m.group(2)))
        if p.returncode != 0:
            res['stderr'] = p.stderr[-2000:]
        rows = [r for r in read_rows(out_dir / 'runs.csv') if r.get('status') == 'ok'] if (out_dir / 'runs.csv').exists() else []
        if rows and res.get('sweep_wall_s'):
            data = yaml.safe_load(spec_path.read_text())
            base = data['base']
            rate = 100.0  # the realistic preset's control rate
            steps = round(float(base['duration_s']) * rate)
            run_wall = [float(r['wall_s']) for r in rows]
            loop = [float(r['us_per_step']) * steps * 1e-6 for r in rows]
            outside = [w - lp for w, lp in zip(run_wall, loop)]
            sched = (res['sweep_wall_s'] * 2 - sum(run_wall)) / len(rows)
            # the first run on each worker also loads the compiled kernels: the 2 largest
            steady = sorted(outside)[:-2] if len(outside) > 4 else outside
            res.update(record_s=float(base['duration_s']), run_wall_s=spread(run_wall), loop_s=spread(loop),
                       outside_loop_ms_per_run=spread([1e3 * x for x in outside]),
                       outside_loop_ms_mean=round(1e3 * statistics.mean(outside), 1),
                       outside_loop_ms_mean_without_first_runs=round(1e3 * statistics.mean(steady), 1),
                       scheduling_ms_per_run=round(1e3 * sched, 1),
                       outside_share_of_a_run=round((statistics.mean(outside) + sched) / statistics.mean(loop), 4),
                       outside_share_without_first_runs=round((statistics.mean(steady) + sched) / statistics.mean(loop), 4),
                       us_per_plant_step=spread([float(r['us_per_step']) / 10.0 for r in rows]))
        shutil.rmtree(out_dir, ignore_errors=True)
        out[f'{name}_{cache}'] = res
        print(f'  sweep {name} ({cache} sea cache): {res.get("runs")} runs, {res.get("sweep_wall_s")} s (process '
              f'{res["process_wall_s"]} s)',
              flush=True)
    return out


def fmt(v, spec: str = '.2f') -> str:
    if v is None:
        return '-'
    if isinstance(v, dict):
        v = v.get('median')
        if v is None:
            return '-'
    return format(v, spec)


def table(res: dict) -> str:
    lines = []
    m = res['meta']
    lines.append(f"Machine: {m['machine']['nproc']} x {m['machine']['cpu_model']}, {m['machine']['mem_gib']} GiB; "
                 f"load average {m['load_start']} at start, {m.get('load_end')} at end; "
                 f"CPU share of a busy loop per core {m.get('cpu_available_start')} at start, "
                 f"{m.get('cpu_available_end')} at end; "
                 f"mode {'quick' if m['quick'] else 'full'}; {m.get('elapsed_s', 0):.0f} s")
    rows: list[tuple[str, str]] = []
    g = res.get('graph', {})
    for key in g:
        e = g[key]
        rows.append((f'graph RTF, {key} control, {e["runs"][0]["duration_s"]:g} s (median of {e["rtf"].get("n", 0)})',
                     f'{fmt(e["rtf"], ".3f")}  [{fmt(e["rtf"].get("min"), ".3f")} .. {fmt(e["rtf"].get("max"), ".3f")}]'))
        rows.append(('  wall per run incl. start/stop (s); start/stop overhead (s)',
                     f'{fmt(e["wall_s"], ".1f")}; {fmt(e["overhead_s"], ".1f")}'))
        cpu = e['cpu_us_per_step']
        rows.append(('  CPU us/step plant / waves / controller / recorder = total',
                     ' / '.join(fmt(cpu.get(r), '.0f') for r in ('plant', 'waves', 'controller', 'recorder'))
                     + f' = {fmt(cpu.get("total"), ".0f")}'))
        dt = e.get('cpu_us_per_step_dds_threads', {})
        rows.append(('  of which in non-main (DDS) threads, us/step',
                     ' / '.join(fmt(dt.get(r), '.0f') for r in ('plant', 'waves', 'controller', 'recorder'))))
        rows.append(('  context switches per step (all threads) plant / waves / controller / recorder',
                     ' / '.join(fmt(e['ctx_per_step'].get(r), '.1f') for r in ('plant', 'waves', 'controller', 'recorder'))))
        rows.append(('  peak memory VmHWM MB plant / waves / controller / recorder',
                     ' / '.join(fmt(e['peak_rss_mb'].get(r), '.0f') for r in ('plant', 'waves', 'controller', 'recorder'))))
        rows.append(('  bag bytes per simulated s; messages per simulated s',
                     f'{fmt(e["bag_bytes_per_sim_s"], ".0f")}; {fmt(e["messages_per_sim_s"], ".0f")}'))
        rows.append((f'  runs per hour ({e.get("record_s", 0):g} s record, one at a time)', fmt(e.get('runs_per_hour'), '.1f')))
    for key, e in res.get('composed', {}).items():
        rows.append((f'composed layout (one process) RTF, {key} control, {e["runs"][0]["duration_s"]:g} s '
                     f'(median of {e["rtf"].get("n", 0)})',
                     f'{fmt(e["rtf"], ".3f")}  [{fmt(e["rtf"].get("min"), ".3f")} .. {fmt(e["rtf"].get("max"), ".3f")}]'))
        rows.append(('  CPU us/step (the one process); context switches per step; peak memory MB',
                     f'{fmt(e["cpu_us_per_step"].get("total"), ".0f")}; {fmt(e["ctx_per_step"].get("graph"), ".1f")}; '
                     f'{fmt(e["peak_rss_mb"].get("graph"), ".0f")}'))
        rows.append(('  wall per run incl. start/stop (s); overhead (s); bag bytes per simulated s',
                     f'{fmt(e["wall_s"], ".1f")}; {fmt(e["overhead_s"], ".1f")}; {fmt(e["bag_bytes_per_sim_s"], ".0f")}'))
        rows.append((f'  runs per hour ({e.get("record_s", 0):g} s record, one at a time)', fmt(e.get('runs_per_hour'), '.1f')))
    if 'intra' in res:
        e = res['intra']
        for variant in ('intra', 'dds'):
            v = e[variant]
            rows.append((f'composed 1khz, {"intra-process delivery" if variant == "intra" else "every message via DDS"}: '
                         f'RTF median [min .. max] (n); CPU us/step',
                         f'{fmt(v["rtf"], ".3f")}  [{fmt(v["rtf"].get("min"), ".3f")} .. {fmt(v["rtf"].get("max"), ".3f")}] '
                         f'({v["rtf"].get("n", 0)}); {fmt(v["cpu_us_per_step"], ".0f")}'))
        rows.append(('  RTF ratio intra / DDS (medians, pairs alternated)', fmt(e.get('rtf_ratio'), '.2f')))
    for layout, e in res.get('live', {}).items():
        for variant in ('off', 'live_no_client', 'live_client'):
            v = e[variant]
            change = '' if variant == 'off' else f'; {fmt(v.get("rtf_change_pct"), "+.1f")} % vs off'
            rows.append((f'live view {layout} 1khz {variant}: RTF median [min .. max] (n); CPU us/step',
                         f'{fmt(v["rtf"], ".3f")}  [{fmt(v["rtf"].get("min"), ".3f")} .. '
                         f'{fmt(v["rtf"].get("max"), ".3f")}] ({v["rtf"].get("n", 0)}); '
                         f'{fmt(v["cpu_us_per_step"], ".0f")}{change}'))
    pr = res.get('profile', {})
    for key, e in pr.items():
        for node, d in e['nodes'].items():
            sh, us = d['share_of_step'], d['groups_us_per_step']
            b = d['share_of_busy']
            rows.append((f'profile {key} {node}: transport / callbacks / cores, % of step (us)',
                         f'{100 * sh["transport"]:.0f} / {100 * sh["callbacks"]:.0f} / {100 * sh["cores"]:.0f} %  '
                         f'({us["transport"]:.0f} / {us["callbacks"]:.0f} / {us["cores"]:.0f}); of busy time '
                         f'{100 * b["transport"]:.0f} / {100 * b["callbacks"]:.0f} / {100 * b["cores"]:.0f} %'))
        rows.append((f'  (profiled run RTF {e["rtf_profiled"]:.3f}: cProfile slows the graph; shares, not absolutes)', ''))
    d = res.get('dds')
    if d:
        rt = d['round_trip']
        rows.append(('DDS round trip Float64 (median of medians, us); p90', f'{fmt(rt["median_us"], ".0f")}; '
                     f'{fmt(rt["p90_us"], ".0f")}'))
        rows.append(('  wall per trip (us) -> RTF ceiling at 1 ms with one trip/step',
                     f'{fmt(rt["wall_us_per_trip"], ".0f")} -> {fmt(rt["rtf_ceiling_1khz_one_trip"], ".2f")}'))
        rows.append(('  CPU per trip ping + echo (us)', f'{fmt(rt["cpu_us_per_trip_ping"], ".0f")} + '
                     f'{fmt(rt["cpu_us_per_trip_echo"], ".0f")}'))
        for name in ('Clock', 'Imu', 'Odometry', 'JointState', 'WrenchStamped', 'FinRateCommand'):
            p = d['publish'][name]
            rows.append((f'  publish {name} us: hot 0/1/2 readers; paced (1 per ms) 0/1/2; build',
                         f'{p["r0_hot_us"]:.0f}/{p["r1_hot_us"]:.0f}/{p["r2_hot_us"]:.0f}; '
                         f'{p["r0_paced_us"]:.0f}/{p["r1_paced_us"]:.0f}/{p["r2_paced_us"]:.0f}; {p["build_us"]:.1f}'))
        rows.append(('  idle spin_once(0) us; empty take us', f'{d["idle_spin_once_us"]:.0f}; {d["empty_take_us"]:.0f}'))
    sk = res.get('skeleton')
    if sk:
        for variant, e in sk.items():
            rows.append((f'skeleton (no cores) {variant}: RTF at 1 ms; CPU us/step all processes',
                         f'{fmt(e["rtf_at_1ms"], ".2f")}; {fmt(e["cpu_us_per_step_all"], ".0f")}'))
    en = res.get('engine')
    if en:
        rows.append(('engine us/step wall; CPU (compiled, fused loop)', f'{fmt(en["us_per_step_wall"], ".1f")}; {fmt(en["us_per_step_cpu"], ".1f")}'))
        if 'reference_us_per_step_wall' in en:
            rows.append(('engine us/step wall: per-step compiled classes / reference cores',
                         f'{fmt(en["stepwise_compiled_us_per_step_wall"], ".1f")} / {fmt(en["reference_us_per_step_wall"], ".1f")}'))
        for label, st in en.get('startup_warm_cache', {}).items():
            rows.append((f'  start-up s ({label}): import + build + first step; + first engine run',
                         f'{fmt(st["import_build_first_step_s"], ".2f")}; {fmt(st["plus_first_engine_run_s"], ".2f")}'))
        rows.append(('  per core us (wall x CPU share): ' + ' / '.join(en['breakdown_cpu_us_per_step']),
                     ' / '.join(f'{v:.1f}' for v in en['breakdown_cpu_us_per_step'].values())))
    pl = res.get('plant')
    if pl:
        w = pl['us_per_step_wall']
        for name in pl['steps']:
            c, r = w[f'{name}_compiled'], w[f'{name}_reference']
            rows.append((f'plant step us wall, {name} ({pl["sub_steps"][name]} sub-steps): compiled '
                         '[min..max] / reference [min..max]',
                         f'{fmt(c, ".1f")} [{fmt(c.get("min"), ".1f")} .. {fmt(c.get("max"), ".1f")}] / '
                         f'{fmt(r, ".1f")} [{fmt(r.get("min"), ".1f")} .. {fmt(r.get("max"), ".1f")}]'))
        re_ = pl['realistic_engine']['s_per_200s_record']
        rows.append((f'realistic preset in-process, s per 200 s record ({pl["realistic_engine"]["record_s"]:g} s runs): '
                     'plant compiled / reference', f'{fmt(re_["compiled"], ".2f")} / {fmt(re_["reference_plant"], ".2f")}'))
    ex = res.get('experiment')
    if ex:
        rows.append((f'experiment 18 runs x {ex["record_s"]:g} s, feedforward, in-process: wall s (CLI / process)',
                     f'{fmt(ex.get("wall_s"), ".1f")} / {fmt(ex.get("wall_s_total"), ".1f")}; '
                     f'{fmt(ex.get("us_per_step_per_worker"), ".1f")} us/step/worker wall, '
                     f'{fmt(ex.get("cpu_us_per_step"), ".1f")} CPU'))
    w = res.get('waves')
    if w:
        rows.append((f'wave wrench() us/call wall [min..max]; CPU, N = {w["n_components"]}, {w["drag_columns"]} columns',
                     f'{fmt(w["us_per_call"], ".1f")}  [{fmt(w["us_per_call"].get("min"), ".1f")} .. '
                     f'{fmt(w["us_per_call"].get("max"), ".1f")}]; {fmt(w["cpu_us_per_call"], ".1f")}'))
        if 'reference_us_per_call' in w:
            rows.append((f'  kernel alone in a compiled loop (rank {w["kernel_rank"]}) / numpy reference wrench() us',
                         f'{fmt(w["kernel_in_compiled_loop_us"], ".2f")} / {fmt(w["reference_us_per_call"], ".1f")}'))
        for name, e in w.get('error_vs_brute_force', {}).items():
            rows.append((f'  error vs brute force ({name}): max|err|/max|ref|; roll K; pitch M',
                         f'{e["max_abs_err_over_max_abs"]:.1e}; {e["roll_K_rel_err"]:.1e}; {e["pitch_M_rel_err"]:.1e}'))
    sw = res.get('sweep')
    if sw:
        for n in (1, 2):
            e = sw[f'workers_{n}']
            r = e['sim_s_per_wall_s_per_worker']
            o = e['overhead_ms_per_task']
            rows.append((f'sweep, LocalCluster of {n}: sim s per wall s per worker [min..max] ({sw["runs"]} runs x '
                         f'{sw["record_s"]:g} s, 1 kHz); busy share; overhead ms/task [min..max]',
                         f'{fmt(r, ".1f")}  [{fmt(r.get("min"), ".1f")} .. {fmt(r.get("max"), ".1f")}]; '
                         f'{fmt(e["busy_share"], ".2f")}; {fmt(o, ".1f")}  [{fmt(o.get("min"), ".1f")} .. '
                         f'{fmt(o.get("max"), ".1f")}]'))
        rows.append(('sweep scaling, total throughput 2 workers / 1 worker', fmt(sw['scaling_2_over_1'], '.2f')))
    rl = res.get('realistic')
    if rl:
        for key, v in rl['us_per_plant_step_wall'].items():
            rows.append((f'realistic preset us per 1 ms plant step wall [min..max], {key} ({rl["record_s"]:g} s runs; '
                         f'target <= {rl["target_us_per_plant_step"]:g})',
                         f'{fmt(v, ".2f")}  [{fmt(v.get("min"), ".2f")} .. {fmt(v.get("max"), ".2f")}]'))
        b = rl['cpu_ms_outside_the_loop']
        rows.append(('  CPU ms: build_cores with a new sea / the sea of the run before / from disk; a 200 s run\'s '
                     'statistics', f'{fmt(b["new_sea"], ".1f")} / {fmt(b["reused_sea"], ".1f")} / '
                     f'{fmt(b["sea_from_disk"], ".1f")}; {fmt(b["run_statistics"], ".1f")}'))
    sr = res.get('sweep_realistic')
    if sr:
        for name, e in sr.items():
            if not isinstance(e, dict):
                continue
            rows.append((f'sil sweep {name} (sea cache), 2 workers: runs; sweep wall s / process wall s (target <= '
                         f'{sr["target_wall_s"]:g} s); CPU s of all its processes / 2',
                         f'{e.get("runs")}; {fmt(e.get("sweep_wall_s"), ".1f")} / '
                         f'{fmt(e.get("process_wall_s"), ".1f")}; {fmt(e.get("cpu_s_all_processes", 0) / 2, ".1f")}'))
            if 'outside_share_of_a_run' in e:
                rows.append((f'  per run: loop s; outside the loop ms mean (without the workers\' first runs); '
                             f'scheduling ms; share of a {e["record_s"]:g} s run (target <= {sr["target_outside_share"]:.0%})',
                             f'{fmt(e["loop_s"], ".3f")}; {e["outside_loop_ms_mean"]:.1f} '
                             f'({e["outside_loop_ms_mean_without_first_runs"]:.1f}); {e["scheduling_ms_per_run"]:.1f}; '
                             f'{e["outside_share_of_a_run"]:.1%} ({e["outside_share_without_first_runs"]:.1%})'))
    width = max(len(a) for a, _ in rows) if rows else 0
    lines += [f'{a:<{width}}  {b}' for a, b in rows]
    return '\n'.join(lines)


# ---------------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--quick', action='store_true', help='smoke test: 10 s graph runs, short experiment')
    ap.add_argument('--only', default='', help=f'comma-separated sections of: {", ".join(SECTIONS)}')
    ap.add_argument('--repeats', type=int, default=3, help='repeats of each noisy figure (median reported)')
    ap.add_argument('--duration', type=float, default=None, help='graph run length, s (default 60, quick 10)')
    ap.add_argument('--out', default=str(HERE / 'results.json'))
    ap.add_argument('--work', default=None, help='scratch folder for bags (default: a temporary one)')
    args = ap.parse_args(argv)
    only = [s for s in args.only.split(',') if s] or list(SECTIONS)
    bad = [s for s in only if s not in SECTIONS]
    if bad:
        print(f'ERROR: unknown section(s) {", ".join(bad)}; allowed: {", ".join(SECTIONS)}', file=sys.stderr)
        return 2
    quick = args.quick
    duration = args.duration or (10.0 if quick else 60.0)
    repeats = max(1, args.repeats)
    work = pathlib.Path(args.work) if args.work else pathlib.Path(tempfile.mkdtemp(prefix='auv-bench-'))
    work.mkdir(parents=True, exist_ok=True)
    t_start = time.monotonic()
    res: dict = {'meta': {'machine': machine(), 'quick': quick, 'repeats': repeats, 'graph_duration_s': duration,
                          'sections': only, 'load_start': loadavg(), 'cpu_available_start': cpu_available(),
                          'started': datetime.datetime.now().isoformat(timespec='seconds')}}
    print(f'bench: {res["meta"]["machine"]["nproc"]} x {res["meta"]["machine"]["cpu_model"]}, load '
          f'{res["meta"]["load_start"]}; sections {", ".join(only)}; scratch {work}', flush=True)

    def save() -> None:
        res['meta']['load_end'] = loadavg()
        res['meta']['cpu_available_end'] = cpu_available()
        res['meta']['elapsed_s'] = round(time.monotonic() - t_start, 1)
        pathlib.Path(args.out).write_text(json.dumps(res, indent=1, sort_keys=False) + '\n')

    steps = [('waves', lambda: bench_waves(repeats + 2, 5000 if quick else 20000, brute=True)),
             ('engine', lambda: bench_engine(repeats, 5.0 if quick else 10.0)),
             ('plant', lambda: bench_plant(repeats + 2, quick)),
             ('dds', lambda: bench_dds(repeats, 1000 if quick else 3000, 300 if quick else 1000)),
             ('skeleton', lambda: bench_skeleton(['graph', 'noclock', 'norec', 'min', 'now'],
                                                 1 if quick else repeats, 2000 if quick else 5000)),
             ('graph', lambda: bench_graph([1000.0, 100.0], duration, repeats, work)),
             ('composed', lambda: bench_graph([1000.0, 100.0], duration, repeats, work, layout='composed')),
             ('intra', lambda: bench_intra(duration, repeats, work)),
             ('live', lambda: bench_live(duration, repeats, work)),
             ('profile', lambda: bench_profile([1000.0, 100.0], {1000.0: 5.0 if quick else 10.0,
                                                                 100.0: 10.0 if quick else 30.0}, work)),
             ('experiment', lambda: bench_experiment(quick, work)),
             ('sweep', lambda: bench_sweep(repeats, quick, work)),
             ('realistic', lambda: bench_realistic(repeats + 2, quick)),
             ('sweep_realistic', lambda: bench_sweep_realistic(quick, work))]
    try:
        for name, fn in steps:
            if name not in only:
                continue
            print(f'bench: {name} ...', flush=True)
            t0 = time.monotonic()
            try:
                res[name] = fn()
            except Exception as err:  # noqa: BLE001 - keep the other sections
                res[name + '_error'] = f'{type(err).__name__}: {err}'
                print(f'bench: {name} failed: {err}', file=sys.stderr, flush=True)
            print(f'bench: {name} done in {time.monotonic() - t0:.0f} s', flush=True)
            save()
    finally:
        save()
        if not args.work:
            shutil.rmtree(work, ignore_errors=True)
    print()
    print(table(res))
    print(f'\nbench: results in {args.out}')
    return 0 if not any(k.endswith('_error') for k in res) else 1


if __name__ == '__main__':
    sys.exit(main())

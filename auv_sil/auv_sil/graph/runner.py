"""Graph runner: one scenario as four node processes on a ROS domain of its own, recorded to MCAP.

This is what a launch file would do on a full ROS 2 install, plus the supervision a test
bench needs:

- each run gets its own ``ROS_DOMAIN_ID`` (claimed with a lock file, so parallel runs on one
  machine never share one) and localhost-only discovery, unless the caller opts in to a
  real network deliberately (``network=True``);
- start order: recorder (waits for it to be READY), wave node, controller, plant; every
  publisher waits until its readers are matched (``required_subscribers``), so the bag misses
  nothing;
- supervision: a node that dies is noticed within ``poll_s``; the others are stopped, the
  run is marked failed with the reason, and the bag is closed (readable up to the failure);
- SIGINT / SIGTERM to the runner stop every child and close the bag before it exits.

The nodes are the executables ``ros2 run`` would start: ``<prefix>/lib/<pkg>/<exe>`` found
on ``AMENT_PREFIX_PATH``.
"""
from __future__ import annotations

import contextlib
import enum
import fcntl
import math
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import yaml

from auv_controller.law import Input
from auv_controller.params import ControlMode
from auv_plant.sensing import SensingParams, SensorMode, sensing_fields
from auv_waves.params import WaveParams
from auv_io.contract import OPTIONAL_TOPICS
from auv_io.dds_profile import use_bench_dds_profile
from auv_io.status import STATUS_FD_ENV, parse_fields

from auv_core.spec import Spec, check_value

from auv_sil.graph.container import NO_INTRA
from auv_sil.errors import RunFailed
from auv_recorder.live import LiveError, check_live_options, check_port_free
from auv_sil.analysis.results import ResultRow

from auv_sil.sim.scenario import Scenario, build_law_params, core_params, law_registry

__all__ = ['GraphOptions', 'GraphRun', 'RunFailed', 'node_parameters', 'run_graph', 'find_executable',
           'claim_domain', 'check_output_dir']

NODES = (  # (role, package, executable) in start order; the plant starts last
    ('recorder', 'auv_recorder', 'recorder_node'),
    ('waves', 'auv_waves', 'wave_node'),
    ('controller', 'auv_controller', 'controller_node'),
    ('plant', 'auv_plant', 'plant_node'),
)
LAYOUTS = ('processes', 'composed')
CONTROLLERS = ('bench', 'external')
CONTAINER = ('graph', 'auv_sil', 'graph_container')  # the composed layout's one process
MIN_FREE_BYTES_PER_SIM_S = 600_000  # bags measure 441 kB per simulated second at 1 kHz (docs/explanation/performance.md)


@dataclass
class GraphOptions:
    """How the graph is run (not what is simulated: that is the Scenario)."""

    domain_id: int | None = None  # None: claim a free one in 1..100
    network: bool = False  # True: discovery on the subnet (a deliberate opt-in; docs/how-to/drive-a-real-vehicle.md)
    startup_timeout_s: float = 30.0
    lockstep_timeout_s: float = 5.0
    on_timeout: str = 'stop'  # or 'hold'
    progress_interval_s: float = 1.0  # sim seconds between progress reports (0: none)
    poll_s: float = 0.1
    python: str = sys.executable
    wave_source: str = 'model'  # 'model': the wave node; 'replay:<bag>': recorded wave loads
    # 'stamps': the wave node, controller and recorder keep use_sim_time but follow the
    # lockstep stamps instead of each reading /clock (rosio.StampClock); 'topic': rclpy's
    # /clock subscription in every node (docs/explanation/performance.md has the cost of each)
    clock_source: str = 'stamps'
    recorder_batch_ms: float = 5.0  # the recorder takes its messages once per batch (0: per message)
    extra_params: dict[str, dict[str, object]] = field(default_factory=dict)  # role -> overrides
    # 'processes': each node its own process, as ros2 run starts them (the deployment's
    # layout); 'composed': the same nodes in one process (auv_sil.graph.container, a component
    # container's counterpart), 2-3 times faster on 2 cores (docs/explanation/performance.md)
    layout: str = 'processes'
    # composed layout: messages between the container's nodes skip DDS (auv_io.intra,
    # rclcpp's intra-process comms); False sends every message through DDS (A/B benchmarks)
    intra_process: bool = True
    # live view (auv_recorder.live): the recorder serves every recorded topic to Foxglove on
    # ws://live_host:live_port while the run goes (0: off), every live_decimate-th message
    live_port: int = 0
    live_host: str = '127.0.0.1'
    live_decimate: int = 1
    # 'bench': the bench's controller node runs the scenario's law; 'external': no bench
    # controller, the lockstep waits for any node that speaks the controller's side of the
    # contract (docs/reference/graph.md, "An external controller"): a user's node in any language
    controller: str = 'bench'

    def validate(self) -> GraphOptions:
        """Check the options before anything is created; RunFailed (one line) on a bad one."""
        if self.domain_id is not None:
            check_value('domain_id', self.domain_id, Spec(low=0, high=101), int, error=RunFailed)
        for name, low, high in (('startup_timeout_s', 0.0, 3600.0), ('lockstep_timeout_s', 0.001, 3600.0),
                                ('progress_interval_s', 0.0, 1.0e6), ('poll_s', 0.001, 2.0)):
            check_value(name, getattr(self, name), Spec(unit='s', low=low, high=high), float, error=RunFailed)
        for name, choices in (('on_timeout', ('stop', 'hold')), ('clock_source', ('stamps', 'topic')),
                              ('layout', LAYOUTS), ('controller', CONTROLLERS)):
            check_value(name, getattr(self, name), Spec(choices=tuple(choices)), str, error=RunFailed)
        if not (self.wave_source == 'model' or self.wave_source.startswith('replay:')):
            raise RunFailed(f'wave_source = {self.wave_source!r}: allowed model, replay:<bag>')
        check_value('recorder_batch_ms', self.recorder_batch_ms, Spec(unit='ms', low=0.0, high=1000.0), float,
                    error=RunFailed)
        if self.live_port != 0 or self.live_decimate != 1:
            try:
                check_live_options(self.live_port, self.live_decimate)
            except LiveError as err:
                raise RunFailed(str(err)) from err
        return self


@dataclass
class GraphRun:
    """What one graph run produced."""

    scenario: Scenario
    bag: pathlib.Path
    status: str  # ok or failed
    reason: str
    wall_s: float
    sim_s: float
    rtf: float
    exit_codes: dict[str, int | None]
    row: ResultRow | None = None
    cpu_s: dict[str, float] = field(default_factory=dict)  # CPU time (user + system) per node, s
    noticed_at: float | None = None  # time.monotonic() when the runner noticed the failure (None: ok)
    #: published samples the recorder knows are not in the bag (its CLOSED line; None: no such line)
    missing: int | None = None
    #: wall time of the lockstep alone (the plant's last PROGRESS or DONE line), s: ``rtf`` is
    #: ``sim_s / lockstep_wall_s``; ``wall_s`` also holds the start-up and the shut-down
    lockstep_wall_s: float = 0.0


# ---------------------------------------------------------------------- configuration
def _sensing_parameters(sensing: SensingParams, waves: WaveParams) -> dict[str, object]:
    """The plant node's sensor parameters (``sensors``, ``imu.*``, ``dvl.*``, ``depth.*``,
    ``encoder.*``) and the sea its DVL and depth sensor see (``seed``, ``sea.*``)."""
    out: dict[str, object] = {'sensors': sensing.mode.value, 'seed': int(waves.seed)}
    parts = {'imu': sensing.imu, 'dvl': sensing.dvl, 'depth': sensing.depth, 'encoder': sensing.encoder}
    for name, (_cls, fld) in sensing_fields().items():
        value = getattr(parts[name.split('.')[0]], fld)
        out[name] = value if isinstance(value, (bool, int, str)) else float(value)
    for fld in ('H13', 'n_components', 'encounter_deg', 'heading_deg'):
        value = getattr(waves, fld)
        out[f'sea.{fld}'] = value if isinstance(value, int) else float(value)
    out['sea.T1'] = 0.0 if waves.T1 is None else float(waves.T1)
    return out


def node_parameters(s: Scenario, *, bag_dir: pathlib.Path, options: GraphOptions) -> dict[str, dict[str, object]]:
    """The ROS parameters of each node for scenario ``s`` (one place: engine and graph agree)."""
    p = core_params(s)
    w, pl, c = p.waves, p.plant, p.controller
    # what the law reads (nothing beyond the IMU and fins in mode off) decides the readers
    needs = (frozenset() if s.mode is ControlMode.OFF or options.controller == 'external'
             else law_registry.get(s.law).required_inputs(build_law_params(s)))
    feedforward = Input.WAVE_WRENCH in needs
    common = {'use_sim_time': True, 'control_rate_hz': float(s.control_rate_hz),
              'startup_timeout_s': float(options.startup_timeout_s)}
    clock = {'clock_source': options.clock_source}
    coupled = Input.ODOMETRY in needs  # the controller also reads /auv/odom
    realistic = p.sensing.mode is SensorMode.REALISTIC
    # /clock readers that count (reliable ones, rosio.wait_for_matches): the recorder; the
    # nodes' own sim-time /clock subscriptions (clock_source: topic) are best effort
    clock_readers = 1
    params: dict[str, dict[str, object]] = {
        'recorder': {'use_sim_time': True, 'output': str(bag_dir), **clock,
                     'batch_ms': float(options.recorder_batch_ms),
                     **({'live_port': options.live_port, 'live_host': options.live_host,
                         'live_decimate': options.live_decimate} if options.live_port else {})},
        'waves': {**common, 'H13': w.H13, 'T1': 0.0 if w.T1 is None else float(w.T1),
                  'n_components': w.n_components, 'seed': w.seed, 'encounter_deg': float(w.encounter_deg),
                  'speed': float(w.speed), 'moment_arms': w.moment_arms.name.lower(), **clock,
                  'depth_reference': w.depth_reference.name.lower(),
                  'nominal_depth_m': float(s.depth_m),
                  'required_subscribers': ['/waves/wrench=3' if feedforward else '/waves/wrench=2',
                                           '/waves/elevation=1']},
        'controller': {**common, 'mode': c.mode.name.lower(), 'disturbance': c.disturbance.name.lower(),
                       'trigger': 'sample', 'speed': float(s.speed), 'model_terms': c.model_terms.name.lower(),
                       'law': s.law,
                       **{f'law_params.{k}': (v.name.lower() if isinstance(v, enum.Enum) else v)
                          for k, v in s.law_params},
                       'actuator.angle_max_deg': math.degrees(pl.actuator.angle_max),
                       'actuator.rate_max_deg_s': math.degrees(pl.actuator.rate_max),
                       'actuator.time_constant_s': float(pl.actuator.time_constant),
                       **clock,
                       'required_subscribers': ['/auv/fins/cmd=2', '/controller/state=1']},
        'plant': {**common, 'duration_s': float(s.duration_s), 'plant_step_s': float(pl.h),
                  'depth_m': float(s.depth_m), 'initial_roll_deg': float(s.initial_roll_deg),
                  'initial_pitch_deg': float(s.initial_pitch_deg), 'speed': float(s.speed),
                  'actuator.mode': pl.actuator.mode.value,
                  'actuator.angle_max_deg': math.degrees(pl.actuator.angle_max),
                  'actuator.rate_max_deg_s': math.degrees(pl.actuator.rate_max),
                  'actuator.accel_max_deg_s2': math.degrees(pl.actuator.accel_max),
                  'actuator.time_constant_s': float(pl.actuator.time_constant),
                  'actuator.stuck_fin': int(pl.actuator.stuck_fin),
                  'fins.steady_lift': bool(pl.fins.steady_lift),
                  **_sensing_parameters(p.sensing, w),
                  'lockstep_timeout_s': float(options.lockstep_timeout_s), 'on_timeout': options.on_timeout,
                  'progress_interval_s': float(options.progress_interval_s),
                  # readers: odom (waves, recorder, and the controller for model_terms paper or
                  # full), imu and fin state (controller, recorder), clock (see above)
                  'required_subscribers': [f'/auv/odom={3 if coupled else 2}', '/auv/imu=2', '/auv/fins/state=2',
                                           f'/clock={clock_readers}']
                  # the DVL and depth topics (realistic sensors): the recorder
                  + (['/auv/dvl=1', '/auv/depth=1'] if realistic else [])},
    }
    if options.controller == 'external':  # the user's node reads IMU and fins, and maybe more
        del params['controller']
    for role, extra in options.extra_params.items():
        params.setdefault(role, {}).update(extra)
    return params


def find_executable(package: str, executable: str) -> pathlib.Path:
    """``<prefix>/lib/<package>/<executable>`` on AMENT_PREFIX_PATH, as ``ros2 run`` finds it."""
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix:
            path = pathlib.Path(prefix, 'lib', package, executable)
            if path.is_file():
                return path
    raise RunFailed(f'executable {executable!r} of package {package!r} not found on AMENT_PREFIX_PATH '
                    f'(build the workspace: make setup)')


@contextlib.contextmanager
def claim_domain(domain_id: int | None = None) -> Iterator[int]:
    """Hold a ROS domain id for the duration of a run (a lock file per id, released on exit)."""
    lock_dir = pathlib.Path(tempfile.gettempdir(), 'auv_sil_domains')
    lock_dir.mkdir(exist_ok=True)
    candidates = [domain_id] if domain_id is not None else list(range(1 + os.getpid() % 100, 101)) + \
        list(range(1, 1 + os.getpid() % 100))
    for dom in candidates:
        fh = open(lock_dir / f'{dom}.lock', 'w')  # noqa: SIM115 - held for the run
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            continue
        try:
            yield dom
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)
            fh.close()
        return
    raise RunFailed(f'no free ROS domain id (tried {candidates[0]}..); another run holds it' if domain_id
                    else 'no free ROS domain id in 1..100')


def check_output_dir(bag_dir: pathlib.Path, duration_s: float) -> None:
    """Refuse an existing run folder, an unwritable parent, or a disk too full for the bag."""
    for path in (bag_dir, bag_dir.with_name(bag_dir.name + '.run')):
        if path.exists():
            raise RunFailed(f'{path} already exists; a recorded run is never overwritten (choose another --out '
                            f'or remove it)')
    parent = bag_dir.parent
    try:  # os.access() says yes to root on any folder: create and remove a probe file instead
        parent.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix='.write-probe-', dir=parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise RunFailed(f'{parent} is not writable ({err.strerror}); allowed: a folder this user can write '
                        f'(choose another --out)') from err
    need = int(MIN_FREE_BYTES_PER_SIM_S * duration_s) + 10_000_000
    free = shutil.disk_usage(parent).free
    if free < need:
        raise RunFailed(f'{parent} has {free / 1e6:.1f} MB free; this run needs about {need / 1e6:.1f} MB')


def _cpu_seconds(pid: int) -> float:
    """User + system CPU time of a live process (s), from /proc (nan where unavailable)."""
    try:
        fields = pathlib.Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')
    except (OSError, IndexError, ValueError):
        return float('nan')


def graph_env(domain: int, network: bool) -> dict[str, str]:
    """Environment of the children: own domain; localhost-only discovery unless ``network``."""
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'SUBNET' if network else 'LOCALHOST'
    env.pop('ROS_LOCALHOST_ONLY', None)
    if not network:
        env.pop('ROS_STATIC_PEERS', None)
    env['PYTHONUNBUFFERED'] = '1'
    # one BLAS thread per node: a second OpenBLAS thread spin-waits on the other core
    # (docs/explanation/performance.md); a value set by the user is kept
    env.setdefault('OPENBLAS_NUM_THREADS', '1')
    use_bench_dds_profile(env)  # 50 ms heartbeats: a dropped sample is repaired at once (rosio)
    return env


_line_fields = parse_fields  # the ``key=value`` fields of a node's status line


def _bag_complete(state: dict) -> int | None:
    """steps + 1 if the plant finished (``DONE steps=...``) and the recorder's ``CLOSED``
    line says every recorded per-step topic holds steps + 1 messages (t = 0 .. steps Tc) and
    none is missing (the DVL and depth topics, at their own rates, are not counted); else None."""
    steps, counts = state.get('steps'), state.get('counts')
    if not state.get('done') or steps is None or not counts or state.get('missing') != 0:
        return None
    return steps + 1 if all(n == steps + 1 for topic, n in counts.items() if topic not in OPTIONAL_TOPICS) else None


# ---------------------------------------------------------------------- supervision
def _parent_death_signal():
    """A ``preexec_fn`` that asks Linux to send the child SIGTERM when the runner dies
    (``prctl(PR_SET_PDEATHSIG)``): a SIGKILLed runner cannot stop its nodes itself, and
    SIGTERM lets each node finish its step and the recorder close the bag. The C function
    is looked up here, in the parent, so the child between fork and exec only calls it.
    None where prctl does not exist (not Linux)."""
    if not sys.platform.startswith('linux'):
        return None
    try:
        import ctypes
        prctl = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None
    prctl.argtypes = [ctypes.c_int, ctypes.c_ulong, ctypes.c_ulong, ctypes.c_ulong, ctypes.c_ulong]
    pr_set_pdeathsig, sigterm = 1, int(signal.SIGTERM)

    def preexec() -> None:
        prctl(pr_set_pdeathsig, sigterm, 0, 0, 0)
    return preexec


_PREEXEC = _parent_death_signal()


class _Child:
    """One node process: its stdout and stderr (logs) go to a log file, and its status lines
    (``auv_io.status``) come on a pipe of their own, which no log line can reach (issue 24:
    a log line torn into a ``PROGRESS`` line corrupted a run's result)."""

    def __init__(self, role: str, argv: list[str], env: dict[str, str], log_path: pathlib.Path,
                 on_line: Callable[[str, str], None]) -> None:
        self.role = role
        self.log = log_path.open('w')
        read_fd, write_fd = os.pipe()
        env = {**env, STATUS_FD_ENV: str(write_fd)}
        # own session (a Ctrl-C in the terminal reaches the runner only, which stops the
        # nodes in order); SIGTERM to the node if the runner itself is killed
        try:
            self.proc = subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                         stdin=subprocess.DEVNULL, text=True, bufsize=1, start_new_session=True,
                                         preexec_fn=_PREEXEC, pass_fds=(write_fd,))
        except BaseException:
            os.close(read_fd)
            raise
        finally:
            os.close(write_fd)  # the child holds the only write end: EOF when it exits
        self.last_error = ''
        self.signalled = False
        self._thread = threading.Thread(target=self._pump, daemon=True)
        self._thread.start()
        self._status_thread = threading.Thread(target=self._pump_status, args=(read_fd, on_line), daemon=True)
        self._status_thread.start()

    def _pump(self) -> None:
        """The logs: to the log file; the last error line is kept for the failure reason."""
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            self.log.write(line)
            text = line.strip()
            if text.startswith('ERROR') or '[ERROR]' in text or 'Error' in text:
                self.last_error = text
        self.log.flush()

    def _pump_status(self, read_fd: int, on_line: Callable[[str, str], None]) -> None:
        """The status lines, each whole (one atomic write by the child)."""
        with os.fdopen(read_fd, 'r', encoding='utf-8', errors='replace') as fh:
            for line in fh:
                on_line(self.role, line.strip())

    def interrupt(self, sig: int = signal.SIGINT) -> None:
        """Signal the process (group) once, without waiting."""
        if self.proc.poll() is None and not self.signalled:
            self.signalled = True
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.proc.pid, sig)

    def stop(self, sig: int = signal.SIGINT, timeout: float = 10.0) -> int | None:
        """Signal the process (group) unless done already, and wait; escalate to SIGKILL after ``timeout``."""
        if self.proc.poll() is None:
            self.interrupt(sig)
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(timeout=10.0)
        self._thread.join(timeout=5.0)
        self._status_thread.join(timeout=5.0)
        self.log.close()
        return self.proc.returncode


class _Interrupted(Exception):
    pass


def run_graph(s: Scenario, bag_dir: pathlib.Path, options: GraphOptions | None = None, *,
              progress: Callable[[float, float, float], None] | None = None,
              stop: threading.Event | None = None) -> GraphRun:
    """Run scenario ``s`` through the node graph, recording to the new bag directory ``bag_dir``.

    ``progress(sim_s, wall_s, rtf)`` is called as the plant reports. ``stop``: setting it
    interrupts the run as a SIGINT to the runner would (the nodes are stopped, the bag
    closed, then KeyboardInterrupt); for runs in threads, where no signal handler can be
    installed (``sil campaign --jobs``). Raises RunFailed only
    for problems found before any process starts (output folder, executables, domain);
    a failure during the run is returned as ``status = 'failed'`` with the reason.
    """
    options = (options or GraphOptions()).validate()
    s.validate()
    bag_dir = pathlib.Path(bag_dir).absolute()
    check_output_dir(bag_dir, s.duration_s)
    if options.live_port:  # a port in use: one line before any process starts
        try:
            check_port_free(options.live_host, options.live_port)
        except LiveError as err:
            raise RunFailed(str(err)) from err
    roles = [r for r in NODES if not (r[0] == 'controller' and options.controller == 'external')]
    if options.wave_source.startswith('replay:'):
        roles[1] = ('waves', 'auv_sil', 'wave_replay_node')
    composed = options.layout == 'composed'
    if composed:  # one process hosts every node (auv_sil.graph.container)
        hosted = ['recorder', 'wave_replay' if options.wave_source.startswith('replay:') else 'waves',
                  *(['controller'] if options.controller == 'bench' else []), 'plant']
        roles = [CONTAINER]
    exes = {role: find_executable(pkg, exe) for role, pkg, exe in roles}
    driver = 'graph' if composed else 'plant'  # the process whose exit ends the run
    side = bag_dir.with_name(bag_dir.name + '.run')
    side.mkdir(parents=True, exist_ok=False)
    params = node_parameters(s, bag_dir=bag_dir, options=options)
    if options.wave_source.startswith('replay:'):
        params['waves'] = {k: v for k, v in params['waves'].items()
                           if k in ('use_sim_time', 'control_rate_hz', 'startup_timeout_s', 'required_subscribers')}
        params['waves']['bag'] = options.wave_source.split(':', 1)[1]
    if composed:  # one file, keyed by node name (the nodes are named after their roles)
        (side / 'graph.yaml').write_text(yaml.safe_dump({role: {'ros__parameters': values}
                                                         for role, values in params.items()}, sort_keys=True))
    else:
        for role, values in params.items():
            (side / f'{role}.yaml').write_text(yaml.safe_dump({'/**': {'ros__parameters': values}}, sort_keys=True))
    rec_role = 'graph' if composed else 'recorder'  # whose log holds the recorder's lines

    state = {'sim': 0.0, 'wall': 0.0, 'rtf': 0.0, 'ready': False, 'done': False, 'closed': False,
             'missing': None, 'counts': None, 'steps': None}
    stuck: list[str] = []  # the responder killed after the stop grace (at most one: status was ok)

    def on_line(role: str, text: str) -> None:
        try:
            take_status(role, text)
        except ValueError:  # a malformed status line is ignored, never half-applied
            pass

    def take_status(role: str, text: str) -> None:
        if role == rec_role and text.startswith('READY recorder'):
            state['ready'] = True
        elif role == rec_role and text.startswith('CLOSED recorder'):
            fields = _line_fields(text)
            counts = {t: int(n) for t, _, n in (e.rpartition(':') for e in fields.get('counts', '').split(',') if e)}
            state['closed'] = True
            if fields.get('missing', '').isdigit():
                state['missing'] = int(fields['missing'])
            state['counts'] = counts
        elif role == driver and (text.startswith('PROGRESS ') or text.startswith('DONE ')):
            fields = _line_fields(text)
            sim, wall, rtf = (float(fields[k]) for k in ('sim_s', 'wall_s', 'rtf'))
            if not all(map(math.isfinite, (sim, wall, rtf))):
                raise ValueError(text)
            done = text.startswith('DONE ')
            steps = int(fields['steps']) if done else None
            cpu_s = float(fields['cpu_s']) if 'cpu_s' in fields else None
            state['sim'], state['wall'], state['rtf'] = sim, wall, rtf
            if cpu_s is not None:
                cpu[driver] = cpu_s
            state['done'] = done
            if done:
                state['steps'] = steps
            if progress is not None:
                progress(state['sim'], state['wall'], state['rtf'])

    children: dict[str, _Child] = {}
    cpu: dict[str, float] = {}
    status, reason = 'ok', ''
    t0 = time.monotonic()
    interrupted: list[int] = []
    stopping: list[bool] = []
    noticed: list[float] = []

    def on_signal(signum, _frame):
        interrupted.append(signum)
        if len(interrupted) == 1 and not stopping:  # later signals must not cut the clean-up short
            raise _Interrupted()

    def _check_stop() -> None:
        if stop is not None and stop.is_set() and not interrupted:
            interrupted.append(signal.SIGINT)
            raise _Interrupted()

    old = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)} \
        if threading.current_thread() is threading.main_thread() else {}
    try:
        with claim_domain(options.domain_id) as domain:
            env = graph_env(domain, options.network)

            def start(role: str) -> None:
                if composed:
                    argv = [options.python, str(exes[role]), *hosted,
                            *([] if options.intra_process else [NO_INTRA]), '--ros-args', '--params-file',
                            str(side / 'graph.yaml')]
                else:
                    argv = [options.python, str(exes[role]), '--ros-args', '--params-file', str(side / f'{role}.yaml')]
                children[role] = _Child(role, argv, env, side / f'{role}.log', on_line)

            try:
                start(rec_role)
                deadline = time.monotonic() + options.startup_timeout_s
                while not state['ready']:
                    _check_stop()
                    if children[rec_role].proc.poll() is not None:
                        raise RunFailed(f'{"graph container" if composed else "recorder"} exited with '
                                        f'{children[rec_role].proc.returncode} before it was '
                                        f'ready: {children[rec_role].last_error or "see " + str(side / (rec_role + ".log"))}')
                    if time.monotonic() > deadline:
                        raise RunFailed(f'recorder not ready within {options.startup_timeout_s:g} s')
                    time.sleep(0.02)
                for role in () if composed else [r for r, _, _ in roles if r != 'recorder']:
                    start(role)
                # Supervise until the plant is done or any node dies.
                while True:
                    _check_stop()
                    plant_rc = children[driver].proc.poll()
                    dead = [r for r, c in children.items() if r != driver and c.proc.poll() is not None]
                    if dead:
                        r = dead[0]
                        c = children[r]
                        raise RunFailed(f'{r} node died (exit {c.proc.returncode}) at sim t = {state["sim"]:.3f} s'
                                        + (f': {c.last_error}' if c.last_error else ''))
                    if plant_rc is not None:
                        if plant_rc != 0:
                            c = children[driver]
                            time.sleep(0.2)
                            raise RunFailed(f'{"graph container" if composed else "plant"} exited with {plant_rc} '
                                            f'at sim t = {state["sim"]:.3f} s'
                                            + (f': {c.last_error}' if c.last_error else ''))
                        break
                    time.sleep(options.poll_s)
            except RunFailed as err:
                noticed.append(time.monotonic())
                status, reason = 'failed', str(err)
            except _Interrupted:
                noticed.append(time.monotonic())
                status, reason = 'failed', f'interrupted by signal {interrupted[-1]}'
            finally:
                stopping.append(True)
                for role, child in children.items():
                    if role != driver and child.proc.poll() is None:
                        cpu[role] = _cpu_seconds(child.proc.pid)
                # Stop the responders (all at once), then close the bag (the recorder drains what it holds).
                for role in ('plant', 'waves', 'controller'):
                    if role in children:
                        children[role].interrupt(signal.SIGINT)
                for role in ('plant', 'waves', 'controller'):
                    if role in children:
                        rc = children[role].stop(signal.SIGINT, timeout=10.0)
                        if status == 'ok' and rc not in (0, None) and role != 'plant':
                            status, reason = 'failed', f'{role} node exited with {rc} while stopping'
                            if rc == -signal.SIGKILL:  # it outlived the grace, not an error exit
                                stuck.append(role)
                if rec_role in children:  # composed: the container closes the bag as it stops
                    children[rec_role].stop(signal.SIGINT, timeout=30.0)
                if status == 'ok' and state['missing']:
                    status, reason = 'failed', (f'the bag lacks {state["missing"]} published samples '
                                                f'(named in {side / (rec_role + ".log")})')
                complete = _bag_complete(state)
                if stuck and complete:
                    # The run itself is whole: the plant finished, and the recorder closed the
                    # bag with every topic's steps + 1 messages and nothing missing; only the
                    # responder's exit hung (its stacks are in its log, rosio.STUCK_AFTER_STOP_S).
                    status, reason = 'ok', (f'warning: {reason} (did not exit within 10 s of SIGINT; '
                                            f'stacks in {side / (stuck[0] + ".log")}); the bag is complete: '
                                            f'{complete} messages on every topic, none missing')
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
    wall = time.monotonic() - t0
    run = GraphRun(scenario=s, bag=bag_dir, status=status, reason=reason, wall_s=wall, sim_s=state['sim'],
                   rtf=state['rtf'], exit_codes={r: c.proc.returncode for r, c in children.items()},
                   noticed_at=noticed[0] if noticed else None, cpu_s=cpu, missing=state['missing'],
                   lockstep_wall_s=state['wall'])
    if interrupted:
        raise KeyboardInterrupt(reason)
    return run

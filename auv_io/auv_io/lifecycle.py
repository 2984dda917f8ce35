"""The life cycle of a bench node process: init, build, run, drain on a stop signal, clean up."""
from __future__ import annotations

import faulthandler
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node

from auv_io.dds_profile import use_bench_dds_profile
from auv_io.errors import ParamError, StartupError

__all__ = ['NodeExit', 'STOP', 'STUCK_AFTER_STOP_S', 'stop_requested', 'drain_publishers', 'init_process',
           'install_stop_handlers', 'run_profiled', 'run_node']


@dataclass
class NodeExit:
    """Exit status a node's main() returns."""

    code: int
    message: str = ''


#: Set by SIGINT / SIGTERM in a node started by :func:`run_node`; the nodes' loops end on it.
STOP = threading.Event()

#: A node that has not exited this long after its stop signal prints every thread's stack
#: to stderr (``faulthandler``; the runner's grace before SIGKILL is 10 s).
STUCK_AFTER_STOP_S = 6.0


def stop_requested() -> bool:
    """True once SIGINT or SIGTERM arrived (the node should finish its step and drain)."""
    return STOP.is_set()


def drain_publishers(node: Node, timeout_s: float) -> None:
    """Wait (bounded) until every reader acknowledged what this node published.

    A node that exits with unacknowledged samples loses them for slow readers (the recorder),
    so every node drains before it exits.
    """
    from rclpy.duration import Duration
    end = time.monotonic() + timeout_s
    for pub in list(node.publishers):
        left = end - time.monotonic()
        if left <= 0.0:
            break
        try:
            pub.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9)))
        except Exception:  # noqa: BLE001 - context already shut down
            pass


def init_process(args: Sequence[str] | None) -> bool:
    """Start rclpy in a node process: the bench's DDS profile, rclpy's signal handlers
    replaced by :func:`install_stop_handlers`. False (after one ``ERROR:`` line) on
    malformed ``--ros-args``."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    use_bench_dds_profile()
    try:
        rclpy.init(args=list(args) if args is not None else None, signal_handler_options=SignalHandlerOptions.NO)
    except _rclpy.RCLError as err:  # malformed --ros-args (rcl has logged its own line too)
        print(f'ERROR: bad --ros-args: {str(err).splitlines()[0]}; allowed: -p NAME:=VALUE, --params-file FILE',
              file=sys.stderr, flush=True)
        return False
    install_stop_handlers()
    return True


def install_stop_handlers() -> None:
    """SIGINT / SIGTERM set :data:`STOP` (the loops end on it, the node drains and exits)."""
    def on_stop(*_args: object) -> None:
        if not STOP.is_set():
            # A node still alive this long after the stop signal (drain <= 2 s) is stuck: its
            # log gets every thread's stack before the runner's 10 s grace ends in SIGKILL.
            faulthandler.dump_traceback_later(STUCK_AFTER_STOP_S, exit=False)
        STOP.set()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, on_stop)


def run_profiled(fn: Callable[[], Any], name: str) -> int:
    """``int(fn())``; with ``AUV_SIL_PROFILE`` set (the benchmarks), under cProfile, whose
    statistics go to ``$AUV_SIL_PROFILE/<name>.prof``."""
    profile_dir = os.environ.get('AUV_SIL_PROFILE')
    if not profile_dir:
        return int(fn())
    import cProfile
    prof = cProfile.Profile()
    try:
        return int(prof.runcall(fn))
    finally:
        prof.dump_stats(os.path.join(profile_dir, f'{name}.prof'))


def run_node(factory: Callable[[], Any], args: Sequence[str] | None = None, *,
             drain_s: float = 5.0) -> int:
    """The ``main()`` of the bench's nodes: init, build, run, drain, clean up.

    ``factory()`` builds the node object (it must expose ``node`` and ``run() -> int``;
    ``run`` returns when :func:`stop_requested`). rclpy's own signal handlers are replaced by
    one that sets :data:`STOP`: the node finishes its current step, then every publisher
    waits (at most ``drain_s``) for its readers' acknowledgements, so a stop signal never
    loses the last messages. Bad parameters and start-up failures print one ``ERROR:`` line
    and exit 2; a stop signal ends the run with exit 0 unless the node says otherwise.
    """
    if not init_process(args):
        return 2
    import rclpy
    app = None
    try:
        app = factory()
        code = run_profiled(app.run, app.node.get_name())
        # After a stop signal a reader may be dead and never acknowledge: drain briefly.
        drain_publishers(app.node, min(drain_s, 2.0) if stop_requested() else drain_s)
        return code
    except (ParamError, StartupError) as err:
        print(f'ERROR: {err}', file=sys.stderr, flush=True)
        return 2
    except KeyboardInterrupt:
        return 0
    finally:
        if app is not None:
            try:
                app.node.destroy_node()
            except Exception:  # noqa: BLE001 - best effort on the way out
                pass
        rclpy.try_shutdown()

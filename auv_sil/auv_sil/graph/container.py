"""Graph container: the bench's nodes composed in one process, one thread, one wait set.

ROS 2's counterpart is a component container (``rclcpp_components``): separate nodes, each
with its own name, parameters, topics and QoS, in one process. Here the nodes are the very
classes the node executables run (``PlantNode``, ``WaveNode``, ``ControllerNode``,
``RecorderNode``, ``WaveReplayNode``), built in one rclpy context and served by one
:class:`auv_io.LeanSpinner`: the plant's lockstep loop drives, and every wait of
it dispatches the other nodes' messages too. The messages still go through DDS with the
same topics, types and QoS (Fast DDS delivers between endpoints of one process without a
socket), so a node in another process (a viewer, a second recorder, a vehicle driver)
sees the same graph, and the bag is the same bag: ``tests/integration/test_container.py`` checks it
against the four-process graph and the engine, message for message.

What it saves is what docs/explanation/performance.md measured as the four-process graph's limit:
the per-message cost of waking another process on a 2-core machine (context switches, cold
caches, the DDS receive threads).

Intra-process delivery (the default; ``--no-intra-process`` turns it off): a message
between two nodes of the container goes from the publisher's call straight to the local
subscriptions' callbacks (:mod:`auv_io.intra`, rclcpp's ``use_intra_process_comms``),
without the DDS copy, the takes and the empty polls. The nodes' DDS publishers stay, and
publish whenever a reader in another process is matched, so outside tools see the same
graph. The bag is the same either way (``tests/integration/test_container.py``).

Usage (``ros2 run`` form)::

    tools/ros2run auv_sil graph_container [ROLE ...] --ros-args --params-file graph.yaml

ROLE is one of ``recorder``, ``waves``, ``wave_replay``, ``controller``, ``plant``
(default: ``recorder waves controller plant``); ``--no-intra-process`` sends every message
through DDS. The parameter file is keyed by node name
(``plant:``, ``waves:``, ``controller:``, ``recorder:``; the replay node is also
``waves``), as for any ROS 2 process hosting several nodes. Without ``plant`` the container
spins until SIGINT / SIGTERM. The runner starts it with ``--layout composed``
(``auv_sil.graph.runner.GraphOptions.layout``).

Stop: SIGINT / SIGTERM end the plant's loop after its step; the container then lets the
responders answer the last state, drains every publisher, and the recorder closes the bag
and prints its ``CLOSED`` line. A start-up or lockstep failure prints one ``ERROR:`` line and
exits 2, with the bag closed.
"""
from __future__ import annotations

import importlib
import sys
from collections.abc import Sequence

from auv_io.errors import ParamError, StartupError
from auv_io.intra import wire
from auv_io.lifecycle import drain_publishers, init_process, run_profiled, stop_requested
from auv_io.spin import LeanSpinner, spin_until_quiet
from auv_io.status import status

__all__ = ['ROLES', 'DEFAULT_ROLES', 'NO_INTRA', 'parse_roles', 'main']

#: role -> (module, class); the order is the build order (the plant last, as the runner starts it)
ROLES = {
    'recorder': ('auv_recorder.recorder_node', 'RecorderNode'),
    'waves': ('auv_waves.wave_node', 'WaveNode'),
    'wave_replay': ('auv_sil.graph.wave_replay_node', 'WaveReplayNode'),
    'controller': ('auv_controller.controller_node', 'ControllerNode'),
    'plant': ('auv_plant.plant_node', 'PlantNode'),
}
DEFAULT_ROLES = ('recorder', 'waves', 'controller', 'plant')
NO_INTRA = '--no-intra-process'  # the flag that sends every message through DDS


def parse_roles(words: Sequence[str]) -> list[str]:
    """The roles to host, in build order; ParamError (one line) on a bad list."""
    words = list(words) or list(DEFAULT_ROLES)
    allowed = ', '.join(ROLES)
    for w in words:
        if w not in ROLES:
            raise ParamError(f'graph_container: unknown role {w!r}; allowed: {allowed}')
    if len(set(words)) != len(words):
        raise ParamError(f'graph_container: a role is named twice in {" ".join(words)!r}; allowed: each of {allowed} '
                         f'at most once')
    if 'waves' in words and 'wave_replay' in words:
        raise ParamError('graph_container: waves and wave_replay both publish /waves/wrench; allowed: one of them')
    return [r for r in ROLES if r in words]


def _build(role: str):
    module, cls = ROLES[role]
    return getattr(importlib.import_module(module), cls)()


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point (``ros2 run auv_sil graph_container``)."""
    from rclpy.utilities import remove_ros_args
    argv = list(sys.argv if argv is None else argv)
    try:
        words = remove_ros_args(args=argv)[1:]
        intra = NO_INTRA not in words
        roles = parse_roles([w for w in words if w != NO_INTRA])
    except ParamError as err:
        print(f'ERROR: {err}', file=sys.stderr, flush=True)
        return 2
    if not init_process(argv):
        return 2
    import rclpy
    apps: dict[str, object] = {}
    code = 0
    try:
        for role in roles:
            apps[role] = _build(role)
        ctrl = apps.get('controller')
        if ctrl is not None and ctrl.trigger != 'sample':
            raise ParamError('controller parameter trigger = timer is not served in graph_container (one lean '
                             'spinner, no timers); allowed: trigger sample, or run controller_node on its own')
        first = next(iter(apps.values()))
        # publishers hand their bytes to this process's readers directly (before the spinner
        # is built: it serves only the DDS subscriptions that remain)
        bus = wire((app.node, role == 'recorder') for role, app in apps.items()) if intra else None
        # poll first: a message published in this process is already in its readers
        spinner = LeanSpinner(first.node, with_info=roles[0] == 'recorder', poll_first=True, intra=bus)
        for role, app in apps.items():
            if app is not first:
                spinner.add(app.node, with_info=role == 'recorder')
        for app in apps.values():
            app.spinner = spinner  # the recorder's adapt mode refreshes it when it subscribes
        rec = apps.get('recorder')
        if rec is not None:
            spinner.between_waits(rec.housekeeping)  # it paces itself (0.1 s adapt, 1 s lockstep)
            rec.announce()
        wired = f' intra_process={",".join(sorted(bus.topics))}' if bus is not None and bus.topics else ''
        status(f'READY graph_container {" ".join(roles)}{wired}')
        def drive() -> int:
            if 'plant' in apps:
                return int(apps['plant'].run())
            while not stop_requested():
                spinner.spin_once(0.1)
            return 0
        code = run_profiled(drive, 'graph')  # AUV_SIL_PROFILE: the benchmarks' cProfile
        # The responders answer the last state and the recorder takes it (delivery inside the
        # process is immediate; the quiet time is for writers in other processes).
        spin_until_quiet(spinner.spin_once, rec.drain_s if rec is not None else 0.05, poll_s=0.02, max_s=10.0)
        for app in apps.values():  # readers in other processes acknowledge what was sent
            drain_publishers(app.node, 2.0 if stop_requested() else 5.0)
        return code
    except (ParamError, StartupError) as err:
        print(f'ERROR: {err}', file=sys.stderr, flush=True)
        return 2
    except KeyboardInterrupt:
        return 0
    finally:
        rec = apps.get('recorder')
        if rec is not None:
            rec.finish()  # closes the bag (idempotent) and prints the CLOSED line
        for app in apps.values():
            try:
                app.node.destroy_node()
            except Exception:  # noqa: BLE001 - best effort on the way out
                pass
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())

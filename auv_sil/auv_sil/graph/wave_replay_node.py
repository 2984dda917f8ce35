"""Wave replay node: the recorded sea, one reply per plant state, in place of the wave node.

On every ``/auv/odom`` stamped t_k it publishes the recorded ``/waves/wrench`` and
``/waves/elevation`` messages of stamp t_k from the bag named by parameter ``bag``, as the
recorded CDR bytes, unchanged (``Publisher.publish(bytes)``, rclpy's raw path), so the
plant and the controller see exactly the recorded loads, bit for bit. If the bag holds no
message of that stamp the node prints one line ``ERROR: ...`` and exits with 2 (the graph
runner then stops the run and names the reason). A bag without ``/waves/elevation``
replays the wrench only.

Parameters (the wave node's timing ones, as the runner passes them): ``use_sim_time``,
``control_rate_hz`` (kept for the contract; the stamps come from the odometry),
``startup_timeout_s``, ``required_subscribers`` and ``bag``. Run alone:
``tools/ros2run auv_sil wave_replay_node --ros-args -p bag:=bags/run1``.
"""
from __future__ import annotations

import sys

from auv_io.contract import QOS_LOCKSTEP, TOPICS
from auv_io.errors import ParamError
from auv_io.lifecycle import run_node, stop_requested
from auv_io.params import declare, parse_counts
from auv_io.spin import LeanSpinner, wait_for_matches
from auv_stab_msgs.msg import WaveElevation
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node

from auv_bag import BagError
from auv_sil.graph.replay import ELEVATION, WRENCH, RecordedWaves, ReplayError, cdr_stamp_ns

__all__ = ['WaveReplayNode', 'main']


class WaveReplayNode:
    """Thin adapter: raw odometry stamp -> recorded raw wrench and elevation of that stamp."""

    def __init__(self) -> None:
        node = Node('waves')
        self.node = node
        declare(node, 'control_rate_hz', 1000.0, 'lockstep rate 1/Tc (must match the plant)', unit='Hz',
                low=0.1, high=1000.0)
        self.startup_timeout = declare(node, 'startup_timeout_s', 30.0, 'wait for readers before the first reply',
                                       unit='s', low=0.0, high=3600.0)
        self.required = parse_counts(declare(node, 'required_subscribers', [''],
                                             'TOPIC=COUNT readers to wait for before the first reply'),
                                     'required_subscribers')
        bag = declare(node, 'bag', '', 'recorded bag (directory or .mcap) whose wave messages are replayed')
        if not bag:
            raise ParamError('parameter bag is empty; allowed: the path of a recorded bag')
        try:
            self.waves = RecordedWaves(bag, topics=(WRENCH, ELEVATION))
        except (BagError, ReplayError) as err:
            raise ParamError(f'parameter bag = {bag!r}: {err}') from err
        if self.waves.skipped:
            node.get_logger().warning(f'the bag has no {", ".join(self.waves.skipped)}: replaying '
                                      f'{", ".join(self.waves.topics)} only')
        self.pub = {WRENCH: node.create_publisher(WrenchStamped, TOPICS['wrench'], QOS_LOCKSTEP),
                    ELEVATION: node.create_publisher(WaveElevation, TOPICS['elevation'], QOS_LOCKSTEP)}
        node.create_subscription(Odometry, TOPICS['odom'], self._on_odom, QOS_LOCKSTEP, raw=True)
        self.spinner = LeanSpinner(node)
        self._matched = not self.required
        self.replies = 0

    def _on_odom(self, raw: bytes) -> None:
        if not self._matched:
            wait_for_matches(self.node, {TOPICS['wrench']: self.pub[WRENCH], TOPICS['elevation']: self.pub[ELEVATION]},
                             self.required, {}, {}, self.startup_timeout)
            self._matched = True
        recorded = self.waves.get(cdr_stamp_ns(raw))  # ReplayError if the bag lacks the stamp
        for topic in (WRENCH, ELEVATION):  # the wave node's order
            data = recorded.get(topic)
            if data is not None:
                self.pub[topic].publish(data)
        self.replies += 1

    def run(self) -> int:
        """Reply to every odometry message until a stop signal; 2 on a stamp the bag lacks.

        ``run_node`` then drains the publishers (every reader acknowledges every reply), so
        the recorder gets the last ones too.
        """
        spin = self.spinner.spin_once
        try:
            while not stop_requested():
                spin(0.1)
        except ReplayError as err:
            print(f'ERROR: {err}', file=sys.stderr, flush=True)
            return 2
        return 0


def main(args: list[str] | None = None) -> int:
    """Entry point (``ros2 run auv_sil wave_replay_node``)."""
    return run_node(WaveReplayNode, args)


if __name__ == '__main__':
    sys.exit(main())

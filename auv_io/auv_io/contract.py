"""The topic contract of the bench: every topic, its type, QoS and direction, in one table.

This module is the one place that knows topic names, message types and QoS. A newcomer
looking for "who publishes /auv/imu, of what type, with what QoS" reads :data:`CONTRACT`.
Every node lets a name be remapped with the usual ``--ros-args -r old:=new``.

Frames: body topics are REP-103 (``base_link`` FLU, ``world`` ENU); the cores work in
NED/FRD and convert only through :mod:`auv_core.frames`.

Optional topics (``Topic.optional``): the realistic vehicle's sensor topics ``/auv/dvl`` and
``/auv/depth`` are published only when the plant runs with realistic sensors; in the
default (``paper``) configuration nothing publishes them. The recorder still subscribes
to them, and a topic enters the bag with its first message, so a paper run's bag does not
hold them at all (as ``ros2 bag record`` leaves out a topic nobody publishes). Whatever
reads a bag takes an optional topic that is absent or has no message as "not published".
:data:`GRAPH_TOPICS` are the others: every graph run publishes each of them once per step.

Covariance conventions of the sensor topics (row-major 6x6, the variables in the message's
order: linear x y z then angular x y z for a twist; position x y z then the rotations
about x y z for a pose):

- ``/auv/dvl`` (``TwistWithCovarianceStamped``, ``base_link`` FLU): the linear block is the
  DVL's velocity covariance turned to FLU; a DVL does not measure rates, so the angular
  twist is zero with the sensor model's angular variance on its diagonal. An invalid ping
  (no bottom lock, a dropout) is still published, at its stamp: twist all NaN and
  ``covariance[0] = -1`` (the "no estimate" marker of ``sensor_msgs/Imu``).
- ``/auv/depth`` (``PoseWithCovarianceStamped``, ``world`` ENU): ``pose.position.z =
  -depth`` (up positive, REP-103), ``covariance[14]`` its variance. Position x, y and the
  orientation are not measured: x = y = 0, orientation (0, 0, 0, 1), and their variances
  ``covariance[0]``, ``[7]``, ``[21]``, ``[28]``, ``[35]`` are -1 ("not measured", the
  ``sensor_msgs/Imu`` marker applied per variable; no filter can take a negative
  variance for a measurement); the off-diagonal terms are 0. robot_localization picks
  the variables it fuses by configuration, not from the covariance: fuse z alone
  (``pose0_config`` true only for z).
"""
from __future__ import annotations

from dataclasses import dataclass

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

__all__ = ['Topic', 'CONTRACT', 'TOPICS', 'TOPIC_TYPES', 'GRAPH_TOPICS', 'OPTIONAL_TOPICS', 'FIN_NAMES',
           'QOS_LOCKSTEP', 'QOS_VEHICLE_IN', 'QOS_VEHICLE_OUT', 'topic']


@dataclass(frozen=True)
class Topic:
    """One row of the contract."""

    key: str  # short name used in code (TOPICS[key])
    name: str  # default topic name
    type: str  # message type as rosbag2 names it
    publisher: str  # the role that publishes it in the SIL graph
    subscribers: tuple[str, ...]  # roles that may read it (the recorder reads everything)
    qos: str  # 'lockstep' in the SIL graph (QOS_LOCKSTEP); vehicle-side QoS in docs/reference/graph.md
    meaning: str  # one line: what it carries, frame
    optional: bool = False  # published only in some configurations: a run may have no message on it


#: The topic contract (docs/reference/topics.md), in the order the bag lists them.
CONTRACT: tuple[Topic, ...] = (
    Topic('clock', '/clock', 'rosgraph_msgs/msg/Clock', 'plant', ('recorder',), 'lockstep',
          'sim time t_k, published after the state of t_k'),
    Topic('imu', '/auv/imu', 'sensor_msgs/msg/Imu', 'plant', ('controller', 'recorder'), 'lockstep',
          'attitude (world ENU -> base_link FLU) and body rates; a vehicle driver in the field'),
    Topic('odom', '/auv/odom', 'nav_msgs/msg/Odometry', 'plant', ('waves', 'controller', 'recorder'),
          'lockstep', 'ground truth pose (world ENU) and body twist (base_link FLU)'),
    Topic('fins_state', '/auv/fins/state', 'sensor_msgs/msg/JointState', 'plant', ('controller', 'recorder'),
          'lockstep', 'fin1..fin4 angle (rad) and rate (rad/s); a vehicle driver in the field'),
    Topic('dvl', '/auv/dvl', 'geometry_msgs/msg/TwistWithCovarianceStamped', 'plant', ('controller', 'recorder'),
          'lockstep', 'DVL bottom-track velocity over ground, base_link FLU (m/s), with covariance; realistic '
          'sensors only (an invalid ping: NaN twist, covariance[0] = -1)', optional=True),
    Topic('depth', '/auv/depth', 'geometry_msgs/msg/PoseWithCovarianceStamped', 'plant', ('controller', 'recorder'),
          'lockstep', 'pressure depth as pose.position.z = -depth (world ENU, m, up +), covariance[14] its '
          'variance; x, y, orientation not measured (variance -1); realistic sensors only', optional=True),
    Topic('fins_cmd', '/auv/fins/cmd', 'auv_stab_msgs/msg/FinRateCommand', 'controller', ('plant', 'recorder'),
          'lockstep', 'fin rate command (rad/s), fin numbering and sign in the message'),
    Topic('wrench', '/waves/wrench', 'geometry_msgs/msg/WrenchStamped', 'waves',
          ('plant', 'controller', 'recorder'), 'lockstep', 'wave force and moment on the hull, base_link FLU'),
    Topic('elevation', '/waves/elevation', 'auv_stab_msgs/msg/WaveElevation', 'waves', ('recorder',),
          'lockstep', 'free-surface elevation above the vehicle (m, up +)'),
    Topic('controller_state', '/controller/state', 'auv_stab_msgs/msg/ControllerState', 'controller',
          ('recorder',), 'lockstep', 'sliding surfaces, adaptive gains, righting moments, faults'),
)

#: key -> default topic name (``TOPICS['imu'] == '/auv/imu'``).
TOPICS: dict[str, str] = {t.key: t.name for t in CONTRACT}

#: topic name -> message type, as rosbag2 names them.
TOPIC_TYPES: dict[str, str] = {t.name: t.type for t in CONTRACT}

#: Topics that only some configurations publish (the realistic sensors): a bag may not hold them.
OPTIONAL_TOPICS: frozenset[str] = frozenset(t.name for t in CONTRACT if t.optional)

#: Topics every graph run publishes, one message per step (every run's bag holds them), in
#: contract order.
GRAPH_TOPICS: tuple[str, ...] = tuple(t.name for t in CONTRACT if not t.optional)

#: Joint names of the four horizontal fins in ``/auv/fins/state`` (auv_stab_msgs/FinRateCommand).
FIN_NAMES = ('fin1', 'fin2', 'fin3', 'fin4')


def topic(name: str) -> Topic:
    """The contract row of topic ``name`` (a default name such as ``/auv/imu``)."""
    for t in CONTRACT:
        if t.name == name:
            return t
    raise KeyError(f'{name} is not a contract topic; allowed: {", ".join(TOPICS.values())}')


#: Every stream of the graph: reliable and keep-all, so that a slow reader (the recorder)
#: back-pressures the simulation instead of losing samples. Volatile: a late joiner gets
#: nothing old (the nodes wait for their readers before they publish, see wait_for_matches).
QOS_LOCKSTEP = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)

#: A node on a real vehicle (the controller with ``trigger: timer``) reads sensors best
#: effort, the newest 10: a best-effort reader matches both a driver's best-effort
#: (``SensorDataQoS``) and reliable writers, and a lost sample is simply skipped instead of
#: holding the later ones back until a reliable repair. A reliable reader would not match a
#: best-effort driver at all.
QOS_VEHICLE_IN = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.BEST_EFFORT,
                            durability=DurabilityPolicy.VOLATILE)
#: ... and publishes commands reliable, the newest 10 (rclpy's default profile): any reader
#: matches, and a reader that stops acknowledging never blocks the control loop.
QOS_VEHICLE_OUT = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.VOLATILE)

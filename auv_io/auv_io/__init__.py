"""The bench's shared ROS I/O layer: the topic contract, QoS, CDR codecs, frame conversions,
parameter declaration from the cores' typed parameters, the lean spinner and the node life
cycle.

Every node (plant, waves, controller, recorder, replay) goes through this package between
its pure core and DDS: messages -> :mod:`auv_bag.cdr` / :mod:`auv_core.frames` -> core ->
back. The cores never import it, except :mod:`auv_core.spec` (pure Python, no rclpy), where
their typed parameters are declared.

Modules: ``contract`` (topics, types, QoS, direction), ``cdr`` (codecs), ``frames``
(NED/FRD <-> ENU/FLU), ``spec`` (typed parameters, one validation style), ``params`` (ROS
parameters from ``spec``), ``spin`` (lean spinner, start-up matching, stamp clock),
``lifecycle`` (process init, stop signals, drain), ``dds_profile`` (the Fast DDS profile),
``errors``.
"""

"""What a vehicle installs to record its runs: the MCAP (rosbag2) recorder node and the
Foxglove live view, with no simulator, dask or matplotlib.

- :mod:`auv_recorder.recorder_node`: records the graph's topics to an MCAP bag in the
  rosbag2 layout (``qos: lockstep`` for the SIL graph, ``qos: adapt`` on a vehicle);
- :mod:`auv_recorder.live` and :mod:`auv_recorder.live_node`: the Foxglove WebSocket live
  view of the topics;
- :mod:`auv_recorder.seq_ledger`: the recorder's ledger of lost messages;
- :mod:`auv_recorder.errors`: :class:`RecorderError`, the base of its errors.
"""

# Recorder node defaults (ros2 run auv_sil recorder_node --ros-args --params-file recorder.yaml -p output:=DIR).
/**:
  ros__parameters:
    use_sim_time: true
    output: ''                    # the new bag directory (required; never overwritten)
    drain_s: 0.3                  # after a stop signal, quiet time that ends the drain (s)
    qos: lockstep                 # lockstep: reliable keep-all from the start (SIL); adapt: each publisher's QoS (a vehicle)
    batch_ms: 5.0                 # after a wake-up wait this long, then take everything ready (0: per message)
    clock_source: topic           # with use_sim_time: topic (/clock) or stamps (the recorded /clock's own data)

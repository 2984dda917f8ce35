# Plant node defaults (ros2 run auv_plant plant_node --ros-args --params-file plant.yaml).
# Every value has a descriptor with its range and unit (ros2 param describe /plant <name>).
/**:
  ros__parameters:
    use_sim_time: true            # the plant publishes /clock and runs on it too
    control_rate_hz: 1000.0       # lockstep / control rate 1/Tc (Hz)
    plant_step_s: 0.001           # RK4 step h (s); 1/control_rate_hz must be a multiple of it
    duration_s: 10.0              # sim time to run, then exit (s); 0 = until stopped
    depth_m: 5.0                  # initial depth of the hull axis (m)
    initial_roll_deg: 0.0
    initial_pitch_deg: 0.0
    speed: 1.832                  # surge speed U0 (m/s), seed [1]
    actuator.mode: limited        # limited (realistic default) or ideal (the paper's)
    actuator.angle_max_deg: 20.0  # MSS npsauv.m plane limit
    actuator.rate_max_deg_s: 60.0
    actuator.accel_max_deg_s2: 600.0
    lockstep_timeout_s: 5.0       # wait for a fin command / wave wrench (s)
    startup_timeout_s: 30.0       # wait for the graph before step 0 (s)
    on_timeout: stop              # stop (one line, exit 1) or hold the last input
    lockstep_controller: true     # false: no controller in the graph (zero fin command)
    lockstep_waves: true          # false: no wave node (calm water)
    progress_interval_s: 0.0      # print PROGRESS every this much sim time (0: never)
    required_subscribers: ['']    # TOPIC=COUNT readers to wait for before step 0

# Wave node defaults (ros2 run auv_waves wave_node --ros-args --params-file waves.yaml).
/**:
  ros__parameters:
    use_sim_time: true
    control_rate_hz: 1000.0       # must match the plant's
    H13: 1.0                      # significant wave height (m), seed section 6
    T1: 0.0                       # mean period (s); 0 = 3.86 sqrt(H13) (ITTC one-parameter)
    n_components: 100
    seed: 1
    encounter_deg: 90.0           # 0 following, 90 beam, 180 head seas
    speed: 1.832                  # vehicle speed U0 (m/s), for the encounter frequency
    heading_deg: 0.0
    moment_arms: seed             # the seed's moment integrals (docs/model.md); or cross_product
    phase_reference: odometry     # phase at the vehicle's odometry position; or nominal_track
    depth_reference: nominal      # attenuate at nominal_depth_m (the paper's fixed depth); or actual
    nominal_depth_m: 5.0          # h_B (m); match the plant's depth_m
    clock_source: topic           # with use_sim_time: topic (/clock) or stamps (follow the odometry stamps)
    relative_velocity: true       # drag on V_W - V (seed [11], [13])
    relative_acceleration: true   # inertia on a_W - a (seed [12], [13])
    C_D: 1.0
    C_M: 2.0
    hull_radius: 0.5
    hull_length: 5.3
    startup_timeout_s: 30.0
    required_subscribers: ['']

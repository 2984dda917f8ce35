# Waves node parameters: every parameter WaveNode declares, with its default.
# Generated from the declarations (the numbers come from the cores' typed parameters,
# auv_core.spec): tools/with-env.sh python -m auv_sil.graph.node_config --write. Do not edit by hand;
# tests/unit/test_param_sources.py fails when this file and the node disagree.
# Use: tools/ros2run auv_waves wave_node --ros-args --params-file auv_waves/config/waves.yaml

/**:
  ros__parameters:
    use_sim_time: true  # the bench runs on the plant's sim clock
    H13: 1.0  # significant wave height h1/3 (default: seed section 6: 1 m) [m]
    T1: 0.0  # mean (centroid) period 2 pi m0/m1; none: 3.86 sqrt(H13) (default: ITTC one-parameter relation (reading 1)) [s]; 0 < T1 <= 60 (s), or 0
    n_components: 100  # number of wave components N in [6] (default: docs/explanation/model.md 1.2)
    seed: 1  # sea realisation seed (numpy default_rng) (default: bench convention: seeds 1..N)
    encounter_deg: 90.0  # encounter angle gamma: 0 following, 90 beam, 180 head (default: seed section 6: 45, 90, 135 deg) [deg]
    speed: 1.832  # vehicle surge speed U = U0 [1] (default: nps-auv-ii.md: U0 = 6 ft/s) [m/s]
    heading_deg: 0.0  # nominal heading psi0 of the hull grid and track (from north) [deg]
    moment_arms: seed  # moment integrals of the wrench (see MomentArms) (default: the seed's dM integrals (docs/explanation/model.md 3.1)); one of: cross_product, seed
    phase_reference: odometry  # where the wave phase is taken; one of: odometry, nominal_track
    depth_reference: nominal  # depth that attenuates the kinematics: nominal = nominal_depth (the paper: depth held at h_B), actual = the vehicle depth eta[2] (default: seed section 6); one of: nominal, actual
    nominal_depth_m: 5.0  # h_B of depth_reference nominal, depth of the hull axis; > R (default: seed section 6: 5 m and 10 m) [m]; 0 < nominal_depth_m <= 10000 (m), or 0
    relative_velocity: true  # drag on the relative velocity V_W - V [11], [13]
    relative_acceleration: true  # inertia on the relative acceleration a_W - a [12], [13]
    C_D: 1.0  # cross-flow drag coefficient on projected area (default: docs/explanation/model.md 3.1)
    C_M: 2.0  # cross-flow inertia coefficient 1 + C_A (default: circular cylinder C_A = 1)
    hull_radius: 0.5  # hull radius = half-width (default: seed: radius R is 0.5 m, width B is 1 m) [m]
    hull_length: 5.3  # hull overall length (default: nps-auv-ii.md: L = 5.3 m) [m]
    control_rate_hz: 1000.0  # lockstep rate 1/Tc (must match the plant) (default: seed [49]: T = 1 ms) [Hz]
    startup_timeout_s: 30.0  # wait for readers before the first reply [s]
    required_subscribers: ['']  # TOPIC=COUNT readers to wait for before the first reply
    clock_source: topic  # with use_sim_time: topic = subscribe /clock (rclpy default); stamps = follow the stamps of the lockstep messages (no /clock reader, used by the SIL runner); one of: topic, stamps

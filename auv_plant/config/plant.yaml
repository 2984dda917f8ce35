# Plant node parameters: every parameter PlantNode declares, with its default.
# Generated from the declarations (the numbers come from the cores' typed parameters,
# auv_core.spec): tools/with-env.sh python -m auv_sil.graph.node_config --write. Do not edit by hand;
# tests/unit/test_param_sources.py fails when this file and the node disagree.
# Use: tools/ros2run auv_plant plant_node --ros-args --params-file auv_plant/config/plant.yaml

/**:
  ros__parameters:
    use_sim_time: true  # the bench runs on the plant's sim clock
    control_rate_hz: 1000.0  # lockstep and control rate 1/Tc (default: seed [49]: T = 1 ms) [Hz]
    plant_step_s: 0.001  # fixed RK4 step h (default: seed [49]: T = 1 ms) [s]
    duration_s: 200.0  # simulated time to run (the plant node: then exit; 0 = until stopped) (default: docs/explanation/results.md section 11: 200 s records) [s]
    depth_m: 5.0  # initial depth of the hull axis below the mean free surface h_B (default: seed section 6: 5 m and 10 m) [m]
    initial_roll_deg: 0.0  # initial roll angle (FRD, starboard down +) [deg]
    initial_pitch_deg: 0.0  # initial pitch angle (FRD, bow up +) [deg]
    hull_half_height_m: 0.5  # hull half-height (the wave model's R) [m]
    speed: 1.832  # surge speed U0 held constant [1] (default: nps-auv-ii.md: 6 ft/s) [m/s]
    actuator.time_constant_s: 0.1  # time constant T of the first-order fin servo lag (servo mode) (default: MSS npsauv.m: T_actuator = 0.1 s (first-order lag)) [s]
    actuator.stuck_fin: 0  # a fin that ignores its commands (1..4; 0: none): it holds its angle (a jammed servo; robustness studies) (default: fault study: none by default)
    actuator.mode: ideal  # fin actuator model: ideal (the seed: no limits), limited (angle, rate, acceleration limits) or servo (first-order lag with rate and angle limits, auv_plant.fin_actuator) (default: seed [49]); one of: ideal, limited, servo
    actuator.angle_max_deg: 20.0  # fin angle stop (default: MSS npsauv.m: 20 deg) [deg]
    actuator.rate_max_deg_s: 59.99999999999999  # fin rate limit (limited and servo modes) (default: ASSUMPTION: 60 deg/s (no published fin rate for NPS AUV II, REMUS, Iver or Bluefin; docs/explanation/realistic-vehicle.md, sensitivity in docs/explanation/results.md)) [deg/s]
    actuator.accel_max_deg_s2: 599.9999999999999  # fin acceleration limit (limited mode) (default: rate_max / T, T = 0.1 s of MSS npsauv.m) [deg/s^2]
    lockstep_timeout_s: 5.0  # wait for a fin command / wave wrench [s]
    startup_timeout_s: 30.0  # wait for the graph before the first step [s]
    on_timeout: stop  # what a missing lockstep input does; one of: stop, hold
    lockstep_waves: true  # wait for /waves/wrench each step (false: zero wave load)
    lockstep_controller: true  # wait for /auv/fins/cmd each step (false: zero command)
    progress_interval_s: 0.0  # print a progress line every this much sim time (0: never) [s]
    fins.steady_lift: false  # add each fin's steady lift (rho/2) U^2 S C_L(alpha) at speed (reading 14) to the seed's flapping terms (default: seed: off (its fins are zero-speed flapping plates); the realistic preset turns it on (reading 14))
    sensors: ideal  # sensor models: ideal (the seed: the true state) or realistic (AHRS/IMU noise and error, fin encoder, DVL over ground, depth) (default: seed: ideal; docs/explanation/realistic-vehicle.md for the realistic models); one of: ideal, realistic
    imu.gyro_noise_density: 0.00017453292519943296  # gyro angle random walk (white rate noise density) N (default: Xsens MTi-300 datasheet: 0.01 deg/s/sqrt(Hz)) [rad/s/sqrt(Hz)]
    imu.gyro_bias_instability: 4.84813681109536e-05  # gyro in-run bias instability B (Allan deviation minimum) (default: Xsens MTi-300 datasheet: in-run bias stability 10 deg/h (Allan minimum)) [rad/s]
    imu.gyro_bias_corr_time: 100.0  # correlation time T_b of the Gauss-Markov gyro bias (default: ASSUMPTION: 100 s (no datasheet figure; puts the Allan minimum near 190 s)) [s]
    imu.roll_pitch_accuracy: 0.005235987755982988  # total RMS error of the roll and pitch output (default: Xsens MT0605P user manual: MTi-300 roll/pitch dynamic 0.3 deg typical (RMS)) [rad]
    imu.heading_accuracy: 0.017453292519943295  # total RMS error of the heading (yaw) output (default: Xsens MTi-300 datasheet: heading 1 deg RMS) [rad]
    imu.attitude_white_std: 0.00017453292519943296  # per-sample white part sigma_w of the attitude error (default: ASSUMPTION: 0.01 deg white part per sample (the datasheet gives only the total); the slow part carries the rest of the RMS) [rad]
    imu.attitude_corr_time: 10.0  # correlation time T_a of the slow (Gauss-Markov) attitude error (default: ASSUMPTION: 10 s correlation time of the AHRS attitude error (no source)) [s]
    imu.latency: 0.0  # delay from measurement to publication (default: ASSUMPTION: 0 (published at the step of measurement)) [s]
    dvl.rate_hz: 5.0  # bottom-track ping rate (default: Water Linked A50: 5-6 Hz ping rate at 1.5-14 m altitude) [Hz]
    dvl.noise_floor: 0.02626  # per-ping velocity noise std at zero speed (default: HoloOcean default DVL velocity sigma 0.02626 m/s (simulator default, no datasheet per-ping figure found)) [m/s]
    dvl.noise_fraction: 0.01  # per-ping velocity noise std as a fraction of the speed over ground (default: Water Linked A50 accuracy 1 % (standard); ASSUMPTION: read as a per-ping 1-sigma fraction of the speed)
    dvl.latency: 0.004  # delay from measurement (ping) to publication (default: Water Linked A50: Ethernet latency about 4 ms mean (2 ms std, 13 ms worst)) [s]
    dvl.lever_x: 0.0  # DVL position in the body frame, x (FRD, forward) (default: ASSUMPTION: DVL under the origin (x = 0)) [m]
    dvl.lever_y: 0.0  # DVL position in the body frame, y (FRD, starboard) (default: ASSUMPTION: on the centre line (y = 0)) [m]
    dvl.lever_z: 0.5  # DVL position in the body frame, z (FRD, down) (default: ASSUMPTION: on the keel, z = R = 0.5 m (hull radius, docs/explanation/model.md section 2)) [m]
    dvl.seafloor_depth: 20.0  # water depth of the flat sea floor below the mean free surface (default: ASSUMPTION: 20 m of water (altitude 10-15 m at the 5-10 m runs, inside the A50 5-6 Hz band)) [m]
    dvl.min_altitude: 0.05  # lowest altitude above the sea floor with bottom lock (default: Water Linked A50: lowest band 0.05 m) [m]
    dvl.max_altitude: 36.0  # highest altitude above the sea floor with bottom lock (default: Water Linked A50: highest ping-rate band quoted ends at 36 m; ASSUMPTION: bottom lock lost above it) [m]
    dvl.dropout_probability: 0.0  # probability that a ping loses bottom lock at random (default: ASSUMPTION: 0 (no random loss of bottom lock); configurable)
    dvl.angular_variance: 1000000.0  # variance of the (unmeasured) angular rates in the twist covariance (default: ASSUMPTION: rates not measured by a DVL; a large variance in the message) [rad^2/s^2]
    depth.rate_hz: 10.0  # depth sample and publish rate (default: ASSUMPTION: 10 Hz (the MS5837 converts in 0.5-18 ms; no vehicle rate source found)) [Hz]
    depth.noise_std: 0.002  # per-sample white noise std of the depth reading (default: TE MS5837-30BA datasheet: resolution 0.2 mbar = 2 mm of water (taken as the per-sample 1-sigma noise)) [m]
    depth.bias: 0.0  # constant offset of the depth reading (down +) (default: ASSUMPTION: 0 (zero offset, calibrated at the surface)) [m]
    depth.lever_x: 0.0  # pressure port position in the body frame, x (FRD, forward) (default: ASSUMPTION: at the origin (x = 0)) [m]
    depth.lever_y: 0.0  # pressure port position in the body frame, y (FRD, starboard) (default: ASSUMPTION: on the centre line) [m]
    depth.lever_z: 0.0  # pressure port position in the body frame, z (FRD, down) (default: ASSUMPTION: at the axis (z = 0)) [m]
    depth.latency: 0.0  # delay from measurement to publication (default: ASSUMPTION: 0) [s]
    encoder.bits: 12  # encoder resolution: counts per span are 2^bits (default: ASSUMPTION: 12 bit per turn (a common absolute magnetic encoder); no NPS AUV II figure) [bit]
    encoder.span: 6.283185307179586  # shaft angle covered by the encoder code range (default: ASSUMPTION: the code range covers one full turn of the shaft) [rad]
    encoder.rate_source: difference  # the reported fin rate: difference (the backward difference of the reported angles, what an encoder alone gives: quantised and half a period late) or servo (the servo drive's own rate reading, taken as the true rate) (default: ASSUMPTION: an encoder without a rate output (difference)); one of: difference, servo
    seed: 1  # scenario seed: the sensor noise streams and the sea of the DVL and depth sensor (as the wave node's) (default: bench convention: seeds 1..N)
    sea.H13: 1.0  # significant wave height h1/3 (default: seed section 6: 1 m) [m]
    sea.T1: 0.0  # mean (centroid) period 2 pi m0/m1; none: 3.86 sqrt(H13) (default: ITTC one-parameter relation (reading 1)) [s]; 0 < sea.T1 <= 60 (s), or 0
    sea.n_components: 100  # number of wave components N in [6] (default: docs/explanation/model.md 1.2)
    sea.encounter_deg: 90.0  # encounter angle gamma: 0 following, 90 beam, 180 head (default: seed section 6: 45, 90, 135 deg) [deg]
    sea.heading_deg: 0.0  # nominal heading psi0 of the hull grid and track (from north) [deg]
    required_subscribers: ['']  # TOPIC=COUNT readers to wait for before step 0

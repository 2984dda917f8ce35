# Controller node parameters: every parameter ControllerNode declares, with its default.
# Generated from the declarations (the numbers come from the cores' typed parameters,
# auv_core.spec): tools/with-env.sh python -m auv_sil.graph.node_config --write. Do not edit by hand;
# tests/unit/test_param_sources.py fails when this file and the node disagree.
# Use: tools/ros2run auv_controller controller_node --ros-args --params-file auv_controller/config/controller.yaml

/**:
  ros__parameters:
    use_sim_time: true  # the bench runs on the plant's sim clock
    mode: integrated  # what the fins are asked to do (default: the paper's integrated controller); one of: off, roll_only, integrated
    disturbance: feedforward  # wave knowledge: feedforward of the wave wrench, or none (default: seed [40], [47]); one of: none, feedforward
    model_terms: full  # terms of the inversion [40]/[47]: measured (IMU and fins only), paper (+ v, w terms as printed), full (+ rigid-body m zG v_dot) (default: the paper's experiment (docs/controller_findings.md)); one of: measured, paper, full
    law: paper_smc  # control law: paper_smc (the seed's integrated sliding-mode controller) or observer_smc (the wave-free disturbance-observer sliding-mode law, docs/observer_smc.md) (default: the seed: paper_smc); one of: paper_smc, observer_smc
    control_rate_hz: 1000.0  # control rate 1/T (sample period of [49]) (default: seed [49]: T = 1 ms) [Hz]
    trigger: sample  # sample: one step per IMU sample (SIL); timer: own rate; one of: sample, timer
    qos: auto  # QoS of the topics: lockstep (reliable, keep all: the SIL graph), vehicle (inputs best effort, newest 10, matching a driver's sensor QoS; outputs reliable, newest 10), auto (lockstep with trigger sample, vehicle with trigger timer); one of: auto, lockstep, vehicle
    input_timeout_s: 0.5  # inputs older than this are faults [s]
    safe_rate_deg_s: 60.0  # fin rate limit of the safe state [deg/s]
    startup_timeout_s: 30.0  # wait for readers before the first command [s]
    required_subscribers: ['']  # TOPIC=COUNT readers to wait for before the first command
    gains.eps1: 0.04  # initial reaching gain, roll (default: seed Table I (reading 12)) [(rad/s^2)/(rad/s)^beta1]
    gains.alpha1: 0.1  # fading-factor rate, roll (0: no fading) (default: seed Table I (reading 12)) [1/s]
    gains.beta1: 2.0  # reaching-law exponent, roll (reading 7) (default: seed Table I (reading 12))
    gains.k1: 0.6  # exponential reaching rate, roll (default: seed Table I (reading 12)) [1/s]
    gains.C_roll: 0.3  # sliding-surface slope, roll (default: seed Table I (reading 12)) [1/s]
    gains.eps2: 0.01  # initial reaching gain, pitch (default: seed Table I (reading 12)) [(rad/s^2)/(rad/s)^beta2]
    gains.alpha2: 0.1  # fading-factor rate, pitch (default: seed Table I (reading 12)) [1/s]
    gains.beta2: 2.0  # reaching-law exponent, pitch (default: seed Table I (reading 12))
    gains.k2: 0.8  # exponential reaching rate, pitch (default: seed Table I (reading 12)) [1/s]
    gains.C_pitch: 0.3  # sliding-surface slope, pitch (default: seed Table I (reading 12)) [1/s]
    gains.k_prime: 0.5  # neuron gain k' (units of eps per rad/s; 0 freezes eps) (default: seed Table I (reading 12))
    gains.eta: 2.0  # Hebb learning rate per sample (default: seed Table I (reading 12)) [1/(rad/s)^3]
    gains.cos_floor: 0.02  # floor on |cos(alpha)| in w_dot = (F/cos(alpha) - a1 w|w|)/a2 (default: docs/model.md 8.4)
    gains.adapt_eps: true  # tune eps1, eps2 by the adaptive neuron [30-33]
    speed: 1.832  # surge speed U0 the inversion [40], [47] assumes (default: nps-auv-ii.md: 6 ft/s) [m/s]
    observer.observer_bandwidth: 6.0  # extended-state observer bandwidth w_o of the roll axis (multiple pole) (default: design: tuned on the realistic preset, 60 s, seed 1 (docs/observer_smc.md); order 2: 4 -> 67 / 95 %, 6 -> 83 / 97 %, 10 -> 94 % (90 deg) roll at 135 / 45 deg) [rad/s]
    observer.observer_order: 2  # extended-state observer order: 1 (disturbance) or 2 (disturbance and its rate: no lag in the wave band, more noise) (default: design: order 2 at 6 rad/s gives 94 / 73 % roll / pitch at 90 deg against order 1 at 12 rad/s 92 / 70 % (realistic preset, 60 s, seed 1))
    observer.observer_bandwidth_pitch: 6.0  # extended-state observer bandwidth of the pitch axis (default: design: tuned as the roll axis (order 2: 4 -> 39 %, 6 -> 45 % pitch at 135 deg; 6 -> 73 %, 10 -> 66 % at 90 deg)) [rad/s]
    observer.attitude_crossover: 0.01  # crossover of the complementary filter: the AHRS attitude below it, the integrated gyro rates above (default: design: the AHRS error (0.3 deg, 10 s) is as large as the wave roll in the wave band, the gyro (0.01 deg/s/sqrt(Hz)) is not; 0.2 -> -37 %, 0.05 -> 68 %, 0.01 -> 75 % roll at 90 deg) [rad/s]
    observer.attitude_highpass: 0.5  # corner of the high-pass on the attitude and the disturbance estimate (0: none) (default: design: roll variance over t = 50-200 s at 90 deg, 5 m, seed 1 (OFF 0.0127 deg^2): 0.1 -> 0.0032, 0.3 -> 0.0012, 0.5 -> 0.0007, 1.0 -> 0.0006 deg^2; below the roll natural frequency 0.88 rad/s) [rad/s]
    observer.disturbance_highpass: 0.5  # corner of the high-pass on the disturbance estimates (0: none) (default: design: 0.1 leaves the slow sensor errors in the estimate (135 deg, 5 m: roll worse than OFF)) [rad/s]
    observer.pitch_share: 0.7  # largest fraction of the fin lift the pitch demand may use (roll has priority within the rest) (default: design: 135 deg, 5 m, t = 50-200 s: 1.0 -> roll 82 %, 0.7 -> 80-87 %, 0.5 -> 83-89 % with the pitch unchanged (authority-bound there))
    observer.lambda_roll: 0.1  # sliding-surface slope, roll (default: design: the attitude path carries the AHRS error; 200 s, seeds 1-2: 1.0 -> 92 / 12-27 %, 0.3 -> 48-54 %, 0.1 -> 95 / 56-60 % roll at 90 deg 5 m / 135 deg 10 m) [1/s]
    observer.k_roll: 1.0  # linear reaching rate, roll (default: design) [1/s]
    observer.eta_roll: 0.002  # switching gain, roll (default: design: about the observer residual) [rad/s^2]
    observer.lambda_pitch: 0.1  # sliding-surface slope, pitch (default: design: as lambda_roll) [1/s]
    observer.k_pitch: 0.3  # linear reaching rate, pitch (default: design: 1.0 -> 18-43 %, 0.3 -> 42-52 % pitch at 90 deg, 5 m (seeds 1-2)) [1/s]
    observer.eta_pitch: 0.002  # switching gain, pitch (default: design) [rad/s^2]
    observer.boundary: 0.01  # boundary layer eps of sat(s/eps) (default: design: above the gyro noise) [rad/s]
    observer.design_speed: 1.832  # speed the gains are designed at: below it the demanded moments scale with (U0 / design_speed)^2, the fins' lift, so the fin motion per unit disturbance stays that of the design speed (default: design: at 0.5 m/s the unscheduled loop is unstable (linear_analysis: a pole at z = -7, the flapping reaction 20x the lift)) [m/s]
    observer.servo_lead: 0.0  # fraction of the servo time constant the reference leads by (0: none) (default: design)
    observer.model_inertia_scale: 1.0  # factor on the model inertias I_r, I_p (default: 1: the plant's a22, c22)
    observer.model_restoring_scale: 1.0  # factor on the model restoring zG W (default: 1: the plant's zG W)
    observer.model_damping_scale: 1.0  # factor on the model damping U0 b22, U0 d22 (default: 1: the plant's)
    actuator.angle_max_deg: 20.0  # fin angle stop (default: MSS npsauv.m: 20 deg) [deg]
    actuator.rate_max_deg_s: 59.99999999999999  # fin rate limit (limited and servo modes) (default: ASSUMPTION: 60 deg/s (no published fin rate for NPS AUV II, REMUS, Iver or Bluefin; docs/realistic-vehicle.md, sensitivity in docs/results.md)) [deg/s]
    actuator.time_constant_s: 0.1  # time constant T of the first-order fin servo lag (servo mode) (default: MSS npsauv.m: T_actuator = 0.1 s (first-order lag)) [s]
    clock_source: topic  # with use_sim_time: topic = subscribe /clock (rclpy default); stamps = follow the stamps of the lockstep messages (no /clock reader, used by the SIL runner); one of: topic, stamps

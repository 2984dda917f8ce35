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
    model_terms: full  # terms of the inversion [40]/[47]: measured (IMU and fins only), paper (+ v, w terms as printed), full (+ rigid-body m zG v_dot) (default: the paper's experiment (docs/explanation/controller_findings.md)); one of: measured, paper, full
    law: paper_smc  # the control law: a registered name (installed plug-ins add theirs, entry-point group auv_stab.laws; sil laws lists them)
    control_rate_hz: 1000.0  # control rate 1/T (sample period of [49]) (default: seed [49]: T = 1 ms) [Hz]
    trigger: sample  # sample: one step per IMU sample (SIL); timer: own rate; one of: sample, timer
    qos: auto  # QoS of the topics: lockstep (reliable, keep all: the SIL graph), vehicle (inputs best effort, newest 10, matching a driver's sensor QoS; outputs reliable, newest 10), auto (lockstep with trigger sample, vehicle with trigger timer); one of: auto, lockstep, vehicle
    input_timeout_s: 0.5  # inputs older than this are faults [s]
    safe_rate_deg_s: 60.0  # fin rate limit of the safe state [deg/s]
    startup_timeout_s: 30.0  # wait for readers before the first command [s]
    required_subscribers: ['']  # TOPIC=COUNT readers to wait for before the first command
    speed: 1.832  # surge speed U0 of the law's design model (the inversion [40], [47]) (default: nps-auv-ii.md: 6 ft/s) [m/s]
    law_params.eps1: 0.04  # initial reaching gain, roll (default: seed Table I (reading 12)) [(rad/s^2)/(rad/s)^beta1]
    law_params.alpha1: 0.1  # fading-factor rate, roll (0: no fading) (default: seed Table I (reading 12)) [1/s]
    law_params.beta1: 2.0  # reaching-law exponent, roll (reading 7) (default: seed Table I (reading 12))
    law_params.k1: 0.6  # exponential reaching rate, roll (default: seed Table I (reading 12)) [1/s]
    law_params.C_roll: 0.3  # sliding-surface slope, roll (default: seed Table I (reading 12)) [1/s]
    law_params.eps2: 0.01  # initial reaching gain, pitch (default: seed Table I (reading 12)) [(rad/s^2)/(rad/s)^beta2]
    law_params.alpha2: 0.1  # fading-factor rate, pitch (default: seed Table I (reading 12)) [1/s]
    law_params.beta2: 2.0  # reaching-law exponent, pitch (default: seed Table I (reading 12))
    law_params.k2: 0.8  # exponential reaching rate, pitch (default: seed Table I (reading 12)) [1/s]
    law_params.C_pitch: 0.3  # sliding-surface slope, pitch (default: seed Table I (reading 12)) [1/s]
    law_params.k_prime: 0.5  # neuron gain k' (units of eps per rad/s; 0 freezes eps) (default: seed Table I (reading 12))
    law_params.eta: 2.0  # Hebb learning rate per sample (default: seed Table I (reading 12)) [1/(rad/s)^3]
    law_params.adapt_eps: true  # tune eps1, eps2 by the adaptive neuron [30-33]
    law_params.eps1_min: 0.004  # lower bound of the adapted eps1 (default: docs/explanation/model.md 9: Table I / 10) [(rad/s^2)/(rad/s)^beta1]
    law_params.eps1_max: 0.4  # upper bound of the adapted eps1 (default: docs/explanation/model.md 9: Table I x 10) [(rad/s^2)/(rad/s)^beta1]
    law_params.eps2_min: 0.001  # lower bound of the adapted eps2 (default: docs/explanation/model.md 9: Table I / 10) [(rad/s^2)/(rad/s)^beta2]
    law_params.eps2_max: 0.1  # upper bound of the adapted eps2 (default: docs/explanation/model.md 9: Table I x 10) [(rad/s^2)/(rad/s)^beta2]
    law_params.cos_floor: 0.02  # floor on |cos(alpha)| in w_dot = (F/cos(alpha) - a1 w|w|)/a2 (default: docs/explanation/model.md 8.4)
    actuator.angle_max_deg: 20.0  # fin angle stop (default: MSS npsauv.m: 20 deg) [deg]
    actuator.rate_max_deg_s: 59.99999999999999  # fin rate limit (limited and servo modes) (default: ASSUMPTION: 60 deg/s (no published fin rate for NPS AUV II, REMUS, Iver or Bluefin; docs/explanation/realistic-vehicle.md, sensitivity in docs/explanation/results.md)) [deg/s]
    actuator.time_constant_s: 0.1  # time constant T of the first-order fin servo lag (servo mode) (default: MSS npsauv.m: T_actuator = 0.1 s (first-order lag)) [s]
    clock_source: topic  # with use_sim_time: topic = subscribe /clock (rclpy default); stamps = follow the stamps of the lockstep messages (no /clock reader, used by the SIL runner); one of: topic, stamps

# Controller node defaults (ros2 run auv_controller controller_node --ros-args --params-file controller.yaml).
# Gains: the seed's Table I (docs/model.md, reading 12).
/**:
  ros__parameters:
    use_sim_time: true
    mode: integrated              # off, roll_only, integrated
    disturbance: feedforward      # feedforward (the paper's: reads /waves/wrench) or none
    model_terms: full             # full / paper read v, w from /auv/odom twist; measured: IMU + fins only
    clock_source: topic           # with use_sim_time: topic (/clock) or stamps (follow the lockstep stamps)
    control_rate_hz: 1000.0       # T = 1 ms, seed [49]
    trigger: sample               # sample: one step per IMU sample (SIL); timer: own rate (vehicle)
    qos: auto                     # lockstep (reliable, keep all), vehicle (inputs best effort), auto: by trigger
    input_timeout_s: 0.5          # older inputs are faults (timer trigger)
    safe_rate_deg_s: 60.0         # fin rate limit of the safe state
    speed: 1.832
    startup_timeout_s: 30.0
    required_subscribers: ['']
    gains.eps1: 0.04
    gains.alpha1: 0.1
    gains.beta1: 2.0
    gains.k1: 0.6
    gains.C_roll: 0.3
    gains.eps2: 0.01
    gains.alpha2: 0.1
    gains.beta2: 2.0
    gains.k2: 0.8
    gains.C_pitch: 0.3
    gains.k_prime: 0.5
    gains.eta: 2.0
    gains.cos_floor: 0.02
    gains.adapt_eps: true

# A scenario for `sil run --scenario FILE` / `sil experiment --scenario FILE` (auv_sil.scenario.Scenario).
# Defaults: the seed paper's configuration.
scenario:
  depth_m: 5.0
  encounter_deg: 90.0
  mode: integrated          # off, roll_only, integrated
  disturbance: feedforward  # feedforward, none
  model_terms: full         # full (paper's experiment: v, w terms and m zG v_dot), paper, measured (IMU only)
  H13: 1.0
  T1: null                  # null: 3.86 sqrt(H13)
  n_components: 100
  seed: 1
  moment_arms: seed
  depth_reference: nominal  # nominal (loads at the fixed depth_m, the paper's) or actual (vehicle's depth)
  speed: 1.832
  actuator: ideal           # ideal (paper) or limited
  initial_roll_deg: 0.0
  initial_pitch_deg: 0.0
  duration_s: 200.0
  transient_s: 50.0
  control_rate_hz: 1000.0
  plant_step_s: 0.001

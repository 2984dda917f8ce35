# Robustness of the wave-free law on the realistic vehicle (issue 15, deliver 2): the law's
# model mismatched against the plant (inertia, restoring and damping each +-20 %), and one
# fin stuck at zero (fin 1, stern starboard). Sensor latency: the IMU's is 0 in the lockstep
# (checked), so its doubling is covered by the linearised delay margin (docs/explanation/observer_smc.md).
#   tools/ros2run auv_sil sil sweep auv_sil/config/sweeps/observer_robustness.yaml --out results/robustness
#   tools/ros2run auv_sil sil sweep-table results/robustness --markdown
# 8 cases x 3 encounter angles x OFF/integrated x 2 seeds at 5 m = 96 runs of 200 s.
description: wave-free law robustness (model mismatch, stuck fin)
base:
  preset: realistic
  law: observer_smc
  duration_s: 200.0
  transient_s: 50.0
  depth_m: 5.0
grid:
  encounter_deg: [45.0, 90.0, 135.0]
  mode: [off, integrated]
cases:
  - {name: nominal}
  - {name: inertia_minus20, law_params.model_inertia_scale: 0.8}
  - {name: inertia_plus20, law_params.model_inertia_scale: 1.2}
  - {name: restoring_minus20, law_params.model_restoring_scale: 0.8}
  - {name: restoring_plus20, law_params.model_restoring_scale: 1.2}
  - {name: damping_minus20, law_params.model_damping_scale: 0.8}
  - {name: damping_plus20, law_params.model_damping_scale: 1.2}
  - {name: fin1_stuck, stuck_fin: 1}
seeds: 2

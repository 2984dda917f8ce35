# The wave-free law in the idealised paper preset (ideal rate-driven fins without limits, no
# fin lift, true state, 1 kHz), to compare the two laws in both worlds (issue 15). The law
# allocates with the fins' lift, which the paper preset's plant does not have: docs/explanation/results.md
# says what that means for its figures.
#   tools/ros2run auv_sil sil sweep auv_sil/config/sweeps/observer_paper_preset.yaml --out results/observer_paper
# 2 depths x 3 encounter angles x 3 modes x 3 seeds = 54 runs of 200 s.
description: wave-free law in the paper preset, paper grid, 3 seeds
base:
  preset: paper
  law: observer_smc
  duration_s: 200.0
  transient_s: 50.0
grid:
  depth_m: [5.0, 10.0]
  encounter_deg: [45.0, 90.0, 135.0]
  mode: [off, roll_only, integrated]
seeds: 3

# The wave-free law (law: observer_smc, docs/explanation/observer_smc.md) on the realistic vehicle, the
# paper's grid, 10 sea seeds per condition, documented record length (issue 15, the tables).
#   tools/ros2run auv_sil sil sweep auv_sil/config/sweeps/observer_grid_10seeds.yaml --out results/observer10
# 2 depths x 3 encounter angles x 3 modes x 10 seeds = 180 runs of 200 s.
description: wave-free law on the realistic vehicle, paper grid, 10 seeds
base:
  preset: realistic
  law: observer_smc
  duration_s: 200.0
  transient_s: 50.0
grid:
  depth_m: [5.0, 10.0]
  encounter_deg: [45.0, 90.0, 135.0]
  mode: [off, roll_only, integrated]
seeds: 10

# The paper's experiment grid (section 6) on the realistic vehicle (the realistic preset:
# sensors, servo fins with lag and limits, fin lift, the controller at 100 Hz with no wave
# knowledge), 10 sea seeds per condition, at the documented record length (issue 14, item 3).
#   tools/ros2run auv_sil sil sweep auv_sil/config/sweeps/realistic_grid_10seeds.yaml --out results/realistic10
# 2 depths x 3 encounter angles x 3 modes x 10 seeds = 180 runs of 200 s.
description: paper grid on the realistic vehicle, 10 seeds
base:
  preset: realistic
  duration_s: 200.0
  transient_s: 50.0
grid:
  depth_m: [5.0, 10.0]
  encounter_deg: [45.0, 90.0, 135.0]
  mode: [off, roll_only, integrated]
seeds: 10

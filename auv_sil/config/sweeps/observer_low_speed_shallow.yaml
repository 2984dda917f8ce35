# The wave-free law (law: observer_smc) in the same conditions as realistic_low_speed_shallow.yaml.
# "Near the surface at low speed" (the seed's title) on the realistic vehicle: 0.5 m/s beside
# the paper's 1.832 m/s, at 3 m beside 5 m, where the passive roll damping from forward speed
# and the fins' lift (both ~U^2) fall away (issue 14, item 3). The fin-authority bound of the
# same conditions: `sil authority --preset realistic --speeds 1.832,0.5 --depths 3,5`.
#   tools/ros2run auv_sil sil sweep auv_sil/config/sweeps/observer_low_speed_shallow.yaml --out results/observer_lowspeed
# 2 speeds x 2 depths x 3 encounter angles x 3 modes x 2 seeds = 72 runs of 200 s.
description: the wave-free law at low speed and shallow depth
base:
  preset: realistic
  law: observer_smc
  duration_s: 200.0
  transient_s: 50.0
grid:
  speed: [0.5, 1.832]
  depth_m: [3.0, 5.0]
  encounter_deg: [45.0, 90.0, 135.0]
  mode: [off, roll_only, integrated]
seeds: 2

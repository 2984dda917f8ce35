# Realism sensitivity (docs/explanation/sensitivity.md): the paper's controller on the idealised paper
# preset, with ONE realism element switched on per case; then the paper's oracle inputs
# (1 kHz control, the wave feedforward, the full model terms) taken away one at a time; then
# all of it (the realistic preset).
#   tools/ros2run auv_sil sil sweep auv_sil/config/sweeps/realism_sensitivity.yaml --out results/realism
#   tools/ros2run auv_sil sil sweep-table results/realism --markdown
# 16 cases x 3 encounter angles x OFF/integrated x 1 seed = 96 runs of 200 s (statistics from
# 50 s), depth 5 m (docs/explanation/sensitivity.md gives the measured wall time).
# With `sensors: realistic` every sensor model is on with its default noise, so a case that
# wants one sensor element sets the others to zero (encoder_bits 32: no quantisation to speak of;
# encoder_rate servo: the fin rate is the servo's own reading, not differenced from the angles).
# Units are the cores': rad, rad/s, s.
description: realism sensitivity, one element at a time on the paper preset
base:
  duration_s: 200.0
  transient_s: 50.0
  depth_m: 5.0
grid:
  encounter_deg: [45.0, 90.0, 135.0]
  mode: [off, integrated]
cases:
  # the idealised paper preset: true state, ideal fins, 1 kHz, feedforward, full terms
  - {name: paper}
  # --- one sensor element (the controller reads the sensors instead of the true state)
  # (the other sensors' noise off; the fin state exact: 32-bit angles, the servo's own rate)
  - {name: ahrs_error, sensors: realistic, gyro_noise_density: 0.0, gyro_bias_instability: 0.0,
     encoder_bits: 32, encoder_rate: servo}
  - {name: gyro_noise, sensors: realistic, roll_pitch_accuracy: 0.0, attitude_white_std: 0.0,
     encoder_bits: 32, encoder_rate: servo}
  # the fin encoder: 12-bit angles and the rate differenced from them (the realistic one)
  - {name: encoder, sensors: realistic, gyro_noise_density: 0.0, gyro_bias_instability: 0.0,
     roll_pitch_accuracy: 0.0, attitude_white_std: 0.0}
  # ... and its two parts: the quantised angle alone, the differenced rate alone
  - {name: encoder_angle_only, sensors: realistic, gyro_noise_density: 0.0, gyro_bias_instability: 0.0,
     roll_pitch_accuracy: 0.0, attitude_white_std: 0.0, encoder_rate: servo}
  - {name: encoder_rate_only, sensors: realistic, gyro_noise_density: 0.0, gyro_bias_instability: 0.0,
     roll_pitch_accuracy: 0.0, attitude_white_std: 0.0, encoder_bits: 32}
  # the DVL and depth sensor alone (the paper's law reads neither: no change expected)
  - {name: dvl, sensors: realistic, gyro_noise_density: 0.0, gyro_bias_instability: 0.0,
     roll_pitch_accuracy: 0.0, attitude_white_std: 0.0, encoder_bits: 32, encoder_rate: servo}
  # --- one actuator / fin element
  - {name: lag, actuator: servo, fin_rate_max: 100.0, fin_angle_max: 1.5707963267948966}
  - {name: rate_limit, actuator: limited, fin_angle_max: 1.5707963267948966, fin_accel_max: 10000.0}
  - {name: angle_limit, actuator: limited, fin_rate_max: 100.0, fin_accel_max: 10000.0}
  - {name: lift, steady_lift: true}
  # --- the oracle inputs removed one by one
  - {name: paper_terms, model_terms: paper}
  - {name: rate_100hz, control_rate_hz: 100.0, model_terms: paper}   # full terms need >= 200 Hz
  - {name: no_feedforward, disturbance: none}
  - {name: measured_terms, model_terms: measured}
  # --- everything: 100 Hz, no feedforward, measured terms, servo fins, lift, all sensors
  - {name: realistic, preset: realistic}
seeds: 1

# A vehicle as built (issue 14; docs/explanation/realistic-vehicle.md gives each model and source):
# - the plant node publishes what the vehicle's drivers would: an MTi-300-class AHRS/IMU at
#   100 Hz (gyro white noise and a wandering bias, a slow attitude error), the fin state from
#   12-bit encoders, a bottom-track DVL over ground at 5 Hz with noise and latency, and a
#   pressure depth sensor; ground truth (/auv/odom) is still published, for analysis only;
# - fin servos with the first-order lag of MSS npsauv.m (0.1 s), a rate limit (an
#   assumption: 60 deg/s) and the +-20 deg stops; each fin's steady lift at speed is on;
# - the controller runs at the IMU's rate, driven by it, with no wave knowledge and no
#   ground truth: the wave feedforward off and the IMU-only model terms.
# The numbers are the cores' typed defaults (auv_core.spec); this overlay only switches the
# realistic elements on and sets the rate.
description: a vehicle as built (AHRS/IMU, DVL, depth and fin encoders; servo fins with lag, rate and angle limits; fin lift; the controller at 100 Hz with no wave or ground-truth input)
scenario:
  sensors: realistic
  actuator: servo
  steady_lift: true
  control_rate_hz: 100
  disturbance: none
  model_terms: measured

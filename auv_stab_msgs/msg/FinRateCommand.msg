# Fin rate command for the four horizontal rudders of NPS AUV II, used as zero-speed fin
# stabilisers. Published by the controller on /auv/fins/cmd, once per control period.
#
# Meaning: the angular rate each fin shall reach at the end of the control period that
# starts at header.stamp. An ideal actuator ramps each fin's rate linearly to this value
# over the period (constant fin acceleration, the seed paper's eq. [49]); a limited
# actuator also clips it to its rate, acceleration and angle limits.
#
# Units: rad/s. Frame: each fin's own shaft axis (the fin angle is 0 when the fin is
# horizontal, level with the body x-y plane).
#
# Fin numbering (seed paper Fig. 1 and Fig. 4), positions in the body frame FRD
# (x forward, y starboard, z down), L_f = 2 m, l_f = 0.625 m:
#   fin 1: stern, starboard  (x = -L_f, y = +l_f)   pair 1
#   fin 2: bow,   starboard  (x = +L_f, y = +l_f)   pair 2
#   fin 3: bow,   port       (x = +L_f, y = -l_f)   pair 1
#   fin 4: stern, port       (x = -L_f, y = -l_f)   pair 2
# Sign: a positive rate on fin 1 or fin 2 makes a force that pushes that fin down
# (+z FRD, -z in REP-103 FLU); on fin 3 or fin 4 it pushes that fin up. The two fins of a
# pair are commanded the same rate, so their vertical forces are equal and opposite.
# Index i of `rate` is fin i+1.

std_msgs/Header header   # stamp: start of the control period (sim time in SIL); frame_id: body frame
float64[4] rate          # commanded fin rate, rad/s, fins 1..4

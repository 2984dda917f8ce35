# Diagnostic state of the integrated roll/pitch sliding-mode controller, published on
# /controller/state once per control period, stamped like the FinRateCommand it explains.
#
# Sign convention: all angles, rates, surfaces and moments below use the seed paper's body
# frame FRD (x forward, y starboard, z down): roll positive starboard side down, pitch
# positive bow up. (REP-103 FLU flips the sign of pitch and of the y and z moments; these
# are controller-internal quantities and keep the paper's convention so that they can be
# compared with its equations.)
#
# Fin numbering and the fin rate sign are documented in FinRateCommand.msg.

std_msgs/Header header

# Controller mode.
uint8 MODE_OFF=0            # fins commanded to rest, no righting moment
uint8 MODE_ROLL_ONLY=1      # roll reduction only: all fins at one rate, zero pitch moment
uint8 MODE_INTEGRATED=2     # integrated roll and pitch reduction (the paper's controller)
uint8 mode

# What the controller knows of the disturbance.
uint8 DISTURBANCE_NONE=0          # no wave information: feedback only
uint8 DISTURBANCE_FEEDFORWARD=1   # the paper's: wave roll/pitch moments fed forward from /waves/wrench
uint8 disturbance

# Sliding surfaces, rad/s: s1 = -phi_dot - C_roll phi [36], s2 = -theta_dot - C_pitch theta [43].
float64 sliding_surface_roll
float64 sliding_surface_pitch

# Adaptive reaching-law gains epsilon1, epsilon2 (rad/s^2 for beta = 1; units of s_dot / |s|^beta),
# tuned each sample by the adaptive neuron [30-33].
float64 reaching_gain_roll
float64 reaching_gain_pitch

# Desired righting moments from [40] and [47], N m, about the body x and y axes (FRD).
float64 righting_moment_roll
float64 righting_moment_pitch

# Flags.
bool saturated     # an actuator bound or the allocation's cos(alpha) floor limited the command
bool input_fault   # the inputs were non-finite or stale: the fins are commanded to the safe state

# Which input fault, if any.
uint8 FAULT_NONE=0
uint8 FAULT_NONFINITE_IMU=1        # NaN or infinite attitude or rate
uint8 FAULT_NONFINITE_FINS=2       # NaN or infinite fin angle or rate
uint8 FAULT_STALE_IMU=3            # no IMU sample within the timeout
uint8 FAULT_STALE_FINS=4           # no fin state within the timeout
uint8 FAULT_STALE_WAVES=5          # feedforward mode and no wave wrench within the timeout
uint8 FAULT_STALE_VELOCITY=6       # model_terms paper/full and no /auv/odom twist within the timeout
uint8 fault

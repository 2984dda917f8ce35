# Undisturbed sea-surface elevation at the vehicle's horizontal position, published by the
# wave node on /waves/elevation once per control period, stamped with the step time.
#
# Units: m, positive up (above the mean free surface). Linear (Airy) long-crested sea from
# the ITTC two-parameter spectrum, evaluated at the vehicle's current north/east position.

std_msgs/Header header   # stamp: step time (sim time in SIL); frame_id: world frame
float64 elevation        # m, positive up

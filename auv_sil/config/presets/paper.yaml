# The seed paper's idealised configuration, the bench's default: the exact wave moment fed
# forward, the full inversion with the true water-relative sway and heave velocities, and
# ideal fins without limits. The overlay is empty on purpose: the cores' typed parameters
# default to this configuration (auv_core.spec), so its numbers live there and only there.
description: the seed paper's idealised configuration (feedforward of the exact wave moment, full inversion, ideal fins)
scenario: {}

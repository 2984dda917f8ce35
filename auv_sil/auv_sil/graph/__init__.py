"""The ROS 2 node graph: the runner that starts the nodes on their own domain, the composed
container, node parameter files, bag replay and the wave replay node."""

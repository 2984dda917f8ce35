# rosdep keys of the packages' package.xml that the ROS rosdep database (rosdep/python.yaml of
# ros/rosdistro) does not define. On a stock ROS 2 Jazzy install, add this file as a source
# before `rosdep install`:
#   echo "yaml file://$PWD/tools/rosdep.yaml" | sudo tee /etc/ros/rosdep/sources.list.d/50-auv-stab-sil.list
#   rosdep update
# (apt package names as in Debian 12 and Ubuntu 24.04; mcap, foxglove-sdk, dask/distributed and osqp at the pinned versions are on PyPI only, hence the -pip keys,
# the rosdistro convention for pip-only keys.)
python3-lz4:
  debian: [python3-lz4]
  ubuntu: [python3-lz4]
python3-mcap-pip:
  debian:
    pip:
      packages: [mcap]
  ubuntu:
    pip:
      packages: [mcap]
python3-zstandard:
  debian: [python3-zstandard]
  ubuntu: [python3-zstandard]
python3-foxglove-sdk-pip:
  debian:
    pip:
      packages: [foxglove-sdk]
  ubuntu:
    pip:
      packages: [foxglove-sdk]
python3-dask-distributed-pip:
  debian:
    pip:
      packages: [dask, distributed]
  ubuntu:
    pip:
      packages: [dask, distributed]
python3-osqp-pip:
  debian:
    pip:
      packages: [osqp]
  ubuntu:
    pip:
      packages: [osqp]

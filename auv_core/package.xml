<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_core</name>
  <version>0.2.0</version>
  <description>ROS-free vehicle description and core utilities of the AUV stabilisation bench: typed parameters, the NPS AUV II vehicle, fin, lift and actuator parameters, frames, the lockstep timing and the numba set-up.</description>
  <maintainer email="auv-stab-sil@example.com">AUV stabilisation SIL team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

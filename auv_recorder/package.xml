<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_recorder</name>
  <version>0.2.0</version>
  <description>Vehicle-side MCAP (rosbag2) recorder node and the Foxglove live view of the AUV stabilisation bench; installs without the simulator, dask or matplotlib.</description>
  <maintainer email="auv-stab-sil@example.com">AUV stabilisation SIL team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>auv_core</exec_depend>
  <exec_depend>auv_io</exec_depend>
  <exec_depend>auv_bag</exec_depend>
  <exec_depend>python3-foxglove-sdk-pip</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_io</name>
  <version>0.1.0</version>
  <description>The AUV stabilisation bench's shared ROS I/O layer: topic contract, QoS, the ROS declaration of the cores' typed parameters, the lean spinner and the node life cycle.</description>
  <maintainer email="auv-stab-sil@example.com">AUV stabilisation SIL team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>auv_core</exec_depend>
  <!-- The interfaces the topic contract names and whose CDR layouts cdr.py decodes. -->
  <exec_depend>auv_stab_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_controller</name>
  <version>0.1.0</version>
  <description>Integrated roll/pitch modified exponential reaching-law sliding-mode controller with adaptive-neuron gain tuning; controller node.</description>
  <maintainer email="auv-stab-sil@example.com">AUV stabilisation SIL team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>auv_core</exec_depend>
  <exec_depend>auv_io</exec_depend>
  <exec_depend>auv_bag</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-osqp-pip</exec_depend>
  <exec_depend>auv_stab_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_sil</name>
  <version>0.1.0</version>
  <description>Scenario runner, in-process engine, MCAP (rosbag2) recorder, report and replay of the AUV stabilisation SIL bench.</description>
  <maintainer email="auv-stab-sil@example.com">AUV stabilisation SIL team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>auv_core</exec_depend>
  <exec_depend>auv_io</exec_depend>
  <exec_depend>auv_bag</exec_depend>
  <exec_depend>auv_recorder</exec_depend>
  <exec_depend>auv_waves</exec_depend>
  <exec_depend>auv_plant</exec_depend>
  <exec_depend>auv_controller</exec_depend>
  <exec_depend>auv_stab_msgs</exec_depend>
  <!-- Interfaces whose types the recorder, report and replay name (the bag schemas are read from their .msg files). -->
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <!-- Python libraries. python3-dask-distributed-pip and python3-osqp-pip are not in the ROS rosdep database: tools/rosdep.yaml defines them. -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-dask-distributed-pip</exec_depend>
  <!-- OSQP: the perfect-preview bound's QP (auv_sil.bounds); a pip-only key, tools/rosdep.yaml. -->
  <exec_depend>python3-osqp-pip</exec_depend>

  <!-- Optional, not declared: pandas (rosdep key python3-pandas), imported only inside the to_pandas() methods of the engine record, the results and the sweep tables,
       on lines marked "# optional dependency"; pinned in tools/requirements.txt. -->

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

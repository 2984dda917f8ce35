<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_bag</name>
  <version>0.2.0</version>
  <description>ROS-free rosbag2 (MCAP) bag library of the AUV stabilisation bench: writer, reader, recovery, metadata, CDR codecs and a bag's time series.</description>
  <maintainer email="auv-stab-sil@example.com">AUV stabilisation SIL team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>auv_core</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- The keys python3-mcap-pip, python3-zstandard and python3-lz4 are not in the ROS rosdep database: tools/rosdep.yaml defines them. -->
  <exec_depend>python3-mcap-pip</exec_depend>
  <exec_depend>python3-zstandard</exec_depend>
  <exec_depend>python3-lz4</exec_depend>
  <!-- The .msg files the bag schemas are read from (share/<pkg>/msg); no Python import of them. -->
  <exec_depend>auv_stab_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>

  <!-- Optional, not declared: pandas (rosdep key python3-pandas), imported only inside Series.to_pandas and RunData.to_pandas (auv_bag/series.py),
       on lines marked "# optional dependency"; pinned in tools/requirements.txt. -->

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

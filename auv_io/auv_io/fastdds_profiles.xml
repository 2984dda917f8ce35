<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS profile of the AUV SIL bench (docs/reference/graph.md, "Reliable repair").

  Loaded by every bench process through FASTRTPS_DEFAULT_PROFILES_FILE, unless the user
  has set that variable (or FASTDDS_DEFAULT_PROFILES_FILE) to a file of their own.
  rmw_fastrtps starts every DataWriter from this default profile and then applies the ROS
  QoS (reliable, keep-all, volatile) on top; only what ROS QoS cannot express is set here.

  heartbeatPeriod: a reliable reader asks for a sample it missed (a sample dropped by the
  transport, e.g. a full shared-memory port while its process was descheduled) only after
  the writer's next HEARTBEAT. Fast DDS 2.14 sends one every 3 s, piggy-backs them on data
  only after a socket-buffer's worth of bytes (thousands of 12-byte /clock samples), and
  keeps every sample after the gap from the application until the repair. Measured on the
  bench: a graph stopped about 1 s into its run lost the tail of one topic in 3 of 23 bags
  (/clock 63 and 116 of ~1010 samples) with 3 s; with 50 ms, 0 of 24. 50 ms bounds a
  repair (and a lockstep stall waiting for one) to about 60 ms, for about 20 heartbeats
  per second per writer against 1000 data samples.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="auv_sil_default_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>50000000</nanosec>
        </heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>

<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile of the ridelab rig: the default DataWriter of every node that
  `ridelab run` starts (FASTDDS_DEFAULT_PROFILES_FILE, unless you set your own).
  rmw_fastrtps still applies each topic's ROS QoS (reliability, history, depth,
  durability) over it; the profile only sets the reliable writer's timers, which ROS
  QoS does not cover. See docs/rig.md, "Fast DDS profile".

  nack_supression_duration (Fast DDS default 0): how long after sending a sample the
  writer ignores NACKs for it. With 0, every sample written to a reliable reader
  arms a zero-delay timer per matched reader, which wakes the participant's event
  thread and contends for the writer's lock: at 1 900 lockstep steps per second the
  sim node's event thread switched 15 000 times a second and its main thread 18 000.
  With 5 ms the timer fires at most every 5 ms per reader, whatever the rate. A NACK
  for a sample younger than that is answered at the reader's next one (after the
  next heartbeat); on shared memory and loopback samples are not lost in flight, and
  5 ms equals the reader's default heartbeat response delay.
-->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <data_writer profile_name="ridelab_rig_writer" is_default_profile="true">
      <times>
        <nack_supression_duration>
          <sec>0</sec>
          <nanosec>5000000</nanosec>
        </nack_supression_duration>
      </times>
    </data_writer>
  </profiles>
</dds>

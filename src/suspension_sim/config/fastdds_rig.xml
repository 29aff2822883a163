<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile of the ridelab rig: the default participant and DataWriter of every
  node that `ridelab run` starts (FASTDDS_DEFAULT_PROFILES_FILE, unless you set your own).
  rmw_fastrtps still applies each topic's ROS QoS (reliability, history, depth,
  durability) over it. See docs/rig.md, "Fast DDS profile".

  Transports (localhost only, the default of `ridelab run`): shared memory, and UDPv4 on
  the loopback interface only. Without this, localhost-only discovery still binds UDP on
  0.0.0.0 and on the host's address, and a participant on the host address receives the
  rig's topics. the no-localhost-only option of `ridelab run` uses fastdds_rig_network.xml instead,
  which has the writer timers below and Fast DDS's built-in transports.

  nack_supression_duration (Fast DDS default 0): how long after sending a sample the
  writer ignores NACKs for it. With 0, every sample written to a reliable reader
  arms a zero-delay timer per matched reader, which wakes the participant's event
  thread and contends for the writer's lock: at 1 900 lockstep steps per second the
  sim node's event thread switched 15 000 times a second and its main thread 18 000.
  With 5 ms the timer fires at most every 5 ms per reader, whatever the rate. A NACK
  for a sample younger than that is answered at the reader's next one (after the
  next heartbeat); on shared memory and loopback samples are not lost in flight, and
  5 ms equals the reader's default heartbeat response delay.

  heartbeat_period (Fast DDS default 3 s): a reliable reader acknowledges when a
  heartbeat asks. A node that waits for its last samples to be acknowledged before it
  leaves (the sim node after its last step, the controller when stopped) waited up to
  3 s for the next heartbeat (2.6 to 3.0 s after a 1 s run); with 0.1 s, 0.05 to 0.11 s.
  The cost is one heartbeat per writer and matched reader every 0.1 s.

  leaseDuration 3 s (Fast DDS default 20 s): a node killed without leaving the graph
  (SIGKILL) keeps its readers matched, acknowledging nothing, until its participant's lease
  expires; the sim node's keep-all writes wait for that, so a run whose controller was
  killed took up to 20 s longer.

  leaseAnnouncement 0.1 s and initialAnnouncements 10 every 20 ms (Fast DDS defaults 3 s,
  and 5 every 0.1 s): a participant that joins a graph (the sim node, last of a run's
  nodes) is matched by the others at their first announcement it hears. Measured with a
  participant joining a running one (8 joins each): matched after 0.05 to 0.83 s with an
  announcement every 0.5 s, 0.03 to 0.12 s with these. The cost is a few hundred bytes per
  participant every 0.1 s.
-->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>ridelab_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>ridelab_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaces>
          <allowlist>
            <interface name="127.0.0.1" netmask_filter="OFF"/>
          </allowlist>
        </interfaces>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="ridelab_rig_participant" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>3</sec>
              <nanosec>0</nanosec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>100000000</nanosec>
            </leaseAnnouncement>
            <initialAnnouncements>
              <count>10</count>
              <period>
                <sec>0</sec>
                <nanosec>20000000</nanosec>
              </period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>ridelab_shm</transport_id>
          <transport_id>ridelab_udp_loopback</transport_id>
        </userTransports>
      </rtps>
    </participant>
    <data_writer profile_name="ridelab_rig_writer" is_default_profile="true">
      <times>
        <heartbeat_period>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeat_period>
        <nack_supression_duration>
          <sec>0</sec>
          <nanosec>5000000</nanosec>
        </nack_supression_duration>
      </times>
    </data_writer>
  </profiles>
</dds>

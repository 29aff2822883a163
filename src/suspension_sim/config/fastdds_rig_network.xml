<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile of the ridelab rig opened to the network (the no-localhost-only option
  of `ridelab run`): the default DataWriter of every node, over Fast DDS's built-in
  transports (shared memory and UDPv4 on every interface). The participant's lease and
  announcement period and the writer timers are those of fastdds_rig.xml, which says why;
  it is the profile of the default, localhost-only rig.
-->
<dds xmlns="http://www.eprosima.com">
  <profiles>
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

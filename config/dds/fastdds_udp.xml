<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS profile of a run spread over several hosts (wind-emulator run -\-transport udp; docs/deploy.md).
     UDPv4 only: no shared-memory transport, so processes on one machine in different network
     namespaces talk over the network as on separate hosts, and nothing relies on /dev/shm.
     Reliable writers send a heartbeat every 10 ms (Fast DDS default: 3 s), so a sample lost on the
     network is repaired within about a step instead of after seconds of a stalled lockstep. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>wind_emulator_udpv4</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="wind_emulator_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>wind_emulator_udpv4</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
    <data_writer profile_name="wind_emulator_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>10000000</nanosec>
        </heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>

<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS profile of a run spread over hosts: `wind-emulator run -\-role ...` sets
     FASTRTPS_DEFAULT_PROFILES_FILE to this file unless it is set already (docs/deploy.md).

     The lockstep is a chain of small RELIABLE exchanges, each waiting for the one before. A sample
     lost on the network is resent only after its writer sends a heartbeat and the reader answers
     with a NACK; with Fast DDS's defaults (heartbeat every 3 s, 5 ms response delays) one lost
     UDP datagram stalls the run for up to seconds. Measured with park7 over 1 ms one-way delay and
     1 % packet loss (bench/multi_host.py): defaults gave a real-time factor of 0.16 (p99 step
     latency 754 ms); these settings give 1.0 (p99 9.7 ms). A heartbeat is sent only while a writer
     has samples not yet acknowledged, so a quiet or loss-free link costs almost nothing more. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="wind_emulator_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>5000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><sec>0</sec><nanosec>0</nanosec></nackResponseDelay>
      </times>
    </data_writer>
    <data_reader profile_name="wind_emulator_reader" is_default_profile="true">
      <times>
        <heartbeatResponseDelay><sec>0</sec><nanosec>0</nanosec></heartbeatResponseDelay>
      </times>
    </data_reader>
  </profiles>
</dds>

rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 2000000000
  starting_time:
    nanoseconds_since_epoch: 0
  message_count: 969
  topics_with_message_count:
  - topic_metadata:
      name: /grid/bus_voltages
      type: wind_emulator_interfaces/msg/BusVoltages
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 100
        reliability: reliable
        durability: volatile
        deadline:
          sec: 0
          nsec: 0
        lifespan:
          sec: 0
          nsec: 0
        liveliness: system_default
        liveliness_lease_duration:
          sec: 0
          nsec: 0
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_7bb05413a4af7e2cbb5ff5ca1a7041cdf02c19137902597f40ebf2cfadb2117a
    message_count: 483
  - topic_metadata:
      name: /grid/events
      type: wind_emulator_interfaces/msg/GridEvent
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 1000
        reliability: reliable
        durability: transient_local
        deadline:
          sec: 0
          nsec: 0
        lifespan:
          sec: 0
          nsec: 0
        liveliness: system_default
        liveliness_lease_duration:
          sec: 0
          nsec: 0
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_e3b7f831f46f7c5cd949029d759ba8d90f02ec02fbd1477debbe54e60cb950b7
    message_count: 2
  - topic_metadata:
      name: /wt01/state
      type: wind_emulator_interfaces/msg/DeviceState
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 100
        reliability: reliable
        durability: volatile
        deadline:
          sec: 0
          nsec: 0
        lifespan:
          sec: 0
          nsec: 0
        liveliness: system_default
        liveliness_lease_duration:
          sec: 0
          nsec: 0
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_ddb502efebf5caaf429b8b1fc5375abfe945f16b694db4842e03b9a7cf770826
    message_count: 483
  - topic_metadata:
      name: /wt01/info
      type: wind_emulator_interfaces/msg/DeviceInfo
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 1
        reliability: reliable
        durability: transient_local
        deadline:
          sec: 0
          nsec: 0
        lifespan:
          sec: 0
          nsec: 0
        liveliness: system_default
        liveliness_lease_duration:
          sec: 0
          nsec: 0
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_933212a0e1097666c0d55428b28b0028e77ddf17a16189df1b67001cd2f01d25
    message_count: 1
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - example1_short_0.mcap
  files:
  - path: example1_short_0.mcap
    starting_time:
      nanoseconds_since_epoch: 0
    duration:
      nanoseconds: 2000000000
    message_count: 969
  custom_data: null
  ros_distro: jazzy

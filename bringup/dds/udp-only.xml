<?xml version="1.0" encoding="UTF-8"?>
<!-- UDPv4 only: for containers or pods that do not share /dev/shm (no ipc: host), where Fast DDS
     would otherwise pick shared memory between participants of one host and deliver nothing; and
     the default of the on-host launch files, where it measured a ~7 % lower median latency than shared
     memory (docs/results.md). -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>edgefly_udp</transport_id>
      <type>UDPv4</type>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="edgefly_udp_only" is_default_profile="true">
    <rtps>
      <userTransports><transport_id>edgefly_udp</transport_id></userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <builtin>
        <discovery_config>
          <leaseDuration><sec>5</sec></leaseDuration>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>

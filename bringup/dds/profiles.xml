<?xml version="1.0" encoding="UTF-8"?>
<!-- Default DDS profile of edgefly (select with FASTRTPS_DEFAULT_PROFILES_FILE): Fast DDS's builtin
     transports, shared memory + UDPv4. Shared memory is used between processes of one host (and
     between containers only with ipc: host). -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="edgefly_default" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <leaseDuration><sec>5</sec></leaseDuration>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>

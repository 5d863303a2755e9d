{{/* Contents of the configuration files, shared by configmap.yaml and the pods' checksums. */}}

{{- define "edgefly.mpcYaml" -}}
# edgefly-mpc configuration (from the chart's mpc.config); per-vehicle flags come on the command line.
{{ toYaml .Values.mpc.config }}
{{- end }}

{{- define "edgefly.simYaml" -}}
{{ toYaml .Values.simulation.statePublisher.config }}
{{ toYaml .Values.simulation.referenceGenerator.config }}
{{ toYaml .Values.simulation.commandRelay.config }}
{{- end }}

{{/*
Profile of the discovery servers when DDS Security is on (`fastdds discovery -x`). It must name
the SERVER protocol itself: measured with 2.9.1, a profile without it turns the server into a
SIMPLE participant although -i/-l/-p are given.
*/}}
{{- define "edgefly.discoverySecurityXml" -}}
{{- $dir := .Values.security.mountPath }}
{{- $role := .Values.security.discoveryRole -}}
<?xml version="1.0" encoding="UTF-8"?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>edgefly_udp</transport_id>
      <type>UDPv4</type>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="edgefly_discovery_secure" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <discoveryProtocol>SERVER</discoveryProtocol>
        </discovery_config>
      </builtin>
      <userTransports>
        <transport_id>edgefly_udp</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <propertiesPolicy>
        <properties>
          <property><name>dds.sec.auth.plugin</name><value>builtin.PKI-DH</value></property>
          <property><name>dds.sec.auth.builtin.PKI-DH.identity_ca</name><value>file://{{ $dir }}/ca_cert.pem</value></property>
          <property><name>dds.sec.auth.builtin.PKI-DH.identity_certificate</name><value>file://{{ $dir }}/{{ $role }}_cert.pem</value></property>
          <property><name>dds.sec.auth.builtin.PKI-DH.private_key</name><value>file://{{ $dir }}/{{ $role }}_key.pem</value></property>
          <property><name>dds.sec.access.plugin</name><value>builtin.Access-Permissions</value></property>
          <property><name>dds.sec.access.builtin.Access-Permissions.permissions_ca</name><value>file://{{ $dir }}/ca_cert.pem</value></property>
          <property><name>dds.sec.access.builtin.Access-Permissions.governance</name><value>file://{{ $dir }}/governance.smime</value></property>
          <property><name>dds.sec.access.builtin.Access-Permissions.permissions</name><value>file://{{ $dir }}/{{ $role }}_permissions.smime</value></property>
          <property><name>dds.sec.crypto.plugin</name><value>builtin.AES-GCM-GMAC</value></property>
        </properties>
      </propertiesPolicy>
    </rtps>
  </participant>
</profiles>
{{- end }}

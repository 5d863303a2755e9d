{{- /* Configuration from values: the DDS profiles and each component's YAML. Pods carry a checksum
of exactly the parts they mount, so changing one component's config rolls only that component. */ -}}
{{- include "edgefly.validate" . }}
apiVersion: v1
kind: ConfigMap
metadata:
  name: {{ include "edgefly.fullname" . }}-dds
  labels:
    {{- include "edgefly.labels" . | nindent 4 }}
data:
  profiles.xml: |
    {{- .Values.dds.profilesXml | nindent 4 }}
  {{- if and .Values.security.enabled (include "edgefly.discoveryServersOn" .) }}
  discovery-security.xml: |
    {{- include "edgefly.discoverySecurityXml" . | nindent 4 }}
  {{- end }}
---
apiVersion: v1
kind: ConfigMap
metadata:
  name: {{ include "edgefly.fullname" . }}-config
  labels:
    {{- include "edgefly.labels" . | nindent 4 }}
data:
  mpc.yaml: |
    {{- include "edgefly.mpcYaml" . | nindent 4 }}
  {{- if .Values.simulation.enabled }}
  state_publisher.yaml: |
    {{- toYaml .Values.simulation.statePublisher.config | nindent 4 }}
  reference_generator.yaml: |
    {{- toYaml .Values.simulation.referenceGenerator.config | nindent 4 }}
  command_relay.yaml: |
    {{- toYaml .Values.simulation.commandRelay.config | nindent 4 }}
  {{- end }}

{{/*
Shared helpers of the edgefly chart: names, labels, image, the discovery addresses every
participant gets, and the pieces every edgefly container has in common (env, mounts, security).
*/}}

{{- define "edgefly.name" -}}
{{- default .Chart.Name .Values.nameOverride | trunc 63 | trimSuffix "-" }}
{{- end }}

{{/* Resource name prefix: the release name, plus the chart name when the release name lacks it. */}}
{{- define "edgefly.fullname" -}}
{{- if .Values.fullnameOverride }}
{{- .Values.fullnameOverride | trunc 63 | trimSuffix "-" }}
{{- else }}
{{- $name := default .Chart.Name .Values.nameOverride }}
{{- if contains $name .Release.Name }}
{{- .Release.Name | trunc 63 | trimSuffix "-" }}
{{- else }}
{{- printf "%s-%s" .Release.Name $name | trunc 63 | trimSuffix "-" }}
{{- end }}
{{- end }}
{{- end }}

{{- define "edgefly.chart" -}}
{{- printf "%s-%s" .Chart.Name .Chart.Version | replace "+" "_" | trunc 63 | trimSuffix "-" }}
{{- end }}

{{/* Selector labels: stable across upgrades, so never the chart or app version. */}}
{{- define "edgefly.selectorLabels" -}}
app.kubernetes.io/name: {{ include "edgefly.name" . }}
app.kubernetes.io/instance: {{ .Release.Name }}
{{- end }}

{{- define "edgefly.labels" -}}
helm.sh/chart: {{ include "edgefly.chart" . }}
{{ include "edgefly.selectorLabels" . }}
app.kubernetes.io/version: {{ .Chart.AppVersion | quote }}
app.kubernetes.io/managed-by: {{ .Release.Service }}
app.kubernetes.io/part-of: edgefly
{{- end }}

{{/* Image reference; `tag` overrides image.tag (one discovery server upgraded at a time). */}}
{{- define "edgefly.image" -}}
{{- $root := .root }}
{{- $tag := default (default $root.Chart.AppVersion $root.Values.image.tag) .tag }}
{{- if eq $tag "latest" }}
{{- fail "image.tag=latest is not allowed: pin a version (empty = the chart's appVersion)" }}
{{- end }}
{{- printf "%s:%s" $root.Values.image.repository $tag }}
{{- end }}

{{/*
Whether the Fast DDS discovery servers are deployed and used: "true" or "". Always with security
off; with security on only for security.discovery=server. security.discovery=simple (the default)
uses SPDP multicast instead, because a secure discovery server aborts with Fast DDS 2.9.1
(docs/security.md, "Discovery").
*/}}
{{- define "edgefly.discoveryServersOn" -}}
{{- if or (not .Values.security.enabled) (eq .Values.security.discovery "server") }}true{{ end }}
{{- end }}

{{- define "edgefly.discoveryName" -}}
{{- printf "%s-discovery-%d" (include "edgefly.fullname" .root) (int .id) }}
{{- end }}

{{/*
ROS_DISCOVERY_SERVER for every participant: "addr0:port0;addr1:port1" (position = server id).
With discovery.hostAddresses the node addresses (the same string the robot uses); otherwise the
discovery Services' DNS names, which resolve in pods (dnsPolicy ClusterFirstWithHostNet under
hostNetwork) and stay valid across server restarts because a Service's ClusterIP is stable.
*/}}
{{- define "edgefly.discoveryServers" -}}
{{- $root := . }}
{{- $out := list }}
{{- $n := len .Values.discovery.servers }}
{{- with .Values.discovery.hostAddresses }}
{{- if ne (len .) $n }}
{{- fail (printf "discovery.hostAddresses has %d entries but discovery.servers has %d: give one node address per server, in order (or [] to use the Service names)" (len .) $n) }}
{{- end }}
{{- end }}
{{- range $i, $s := .Values.discovery.servers }}
{{- $addr := "" }}
{{- if $root.Values.discovery.hostAddresses }}
{{- $addr = index $root.Values.discovery.hostAddresses $i }}
{{- else }}
{{- $addr = printf "%s.%s.svc.%s" (include "edgefly.discoveryName" (dict "root" $root "id" $i)) $root.Release.Namespace $root.Values.clusterDomain }}
{{- end }}
{{- $out = append $out (printf "%s:%d" $addr (int $s.port)) }}
{{- end }}
{{- join ";" $out }}
{{- end }}

{{/* Pod-level settings shared by every pod: networking, DNS, security, pull secrets. */}}
{{- define "edgefly.podCommon" -}}
hostNetwork: {{ .Values.hostNetwork }}
dnsPolicy: {{ ternary "ClusterFirstWithHostNet" "ClusterFirst" .Values.hostNetwork }}
enableServiceLinks: false
automountServiceAccountToken: false
securityContext:
  {{- toYaml .Values.podSecurityContext | nindent 2 }}
{{- with .Values.imagePullSecrets }}
imagePullSecrets:
  {{- range . }}
  - name: {{ . }}
  {{- end }}
{{- end }}
{{- end }}

{{/* Environment of every DDS participant container (not the discovery servers). Without the
servers there is no ROS_DISCOVERY_SERVER: the components would otherwise pick it up. */}}
{{- define "edgefly.participantEnv" -}}
{{- if include "edgefly.discoveryServersOn" . -}}
- name: ROS_DISCOVERY_SERVER
  value: {{ include "edgefly.discoveryServers" . | quote }}
{{ end -}}
- name: FASTRTPS_DEFAULT_PROFILES_FILE
  value: /etc/edgefly/dds/profiles.xml
{{- end }}

{{/* Common arguments of every component: domain, security (when on), simple discovery (when
security is on without discovery servers). */}}
{{- define "edgefly.componentArgs" -}}
- --domain-id
- {{ .Values.dds.domainId | quote }}
{{- if .Values.security.enabled }}
- --set
- {{ printf "dds.security_dir=%s" .Values.security.mountPath | quote }}
{{- end }}
{{- if not (include "edgefly.discoveryServersOn" .) }}
- --set
- dds.discovery=simple
{{- end }}
{{- end }}

{{/* `--set key=value` for each entry of a map, in key order (stable renders, stable checksums). */}}
{{- define "edgefly.setArgs" -}}
{{- range $k, $v := . }}
- --set
- {{ printf "%s=%v" $k $v | quote }}
{{- end }}
{{- end }}

{{/* Volume mounts of every participant container: the DDS profile, /tmp, the security material. */}}
{{- define "edgefly.participantMounts" -}}
- name: dds
  mountPath: /etc/edgefly/dds
  readOnly: true
- name: tmp
  mountPath: /tmp
{{- if .Values.security.enabled }}
- name: dds-security
  mountPath: {{ .Values.security.mountPath }}
  readOnly: true
{{- end }}
{{- end }}

{{- define "edgefly.participantVolumes" -}}
- name: dds
  configMap:
    name: {{ include "edgefly.fullname" . }}-dds
    items:
      - key: profiles.xml
        path: profiles.xml
- name: tmp
  emptyDir:
    sizeLimit: 64Mi
{{- if .Values.security.enabled }}
- name: dds-security
  secret:
    secretName: {{ .Values.security.existingSecret }}
    defaultMode: 0440
{{- end }}
{{- end }}

{{/* requests = limits from a {cpu, memory} map: Guaranteed QoS. */}}
{{- define "edgefly.resources" -}}
requests:
  cpu: {{ .cpu | quote }}
  memory: {{ .memory | quote }}
limits:
  cpu: {{ .cpu | quote }}
  memory: {{ .memory | quote }}
{{- end }}

{{/* An HTTP probe of a component's /healthz. */}}
{{- define "edgefly.healthProbe" -}}
httpGet:
  path: /healthz
  port: {{ .port }}
periodSeconds: {{ .probe.periodSeconds }}
failureThreshold: {{ .probe.failureThreshold }}
timeoutSeconds: {{ default 1 .probe.timeoutSeconds }}
{{- end }}

{{/* Checksum of a rendered template file, for the pod annotation that rolls pods on change. */}}
{{- define "edgefly.checksum" -}}
{{- . | sha256sum }}
{{- end }}

{{/* Simulation metrics ports of a vehicle: vehicles.<v>.simulationPorts over simulation.*.metricsPort. */}}
{{- define "edgefly.simPorts" -}}
{{- $root := .root }}
{{- $own := default dict .vehicle.simulationPorts }}
{{- $sim := $root.Values.simulation }}
statePublisher: {{ default $sim.statePublisher.metricsPort $own.statePublisher }}
referenceGenerator: {{ default $sim.referenceGenerator.metricsPort $own.referenceGenerator }}
commandRelay: {{ default $sim.commandRelay.metricsPort $own.commandRelay }}
{{- end }}

{{/* Metrics port of MPC replica `idx` (0 = a, 1 = b) of a vehicle. */}}
{{- define "edgefly.mpcPort" -}}
{{- add (int .vehicle.metricsPort) (mul (int .idx) (int .root.Values.mpc.standbyMetricsPortOffset)) }}
{{- end }}

{{/* In-cluster DNS name of a Service of this release: <name>.<namespace>.svc.<clusterDomain>. */}}
{{- define "edgefly.serviceHost" -}}
{{- printf "%s.%s.svc.%s" .name .root.Release.Namespace .root.Values.clusterDomain }}
{{- end }}

{{/* Names of the simulation pod's metrics ports (simulation.yaml), by component: the metrics
Service and the ServiceMonitor refer to the ports by these names. */}}
{{- define "edgefly.simPortNames" -}}
statePublisher: sp-metrics
referenceGenerator: rg-metrics
commandRelay: relay-metrics
{{- end }}

{{/*
Rules across values that values.schema.json cannot express. Each message names the key, the value
and the fix. Included once, from configmap.yaml (always rendered).
*/}}
{{- define "edgefly.validate" -}}
{{- $v := .Values }}
{{- $n := len $v.discovery.servers }}

{{- with $v.discovery.hostAddresses }}
{{- if ne (len .) $n }}
{{- fail (printf "discovery.hostAddresses has %d entries but discovery.servers has %d: give one node address per server, in order (or [] to use the Service names)" (len .) $n) }}
{{- end }}
{{- if not $v.hostNetwork }}
{{- fail "discovery.hostAddresses is set but hostNetwork is false: without host networking the servers are reached through their Services; remove discovery.hostAddresses" }}
{{- end }}
{{- end }}

{{- with $v.discovery.service.nodePorts }}
{{- if ne $v.discovery.service.type "NodePort" }}
{{- fail (printf "discovery.service.nodePorts is set but discovery.service.type is %s: set type NodePort or remove nodePorts" $v.discovery.service.type) }}
{{- end }}
{{- if ne (len .) $n }}
{{- fail (printf "discovery.service.nodePorts has %d entries but discovery.servers has %d: one per server, in order" (len .) $n) }}
{{- end }}
{{- end }}
{{- with $v.discovery.service.clusterIPs }}
{{- if ne (len .) $n }}
{{- fail (printf "discovery.service.clusterIPs has %d entries but discovery.servers has %d: one per server, in order" (len .) $n) }}
{{- end }}
{{- end }}

{{- if $v.security.enabled }}
{{- if not $v.security.existingSecret }}
{{- fail "security.enabled is true but security.existingSecret is empty: create the DDS Security material (scripts/make-pki DIR; kubectl create secret generic edgefly-dds-security --from-file=DIR) and set security.existingSecret, or set security.enabled=false (unauthenticated DDS: for trials only)" }}
{{- end }}
{{- /* lookup answers only when talking to a cluster (install/upgrade); template and lint skip this. */}}
{{- if and $v.security.verifySecret (lookup "v1" "Namespace" "" .Release.Namespace) }}
{{- if not (lookup "v1" "Secret" .Release.Namespace $v.security.existingSecret) }}
{{- fail (printf "security.existingSecret=%s: no such Secret in namespace %s. Create it first (scripts/make-pki DIR; kubectl -n %s create secret generic %s --from-file=DIR) or install with --set security.enabled=false" $v.security.existingSecret .Release.Namespace .Release.Namespace $v.security.existingSecret) }}
{{- end }}
{{- end }}
{{- end }}

{{- if and $v.tests.enabled (ge (int $v.tests.window.seconds) (int $v.tests.durationSeconds)) }}
{{- fail (printf "tests.window.seconds=%d must be less than tests.durationSeconds=%d: the judged window is the end of the recording, after the reference's ramp-in (e.g. durationSeconds 15, window.seconds 5)" (int $v.tests.window.seconds) (int $v.tests.durationSeconds)) }}
{{- end }}

{{- /* Under hostNetwork every port is a port on the node: two users of one port cannot share a node. */}}
{{- if $v.hostNetwork }}
{{- $seen := dict }}
{{- /* The servers' ports count only where the servers are deployed (not with secure simple discovery). */}}
{{- $servers := list }}
{{- if include "edgefly.discoveryServersOn" . }}{{ $servers = $v.discovery.servers }}{{ end }}
{{- range $i, $s := $servers }}
{{- $key := toString (int $s.port) }}
{{- if hasKey $seen $key }}{{ fail (printf "port %s is used by both %s and discovery.servers[%d].port (hostNetwork: every port must be unique in the release)" $key (get $seen $key) $i) }}{{ end }}
{{- $_ := set $seen $key (printf "discovery.servers[%d].port" $i) }}
{{- end }}
{{- range $name, $veh := $v.vehicles }}
{{- range $idx := until (int $v.mpc.replicas) }}
{{- $key := include "edgefly.mpcPort" (dict "root" $ "vehicle" $veh "idx" $idx) }}
{{- $who := printf "vehicles.%s.metricsPort (MPC replica %s)" $name (index (list "a" "b") $idx) }}
{{- if hasKey $seen $key }}{{ fail (printf "port %s is used by both %s and %s (hostNetwork: every port must be unique in the release; change one)" $key (get $seen $key) $who) }}{{ end }}
{{- $_ := set $seen $key $who }}
{{- end }}
{{- if $v.simulation.enabled }}
{{- $ports := include "edgefly.simPorts" (dict "root" $ "vehicle" $veh) | fromYaml }}
{{- range $comp := list "statePublisher" "referenceGenerator" "commandRelay" }}
{{- $key := toString (index $ports $comp) }}
{{- $who := printf "the %s port of vehicle %s (vehicles.%s.simulationPorts.%s)" $comp $name $name $comp }}
{{- if hasKey $seen $key }}{{ fail (printf "port %s is used by both %s and %s (hostNetwork: every port must be unique in the release; set vehicles.%s.simulationPorts)" $key (get $seen $key) $who $name) }}{{ end }}
{{- $_ := set $seen $key $who }}
{{- end }}
{{- end }}
{{- end }}
{{- end }}
{{- end }}

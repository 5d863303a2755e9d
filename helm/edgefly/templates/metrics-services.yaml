{{- /*
Headless Services naming the components' metrics ports: one per MPC replica (<vehicle>-mpc-a,
-mpc-b) and, with the simulation, one per simulation pod (<vehicle>-sim). They give the helm test
stable DNS names to scrape /metrics and /healthz through, and they are what the optional
ServiceMonitor selects (label edgefly.io/metrics). Headless (clusterIP None): a scrape reaches
each pod itself, not a load-balanced one; under hostNetwork the endpoints are the nodes' addresses
with the components' own ports. The discovery servers serve no HTTP and have no metrics Service.
*/ -}}
{{- $root := . }}
{{- $fullname := include "edgefly.fullname" . }}
{{- range $vehicle, $veh := .Values.vehicles }}
{{- range $idx := until (int $root.Values.mpc.replicas) }}
{{- $controllerId := printf "mpc-%s" (index (list "a" "b") $idx) }}
{{- $port := int (include "edgefly.mpcPort" (dict "root" $root "vehicle" $veh "idx" $idx)) }}
---
apiVersion: v1
kind: Service
metadata:
  name: {{ printf "%s-%s-%s" $fullname $vehicle $controllerId }}
  labels:
    {{- include "edgefly.labels" $root | nindent 4 }}
    app.kubernetes.io/component: mpc
    edgefly.io/vehicle: {{ $vehicle }}
    edgefly.io/replica: {{ $controllerId }}
    edgefly.io/metrics: "true"
spec:
  clusterIP: None
  selector:
    {{- include "edgefly.selectorLabels" $root | nindent 4 }}
    app.kubernetes.io/component: mpc
    edgefly.io/vehicle: {{ $vehicle }}
    edgefly.io/replica: {{ $controllerId }}
  ports:
    - name: metrics
      protocol: TCP
      port: {{ $port }}
      targetPort: metrics
{{- end }}
{{- if $root.Values.simulation.enabled }}
{{- $ports := include "edgefly.simPorts" (dict "root" $root "vehicle" $veh) | fromYaml }}
{{- $names := include "edgefly.simPortNames" $root | fromYaml }}
---
apiVersion: v1
kind: Service
metadata:
  name: {{ printf "%s-%s-sim" $fullname $vehicle }}
  labels:
    {{- include "edgefly.labels" $root | nindent 4 }}
    app.kubernetes.io/component: simulation
    edgefly.io/vehicle: {{ $vehicle }}
    edgefly.io/metrics: "true"
spec:
  clusterIP: None
  selector:
    {{- include "edgefly.selectorLabels" $root | nindent 4 }}
    app.kubernetes.io/component: simulation
    edgefly.io/vehicle: {{ $vehicle }}
  ports:
    {{- range $comp := list "statePublisher" "referenceGenerator" "commandRelay" }}
    - name: {{ index $names $comp }}
      protocol: TCP
      port: {{ index $ports $comp }}
      targetPort: {{ index $names $comp }}
    {{- end }}
{{- end }}
{{- end }}

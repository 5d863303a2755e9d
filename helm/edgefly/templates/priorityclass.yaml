{{- /* Optional: lets the MPC preempt less important pods when a node is full. Cluster-scoped. */ -}}
{{- if .Values.priorityClass.create }}
apiVersion: scheduling.k8s.io/v1
kind: PriorityClass
metadata:
  name: {{ default (printf "%s-mpc" (include "edgefly.fullname" .)) .Values.priorityClass.name }}
  labels:
    {{- include "edgefly.labels" . | nindent 4 }}
{{- /* int64: helm reads 1000000 as a float and would print 1e+06, which is no int32 for the API. */}}
value: {{ int64 .Values.priorityClass.value }}
globalDefault: false
preemptionPolicy: PreemptLowerPriority
description: "edgefly MPC: the vehicle's controller; preempts lower-priority pods"
{{- end }}

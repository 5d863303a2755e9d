{{- /* Optional: lets the MPC preempt less important pods when a node is full. Cluster-scoped. */ -}}
{{- if .Values.priorityClass.create }}
apiVersion: scheduling.k8s.io/v1
kind: PriorityClass
metadata:
  name: {{ default (printf "%s-mpc" (include "edgefly.fullname" .)) .Values.priorityClass.name }}
  labels:
    {{- include "edgefly.labels" . | nindent 4 }}
value: {{ .Values.priorityClass.value }}
globalDefault: false
preemptionPolicy: PreemptLowerPriority
description: "edgefly MPC: the vehicle's controller; preempts lower-priority pods"
{{- end }}

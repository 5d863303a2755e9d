{{- /* Drains must leave minAvailable MPC pods of each vehicle running. With one replica a drain of
its node waits until the operator moves the vehicle off it (deliberate: no surprise controller loss
mid-flight); a crash-looping MPC does not block drains (AlwaysAllow). */ -}}
{{- if .Values.mpc.podDisruptionBudget.enabled }}
{{- $root := . }}
{{- range $vehicle, $veh := .Values.vehicles }}
---
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: {{ printf "%s-%s-mpc" (include "edgefly.fullname" $root) $vehicle }}
  labels:
    {{- include "edgefly.labels" $root | nindent 4 }}
    app.kubernetes.io/component: mpc
    edgefly.io/vehicle: {{ $vehicle }}
spec:
  minAvailable: {{ $root.Values.mpc.podDisruptionBudget.minAvailable }}
  unhealthyPodEvictionPolicy: AlwaysAllow
  selector:
    matchLabels:
      {{- include "edgefly.selectorLabels" $root | nindent 6 }}
      app.kubernetes.io/component: mpc
      edgefly.io/vehicle: {{ $vehicle }}
{{- end }}
{{- end }}

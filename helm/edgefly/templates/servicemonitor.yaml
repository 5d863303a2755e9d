{{- /*
Optional prometheus-operator ServiceMonitor: scrapes /metrics of every metrics Service of this
release (metrics-services.yaml), the MPCs and, with the simulation, the robot-side components.
The components label their series with vehicle and component themselves; the target adds the
Kubernetes namespace and pod, and the pod's edgefly.io/replica tells hot-standby replicas apart.
*/ -}}
{{- if .Values.serviceMonitor.enabled }}
{{- $sm := .Values.serviceMonitor }}
apiVersion: monitoring.coreos.com/v1
kind: ServiceMonitor
metadata:
  name: {{ include "edgefly.fullname" . }}
  labels:
    {{- include "edgefly.labels" . | nindent 4 }}
    app.kubernetes.io/component: metrics
    {{- with $sm.labels }}
    {{- toYaml . | nindent 4 }}
    {{- end }}
spec:
  selector:
    matchLabels:
      {{- include "edgefly.selectorLabels" . | nindent 6 }}
      edgefly.io/metrics: "true"
  namespaceSelector:
    matchNames:
      - {{ .Release.Namespace }}
  podTargetLabels:
    - edgefly.io/vehicle
    - edgefly.io/replica
  endpoints:
    {{- $ports := list "metrics" }}
    {{- if .Values.simulation.enabled }}
    {{- $ports = concat $ports (values (include "edgefly.simPortNames" . | fromYaml) | sortAlpha) }}
    {{- end }}
    {{- range $ports }}
    - port: {{ . }}
      path: /metrics
      scheme: http
      interval: {{ $sm.interval }}
      scrapeTimeout: {{ $sm.scrapeTimeout }}
    {{- end }}
{{- end }}

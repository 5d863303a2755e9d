{{- /*
Optional: the edgefly Grafana dashboard (dashboards/edgefly.json, also importable by hand) in a
ConfigMap carrying the label Grafana's dashboard sidecar selects (grafana.dashboard.label).
docs/grafana.md lists the panels and the metrics behind them.
*/ -}}
{{- if .Values.grafana.dashboard.enabled }}
{{- $g := .Values.grafana.dashboard }}
apiVersion: v1
kind: ConfigMap
metadata:
  name: {{ include "edgefly.fullname" . }}-grafana-dashboard
  {{- with $g.namespace }}
  namespace: {{ . }}
  {{- end }}
  labels:
    {{- include "edgefly.labels" . | nindent 4 }}
    app.kubernetes.io/component: metrics
    {{ $g.label }}: {{ $g.labelValue | quote }}
  {{- with $g.annotations }}
  annotations:
    {{- toYaml . | nindent 4 }}
  {{- end }}
data:
  edgefly.json: |-
    {{- .Files.Get "dashboards/edgefly.json" | nindent 4 }}
{{- end }}

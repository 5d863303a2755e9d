{{- /*
The edge controller: per vehicle one Deployment per MPC replica (<vehicle>-mpc-a, and -mpc-b with
hot standby). Separate Deployments rather than replicas: each replica has its own controller id,
ownership strength and (under hostNetwork) metrics port.
*/ -}}
{{- $root := . }}
{{- $fullname := include "edgefly.fullname" . }}
{{- $mpc := .Values.mpc }}
{{- $standby := eq (int $mpc.replicas) 2 }}
{{- range $vehicle, $veh := .Values.vehicles }}
{{- range $idx := until (int $mpc.replicas) }}
{{- $replica := index (list "a" "b") $idx }}
{{- $controllerId := printf "mpc-%s" $replica }}
{{- $port := int (include "edgefly.mpcPort" (dict "root" $root "vehicle" $veh "idx" $idx)) }}
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: {{ printf "%s-%s-%s" $fullname $vehicle $controllerId }}
  labels:
    {{- include "edgefly.labels" $root | nindent 4 }}
    app.kubernetes.io/component: mpc
    edgefly.io/vehicle: {{ $vehicle }}
    edgefly.io/replica: {{ $controllerId }}
spec:
  replicas: 1
  revisionHistoryLimit: 3
  # Deliberate: surge 1 / unavailable 0 starts the new controller and waits for it to be Ready
  # before the old one stops, so a config change never leaves the vehicle without a controller.
  strategy:
    {{- toYaml $mpc.updateStrategy | nindent 4 }}
  selector:
    matchLabels:
      {{- include "edgefly.selectorLabels" $root | nindent 6 }}
      app.kubernetes.io/component: mpc
      edgefly.io/vehicle: {{ $vehicle }}
      edgefly.io/replica: {{ $controllerId }}
  template:
    metadata:
      labels:
        {{- include "edgefly.selectorLabels" $root | nindent 8 }}
        app.kubernetes.io/component: mpc
        edgefly.io/vehicle: {{ $vehicle }}
        edgefly.io/replica: {{ $controllerId }}
      annotations:
        checksum/config: {{ include "edgefly.mpcYaml" $root | sha256sum }}
        checksum/dds: {{ $root.Values.dds.profilesXml | sha256sum }}
        {{- if $root.Values.security.enabled }}
        edgefly.io/security-secret: {{ $root.Values.security.existingSecret | quote }}
        {{- end }}
        prometheus.io/scrape: "true"
        prometheus.io/port: {{ $port | quote }}
        prometheus.io/path: /metrics
        {{- with $root.Values.podAnnotations }}
        {{- toYaml . | nindent 8 }}
        {{- end }}
    spec:
      {{- include "edgefly.podCommon" $root | nindent 6 }}
      terminationGracePeriodSeconds: {{ $mpc.terminationGracePeriodSeconds }}
      {{- if or $root.Values.priorityClass.create $root.Values.priorityClass.name }}
      priorityClassName: {{ default (printf "%s-mpc" $fullname) $root.Values.priorityClass.name }}
      {{- end }}
      {{- with $mpc.nodeSelector }}
      nodeSelector:
        {{- toYaml . | nindent 8 }}
      {{- end }}
      {{- $aff := deepCopy (default dict $mpc.affinity) }}
      {{- if and $standby (not (hasKey $aff "podAntiAffinity")) }}
      {{- /* Hot standby is only worth its CPU if the two replicas do not share a node's fate. The
      term names the other replica only, so a surge pod of this replica is not repelled by its own
      predecessor during a rolling update. */}}
      {{- $other := printf "mpc-%s" (index (list "b" "a") $idx) }}
      {{- $term := dict "topologyKey" "kubernetes.io/hostname" "labelSelector" (dict "matchLabels" (dict "app.kubernetes.io/instance" $root.Release.Name "app.kubernetes.io/component" "mpc" "edgefly.io/vehicle" $vehicle "edgefly.io/replica" $other)) }}
      {{- if eq $mpc.standbyAntiAffinity "required" }}
      {{- $_ := set $aff "podAntiAffinity" (dict "requiredDuringSchedulingIgnoredDuringExecution" (list $term)) }}
      {{- else }}
      {{- $_ := set $aff "podAntiAffinity" (dict "preferredDuringSchedulingIgnoredDuringExecution" (list (dict "weight" 100 "podAffinityTerm" $term))) }}
      {{- end }}
      {{- end }}
      {{- with $aff }}
      affinity:
        {{- toYaml . | nindent 8 }}
      {{- end }}
      {{- with $mpc.tolerations }}
      tolerations:
        {{- toYaml . | nindent 8 }}
      {{- end }}
      containers:
        - name: mpc
          image: {{ include "edgefly.image" (dict "root" $root) }}
          imagePullPolicy: {{ $root.Values.image.pullPolicy }}
          command:
            - edgefly-mpc
            {{- with $mpc.baseConfig }}
            - --config
            - {{ . | quote }}
            {{- end }}
            - --config
            - /etc/edgefly/mpc.yaml
            - --namespace
            - {{ $vehicle }}
            - --metrics-port
            - {{ $port | quote }}
            - --set
            - metrics.bind=0.0.0.0
            - --set
            - {{ printf "controller_id=%s" $controllerId | quote }}
            {{- if $standby }}
            - --set
            - exclusive_ownership=true
            - --set
            - {{ printf "%s=%d" $mpc.ownershipStrengthKey (int (index $mpc.ownershipStrengths $idx)) | quote }}
            {{- end }}
            {{- include "edgefly.componentArgs" $root | nindent 12 }}
            {{- with $mpc.set }}
            {{- include "edgefly.setArgs" . | trim | nindent 12 }}
            {{- end }}
            {{- with $veh.set }}
            {{- include "edgefly.setArgs" . | trim | nindent 12 }}
            {{- end }}
          env:
            {{- include "edgefly.participantEnv" $root | nindent 12 }}
          ports:
            - name: metrics
              containerPort: {{ $port }}
              {{- if $root.Values.hostNetwork }}
              hostPort: {{ $port }}
              {{- end }}
              protocol: TCP
          startupProbe:
            {{- include "edgefly.healthProbe" (dict "port" $port "probe" $mpc.probes.startup) | nindent 12 }}
          readinessProbe:
            {{- include "edgefly.healthProbe" (dict "port" $port "probe" $mpc.probes.readiness) | nindent 12 }}
          livenessProbe:
            {{- include "edgefly.healthProbe" (dict "port" $port "probe" $mpc.probes.liveness) | nindent 12 }}
          resources:
            {{- include "edgefly.resources" $mpc.resources | nindent 12 }}
          securityContext:
            {{- toYaml $root.Values.containerSecurityContext | nindent 12 }}
          volumeMounts:
            - name: config
              mountPath: /etc/edgefly/mpc.yaml
              subPath: mpc.yaml
              readOnly: true
            {{- include "edgefly.participantMounts" $root | nindent 12 }}
      volumes:
        - name: config
          configMap:
            name: {{ $fullname }}-config
            items:
              - key: mpc.yaml
                path: mpc.yaml
        {{- include "edgefly.participantVolumes" $root | nindent 8 }}
{{- end }}
{{- end }}

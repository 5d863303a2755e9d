{{- /*
Optional simulated robot side, one pod per vehicle: state publisher (the vehicle), reference
generator (the trajectory) and command relay (plays the MPC's plan, failsafe). In the paper this
is the local computer running Gazebo; here it lets the chart be tried without hardware.
*/ -}}
{{- if .Values.simulation.enabled }}
{{- $root := . }}
{{- $fullname := include "edgefly.fullname" . }}
{{- $sim := .Values.simulation }}
{{- range $vehicle, $veh := .Values.vehicles }}
{{- $ports := include "edgefly.simPorts" (dict "root" $root "vehicle" $veh) | fromYaml }}
{{- $portNames := include "edgefly.simPortNames" . | fromYaml }}
{{- $components := list
      (dict "name" "state-publisher" "portName" $portNames.statePublisher "exe" "edgefly-state-publisher" "file" "state_publisher.yaml" "port" (int $ports.statePublisher) "set" $sim.statePublisher.set)
      (dict "name" "reference-generator" "portName" $portNames.referenceGenerator "exe" "edgefly-reference-generator" "file" "reference_generator.yaml" "port" (int $ports.referenceGenerator) "set" $sim.referenceGenerator.set)
      (dict "name" "command-relay" "portName" $portNames.commandRelay "exe" "edgefly-command-relay" "file" "command_relay.yaml" "port" (int $ports.commandRelay) "set" $sim.commandRelay.set) }}
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: {{ printf "%s-%s-sim" $fullname $vehicle }}
  labels:
    {{- include "edgefly.labels" $root | nindent 4 }}
    app.kubernetes.io/component: simulation
    edgefly.io/vehicle: {{ $vehicle }}
spec:
  replicas: 1
  revisionHistoryLimit: 3
  # Recreate: two simulated copies of one vehicle would both publish its odometry.
  strategy:
    type: Recreate
  selector:
    matchLabels:
      {{- include "edgefly.selectorLabels" $root | nindent 6 }}
      app.kubernetes.io/component: simulation
      edgefly.io/vehicle: {{ $vehicle }}
  template:
    metadata:
      labels:
        {{- include "edgefly.selectorLabels" $root | nindent 8 }}
        app.kubernetes.io/component: simulation
        edgefly.io/vehicle: {{ $vehicle }}
      annotations:
        checksum/config: {{ include "edgefly.simYaml" $root | sha256sum }}
        checksum/dds: {{ $root.Values.dds.profilesXml | sha256sum }}
        {{- if $root.Values.security.enabled }}
        edgefly.io/security-secret: {{ $root.Values.security.existingSecret | quote }}
        {{- end }}
        {{- with $root.Values.podAnnotations }}
        {{- toYaml . | nindent 8 }}
        {{- end }}
    spec:
      {{- include "edgefly.podCommon" $root | nindent 6 }}
      terminationGracePeriodSeconds: 5
      {{- with $sim.nodeSelector }}
      nodeSelector:
        {{- toYaml . | nindent 8 }}
      {{- end }}
      {{- with $sim.affinity }}
      affinity:
        {{- toYaml . | nindent 8 }}
      {{- end }}
      {{- with $sim.tolerations }}
      tolerations:
        {{- toYaml . | nindent 8 }}
      {{- end }}
      containers:
        {{- range $c := $components }}
        - name: {{ $c.name }}
          image: {{ include "edgefly.image" (dict "root" $root) }}
          imagePullPolicy: {{ $root.Values.image.pullPolicy }}
          command:
            - {{ $c.exe }}
            - --config
            - {{ printf "/etc/edgefly/%s" $c.file }}
            - --namespace
            - {{ $vehicle }}
            - --metrics-port
            - {{ $c.port | quote }}
            - --set
            - metrics.bind=0.0.0.0
            {{- include "edgefly.componentArgs" $root | nindent 12 }}
            {{- with $c.set }}
            {{- include "edgefly.setArgs" . | trim | nindent 12 }}
            {{- end }}
          env:
            {{- include "edgefly.participantEnv" $root | nindent 12 }}
          ports:
            - name: {{ $c.portName }}
              containerPort: {{ $c.port }}
              {{- if $root.Values.hostNetwork }}
              hostPort: {{ $c.port }}
              {{- end }}
              protocol: TCP
          startupProbe:
            {{- include "edgefly.healthProbe" (dict "port" $c.port "probe" (dict "periodSeconds" 1 "failureThreshold" 30)) | nindent 12 }}
          readinessProbe:
            {{- include "edgefly.healthProbe" (dict "port" $c.port "probe" (dict "periodSeconds" 2 "failureThreshold" 2)) | nindent 12 }}
          livenessProbe:
            {{- include "edgefly.healthProbe" (dict "port" $c.port "probe" (dict "periodSeconds" 5 "failureThreshold" 3)) | nindent 12 }}
          resources:
            {{- include "edgefly.resources" $sim.resources | nindent 12 }}
          securityContext:
            {{- toYaml $root.Values.containerSecurityContext | nindent 12 }}
          volumeMounts:
            - name: config
              mountPath: {{ printf "/etc/edgefly/%s" $c.file }}
              subPath: {{ $c.file }}
              readOnly: true
            {{- include "edgefly.participantMounts" $root | nindent 12 }}
        {{- end }}
      volumes:
        - name: config
          configMap:
            name: {{ $fullname }}-config
            items:
              {{- range $c := $components }}
              - key: {{ $c.file }}
                path: {{ $c.file }}
              {{- end }}
        {{- include "edgefly.participantVolumes" $root | nindent 8 }}
{{- end }}
{{- end }}

{{- /*
`helm test`: per vehicle, files/test-loop.sh records every topic for tests.durationSeconds and
judges the last tests.window.seconds: relay in tests.expectFinalState throughout, commands arriving
and accepted at >= minCommandHz with no gap over maxCommandGapMs, RMS tracking error under
maxRmsErrorM; and each MPC replica's /healthz and /metrics (through its metrics Service) at the
window's start and after the recording: healthy, solving at >= minSolveHz, no safe plan. With the
simulation also the relay's. Every check requires its sample count first. Passive (it only
listens), so it is safe with a real robot.
*/ -}}
{{- if .Values.tests.enabled }}
{{- $root := . }}
{{- $fullname := include "edgefly.fullname" . }}
{{- $servers := include "edgefly.discoveryServersOn" . }}
{{- $t := .Values.tests }}
---
# The check script, created with the test Pods (hook) and mounted into them.
apiVersion: v1
kind: ConfigMap
metadata:
  name: {{ $fullname }}-test-loop
  labels:
    {{- include "edgefly.labels" $root | nindent 4 }}
    app.kubernetes.io/component: test
  annotations:
    helm.sh/hook: test
    helm.sh/hook-weight: "-1"
    helm.sh/hook-delete-policy: before-hook-creation
data:
  test-loop.sh: |-
    {{- .Files.Get "files/test-loop.sh" | nindent 4 }}
{{- range $vehicle, $veh := .Values.vehicles }}
{{- $mpcs := list }}
{{- range $idx := until (int $root.Values.mpc.replicas) }}
{{- $id := printf "mpc-%s" (index (list "a" "b") $idx) }}
{{- $host := include "edgefly.serviceHost" (dict "root" $root "name" (printf "%s-%s-%s" $fullname $vehicle $id)) }}
{{- $mpcs = append $mpcs (printf "%s=%s:%s" $id $host (include "edgefly.mpcPort" (dict "root" $root "vehicle" $veh "idx" $idx))) }}
{{- end }}
{{- $relay := "" }}
{{- if $root.Values.simulation.enabled }}
{{- $ports := include "edgefly.simPorts" (dict "root" $root "vehicle" $veh) | fromYaml }}
{{- $relay = printf "%s:%v" (include "edgefly.serviceHost" (dict "root" $root "name" (printf "%s-%s-sim" $fullname $vehicle))) $ports.commandRelay }}
{{- end }}
---
apiVersion: v1
kind: Pod
metadata:
  name: {{ printf "%s-%s-test-loop" $fullname $vehicle }}
  labels:
    {{- include "edgefly.labels" $root | nindent 4 }}
    app.kubernetes.io/component: test
    edgefly.io/vehicle: {{ $vehicle }}
  annotations:
    helm.sh/hook: test
    helm.sh/hook-delete-policy: before-hook-creation
spec:
  {{- include "edgefly.podCommon" $root | nindent 2 }}
  restartPolicy: Never
  terminationGracePeriodSeconds: 5
  activeDeadlineSeconds: {{ add (int $t.durationSeconds) 60 }}
  containers:
    - name: recorder
      image: {{ include "edgefly.image" (dict "root" $root) }}
      imagePullPolicy: {{ $root.Values.image.pullPolicy }}
      command:
        - bash
        - /etc/edgefly/test/test-loop.sh
      # The recorder's command line (files/test-loop.sh runs it, then judges its run folder).
      args:
        - edgefly-recorder
        - --namespace
        - {{ $vehicle }}
        - --duration
        - {{ $t.durationSeconds | quote }}
        - --metrics-port
        - "0"
        - --set
        - output_dir=/work/run
        {{- include "edgefly.componentArgs" $root | nindent 8 }}
      env:
        {{- include "edgefly.participantEnv" $root | nindent 8 }}
        - name: EDGEFLY_TEST_VEHICLE
          value: {{ $vehicle | quote }}
        - name: EDGEFLY_TEST_OUT
          value: /work/run
        - name: EDGEFLY_TEST_DURATION_S
          value: {{ $t.durationSeconds | quote }}
        - name: EDGEFLY_TEST_WINDOW_S
          value: {{ $t.window.seconds | quote }}
        - name: EDGEFLY_TEST_STATE
          value: {{ $t.expectFinalState | quote }}
        - name: EDGEFLY_TEST_MAX_RMS_M
          value: {{ $t.window.maxRmsErrorM | quote }}
        - name: EDGEFLY_TEST_MAX_GAP_MS
          value: {{ $t.window.maxCommandGapMs | quote }}
        - name: EDGEFLY_TEST_MIN_STATUS_HZ
          value: {{ $t.window.minStatusHz | quote }}
        - name: EDGEFLY_TEST_MIN_COMMAND_HZ
          value: {{ $t.window.minCommandHz | quote }}
        - name: EDGEFLY_TEST_MIN_TRACKING_HZ
          value: {{ $t.window.minTrackingHz | quote }}
        - name: EDGEFLY_TEST_MIN_SOLVE_HZ
          value: {{ $t.window.minSolveHz | quote }}
        - name: EDGEFLY_TEST_MPC
          value: {{ join " " $mpcs | quote }}
        - name: EDGEFLY_TEST_RELAY
          value: {{ $relay | quote }}
      resources:
        {{- include "edgefly.resources" (dict "cpu" "500m" "memory" "256Mi") | nindent 8 }}
      securityContext:
        {{- toYaml $root.Values.containerSecurityContext | nindent 8 }}
      volumeMounts:
        - name: work
          mountPath: /work
        - name: test-script
          mountPath: /etc/edgefly/test
          readOnly: true
        {{- include "edgefly.participantMounts" $root | nindent 8 }}
  volumes:
    - name: work
      emptyDir:
        sizeLimit: 256Mi
    - name: test-script
      configMap:
        name: {{ $fullname }}-test-loop
        items:
          - key: test-loop.sh
            path: test-loop.sh
    {{- include "edgefly.participantVolumes" $root | nindent 4 }}
{{- end }}
{{- end }}

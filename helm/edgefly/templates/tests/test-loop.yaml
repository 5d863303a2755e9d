{{- /*
`helm test`: per vehicle, record every topic for tests.durationSeconds and require that the relay
ended in tests.expectFinalState having accepted MPC commands - i.e. the loop robot -> edge -> robot
closes through the discovery servers (or, with secure simple discovery, over multicast discovery).
Passive (it only listens), so it is safe with a real robot.
*/ -}}
{{- if .Values.tests.enabled }}
{{- $root := . }}
{{- $fullname := include "edgefly.fullname" . }}
{{- $servers := include "edgefly.discoveryServersOn" . }}
{{- range $vehicle, $veh := .Values.vehicles }}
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
  activeDeadlineSeconds: {{ add (int $root.Values.tests.durationSeconds) 60 }}
  containers:
    - name: recorder
      image: {{ include "edgefly.image" (dict "root" $root) }}
      imagePullPolicy: {{ $root.Values.image.pullPolicy }}
      command:
        - sh
        - -c
        - |
          set -u
          out=/work/run
          echo "test-loop: recording {{ $vehicle }} for {{ $root.Values.tests.durationSeconds }} s via {{ if $servers }}$ROS_DISCOVERY_SERVER{{ else }}simple discovery (multicast){{ end }}"
          edgefly-recorder --namespace {{ $vehicle }} --duration {{ $root.Values.tests.durationSeconds }} --metrics-port 0 \
            --domain-id {{ $root.Values.dds.domainId }} --set output_dir=$out{{ if $root.Values.security.enabled }} --set dds.security_dir={{ $root.Values.security.mountPath }}{{ end }}{{ if not $servers }} --set dds.discovery=simple{{ end }} || { echo "test-loop: FAIL recorder exited $?"; exit 1; }
          s=$(find $out -name summary.json | head -n 1)
          [ -n "$s" ] || { echo "test-loop: FAIL no summary.json under $out"; exit 1; }
          cat "$s"; echo
          # summary.json: relay.final_state and relay.accepted (docs/dev/runtime-conventions.md)
          state=$(tr -d ' \n' < "$s" | grep -o '"final_state":"[A-Z_]*"' | head -n 1 | cut -d'"' -f4)
          accepted=$(tr -d ' \n' < "$s" | grep -o '"accepted":[0-9]*' | head -n 1 | cut -d: -f2)
          echo "test-loop: relay final_state=${state:-none} accepted=${accepted:-0}"
          [ "$state" = "{{ $root.Values.tests.expectFinalState }}" ] || { echo "test-loop: FAIL final_state is not {{ $root.Values.tests.expectFinalState }}"; exit 1; }
          [ "${accepted:-0}" -gt 0 ] || { echo "test-loop: FAIL no MPC command accepted"; exit 1; }
          echo "test-loop: PASS"
      env:
        {{- include "edgefly.participantEnv" $root | nindent 8 }}
      resources:
        {{- include "edgefly.resources" (dict "cpu" "500m" "memory" "256Mi") | nindent 8 }}
      securityContext:
        {{- toYaml $root.Values.containerSecurityContext | nindent 8 }}
      volumeMounts:
        - name: work
          mountPath: /work
        {{- include "edgefly.participantMounts" $root | nindent 8 }}
  volumes:
    - name: work
      emptyDir:
        sizeLimit: 256Mi
    {{- include "edgefly.participantVolumes" $root | nindent 4 }}
{{- end }}
{{- end }}

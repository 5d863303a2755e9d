{{- /*
The master role: Fast DDS discovery servers, one Deployment + one Service each (ids 0..n-1).
Separate Deployments, not one with replicas: each server has its own id (GUID prefix), port and
address, and its own Recreate strategy - two pods with one id must never run at once.
Not rendered with security on and security.discovery=simple (the default): participants then use
simple discovery (edgefly.discoveryServersOn).
*/ -}}
{{- if include "edgefly.discoveryServersOn" . }}
{{- $root := . }}
{{- $fullname := include "edgefly.fullname" . }}
{{- range $id, $server := .Values.discovery.servers }}
{{- $name := include "edgefly.discoveryName" (dict "root" $root "id" $id) }}
{{- $port := int $server.port }}
{{- $portHex := printf ":%04X " $port }}
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: {{ $name }}
  labels:
    {{- include "edgefly.labels" $root | nindent 4 }}
    app.kubernetes.io/component: discovery
    edgefly.io/discovery-id: {{ $id | quote }}
spec:
  replicas: 1
  # Recreate: the old server stops before the new one starts (same id, same node port). Every
  # participant knows all servers, so matching continues through the others meanwhile.
  strategy:
    type: Recreate
  revisionHistoryLimit: 3
  selector:
    matchLabels:
      {{- include "edgefly.selectorLabels" $root | nindent 6 }}
      app.kubernetes.io/component: discovery
      edgefly.io/discovery-id: {{ $id | quote }}
  template:
    metadata:
      labels:
        {{- include "edgefly.selectorLabels" $root | nindent 8 }}
        app.kubernetes.io/component: discovery
        edgefly.io/discovery-id: {{ $id | quote }}
      annotations:
        {{- if $root.Values.security.enabled }}
        checksum/discovery-security: {{ include "edgefly.discoverySecurityXml" $root | sha256sum }}
        edgefly.io/security-secret: {{ $root.Values.security.existingSecret | quote }}
        {{- end }}
        {{- with $root.Values.podAnnotations }}
        {{- toYaml . | nindent 8 }}
        {{- end }}
    spec:
      {{- include "edgefly.podCommon" $root | nindent 6 }}
      terminationGracePeriodSeconds: {{ $root.Values.discovery.terminationGracePeriodSeconds }}
      {{- $sel := merge (deepCopy (default dict $server.nodeSelector)) (deepCopy (default dict $root.Values.discovery.nodeSelector)) }}
      {{- with $sel }}
      nodeSelector:
        {{- toYaml . | nindent 8 }}
      {{- end }}
      {{- $aff := deepCopy (default dict $root.Values.discovery.affinity) }}
      {{- if and (ne $root.Values.discovery.antiAffinity "none") (not (hasKey $aff "podAntiAffinity")) }}
      {{- $term := dict "topologyKey" "kubernetes.io/hostname" "labelSelector" (dict "matchLabels" (dict "app.kubernetes.io/instance" $root.Release.Name "app.kubernetes.io/component" "discovery")) }}
      {{- if eq $root.Values.discovery.antiAffinity "required" }}
      {{- $_ := set $aff "podAntiAffinity" (dict "requiredDuringSchedulingIgnoredDuringExecution" (list $term)) }}
      {{- else }}
      {{- $_ := set $aff "podAntiAffinity" (dict "preferredDuringSchedulingIgnoredDuringExecution" (list (dict "weight" 100 "podAffinityTerm" $term))) }}
      {{- end }}
      {{- end }}
      {{- with $aff }}
      affinity:
        {{- toYaml . | nindent 8 }}
      {{- end }}
      {{- with $root.Values.discovery.tolerations }}
      tolerations:
        {{- toYaml . | nindent 8 }}
      {{- end }}
      containers:
        - name: discovery
          image: {{ include "edgefly.image" (dict "root" $root "tag" $server.imageTag) }}
          imagePullPolicy: {{ $root.Values.image.pullPolicy }}
          command:
            - fastdds
            - discovery
            - -i
            - {{ $id | quote }}
            - -l
            - 0.0.0.0
            - -p
            - {{ $port | quote }}
            {{- if $root.Values.security.enabled }}
            - -x
            - /etc/edgefly/dds/discovery-security.xml
            {{- end }}
          ports:
            - name: discovery
              containerPort: {{ $port }}
              {{- if $root.Values.hostNetwork }}
              hostPort: {{ $port }}
              {{- end }}
              protocol: UDP
          # The server speaks only UDP/RTPS and serves no HTTP: "ready/alive" = its UDP port is
          # bound (/proc/net/udp lists local ports in hex). A crashed server exits and restarts.
          startupProbe:
            exec:
              command: [sh, -c, {{ printf "grep -q '%s' /proc/net/udp" $portHex | quote }}]
            periodSeconds: 1
            failureThreshold: 30
          readinessProbe:
            exec:
              command: [sh, -c, {{ printf "grep -q '%s' /proc/net/udp" $portHex | quote }}]
            periodSeconds: 5
            failureThreshold: 2
          livenessProbe:
            exec:
              command: [sh, -c, {{ printf "grep -q '%s' /proc/net/udp" $portHex | quote }}]
            periodSeconds: 10
            failureThreshold: 3
          resources:
            {{- include "edgefly.resources" $root.Values.discovery.resources | nindent 12 }}
          securityContext:
            {{- toYaml $root.Values.containerSecurityContext | nindent 12 }}
          volumeMounts:
            - name: tmp
              mountPath: /tmp
            {{- if $root.Values.security.enabled }}
            - name: dds
              mountPath: /etc/edgefly/dds
              readOnly: true
            - name: dds-security
              mountPath: {{ $root.Values.security.mountPath }}
              readOnly: true
            {{- end }}
      volumes:
        - name: tmp
          emptyDir:
            sizeLimit: 64Mi
        {{- if $root.Values.security.enabled }}
        - name: dds
          configMap:
            name: {{ $fullname }}-dds
            items:
              - key: discovery-security.xml
                path: discovery-security.xml
        - name: dds-security
          secret:
            secretName: {{ $root.Values.security.existingSecret }}
            defaultMode: 0440
        {{- end }}
---
# A fixed port and a stable address (ClusterIP + DNS name) for server {{ $id }}, also with hostNetwork.
apiVersion: v1
kind: Service
metadata:
  name: {{ $name }}
  labels:
    {{- include "edgefly.labels" $root | nindent 4 }}
    app.kubernetes.io/component: discovery
    edgefly.io/discovery-id: {{ $id | quote }}
spec:
  type: {{ $root.Values.discovery.service.type }}
  {{- with $root.Values.discovery.service.clusterIPs }}
  clusterIP: {{ index . $id }}
  {{- end }}
  selector:
    {{- include "edgefly.selectorLabels" $root | nindent 4 }}
    app.kubernetes.io/component: discovery
    edgefly.io/discovery-id: {{ $id | quote }}
  ports:
    - name: discovery
      protocol: UDP
      port: {{ $port }}
      targetPort: {{ $port }}
      {{- with $root.Values.discovery.service.nodePorts }}
      nodePort: {{ index . $id }}
      {{- end }}
{{- end }}
{{- end }}

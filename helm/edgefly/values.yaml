# Values of the edgefly chart. Every key is checked by values.schema.json (types, ranges, enums);
# rules across keys (port clashes, address counts, secrets) are checked in templates/_validate.tpl.
# Reference with the reasons behind each default: docs/deploy-kubernetes.md.

# -- Overrides the chart name in resource names and the app.kubernetes.io/name label.
nameOverride: ""
# -- Overrides the full resource name prefix (default: release name, plus chart name if different).
fullnameOverride: ""

image:
  # -- Image holding every edgefly executable and `fastdds` (built by containers/build-images).
  repository: edgefly/edgefly
  # -- Image tag; empty = the chart's appVersion (0.1.0). "latest" is rejected: deployments must be pinned.
  tag: ""
  # -- Kubernetes image pull policy (IfNotPresent suits a pinned tag).
  pullPolicy: IfNotPresent
# -- Names of Secrets for pulling the image from a private registry.
imagePullSecrets: []

# -- Run every pod in the node's network namespace, as the paper does: DDS sees the node's real
# interfaces, so the robot outside the cluster can reach the MPC without NAT. Sets
# dnsPolicy ClusterFirstWithHostNet so pods still resolve Service names.
hostNetwork: true
# -- DNS suffix of the cluster, used to build the discovery Services' names.
clusterDomain: cluster.local

dds:
  # -- DDS domain id passed to every component (--domain-id). The discovery servers are domain-agnostic.
  domainId: 0
  # -- Fast DDS XML profile mounted at /etc/edgefly/dds/profiles.xml (FASTRTPS_DEFAULT_PROFILES_FILE).
  # UDPv4 only: pods on one node share the node's addresses under hostNetwork, so Fast DDS would
  # pick shared memory, but pods do not share /dev/shm - data would silently never arrive.
  profilesXml: |
    <?xml version="1.0" encoding="UTF-8"?>
    <!-- edgefly in Kubernetes: UDPv4 only (no shared memory across pods). -->
    <profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
      <transport_descriptors>
        <transport_descriptor>
          <transport_id>edgefly_udp</transport_id>
          <type>UDPv4</type>
        </transport_descriptor>
      </transport_descriptors>
      <participant profile_name="edgefly_udp_only" is_default_profile="true">
        <rtps>
          <userTransports>
            <transport_id>edgefly_udp</transport_id>
          </userTransports>
          <useBuiltinTransports>false</useBuiltinTransports>
        </rtps>
      </participant>
    </profiles>

# Deployed only when security.enabled is false or security.discovery is "server" (see there): with
# the defaults (security on, simple discovery) no discovery server runs and these keys are unused.
discovery:
  # -- The redundant discovery servers (the ROS master's role). Server i gets `-i i` and is the i-th
  # entry of ROS_DISCOVERY_SERVER. Two are required: Fast DDS 2.9 loses new matches when a lone
  # server restarts under live clients; with two, the other keeps matching.
  servers:
    # -- UDP port server 0 listens on (and its Service exposes).
    - port: 11811
      # -- Extra node labels this server must run on (merged into discovery.nodeSelector), e.g. to pin it to the node whose IP is in hostAddresses.
      nodeSelector: {}
      # -- Image tag for this server only (empty = image.tag): lets an upgrade restart one server at a time.
      imageTag: ""
    # -- UDP port server 1 listens on.
    - port: 11812
      # -- Extra node labels for server 1.
      nodeSelector: {}
      # -- Image tag for server 1 only.
      imageTag: ""
  # -- With hostNetwork: the node IPs (or DNS names) of the discovery servers, one per server, in
  # order. Every participant, and the robot, then uses exactly these. Empty = use the Services'
  # cluster DNS names (in-cluster pods only; the robot still needs the node IPs, see NOTES).
  hostAddresses: []
  service:
    # -- Service type of each discovery server (ClusterIP, or NodePort to reach it from outside without hostNetwork).
    type: ClusterIP
    # -- NodePorts per server, in order (only with type NodePort; empty = assigned by Kubernetes).
    nodePorts: []
    # -- Fixed ClusterIPs per server, in order (empty = assigned); lets clients use numbers instead of names.
    clusterIPs: []
  # -- CPU and memory of each server; used as both requests and limits (Guaranteed QoS).
  resources:
    # -- CPU per server (cores, or millicores like 250m).
    cpu: 250m
    # -- Memory per server.
    memory: 128Mi
  # -- Node labels every discovery server must match (in addition to discovery.affinity).
  nodeSelector: {}
  # -- Scheduling: by default the control-plane (master) node, as in the paper. "Exists" matches
  # kubeadm's empty label value and k3s's "true".
  affinity:
    nodeAffinity:
      requiredDuringSchedulingIgnoredDuringExecution:
        nodeSelectorTerms:
          - matchExpressions:
              - key: node-role.kubernetes.io/control-plane
                operator: Exists
  # -- Tolerations: kubeadm taints the control-plane NoSchedule.
  tolerations:
    - key: node-role.kubernetes.io/control-plane
      operator: Exists
      effect: NoSchedule
  # -- Spread the servers over nodes where possible (preferred) or always (required), or not (none).
  antiAffinity: preferred
  # -- Seconds a server gets to stop after SIGTERM.
  terminationGracePeriodSeconds: 5

mpc:
  # -- Controllers per vehicle: 1, or 2 for hot standby (Deployments <vehicle>-mpc-a and -mpc-b,
  # with distinct DDS ownership strengths; the relay follows the strongest live writer).
  replicas: 1
  # -- Ownership strength of replica a, b (only with replicas 2); must differ so one is primary.
  ownershipStrengths: [200, 100]
  # -- Config key the strength is passed under (--set KEY=N).
  ownershipStrengthKey: ownership_strength
  # -- With replicas 2, replica b's metrics port is the vehicle's metricsPort plus this (both may share a node).
  standbyMetricsPortOffset: 100
  # -- Keep replicas a and b on different worker nodes: preferred (best effort) or required.
  standbyAntiAffinity: preferred
  # -- Config file in the image loaded before /etc/edgefly/mpc.yaml (mpc.config overrides it): the
  # shipped vehicle's MPC config, bringup/uav1/mpc.yaml, with the model identified for the simulated
  # Firefly that simulation.statePublisher flies (docs/identify.md). Another airframe: set
  # mpc.config.model, or "" to start from the MPC's built-in generic model.
  baseConfig: /opt/edgefly/share/edgefly/bringup/uav1/mpc.yaml
  # -- Contents of /etc/edgefly/mpc.yaml (edgefly-mpc's config; keys: edgefly-mpc --print-keys).
  config:
    # -- Log level of the MPC.
    log_level: info
  # -- Extra `--set key=value` overrides for every vehicle's MPC.
  set: {}
  # -- CPU and memory, used as both requests and limits so the pod is Guaranteed QoS. CPU is whole
  # cores: with the kubelet's static CPU manager the solver then gets exclusive cores.
  resources:
    # -- Whole CPU cores (integer).
    cpu: 1
    # -- Memory.
    memory: 512Mi
  probes:
    startup:
      # -- Seconds between startup probes of /healthz.
      periodSeconds: 1
      # -- Startup probes that may fail before the container is restarted (start budget = period x this).
      failureThreshold: 30
    readiness:
      # -- Seconds between readiness probes.
      periodSeconds: 2
      # -- Failed readiness probes before the pod is marked unready.
      failureThreshold: 2
    liveness:
      # -- Seconds between liveness probes: a hung MPC is restarted after period x failureThreshold.
      periodSeconds: 2
      # -- Failed liveness probes before a restart.
      failureThreshold: 3
      # -- Seconds a probe may take.
      timeoutSeconds: 1
  # -- Seconds the MPC gets to stop after SIGTERM (it stops publishing at once; the relay's failsafe covers the gap).
  terminationGracePeriodSeconds: 5
  # -- Rolling update: a new controller is Ready before the old one goes (surge 1, unavailable 0).
  updateStrategy:
    type: RollingUpdate
    rollingUpdate:
      maxSurge: 1
      maxUnavailable: 0
  podDisruptionBudget:
    # -- Create a PodDisruptionBudget per vehicle over its MPC pods.
    enabled: true
    # -- MPC pods of a vehicle that voluntary disruptions (drains) must leave running.
    minAvailable: 1
  # -- Node labels the MPC must match.
  nodeSelector: {}
  # -- Scheduling: workers only (nodes without the control-plane label).
  affinity:
    nodeAffinity:
      requiredDuringSchedulingIgnoredDuringExecution:
        nodeSelectorTerms:
          - matchExpressions:
              - key: node-role.kubernetes.io/control-plane
                operator: DoesNotExist
  # -- Tolerations of the MPC pods.
  tolerations: []

# -- The vehicles served by this release: one MPC Deployment (or two with hot standby) each.
# The key is the vehicle namespace (topics rt/<key>/...).
vehicles:
  uav1:
    # -- MPC metrics/health port of this vehicle (unique per vehicle under hostNetwork).
    metricsPort: 9103
    # -- Extra `--set key=value` overrides for this vehicle's MPC.
    set: {}

priorityClass:
  # -- Create a PriorityClass for the MPC pods (cluster-scoped; needs the rights to create it).
  create: false
  # -- Name of the PriorityClass to use (created one: default <fullname>-mpc; or an existing one).
  name: ""
  # -- Priority value of the created class (higher preempts lower).
  value: 1000000

security:
  # -- DDS Security (PKI-DH authentication, access control, AES-GCM) for every participant, on by default.
  enabled: true
  # -- Secret with the DDS Security material (ca_cert.pem, governance.smime and, per role,
  # <role>_cert.pem, <role>_key.pem, <role>_permissions.smime). Create it before installing.
  existingSecret: edgefly-dds-security
  # -- Where the Secret is mounted; passed as --set dds.security_dir=PATH.
  mountPath: /etc/edgefly/security
  # -- How participants discover each other while security is on (with security.enabled false the
  # discovery servers are always used and this key is ignored):
  #   simple (default): SPDP multicast. Every participant gets `--set dds.discovery=simple` and no
  #     ROS_DISCOVERY_SERVER; the discovery servers and discovery-security.xml are not deployed.
  #     Multicast (239.255.0.1, UDP 7400 + 250 x domainId) must pass between the nodes and the
  #     robot; otherwise add initial peers to dds.profilesXml (docs/deploy-kubernetes.md).
  #   server: secure Fast DDS discovery servers, as with security off. DOES NOT WORK WITH FAST DDS
  #     2.9.1 (measured, docs/security.md "Discovery"): server and clients abort with
  #     `SecurityManager.cpp:2272 encode_rtps_message: Assertion 'receiving_list.size() > 0'` as
  #     soon as a client connects (rtps_protection_kind ENCRYPT); with NONE no data arrives. Only
  #     for an image whose Fast DDS has that fixed.
  discovery: simple
  # -- Identity (file prefix in the Secret) of the discovery servers (only with discovery: server).
  discoveryRole: discovery
  # -- When installing onto a cluster, fail if the Secret does not exist (helm template cannot check).
  verifySecret: true

simulation:
  # -- Run the robot side in the cluster too (state publisher, reference generator, command relay
  # in one pod per vehicle), to try the chart without hardware.
  enabled: false
  statePublisher:
    # -- Metrics port of the state publisher (vehicle-specific ports: vehicles.<v>.simulationPorts).
    metricsPort: 9101
    # -- Contents of /etc/edgefly/state_publisher.yaml.
    config:
      # -- Log level.
      # -- The airframe shipped in the image.
      urdf: /opt/edgefly/share/edgefly/urdf/firefly.urdf
      log_level: info
    # -- Extra `--set key=value` overrides.
    set: {}
  referenceGenerator:
    # -- Metrics port of the reference generator.
    metricsPort: 9102
    # -- Contents of /etc/edgefly/reference_generator.yaml (the trajectory: circle, helix, hover...).
    config:
      # -- Log level.
      log_level: info
    # -- Extra `--set key=value` overrides.
    set: {}
  commandRelay:
    # -- Metrics port of the command relay.
    metricsPort: 9104
    # -- Contents of /etc/edgefly/command_relay.yaml.
    config:
      # -- Log level.
      # -- Accept plans starting up to 20 ms in the future (the MPC predicts over the measured RTT).
      validation:
        early_tolerance_s: 0.02
      log_level: info
    # -- Extra `--set key=value` overrides.
    set: {}
  # -- CPU and memory of each simulation container (requests = limits).
  resources:
    # -- CPU per container.
    cpu: 500m
    # -- Memory per container.
    memory: 256Mi
  # -- Node labels for the simulation pods.
  nodeSelector: {}
  # -- Affinity of the simulation pods (anywhere by default).
  affinity: {}
  # -- Tolerations of the simulation pods.
  tolerations: []

tests:
  # -- Create the `helm test` Pods (one per vehicle): record the vehicle's topics and judge the
  # last tests.window.seconds of the recording, plus the MPC's /healthz and /metrics (below).
  enabled: true
  # -- Seconds the recorder listens; the window is its last part, after the reference's ramp-in.
  durationSeconds: 15
  # -- Relay state required throughout the window (NOMINAL = the MPC's commands are being flown).
  expectFinalState: NOMINAL
  window:
    # -- Length of the judged window: the last this many seconds of the recording (< durationSeconds).
    seconds: 5
    # -- RMS of the tracking error |p - p_ref| over the window (m). Measured helix: 0.011 m (docs/results.md).
    maxRmsErrorM: 0.1
    # -- Largest gap between two MPC commands arriving at the relay, within the window (ms). The
    # relay coasts after 50 ms without a fresh command (command relay fresh_timeout_s).
    maxCommandGapMs: 100
    # -- Fewest relay status samples per second in the window (the relay publishes 20 Hz). Fewer: the
    # window fails on its sample count before any bound is judged.
    minStatusHz: 10
    # -- Fewest commands per second arriving at the relay (loop timing samples) and accepted by it
    # (the MPC runs at 100 Hz).
    minCommandHz: 50
    # -- Fewest tracking samples per second (odometry at 100 Hz with a reference point within 20 ms).
    minTrackingHz: 50
    # -- Fewest MPC solves per second between two scrapes of each replica's /metrics (at the window's
    # start and after the recording); its /healthz must answer 200 "solving" at both.
    minSolveHz: 50

# Prometheus and Grafana (docs/grafana.md). Every component serves /metrics on its metrics port;
# the chart always renders a headless Service per MPC replica and per simulation pod naming those
# ports (label edgefly.io/metrics: "true"), which the helm test and the ServiceMonitor use.
serviceMonitor:
  # -- Create a prometheus-operator ServiceMonitor over the metrics Services (needs the
  # monitoring.coreos.com/v1 CRDs in the cluster).
  enabled: false
  # -- Scrape interval.
  interval: 10s
  # -- Scrape timeout (at most the interval).
  scrapeTimeout: 5s
  # -- Extra labels on the ServiceMonitor, e.g. what your Prometheus's serviceMonitorSelector
  # matches (kube-prometheus-stack: release: <its release name>).
  labels: {}

grafana:
  dashboard:
    # -- Ship the edgefly dashboard (the chart's dashboards/edgefly.json) as a ConfigMap that
    # Grafana's dashboard sidecar loads.
    enabled: false
    # -- Label the sidecar selects dashboards by (kube-prometheus-stack's default: grafana_dashboard).
    label: grafana_dashboard
    # -- Value of that label.
    labelValue: "1"
    # -- Namespace of the ConfigMap (empty = the release's; a sidecar may watch only its own).
    namespace: ""
    # -- Annotations of the ConfigMap, e.g. grafana_folder: edgefly (the sidecar's folderAnnotation).
    annotations: {}

# -- Pod-level security context of every pod (non-root, uid 10001 as in containers/Dockerfile).
podSecurityContext:
  runAsNonRoot: true
  runAsUser: 10001
  runAsGroup: 10001
  fsGroup: 10001
  seccompProfile:
    type: RuntimeDefault
# -- Container-level security context of every container.
containerSecurityContext:
  privileged: false
  allowPrivilegeEscalation: false
  readOnlyRootFilesystem: true
  capabilities:
    drop: [ALL]
# -- Extra annotations on every pod.
podAnnotations: {}

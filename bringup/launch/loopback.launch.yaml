# The closed loop on one host over loopback: discovery server (the ROS master's role), the four
# components as separate processes, and the recorder, which ends the run after DURATION seconds.
#   edgefly-launch bringup/launch/loopback.launch.yaml --var DURATION=30 --var TRAJECTORY=circle
#   ... --var MPC_EXTRA=solver=ceres     (one more --set for the MPC, e.g. the other backend)
#   ... --var DDS_PROFILE=profiles.xml   (shared memory + UDPv4 instead of UDPv4 only)
#   ... --var RECORDER_EXTRA=mcap.enabled=false   (one more --set for the recorder, e.g. no flight.mcap)
run_dir: runs/${RUN_NAME}
vars:
  DURATION: "40"
  TRAJECTORY: helix
  DS_PORT: "11811"
  CFG: ${LAUNCH_DIR}/../uav1
  # The config overlay loaded on top of each ${CFG} file: paper (nothing changed) or realistic
  # (bringup/profiles/README.md); PROFILE_CFG names any other overlay folder.
  PROFILE: paper
  PROFILE_CFG: ${LAUNCH_DIR}/../profiles/${PROFILE}
  RELAY_EXTRA: "playback=timed"     # one more --set for the relay, e.g. playback=on_arrival
  MPC_EXTRA: "solver=riccati"
  RECORDER_EXTRA: "mcap.enabled=true"
  # DDS transports (bringup/dds/): udp-only.xml (default: ~7 % lower median latency than shared
  # memory on loopback in eight alternating flights, p99 no better; docs/results.md) or profiles.xml.
  DDS_PROFILE: udp-only.xml
env:
  ROS_DISCOVERY_SERVER: "127.0.0.1:${DS_PORT}"
  FASTRTPS_DEFAULT_PROFILES_FILE: "${LAUNCH_DIR}/../dds/${DDS_PROFILE}"
processes:
  - name: discovery
    command: [fastdds, discovery, -i, "0", -l, 127.0.0.1, -p, "${DS_PORT}"]
    ready: {log_contains: "Server is running"}
    ready_timeout_s: 15
  - name: vehicle
    command: [edgefly-state-publisher, --config, "${CFG}/state_publisher.yaml", --config, "${PROFILE_CFG}/state_publisher.yaml"]
    after: [discovery]
    ready: {http: "http://127.0.0.1:9101/healthz"}
  - name: mpc
    command: [edgefly-mpc, --config, "${CFG}/mpc.yaml", --config, "${PROFILE_CFG}/mpc.yaml", --set, "${MPC_EXTRA}"]
    after: [discovery]
    ready: {http: "http://127.0.0.1:9103/healthz"}
  - name: relay
    command: [edgefly-command-relay, --config, "${CFG}/command_relay.yaml", --config, "${PROFILE_CFG}/command_relay.yaml", --set, "${RELAY_EXTRA}"]
    after: [discovery]
    ready: {http: "http://127.0.0.1:9104/healthz"}
  - name: recorder
    command: [edgefly-recorder, --config, "${CFG}/recorder.yaml", --config, "${PROFILE_CFG}/recorder.yaml", --set, "output_dir=${RUN_DIR}",
              --set, "${RECORDER_EXTRA}", --duration, "${DURATION}"]
    after: [vehicle, mpc, relay]
    ready: {http: "http://127.0.0.1:9105/healthz"}
    role: primary
  - name: reference
    command: [edgefly-reference-generator, --config, "${CFG}/reference_generator.yaml", --config, "${PROFILE_CFG}/reference_generator.yaml", --set, "type=${TRAJECTORY}"]
    after: [recorder]
    ready: {http: "http://127.0.0.1:9102/healthz"}

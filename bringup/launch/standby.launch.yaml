# Hot standby on one host (docs/resilience.md): two MPC replicas compute from the same odometry and
# publish on one command topic with EXCLUSIVE ownership, mpc-a with strength 20, mpc-b with 10; the
# relay plays the strongest live one (a DEADLINE on its reader and MANUAL_BY_TOPIC liveliness on the
# writers detect a dead replica: Fast DDS 2.9's AUTOMATIC liveliness never would). Two redundant
# discovery servers. Kill the primary and watch the relay switch without leaving NOMINAL:
#   edgefly-launch bringup/launch/standby.launch.yaml --var DURATION=60
#   kill -9 <pid of mpc-a, printed as "started mpc-a (pid N)">
# The launcher restarts mpc-a, which takes ownership back (controller_switches 2).
run_dir: runs/${RUN_NAME}
vars:
  MPC_PORT: "9103"
  RECORDER_PORT: "9105"
  REFERENCE_PORT: "9102"
  RELAY_PORT: "9104"
  VEHICLE_PORT: "9101"
  DURATION: "40"
  TRAJECTORY: circle
  DS_PORT: "11811"
  DS_PORT_B: "11812"
  MPC_B_METRICS_PORT: "9113"
  RESTART_DELAY_S: "0.2"
  DS_RESTART_DELAY_S: "1"
  CFG: ${LAUNCH_DIR}/../uav1
env:
  ROS_DISCOVERY_SERVER: "127.0.0.1:${DS_PORT};127.0.0.1:${DS_PORT_B}"
processes:
  - name: discovery0
    command: [fastdds, discovery, -i, "0", -l, 127.0.0.1, -p, "${DS_PORT}"]
    ready: {log_contains: "Server is running"}
    ready_timeout_s: 15
    restart: on-failure
    restart_delay_s: ${DS_RESTART_DELAY_S}
  - name: discovery1
    command: [fastdds, discovery, -i, "1", -l, 127.0.0.1, -p, "${DS_PORT_B}"]
    ready: {log_contains: "Server is running"}
    ready_timeout_s: 15
    restart: on-failure
    restart_delay_s: ${DS_RESTART_DELAY_S}
  - name: vehicle
    command: [edgefly-state-publisher, --metrics-port, "${VEHICLE_PORT}", --config, "${CFG}/state_publisher.yaml"]
    after: [discovery0, discovery1]
    ready: {http: "http://127.0.0.1:${VEHICLE_PORT}/healthz"}
  - name: mpc-a
    command: [edgefly-mpc, --metrics-port, "${MPC_PORT}", --config, "${CFG}/mpc.yaml", --set, exclusive_ownership=true,
              --set, ownership_strength=20, --set, controller_id=mpc-a]
    after: [discovery0, discovery1]
    ready: {http: "http://127.0.0.1:${MPC_PORT}/healthz"}
    restart: on-failure
    max_restarts: 3
    restart_delay_s: ${RESTART_DELAY_S}
  - name: mpc-b
    command: [edgefly-mpc, --config, "${CFG}/mpc.yaml", --set, exclusive_ownership=true,
              --set, ownership_strength=10, --set, controller_id=mpc-b, --metrics-port, "${MPC_B_METRICS_PORT}"]
    after: [discovery0, discovery1]
    ready: {http: "http://127.0.0.1:${MPC_B_METRICS_PORT}/healthz"}
    restart: on-failure
    max_restarts: 3
    restart_delay_s: ${RESTART_DELAY_S}
  - name: relay
    command: [edgefly-command-relay, --metrics-port, "${RELAY_PORT}", --config, "${CFG}/command_relay.yaml", --set, exclusive_ownership=true]
    after: [discovery0, discovery1]
    ready: {http: "http://127.0.0.1:${RELAY_PORT}/healthz"}
  - name: recorder
    # EXCLUSIVE as the relay (a SHARED reader matches no EXCLUSIVE writer: command.csv would stay empty).
    command: [edgefly-recorder, --metrics-port, "${RECORDER_PORT}", --config, "${CFG}/recorder.yaml", --set, "output_dir=${RUN_DIR}",
              --set, exclusive_ownership=true, --duration, "${DURATION}"]
    after: [vehicle, mpc-a, mpc-b, relay]
    ready: {http: "http://127.0.0.1:${RECORDER_PORT}/healthz"}
    role: primary
  - name: reference
    command: [edgefly-reference-generator, --metrics-port, "${REFERENCE_PORT}", --config, "${CFG}/reference_generator.yaml", --set, "type=${TRAJECTORY}"]
    after: [recorder]
    ready: {http: "http://127.0.0.1:${REFERENCE_PORT}/healthz"}

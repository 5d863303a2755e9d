# TEST: the robot side alone (vehicle, reference, relay, recorder) fed by the test-only
# edgefly-fake-mpc, which sends PD hover plans to (0, 0, 2 m) and falls silent after SILENT_AFTER s
# (it logs that moment on the wall clock, fault_wall_ns=...). The relay publishes its status every tick
# (STATUS_RATE_HZ), so the recorder sees each failsafe transition within 10 ms.
run_dir: runs/${RUN_NAME}
vars:
  DURATION: "30"
  SILENT_AFTER: "14"
  STATUS_RATE_HZ: "100"
  DS_PORT: "11811"
  CFG: ${LAUNCH_DIR}/../uav1
env:
  ROS_DISCOVERY_SERVER: "127.0.0.1:${DS_PORT}"
processes:
  - name: discovery
    command: [fastdds, discovery, -i, "0", -l, 127.0.0.1, -p, "${DS_PORT}"]
    ready: {log_contains: "Server is running"}
    ready_timeout_s: 15
  - name: vehicle
    command: [edgefly-state-publisher, --config, "${CFG}/state_publisher.yaml"]
    after: [discovery]
    ready: {http: "http://127.0.0.1:9101/healthz"}
  - name: relay
    command: [edgefly-command-relay, --config, "${CFG}/command_relay.yaml", --set, "status_rate_hz=${STATUS_RATE_HZ}"]
    after: [discovery]
    ready: {http: "http://127.0.0.1:9104/healthz"}
  - name: recorder
    command: [edgefly-recorder, --config, "${CFG}/recorder.yaml", --set, "output_dir=${RUN_DIR}", --duration, "${DURATION}",
              --set, "cpu.processes=edgefly-fake-mpc"]
    after: [vehicle, relay]
    ready: {http: "http://127.0.0.1:9105/healthz"}
    role: primary
  - name: reference
    command: [edgefly-reference-generator, --config, "${CFG}/reference_generator.yaml", --set, "type=hover",
              --set, "start_mode=immediate", --set, "start.p_m=[0, 0, 2]"]
    after: [recorder]
    ready: {http: "http://127.0.0.1:9102/healthz"}
  - name: fake_mpc
    command: [edgefly-fake-mpc, --metrics-port, "9103", --set, "silent_after_s=${SILENT_AFTER}"]
    after: [recorder]
    ready: {http: "http://127.0.0.1:9103/healthz"}

# Test flight with a fault: the loopback loop plus a "fault" process that freezes this flight's MPC
# (SIGSTOP, a hung controller) FAULT_AT seconds after the reference generator is ready. It finds the
# MPC by pid (the launcher's child named edgefly-mpc: never another flight's MPC on this host), logs
# the moment on the wall clock (fault_wall_ns=..., just before the signal; fault_done_ns= after it),
# which the failsafe test times the relay's COAST -> FALLBACK -> LAND from, and lets the MPC run again
# (SIGCONT) when it is stopped. The relay publishes its status every tick (STATUS_RATE_HZ), so the
# recorder sees each transition within 10 ms. Used by the failsafe integration test.
run_dir: runs/${RUN_NAME}
vars:
  DURATION: "30"
  TRAJECTORY: hover
  FAULT_AT: "10"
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
  - name: mpc
    command: [edgefly-mpc, --config, "${CFG}/mpc.yaml"]
    after: [discovery]
    ready: {http: "http://127.0.0.1:9103/healthz"}
  - name: relay
    command: [edgefly-command-relay, --config, "${CFG}/command_relay.yaml", --set, "status_rate_hz=${STATUS_RATE_HZ}"]
    after: [discovery]
    ready: {http: "http://127.0.0.1:9104/healthz"}
  - name: recorder
    command: [edgefly-recorder, --config, "${CFG}/recorder.yaml", --set, "output_dir=${RUN_DIR}", --duration, "${DURATION}"]
    after: [vehicle, mpc, relay]
    ready: {http: "http://127.0.0.1:9105/healthz"}
    role: primary
  - name: reference
    command: [edgefly-reference-generator, --config, "${CFG}/reference_generator.yaml", --set, "type=${TRAJECTORY}"]
    after: [recorder]
    ready: {http: "http://127.0.0.1:9102/healthz"}
  - name: fault
    command: [sh, -c, "sleep ${FAULT_AT}; pid=$(pgrep -P $PPID -x edgefly-mpc);
              [ -n \"$pid\" ] && [ \"$pid\" -eq \"$pid\" ] 2>/dev/null || { echo \"fault: FAIL no single edgefly-mpc child of the launcher ($PPID): '$pid'\"; exit 1; };
              trap 'kill -CONT $pid 2>/dev/null; exit 0' TERM INT;
              t0=$(date +%s%N); kill -STOP $pid; t1=$(date +%s%N);
              echo \"froze the MPC (pid $pid) fault_wall_ns=$t0 fault_done_ns=$t1\";
              sleep 100000 & wait $!"]
    after: [reference]
    stop_signal: TERM

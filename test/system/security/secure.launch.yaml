# The closed loop of loopback.launch.yaml with DDS Security (test/system/security/secure_loop.sh):
# every component authenticates with its own identity from SECURITY_DIR (scripts/make-pki) and all
# traffic is encrypted. Simple (multicast) discovery on domain DOMAIN, no discovery server, so runs
# do not collide with other tests; metrics ports from P_BASE+1 .. P_BASE+5.
#   edgefly-launch test/system/security/secure.launch.yaml --var SECURITY_DIR=/tmp/pki --var DURATION=25
# SECURITY_DIR=none runs the same loop without security (the overhead baseline).
# MARKER is the MPC's controller_id (carried in every MpcCommand; the capture test looks for it).
run_dir: runs/${RUN_NAME}
vars:
  DURATION: "25"
  TRAJECTORY: circle
  DOMAIN: "61"
  SECURITY_DIR: none
  TRANSPORT: default
  MARKER: mpc-a
  P_BASE: "91"
  CFG: ${LAUNCH_DIR}/../../../bringup/uav1
  DDS: "--domain-id ${DOMAIN} --transport ${TRANSPORT} --set dds.discovery=simple --set dds.security_dir=${SECURITY_DIR}"
processes:
  - name: vehicle
    command: [sh, -c, 'exec edgefly-state-publisher --config "${CFG}/state_publisher.yaml" ${DDS} --metrics-port ${P_BASE}81']
    ready: {http: "http://127.0.0.1:${P_BASE}81/healthz"}
  - name: mpc
    command: [sh, -c, 'exec edgefly-mpc --config "${CFG}/mpc.yaml" ${DDS} --metrics-port ${P_BASE}83 --set controller_id=${MARKER}']
    ready: {http: "http://127.0.0.1:${P_BASE}83/healthz"}
  - name: relay
    command: [sh, -c, 'exec edgefly-command-relay --config "${CFG}/command_relay.yaml" ${DDS} --metrics-port ${P_BASE}84']
    ready: {http: "http://127.0.0.1:${P_BASE}84/healthz"}
  - name: recorder
    command: [sh, -c, 'exec edgefly-recorder --config "${CFG}/recorder.yaml" ${DDS} --metrics-port ${P_BASE}85 --set output_dir=${RUN_DIR} --set cpu.processes=edgefly-mpc,edgefly-command-relay,edgefly-state-publisher --duration ${DURATION}']
    after: [vehicle, mpc, relay]
    ready: {http: "http://127.0.0.1:${P_BASE}85/healthz"}
    ready_timeout_s: 20
    role: primary
  - name: reference
    command: [sh, -c, 'exec edgefly-reference-generator --config "${CFG}/reference_generator.yaml" ${DDS} --metrics-port ${P_BASE}82 --set type=${TRAJECTORY}']
    after: [recorder]
    ready: {http: "http://127.0.0.1:${P_BASE}82/healthz"}

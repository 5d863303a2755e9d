# The closed loop through an emulated WiFi link (the kernel here has no netem): robot side in DDS
# domain 0, edge (MPC) in domain 1, and edgefly-link-emulator forwarding between them with the
# paper's mean one-way delays (14.2 ms up, 17.6 ms down). Simple multicast discovery on loopback.
#   edgefly-launch bringup/launch/wifi.launch.yaml --var DURATION=40
run_dir: runs/${RUN_NAME}
vars:
  DURATION: "40"
  TRAJECTORY: helix
  CFG: ${LAUNCH_DIR}/../uav1
  # The config overlay loaded on top of each ${CFG} file: paper (nothing changed) or realistic
  # (bringup/profiles/README.md); PROFILE_CFG names any other overlay folder.
  PROFILE: paper
  PROFILE_CFG: ${LAUNCH_DIR}/../profiles/${PROFILE}
  RELAY_EXTRA: "playback=timed"     # one more --set for the relay, e.g. playback=on_arrival
  MPC_EXTRA: "delay.compensation=true"
  DDS_PROFILE: udp-only.xml         # or profiles.xml (shared memory + UDPv4), as loopback.launch.yaml
  # Two hosts, two clocks (issue 16), as in netns.launch.yaml: the robot side's wall clock from
  # build/lib/libedgefly-clock-shim.so (CLOCK_REALTIME only). ROBOT_PRELOAD empty: the real clock.
  # With a ROBOT_BOOT_ID of its own the relay sees another host and estimates the T_ttre/T_tter split.
  ROBOT_PRELOAD: ""
  CLOCK_OFFSET_S: "0"
  CLOCK_DRIFT_PPM: "0"
  CLOCK_ANCHOR_NS: ""
  ROBOT_BOOT_ID: ""                # the robot-side env below is one YAML anchor (&robot_clock), reused by each process
env:
  FASTRTPS_DEFAULT_PROFILES_FILE: "${LAUNCH_DIR}/../dds/${DDS_PROFILE}"
processes:
  - name: link
    command: [edgefly-link-emulator, --config, "${CFG}/link_emulator.yaml", --config, "${PROFILE_CFG}/link_emulator.yaml", --set, dds.discovery=simple,
              --set, "output_json=${RUN_DIR}/link_emulator.json"]
    ready: {http: "http://127.0.0.1:9106/healthz"}
  - name: vehicle
    env: &robot_clock {LD_PRELOAD: "${ROBOT_PRELOAD}", EDGEFLY_CLOCK_OFFSET_S: "${CLOCK_OFFSET_S}", EDGEFLY_CLOCK_DRIFT_PPM: "${CLOCK_DRIFT_PPM}",
          EDGEFLY_CLOCK_ANCHOR_NS: "${CLOCK_ANCHOR_NS}", EDGEFLY_CLOCK_BOOT_ID: "${ROBOT_BOOT_ID}"}
    command: [edgefly-state-publisher, --config, "${CFG}/state_publisher.yaml", --config, "${PROFILE_CFG}/state_publisher.yaml", --set, dds.discovery=simple, --domain-id, "0"]
    ready: {http: "http://127.0.0.1:9101/healthz"}
  - name: mpc
    command: [edgefly-mpc, --config, "${CFG}/mpc.yaml", --config, "${PROFILE_CFG}/mpc.yaml", --set, dds.discovery=simple, --domain-id, "1", --set, "${MPC_EXTRA}"]
    ready: {http: "http://127.0.0.1:9103/healthz"}
  - name: relay
    env: *robot_clock
    command: [edgefly-command-relay, --config, "${CFG}/command_relay.yaml", --config, "${PROFILE_CFG}/command_relay.yaml", --set, "${RELAY_EXTRA}", --set, dds.discovery=simple, --domain-id, "0"]
    ready: {http: "http://127.0.0.1:9104/healthz"}
  - name: recorder
    env: *robot_clock
    command: [edgefly-recorder, --config, "${CFG}/recorder.yaml", --config, "${PROFILE_CFG}/recorder.yaml", --set, dds.discovery=simple, --domain-id, "0",
              --set, "output_dir=${RUN_DIR}", --duration, "${DURATION}"]
    after: [link, vehicle, mpc, relay]
    ready: {http: "http://127.0.0.1:9105/healthz"}
    role: primary
  - name: reference
    env: *robot_clock
    command: [edgefly-reference-generator, --config, "${CFG}/reference_generator.yaml", --config, "${PROFILE_CFG}/reference_generator.yaml", --set, dds.discovery=simple,
              --domain-id, "0", --set, "type=${TRAJECTORY}"]
    after: [recorder]
    ready: {http: "http://127.0.0.1:9102/healthz"}

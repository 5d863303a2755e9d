# The closed loop across two "hosts": robot-side components in network namespace ${NS_ROBOT}, the edge
# (discovery server + MPC) in ${NS_EDGE}, joined by a veth pair; discovery through the server's
# address. Create the namespaces first (test/system/netns_loop.sh does, and removes them after).
run_dir: runs/${RUN_NAME}
vars:
  DURATION: "25"
  TRAJECTORY: circle
  CFG: ${LAUNCH_DIR}/../uav1
  # The config overlay loaded on top of each ${CFG} file: paper (nothing changed) or realistic
  # (bringup/profiles/README.md); PROFILE_CFG names any other overlay folder.
  PROFILE: paper
  PROFILE_CFG: ${LAUNCH_DIR}/../profiles/${PROFILE}
  RELAY_EXTRA: "playback=timed"     # one more --set for the relay, e.g. playback=on_arrival
  EDGE_IP: 10.213.7.1
  # Two hosts, two clocks (issue 16; test/system/clock_offset.sh): the robot side's wall clock, applied
  # from outside by build/lib/libedgefly-clock-shim.so (test/tools/clock_shim) as a second host's
  # would be. ROBOT_PRELOAD empty: the real clock. ROBOT_BOOT_ID: the robot "host"'s boot id.
  ROBOT_PRELOAD: ""
  CLOCK_OFFSET_S: "0"
  CLOCK_DRIFT_PPM: "0"
  CLOCK_ANCHOR_NS: ""
  ROBOT_BOOT_ID: ""
  MPC_CLOCKS: independent          # the MPC's timing.clocks
env:
  ROS_DISCOVERY_SERVER: "${EDGE_IP}:11811"
  # Every interface inside the namespaces (the veth pair), whatever the caller restricts DDS to.
  EDGEFLY_DDS_INTERFACES: ""
processes:
  - name: discovery
    netns: ${NS_EDGE}
    command: [fastdds, discovery, -i, "0", -l, "${EDGE_IP}", -p, "11811"]
    ready: {log_contains: "Server is running"}
    ready_timeout_s: 15
  - name: mpc
    netns: ${NS_EDGE}
    command: [edgefly-mpc, --config, "${CFG}/mpc.yaml", --config, "${PROFILE_CFG}/mpc.yaml", --set, "timing.clocks=${MPC_CLOCKS}"]
    after: [discovery]
    ready: {delay_s: 0.5}
  - name: vehicle
    netns: ${NS_ROBOT}
    env: &robot_clock {LD_PRELOAD: "${ROBOT_PRELOAD}", EDGEFLY_CLOCK_OFFSET_S: "${CLOCK_OFFSET_S}", EDGEFLY_CLOCK_DRIFT_PPM: "${CLOCK_DRIFT_PPM}",
          EDGEFLY_CLOCK_ANCHOR_NS: "${CLOCK_ANCHOR_NS}", EDGEFLY_CLOCK_BOOT_ID: "${ROBOT_BOOT_ID}"}
    command: [edgefly-state-publisher, --config, "${CFG}/state_publisher.yaml", --config, "${PROFILE_CFG}/state_publisher.yaml"]
    after: [discovery]
    ready: {delay_s: 0.5}
  - name: relay
    netns: ${NS_ROBOT}
    env: *robot_clock
    command: [edgefly-command-relay, --config, "${CFG}/command_relay.yaml", --config, "${PROFILE_CFG}/command_relay.yaml", --set, "${RELAY_EXTRA}"]
    after: [discovery]
    ready: {delay_s: 0.5}
  - name: recorder
    netns: ${NS_ROBOT}
    env: *robot_clock
    command: [edgefly-recorder, --config, "${CFG}/recorder.yaml", --config, "${PROFILE_CFG}/recorder.yaml", --set, "output_dir=${RUN_DIR}", --duration, "${DURATION}"]
    after: [vehicle, mpc, relay]
    ready: {delay_s: 0.5}
    role: primary
  - name: reference
    netns: ${NS_ROBOT}
    env: *robot_clock
    command: [edgefly-reference-generator, --config, "${CFG}/reference_generator.yaml", --config, "${PROFILE_CFG}/reference_generator.yaml", --set, "type=${TRAJECTORY}"]
    after: [recorder]
    ready: {delay_s: 0.3}

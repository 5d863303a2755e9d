# Realistic profile, relay: bringup/uav1/command_relay.yaml (loaded first) accepting older commands.
validation:
  # 160 ms each way puts a command ~330 ms after its odometry: the default 0.2 s would refuse every
  # command beyond ~100 ms each way, and the tolerance sweep would measure the failsafe, not the
  # controller. The failsafe timers (COAST after 50 ms without a fresh command) are unchanged.
  max_age_s: 0.5

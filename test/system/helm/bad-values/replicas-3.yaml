# expect: at '/mpc/replicas': value must be one of 1, 2
# Hot standby means exactly two replicas; three is rejected.
mpc:
  replicas: 3

# expect: at '/mpc/ownershipStrengths': items at 0 and 1 are equal
# Hot standby needs distinct ownership strengths, else the primary is arbitrary.
mpc:
  replicas: 2
  ownershipStrengths: [100, 100]

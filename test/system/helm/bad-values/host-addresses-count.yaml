# expect: discovery.hostAddresses has 1 entries but discovery.servers has 2
# One node address per discovery server, in order.
discovery:
  hostAddresses: [10.0.0.1]

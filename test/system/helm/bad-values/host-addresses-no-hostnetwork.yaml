# expect: discovery.hostAddresses is set but hostNetwork is false
# Node addresses only make sense with host networking.
hostNetwork: false
discovery:
  hostAddresses: [10.0.0.1, 10.0.0.2]

# Scenario "no-hostnetwork": pod networking; participants reach the discovery servers through
# their Services (fixed ports, DNS names), exposed as NodePorts with fixed numbers.
hostNetwork: false
discovery:
  service:
    type: NodePort
    nodePorts: [31811, 31812]

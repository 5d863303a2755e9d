# expect: discovery.service.nodePorts is set but discovery.service.type is ClusterIP
# NodePorts need a NodePort Service.
discovery:
  service:
    type: ClusterIP
    nodePorts: [31811, 31812]

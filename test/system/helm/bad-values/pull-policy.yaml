# expect: at '/image/pullPolicy': value must be one of
# Enum of Kubernetes pull policies.
image:
  pullPolicy: Sometimes

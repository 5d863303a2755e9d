# expect: image.tag=latest is not allowed: pin a version
# Deployments are pinned; :latest is an anti-pattern.
image:
  tag: latest

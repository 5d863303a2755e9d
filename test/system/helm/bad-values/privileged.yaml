# expect: at '/containerSecurityContext/privileged': value must be false
# Containers are never privileged.
containerSecurityContext:
  privileged: true
  allowPrivilegeEscalation: false
  readOnlyRootFilesystem: true

# expect: Deployment/* spec.template.spec.securityContext.fsGroupChangePolicyy unknown-field
# expect: Pod/* spec.securityContext.fsGroupChangePolicyy unknown-field
# A misspelled key in podSecurityContext (which values.schema.json checks only for non-root):
# accepted by helm, rejected in every pod by the API server.
podSecurityContext:
  fsGroupChangePolicyy: OnRootMismatch

# expect: security.enabled is true but security.existingSecret is empty
# Security on without material must explain how to create it.
security:
  existingSecret: ""

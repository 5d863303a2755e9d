# Scenario "security-off": DDS without authentication or encryption (trials only).
security:
  enabled: false

# expect: at '/security/discovery': value must be one of 'simple', 'server'
# Discovery with DDS Security is simple (multicast, the default) or server; nothing else.
security:
  discovery: client

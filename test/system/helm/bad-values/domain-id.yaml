# expect: at '/dds/domainId': maximum: got 300, want 232
# DDS domain ids stop at 232 (port arithmetic).
dds:
  domainId: 300

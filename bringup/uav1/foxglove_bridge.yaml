# Live view of the vehicle in Foxglove (docs/foxglove.md): every vehicle topic over the Foxglove
# WebSocket protocol, as cdr + ros2msg. In Foxglove: Open connection > Foxglove WebSocket >
# ws://127.0.0.1:8765, then load docs/foxglove-layout.json.
namespace: uav1
ws:
  address: 127.0.0.1                # this host only; 0.0.0.0 exposes the data to the network (no authentication)
  port: 8765
client:
  max_queued_messages: 1000         # a slow client loses its oldest messages beyond these (counted)
  max_queued_kib: 8192
  stall_timeout_s: 5
metrics:
  port: 9109

# Robot-side relay and failsafe. vehicle.* must cover the MPC's input bounds and match the URDF mass.
# All keys: edgefly-command-relay --print-keys
namespace: uav1
rate_hz: 100
vehicle:
  mass_kg: 1.5
metrics:
  port: 9104
validation:
  early_tolerance_s: 0.02           # the MPC's delay compensation may start a plan slightly in the future

# The robot side of a fleet: N simulated Fireflies, their relays and references in one process.
# Vehicle k flies the circle rotated by 2 pi (k-1)/N about its centre at altitude_m + (k-1) * 0.25 m.
# All keys: edgefly-fleet-sim --print-keys (the vehicle, relay and reference keys are those of
# edgefly-state-publisher, edgefly-command-relay and edgefly-reference-generator).
fleet:
  vehicles: 4                       # --vehicles N
  first_vehicle: 1
  namespace_prefix: uav
  altitude_step_m: 0.25
  phase_shift: true
urdf: ../../../bringup/urdf/firefly.urdf   # relative to this file (installed: --set urdf=<prefix>/share/edgefly/urdf/firefly.urdf)
odometry_rate_hz: 100
sim:
  rate_hz: 1000                     # RK4 + onboard attitude controller, 10 substeps per odometry period
  initial_p_W: [0.0, 0.0, 0.0]      # z: on the ground; x, y come from the trajectory and the phase
vehicle:
  mass_kg: 1.5                      # relay: thrust_n = thrust_mps2 * mass (the URDF's mass)
validation:
  early_tolerance_s: 0.02
type: circle
altitude_m: 1.5
centre_xy_m: [0.0, 0.0]
reference_rate_hz: 20                 # the 1.5 s preview covers the 1 s horizon; 20 Hz, as bringup/uav1 (DDS cost, docs/fleet.md)
stagger: true                       # spread the vehicles' ticks over the 10 ms period
output_dir: ""                      # --set output_dir=runs/fleet-x: <ns>/summary.json, fleet_sim.json
metrics:
  port: 0

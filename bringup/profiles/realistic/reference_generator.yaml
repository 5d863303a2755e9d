# Realistic profile, references: faster than bringup/uav1/reference_generator.yaml (loaded first), at
# speeds that need 15-25 degrees of tilt. Tilt = atan(|horizontal acceleration| / g), with the
# model's drag 0.19 1/s in the 3 m/s wind of this profile's state_publisher.yaml (docs/results.md).
circle:
  radius_m: 2.0
  period_s: 5.0                   # 2.51 m/s, 3.16 m/s^2 centripetal: 17.9 deg; with drag in the wind 15.0-21.0 deg
helix:
  radius_m: 2.0
  period_s: 5.0                   # as the circle, climbing 0.1 m/s
  z_start_m: 1.0
  z_end_m: 4.0
  duration_s: 30.0
figure8:
  amplitude_x_m: 2.0
  amplitude_y_m: 1.0
  period_s: 7.0                   # peak 2.54 m/s and 3.42 m/s^2: 19.2 deg; with drag in the wind up to 21.0 deg

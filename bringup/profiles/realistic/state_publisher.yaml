# Realistic profile, vehicle: the Firefly of bringup/uav1/state_publisher.yaml (loaded first) with a
# state estimate as noisy as a visual-inertial one and wind. Sources of the values: docs/results.md
# ("The realistic profile"); none was measured here.
ground_truth_topic: ground_truth/odometry  # the exact state, for the recorder's score; no controller reads it
sim:
  noise:
    # White Gaussian per 100 Hz sample. Typical figures for a visual-inertial odometry (VIO)
    # estimate on a small multirotor (centimetres in position, a few cm/s, about half a degree),
    # not one cited measurement; motion capture is far better in position (sub-millimetre), so this
    # is the VIO end. The same values as issue 17's first probe. A VIO's slow drift is not modelled.
    position_std_m: 0.02
    velocity_std_mps: 0.05
    attitude_std_rad: 0.01        # 0.57 degrees per axis
    rate_std_rad_s: 0.01          # MEMS-gyro order; the MPC's model does not read body rates
    seed: 2                       # scripts/bench-tolerance sets it per seed
  wind:
    # 3 m/s steady towards +x: Beaufort 2, "light breeze" (1.6-3.3 m/s).
    mean_W: [3.0, 0.0, 0.0]
    # Per axis. The MIL-F-8785C low-altitude turbulence model (recalled, no copy here) gives, for
    # 3 m/s at 6 m (20 ft), sigma_w = 0.1 * 3 = 0.3 m/s and at 2 m height sigma_u ~ 2 sigma_w
    # ~ 0.6 m/s with a length scale L_u ~ 15 m, i.e. ~3 s at 5 m/s of airspeed. These gusts are
    # stronger (1 m/s, vertical too) and faster (2 s): a harder case, issue 17's probe values.
    gust_std_mps: 1.0
    gust_time_constant_s: 2.0
    seed: 1                       # scripts/bench-tolerance sets it per seed

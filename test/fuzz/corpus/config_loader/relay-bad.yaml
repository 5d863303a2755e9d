failsafe.fresh_timeout_s=1.0
validation: {max_age_s: .nan, dt_min_s: 1, dt_max_s: 0.1}
vehicle: [1, 2

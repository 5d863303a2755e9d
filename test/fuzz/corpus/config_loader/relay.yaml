validation:
  max_age_s: 0.2
  early_tolerance_s: 0.02
failsafe:
  coast_max_s: 0.5
vehicle:
  mass_kg: 1.5
  thrust_max_mps2: 20

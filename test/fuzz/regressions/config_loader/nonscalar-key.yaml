vehicle:
  ? [mass_kg]
  : 1.5

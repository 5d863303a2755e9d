horizon_steps=50
dt_s: 0.02
solver: ceres
weights: {position: [1, 1, 2]}

# Realistic profile, recorder: score the tracking on the simulator's exact state, not on the noisy
# estimate the controllers see (with 2 cm of white noise per axis the estimate alone would add
# sqrt(3) x 2 cm = 3.5 cm RMS to every figure).
odometry_topic: ground_truth/odometry

# Offline tools that work on recorded runs (no DDS): edgefly-identify.
add_subdirectory(identify)

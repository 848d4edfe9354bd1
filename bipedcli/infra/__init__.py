"""Infrastructure, the bottom layer: errors, asset paths, build stamp, atomic outputs, locks, signals, the process pool. Imports nothing of bipedcli above it."""

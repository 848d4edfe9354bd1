"""The robot: the MJCF loaded and configured (boom, gains, contact), named accessors, the ground (terrain)."""

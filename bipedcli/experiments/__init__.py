"""Experiments on the simulation: a walk, the push sweep, the stability analyses (Floquet, PRC, GSN), the terrain table, the score against the paper."""

"""The closed loop in MuJoCo: robot + CPG + heel-strike detector + first step, in Python and in the C kernel (bit-identical)."""

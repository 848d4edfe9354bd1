"""bipedcli: learning biped locomotion from demonstration (Nakanishi et al. 2004)."""

import os as _os

# headless rendering for the filmstrip: must be set before mujoco is first imported
_os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"

"""The stumble's section of the config: the swing foot caught for a moment (the paper's future work names
perturbations such as stumbling). The paper runs no stumble, so every field is ours.

The stumble sweep shares the push sweep's phase grid, survival test, warm-up and conditions (``sweep.*``); this
section holds only what differs: the perturbation's length and the force range its search covers.
"""

from __future__ import annotations

from pydantic import Field, model_validator

from bipedcli.settings.base import Float, _Strict

_WHY = "the paper runs no stumble"


class StumbleConfig(_Strict):
    """A horizontal force against the walking direction on the swinging foot, for ``duration_s``."""

    duration_s: Float = Field(0.1, ge=0.005, le=1, description="how long the swing foot is held back (s)",
        json_schema_extra={"assumption": f"{_WHY}: the foot is held as long as the paper's push lasts (0.1 s; a "
                           "quarter of a 0.39 s step), so that the two compare force for force"})
    force_max_n: Float = Field(30.0, ge=0.1, le=500, description="largest stumble force tried (N)",
        json_schema_extra={"assumption": f"{_WHY}: the search's largest force, above the largest tolerated on the "
                           "default gait (21.6 N, just before a heel strike; the robot: 19.2 N)"})
    coarse_step_n: Float = Field(1.0, ge=0.01, description="coarse scan step before bisection (N)",
        json_schema_extra={"assumption": f"{_WHY}: the coarse scan's step (the push's is 2 N of 20 N)"})
    resolution_n: Float = Field(0.05, ge=0.001, description="bisection resolution (N)",
        json_schema_extra={"assumption": f"{_WHY}: the bisection's resolution (half the push's: the foot "
                           "tolerates less than the torso, down to 1 N)"})

    @model_validator(mode="after")
    def _search(self) -> "StumbleConfig":
        if self.force_max_n / self.coarse_step_n > 1000:
            raise ValueError("stumble.force_max_n / stumble.coarse_step_n must be at most 1000 coarse steps")
        if self.resolution_n > self.coarse_step_n:
            raise ValueError("stumble.resolution_n must not exceed stumble.coarse_step_n")
        return self

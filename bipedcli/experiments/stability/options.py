"""Settings of `biped analyze`, the return map's coordinates and the two conditions (with and without phase resetting)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from bipedcli.infra.errors import BipedError
from bipedcli.robot.description import default_description
from bipedcli.robot.model import describe_config
from bipedcli.settings.config import Config, parse_override
from bipedcli.settings.base import Bool, Float, Int
from bipedcli.sim.records import CONDITIONS, TrialCondition

TWO_PI = 2.0 * math.pi
DETECTION_LAG_STEPS = 1.5  # touchdown to heel strike: half a step to the grid point, then the sensor's step


class AnalyzeConfig(BaseModel):
    """Settings of ``biped analyze`` (CLI options, or ``--set analyze.KEY=VALUE``)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, validate_assignment=True)

    eps: Float = Field(1e-6, ge=1e-9, le=1e-2, description="finite-difference step, relative to max(|x_i|, 1)")
    eps2: Float | None = Field(None, ge=1e-10, le=1e-2, description="the second step for the check; null = eps / 10")
    check_eps2: Bool = Field(True, description="also the Jacobian at eps2 (a check of the finite-difference step; "
                             "off in reproduce --quick: half the Jacobian's strides)")
    section_delay_s: Float = Field(0.05, ge=0.005, le=0.2, description="the section: this long after a left heel "
                                   "strike (after the impact)")
    newton_tol: Float = Field(1e-10, ge=1e-14, le=1e-3, description="fixed point: max |P(x) - x| / max(|x|, 1)")
    newton_max_iter: Int = Field(12, ge=0, le=100, description="Newton iterations at most")
    selfcheck_strides: Int = Field(5, ge=1, le=50, description="strides of the linear-prediction check")
    selfcheck_max_error: Float = Field(0.5, ge=0.01, le=10, description="the self-check fails the analysis "
                                       "above this relative error: the Jacobian does not predict the map")
    eps_max_rel_diff: Float = Field(0.05, ge=0.0, le=10, description="no multipliers are claimed when max |lambda| "
                                    "at eps and at eps2 differ by more than this (relative): the map is not smooth "
                                    "at those scales")
    selfcheck_size: Float = Field(1e-5, ge=1e-9, le=1e-2, description="size of its random perturbation (relative)")
    seed: Int = Field(0, ge=0, description="seed of the self-check's perturbation")
    prc_strides: Int = Field(20, ge=4, le=500, description="PRC and GSN: strides simulated from the fork's start "
                             "(the asymptotic phase shift is extrapolated from the last ones)")
    prc_half_push: Bool = Field(True, description="PRC and GSN: also the push of half the force (their linearity "
                                "check; off in reproduce --quick: half the forks)")
    prc_force_fraction: Float = Field(0.1, ge=1e-3, le=1, description="PRC push: this fraction of the smallest "
                                      "tolerated push of a sweep (--sweep)")
    prc_default_force_n: Float = Field(0.5, ge=0.01, le=100, description="PRC push without a sweep result (N)")
    prc_force_n: Float | None = Field(None, ge=0.01, le=100, description="PRC push force (N); null = from the sweep "
                                      "or the default")
    prc_duration_s: Float | None = Field(None, ge=0.01, le=2, description="PRC push duration; null = sweep.push_duration_s")
    prc_phase_step_rad: Float | None = Field(None, ge=0.01, le=3.2, description="PRC phase grid; null = "
                                             "sweep.phase_step_rad")
    walk_check_starts: Int = Field(16, ge=3, le=64, description="the walk check (floquet.json walk_decay): the "
                                   "push's deviation averaged over this many starts along the converged walk (one "
                                   "walk's deviation is one sample of its grid noise; fewer starts: a larger standard "
                                   "error, said in decay_se and resolved; 4 in reproduce --quick)")

    @property
    def eps_second(self) -> float:
        return self.eps2 if self.eps2 is not None else self.eps / 10.0


def parse_analyze_sets(items: list[str] | None) -> tuple[list[str], dict]:
    """Split ``--set`` items into the config's and ours (``analyze.KEY=VALUE``, read as YAML)."""

    rest, ours = [], {}
    for item in items or []:
        if item.strip().startswith("analyze."):
            key, value = parse_override(item)
            ours[key.split(".", 1)[1]] = value
        else:
            rest.append(item)
    return rest, ours


def analyze_config(values: dict) -> AnalyzeConfig:
    try:
        return AnalyzeConfig(**values)
    except ValidationError as err:
        e = err.errors()[0]
        loc = ".".join(str(x) for x in e.get("loc", ()))
        raise BipedError(f"analyze.{loc}: {e.get('msg')}") from None


# --------------------------------------------------------------------------- coordinates
def coordinates(phase_reset: bool, adaptation: bool, joints=None) -> list[str]:
    """Names of the return map's coordinates for a condition (``joints``: the robot's joint labels, default
    the bundled robot's)."""
    JOINTS = joints or default_description().labels
    names = ["torso_z", "torso_pitch"] + [f"q_{j}" for j in JOINTS]
    names += ["torso_vx", "torso_vz", "torso_vpitch"] + [f"dq_{j}" for j in JOINTS]
    names += [f"phi_{j}-phi_ref" for j in JOINTS]
    if not phase_reset:
        names.append("phi_ref")
    if adaptation:
        names.append("omega_ref")
    names.append("r")
    names += [f"dmp_y_{j}" for j in JOINTS] + [f"dmp_z_{j}" for j in JOINTS]
    return names


def left_out(phase_reset: bool, adaptation: bool, joints=None) -> dict[str, str]:
    """The coordinates not in the map, and why."""
    JOINTS = joints or default_description().labels
    out = {"torso_x": "horizontal position: the gait is invariant to it"}
    if phase_reset:
        out["phi_ref"] = "fixed by the reset at the heel strike (phi_robot + alpha)"
    if not adaptation:
        out["omega_ref"] = "a constant without frequency adaptation"
    out.update({f"omega_{j}": "= omega_ref (set at every heel strike)" for j in JOINTS})
    out.update({f"dmp_yd_{j}": "an output of the DMP, recomputed every step" for j in JOINTS})
    out["time"] = "the section's coordinate: the state is taken a fixed delay after the heel strike"
    return out


@dataclass(frozen=True)
class Condition(TrialCondition):
    """A sweep condition (``sim.records.TrialCondition``: its name, resetting, adaptation; ``apply``) as the
    stride map takes it: the coordinates it keeps (``names``) and leaves out, and why."""

    note: str = ""
    joints: tuple = ()  # the robot's joint labels (robot.description); () = the bundled robot's

    @classmethod
    def of(cls, name: str, cfg: Config | None = None) -> "Condition":
        """As in the sweep: "phase_reset" = phase resetting and frequency adaptation on, "no_phase_reset"
        = both off. With an annealed adaptation gain (``cpg.anneal``, K = K0 / n, nearly 0 after the
        warm-up) omega_ref drifts too slowly for a periodic orbit: it is frozen (adaptation off)."""
        if name not in CONDITIONS:
            raise ValueError(name)
        on = TrialCondition.named(name).phase_reset
        joints = describe_config(cfg.robot).labels if cfg is not None else ()
        if on and cfg is not None and cfg.cpg.anneal:
            return cls(name, True, False, "frequency adaptation annealed (K = K0 / n): omega_ref frozen at the "
                                          "warm-up's value (its multiplier would be 1 - O(K))", joints)
        return cls(name, on, on, joints=joints)

    @property
    def names(self) -> list[str]:
        return coordinates(self.phase_reset, self.adaptation, self.joints)

    @property
    def left_out(self) -> dict[str, str]:
        out = left_out(self.phase_reset, self.adaptation, self.joints)
        if self.note and "omega_ref" in out:
            out["omega_ref"] = self.note
        return out


def _cond(c) -> Condition:
    return c if isinstance(c, Condition) else Condition.of(c)

"""The weight file: versioned JSON, validated on load, enough to regenerate every trajectory."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from bipedcli.core.dmp import RhythmicDMP
from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import check_input, read_text
from bipedcli.settings.base import Float, Int
from bipedcli.settings.config import clip

FORMAT = "bipedcli.weights"
VERSION = 1


class JointPrimitive(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    y_m: Float = Field(description="offset of the learned cycle (rad), eq 4")
    weights: list[tuple[Float, Float]] = Field(description="w_k of eq 6, one [cos, sin] pair per kernel")
    fit_nrmse: Float
    demo_cycle: list[Float] = Field(description="the demo's mean cycle (rad) on cycle_phase")
    dmp_cycle: list[Float] = Field(description="the DMP's reproduction (rad) on cycle_phase")


class WeightFile(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    format: Literal["bipedcli.weights"] = FORMAT
    version: Int
    period_s: Float = Field(gt=0)
    frequency_hz: Float = Field(gt=0)
    omega_rad_s: Float = Field(gt=0, description="2 pi / period")
    phase_zero: str = "heel strike of the demonstrated leg"
    heel_strike_source: str
    alpha_z: Float = Field(gt=0)
    beta_z: Float = Field(gt=0)
    mu: Float = Field(gt=0)
    r_learn: Float = Field(1.0, gt=0, description="amplitude r the weights were learned at")
    centres: list[Float]
    widths: list[Float]
    cycle_phase: list[Float]
    joints: dict[Literal["hip", "knee", "ankle"], JointPrimitive] = Field(
        description="one primitive per joint kind of the demonstrated leg: hip and knee always, ankle when the "
        "demonstration had one (a robot without ankles ignores it)")
    provenance: dict

    @model_validator(mode="after")
    def _consistent(self) -> "WeightFile":
        if self.version != VERSION:
            raise ValueError(f"weight file version {self.version} is not supported (this bipedcli reads version {VERSION})")
        k = len(self.centres)
        if k == 0 or len(self.widths) != k:
            raise ValueError("centres and widths must be non-empty and of equal length")
        if not {"hip", "knee"} <= set(self.joints):
            raise ValueError("joints must hold 'hip' and 'knee' (and optionally 'ankle')")
        for name, j in self.joints.items():
            if len(j.weights) != k:
                raise ValueError(f"joint {name} has {len(j.weights)} weight pairs for {k} kernels")
            if len(j.demo_cycle) != len(self.cycle_phase) or len(j.dmp_cycle) != len(self.cycle_phase):
                raise ValueError(f"joint {name}: cycles and cycle_phase differ in length")
        return self

    def primitive(self, joint: str) -> RhythmicDMP:
        j = self.joints[joint]
        return RhythmicDMP(weights=np.array(j.weights, float), centres=np.array(self.centres),
                           widths=np.array(self.widths), alpha_z=self.alpha_z, beta_z=self.beta_z,
                           y_m=j.y_m, mu=self.mu)


def load_weights(path: str | Path) -> WeightFile:
    path = Path(path)
    check_input(path, "weight file")
    try:
        raw = json.loads(read_text(path))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise BipedError(f"weight file {path} is corrupt (not JSON: {exc.msg if hasattr(exc, 'msg') else exc})") from None
    if not isinstance(raw, dict) or raw.get("format") != FORMAT:
        raise BipedError(f"{path} is not a bipedcli weight file")
    if raw.get("version") != VERSION:
        raise BipedError(f"weight file {path} has version {raw.get('version')!r}; this bipedcli reads version {VERSION}")
    try:
        return WeightFile.model_validate(raw)
    except ValidationError as err:
        e = err.errors()[0]
        loc = ".".join(str(p) for p in e["loc"])
        raise BipedError(clip(f"weight file {path} is invalid: {loc + ': ' if loc else ''}{e['msg']}")) from None

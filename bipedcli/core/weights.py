"""The weight file: versioned JSON, validated on load, enough to regenerate every trajectory."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from bipedcli.core.dmp import RhythmicDMP
from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import check_input, read_text
from bipedcli.settings.base import Float, Int
from bipedcli.settings.config import DMPConfig, clip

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


#: a weight file of the most kernels the config allows (dmp.n_kernels <= 500) and three joints: a few hundred KB
MAX_BYTES = 4 * 1024 * 1024
#: the most points of a weight file's cycles (learn writes 101)
MAX_CYCLE_POINTS = 10000


def max_kernels() -> int:
    """The most kernels a weight file may have: the config's bound on dmp.n_kernels."""
    return next(int(m.le) for m in DMPConfig.model_fields["n_kernels"].metadata if getattr(m, "le", None))


def check_sizes(raw: dict, path: Path) -> None:
    """Refuse, before anything is validated or built, a weight file with more kernels than the config allows
    (``max_kernels``) or cycles of more than MAX_CYCLE_POINTS points."""
    limit = max_kernels()
    lists = [("centres", raw.get("centres"), limit), ("widths", raw.get("widths"), limit),
             ("cycle_phase", raw.get("cycle_phase"), MAX_CYCLE_POINTS)]
    joints = raw.get("joints") if isinstance(raw.get("joints"), dict) else {}
    for name, j in joints.items():
        if isinstance(j, dict):
            lists += [(f"joints.{name}.weights", j.get("weights"), limit),
                      (f"joints.{name}.demo_cycle", j.get("demo_cycle"), MAX_CYCLE_POINTS),
                      (f"joints.{name}.dmp_cycle", j.get("dmp_cycle"), MAX_CYCLE_POINTS)]
    for key, value, most in lists:
        if isinstance(value, list) and len(value) > most:
            what = "kernels (dmp.n_kernels is at most" if most == limit else "points (at most"
            raise BipedError(f"weight file {path}: {key} has {len(value):,} {what} {most:,})")
    for key in ("alpha_z", "beta_z", "mu"):  # within the bounds the config has for them (dmp.alpha_z, ...)
        value = raw.get(key)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            try:
                DMPConfig.model_validate({key: value})
            except ValidationError as err:
                raise BipedError(clip(f"weight file {path}: {key} {value!r} is outside the config's bounds for "
                                      f"dmp.{key}: {err.errors()[0]['msg']}")) from None


def load_weights(path: str | Path) -> WeightFile:
    path = Path(path)
    check_input(path, "weight file")
    size = os.stat(path).st_size
    if size > MAX_BYTES:
        raise BipedError(f"weight file {path} is {size:,} bytes; at most {MAX_BYTES // (1024 * 1024)} MiB are read "
                         f"(one of {max_kernels()} kernels, the most dmp.n_kernels allows, is a few hundred KB)")
    try:
        raw = json.loads(read_text(path))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise BipedError(f"weight file {path} is corrupt (not JSON: {exc.msg if hasattr(exc, 'msg') else exc})") from None
    if not isinstance(raw, dict) or raw.get("format") != FORMAT:
        raise BipedError(f"{path} is not a bipedcli weight file")
    if raw.get("version") != VERSION:
        raise BipedError(f"weight file {path} has version {raw.get('version')!r}; this bipedcli reads version {VERSION}")
    check_sizes(raw, path)
    try:
        return WeightFile.model_validate(raw)
    except ValidationError as err:
        e = err.errors()[0]
        loc = ".".join(str(p) for p in e["loc"])
        raise BipedError(clip(f"weight file {path} is invalid: {loc + ': ' if loc else ''}{e['msg']}")) from None

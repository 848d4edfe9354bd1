"""Every configuration of every stage, as strict pydantic models, in one place.

The defaults are the paper's values where the paper gives one; where it is
silent the default is our choice and the field's description says so.
A config file is YAML with one section per model below; ``--set a.b=value``
overrides one key (the value is parsed as YAML: ``--set dmp.n_kernels=40``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from .errors import BipedError


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_assignment=True)


# --------------------------------------------------------------------------- demonstration
class AngleColumns(_Strict):
    """Column names and signs of a joint-angle table (flexion positive after the sign)."""

    time_column: str
    hip_column: str
    knee_column: str
    hip_sign: Literal[-1, 1] = 1
    knee_sign: Literal[-1, 1] = 1
    units: Literal["deg", "rad"] = "deg"


class MarkerColumns(_Strict):
    """Sagittal marker table (e.g. Moore et al. 2015): X forward, Y up, one column per coordinate.

    Segment angle phi = atan2(dx, -dy) of the proximal-to-distal vector; hip flexion =
    phi(thigh) - phi(trunk), knee flexion = phi(thigh) - phi(shank).
    """

    time_column: str = "TimeStamp"
    x_suffix: str = ".PosX"
    y_suffix: str = ".PosY"
    trunk: str = Field("RSHO", description="marker at the top of the trunk (shoulder)")
    hip: str = Field("RGTRO", description="hip joint marker (greater trochanter)")
    knee: str = Field("RLEK", description="knee joint marker (lateral epicondyle)")
    ankle: str = Field("RLM", description="ankle marker (lateral malleolus)")
    heel: str | None = Field("RHEE", description="heel marker, for kinematic heel strikes (optional)")
    vertical_force: str | None = Field("FP2.ForY", description="force-plate vertical force under the same leg (optional)")
    force_threshold: float = Field(0.1, gt=0, lt=1, description="heel strike when the force rises through this fraction of its peak")


class DemoConfig(_Strict):
    path: str | None = Field(None, description="demonstration file; null = the bundled Moore et al. (2015) subject-7 recording")
    format: Literal["auto", "csv", "mot", "markers"] = "auto"
    csv: AngleColumns = AngleColumns(time_column="time_s", hip_column="hip_flexion_deg", knee_column="knee_flexion_deg")
    mot: AngleColumns = AngleColumns(time_column="time", hip_column="hip_flexion_r", knee_column="knee_angle_r", knee_sign=-1)
    markers: MarkerColumns = MarkerColumns()
    resample_hz: float | None = Field(None, gt=0, le=10000, description="uniform resampling rate; null = the file's median rate")
    max_gap_s: float = Field(0.1, ge=0, le=2, description="NaN gaps up to this long are interpolated; longer ones are refused")
    lowpass_hz: float | None = Field(6.0, gt=0, description="zero-phase Butterworth low-pass cut-off; null = off (our choice: 6 Hz)")
    min_cycles: float = Field(2.0, ge=1.0, description="refuse recordings with fewer gait cycles than this")
    heel_strike: Literal["auto", "force", "heel_marker", "kinematic"] = Field(
        "auto", description="where phase 0 comes from: force plate, heel marker (Zeni et al. 2008) or joint angles; auto = best available")


class PeriodConfig(_Strict):
    min_period_s: float = Field(0.4, gt=0, description="shortest gait cycle considered")
    max_period_s: float = Field(3.0, gt=0, description="longest gait cycle considered")
    zero_pad: int = Field(64, ge=1, le=4096, description="FFT length = this many times the record length (power of two)")
    n_harmonics: int = Field(6, ge=1, le=30, description="harmonics in the least-squares refinement")
    report: Literal["harmonic_fit", "fft", "autocorrelation"] = Field(
        "harmonic_fit", description="which estimate is reported: harmonic_fit refines the FFT and autocorrelation peaks by least squares")

    @model_validator(mode="after")
    def _range(self) -> "PeriodConfig":
        if self.min_period_s >= self.max_period_s:
            raise ValueError("period.min_period_s must be below period.max_period_s")
        return self


class DMPConfig(_Strict):
    n_kernels: int = Field(30, ge=3, le=500, description="Gaussian kernels over the phase (eq 7); paper: not given")
    alpha_z: float = Field(25.0, gt=0, description="eq 4 time constant; paper: not given (25, Ijspeert et al.)")
    beta_z: float = Field(6.25, gt=0, description="eq 4 time constant; paper: not given (alpha_z/4, critical damping)")
    mu: float = Field(1.0, gt=0, description="eq 2 amplitude convergence rate; paper: not given")
    overlap: float = Field(0.5, gt=0, lt=1, description="kernel value half-way between two centres (sets h_k)")
    cycle_harmonics: int = Field(10, ge=1, le=50, description="Fourier harmonics of the mean demo cycle (periodic derivatives)")


class LWRConfig(_Strict):
    method: Literal["batch", "incremental"] = "batch"
    forgetting: float = Field(1.0, gt=0, le=1, description="lambda of eq 9 (incremental only)")
    epochs: int = Field(20, ge=1, le=10000, description="passes over the demo cycle (incremental only)")
    p0: float = Field(1e6, gt=0, description="initial P_k = p0 * I (incremental only)")
    samples: int = Field(400, ge=20, le=100000, description="samples of the demo cycle the regression sees")


class Config(_Strict):
    """The whole pipeline's configuration (one YAML file, one section per stage)."""

    seed: int = Field(0, ge=0, description="random seed (perturbations, sweeps)")
    demo: DemoConfig = DemoConfig()
    period: PeriodConfig = PeriodConfig()
    dmp: DMPConfig = DMPConfig()
    lwr: LWRConfig = LWRConfig()


# --------------------------------------------------------------------------- loading
def _set_dotted(tree: dict[str, Any], dotted: str, value: Any) -> None:
    keys = dotted.split(".")
    node = tree
    for k in keys[:-1]:
        nxt = node.setdefault(k, {})
        if not isinstance(nxt, dict):
            raise BipedError(f"--set {dotted}: '{k}' is not a section")
        node = nxt
    node[keys[-1]] = value


def parse_override(item: str) -> tuple[str, Any]:
    """``"a.b=value"`` -> ``("a.b", yaml-parsed value)``."""
    if "=" not in item:
        raise BipedError(f"--set expects key=value, got '{item}'")
    key, raw = item.split("=", 1)
    key = key.strip()
    if not key:
        raise BipedError(f"--set expects key=value, got '{item}'")
    try:
        value = yaml.safe_load(raw) if raw.strip() else None
    except yaml.YAMLError:
        value = raw
    return key, value


def format_validation_error(err: ValidationError) -> str:
    """One line naming the first bad key and why."""
    e = err.errors()[0]
    loc = ".".join(str(p) for p in e["loc"]) or "config"
    if e["type"] == "extra_forbidden":
        return f"unknown config key '{loc}'"
    msg = e["msg"]
    if "input" in e and e["type"] != "missing" and not isinstance(e["input"], dict):
        return f"config key '{loc}': {msg} (got {e['input']!r})"
    return f"config key '{loc}': {msg}"


def load_config(path: str | Path | None = None, overrides: list[str] | None = None) -> Config:
    """Read a YAML config (or the bundled default), apply ``--set`` overrides, validate."""
    from .paths import DEFAULT_CONFIG

    src = Path(path) if path is not None else DEFAULT_CONFIG
    tree: dict[str, Any] = {}
    if path is not None or src.is_file():
        if not src.is_file():
            raise BipedError(f"config file not found: {src}")
        try:
            loaded = yaml.safe_load(src.read_text())
        except (yaml.YAMLError, UnicodeDecodeError) as exc:
            raise BipedError(f"config file {src} is not valid YAML: {str(exc).splitlines()[0]}") from None
        if loaded is None:
            loaded = {}
        if not isinstance(loaded, dict):
            raise BipedError(f"config file {src} must hold a mapping of sections")
        tree = loaded
    for item in overrides or []:
        key, value = parse_override(item)
        _set_dotted(tree, key, value)
    try:
        return Config.model_validate(tree)
    except ValidationError as err:
        raise BipedError(format_validation_error(err)) from None


def config_to_yaml(cfg: BaseModel) -> str:
    return yaml.safe_dump(cfg.model_dump(mode="json"), sort_keys=False)

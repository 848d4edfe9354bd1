"""Every configuration of every stage, as strict pydantic models, in one place.

The defaults are the paper's values where the paper gives one; where it is
silent the default is our choice and the field's description says so.
A config file is YAML with one section per model below; ``--set a.b=value``
overrides one key (the value is parsed as YAML: ``--set dmp.n_kernels=40``).
"""

from __future__ import annotations

import difflib
import os
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import (
    BaseModel,
    Field,
    ValidationError,
    model_validator,
)

from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import check_input, read_text, shown
from bipedcli.infra.paths import CONFIGS, DEFAULT_CONFIG
from bipedcli.settings.base import Bool, Float, Int, _Strict
from bipedcli.settings.robot_section import (
    PDConfig,
    RobotConfig,
)


# --------------------------------------------------------------------------- demonstration
class AngleColumns(_Strict):
    """Column names and signs of a joint-angle table (flexion, ankle dorsiflexion, positive after the sign)."""

    time_column: str
    hip_column: str
    knee_column: str
    hip_sign: Literal[-1, 1] = 1
    knee_sign: Literal[-1, 1] = 1
    ankle_column: str | list[str] | None = Field(None, description="ankle dorsiflexion column (optional): a name, or "
        "names tried in order; the first present is read, none present = no ankle (hip and knee only); null = never")
    ankle_sign: Literal[-1, 1] = Field(1, description="sign that makes the ankle column dorsiflexion positive")
    units: Literal["deg", "rad"] = "deg"


class MarkerColumns(_Strict):
    """Sagittal marker table (e.g. Moore et al. 2015): X forward, Y up, one column per coordinate.

    Segment angle phi = atan2(dx, -dy) of the proximal-to-distal vector; hip flexion =
    phi(thigh) - phi(trunk), knee flexion = phi(thigh) - phi(shank), ankle = phi(heel -> toe) - phi(shank) - pi/2.
    """

    time_column: str = "TimeStamp"
    x_suffix: str = ".PosX"
    y_suffix: str = ".PosY"
    trunk: str = Field("RSHO", description="marker at the top of the trunk (shoulder)")
    hip: str = Field("RGTRO", description="hip joint marker (greater trochanter)")
    knee: str = Field("RLEK", description="knee joint marker (lateral epicondyle)")
    ankle: str = Field("RLM", description="ankle marker (lateral malleolus)")
    heel: str | None = Field("RHEE", description="heel marker, for kinematic heel strikes (optional)")
    toe: str | None = Field("RMT5", description="toe marker (5th metatarsal): with the heel marker, the foot heel -> toe "
                            "and the ankle angle (0 = foot perpendicular to the shank, dorsiflexion positive); absent or null = no ankle")
    vertical_force: str | None = Field("FP2.ForY", description="force-plate vertical force under the same leg (optional)")
    force_threshold: Float = Field(0.1, ge=0.01, lt=1, description="heel strike when the force rises through this fraction of its peak")


Axis = Literal["x", "-x", "y", "-y", "z", "-z"]


class C3DConfig(_Strict):
    """How a C3D file's 3-D points map onto the sagittal plane (marker names come from ``demo.markers``)."""

    forward_axis: Axis = Field("x", description="the lab axis the subject walks along (sagittal forward)")
    vertical_axis: Axis = Field("z", description="the lab's up axis")
    vertical_force: str | None = Field(None, description="analog channel of the vertical force under the demonstrated "
                                       "leg (resampled to the point rate; its sign is normalised so that the load is positive, force plates often give -Fz); null = none (then C3D events 'Foot Strike' "
                                       "of demo.c3d.side, else the kinematic rule)")
    side: Literal["Right", "Left"] = Field("Right", description="the demonstrated leg, for C3D EVENT contexts")

    @model_validator(mode="after")
    def _axes(self) -> "C3DConfig":
        if self.forward_axis.lstrip("-") == self.vertical_axis.lstrip("-"):
            raise ValueError("demo.c3d.forward_axis and vertical_axis must be different axes")
        return self


class TRCConfig(_Strict):
    """How a .trc marker file's 3-D points map onto the sagittal plane (marker names come from ``demo.markers``)."""

    forward_axis: Axis = Field("x", description="the lab axis the subject walks along (OpenSim: x)")
    vertical_axis: Axis = Field("y", description="the lab's up axis (OpenSim: y)")

    @model_validator(mode="after")
    def _axes(self) -> "TRCConfig":
        if self.forward_axis.lstrip("-") == self.vertical_axis.lstrip("-"):
            raise ValueError("demo.trc.forward_axis and vertical_axis must be different axes")
        return self


class DemoConfig(_Strict):
    path: str | None = Field(None, description="demonstration file; null = the bundled Moore et al. (2015) subject-7 recording",
        json_schema_extra={"assumption": "the paper's recording (a 29-year-old male, its Ref. 35) is not available: the bundled Moore et al. (2015) subject 7 stands in"})
    format: Literal["auto", "csv", "mot", "markers", "c3d", "trc"] = "auto"
    csv: AngleColumns = AngleColumns(time_column="time_s", hip_column="hip_flexion_deg", knee_column="knee_flexion_deg", ankle_column=["ankle_dorsiflexion_deg", "ankle_flexion_deg"])
    mot: AngleColumns = AngleColumns(time_column="time", hip_column="hip_flexion_r", knee_column="knee_angle_r", knee_sign=-1, ankle_column="ankle_angle_r")  # OpenSim: ankle dorsiflexion positive
    markers: MarkerColumns = MarkerColumns()
    c3d: C3DConfig = C3DConfig()
    trc: TRCConfig = TRCConfig()
    resample_hz: Float | None = Field(None, ge=1, le=10000, description="uniform resampling rate; null = the file's median rate")
    max_gap_s: Float = Field(0.1, ge=0, le=2, description="NaN gaps up to this long are interpolated; longer ones are refused")
    lowpass_hz: Float | None = Field(6.0, le=1000, ge=0.1, description="zero-phase Butterworth low-pass cut-off; null = off (our choice: 6 Hz)",
        json_schema_extra={"assumption": "the paper does not say how (or whether) its motion capture was filtered"})
    min_cycles: Float = Field(2.0, le=1000, ge=1.0, description="refuse recordings with fewer gait cycles than this")
    heel_strike: Literal["auto", "force", "events", "heel_marker", "kinematic"] = Field(
        "auto", description="where phase 0 comes from: force plate, C3D 'Foot Strike' events, heel marker (Zeni et al. "
        "2008) or joint angles; auto = the first available in that order",
        json_schema_extra={"assumption": "the paper puts phase 0 at heel strike but does not say how the demonstration's heel strikes were found"})
    kinematic_delay_cycle: Float = Field(
        0.048, ge=-0.2, le=0.2, description="kinematic heel strikes (heel marker or angles) are moved this fraction of a "
        "cycle later: on the bundled recording, the only one here with both, they precede the force-plate strikes by "
        "0.057 s = 4.8% of the cycle (our calibration; 0 = the raw kinematic rule)",
        json_schema_extra={"assumption": "our calibration of kinematic heel strikes against the bundled force plate; the paper has none"})


class PeriodConfig(_Strict):
    min_period_s: Float = Field(0.4, ge=0.05, le=30, description="shortest gait cycle considered (s)",
        json_schema_extra={"assumption": "the paper does not give the range searched for the gait period"})
    max_period_s: Float = Field(3.0, gt=0.05, le=30, description="longest gait cycle considered (s)",
        json_schema_extra={"assumption": "the paper does not give the range searched for the gait period"})
    zero_pad: Int = Field(64, ge=1, le=4096, description="FFT length = this many times the record length (power of two)",
        json_schema_extra={"assumption": "the paper does not give its FFT length"})
    n_harmonics: Int = Field(6, ge=1, le=30, description="harmonics in the least-squares refinement",
        json_schema_extra={"assumption": "the paper names FFT and autocorrelation only; the harmonic least-squares refinement is ours"})
    report: Literal["harmonic_fit", "fft", "autocorrelation"] = Field(
        "harmonic_fit", description="which estimate is reported: harmonic_fit refines the FFT and autocorrelation peaks by least squares",
        json_schema_extra={"assumption": "the paper does not say how its FFT and autocorrelation estimates were combined into one period"})

    @model_validator(mode="after")
    def _range(self) -> "PeriodConfig":
        if self.min_period_s >= self.max_period_s:
            raise ValueError("period.min_period_s must be below period.max_period_s")
        return self


class DMPConfig(_Strict):
    n_kernels: Int = Field(30, ge=3, le=500, description="Gaussian kernels over the phase (eq 7); paper: not given",
        json_schema_extra={"assumption": "the paper does not give the number of kernels of eq 7"})
    alpha_z: Float = Field(25.0, le=1000, ge=0.01, description="eq 4 time constant; paper: not given (25, Ijspeert et al.)",
        json_schema_extra={"assumption": "the paper does not give alpha_z of eq 4 (ours: the value of Ijspeert et al.)"})
    beta_z: Float = Field(6.25, le=1000, ge=0.01, description="eq 4 time constant; paper: not given (alpha_z/4, critical damping)",
        json_schema_extra={"assumption": "the paper does not give beta_z of eq 4 (ours: alpha_z / 4, critically damped)"})
    mu: Float = Field(1.0, le=100, ge=0.01, description="eq 2 amplitude convergence rate; paper: not given",
        json_schema_extra={"assumption": "the paper does not give the amplitude convergence rate mu of eq 2"})
    overlap: Float = Field(0.5, ge=0.01, lt=1, description="kernel value half-way between two centres (sets h_k)",
        json_schema_extra={"assumption": "the paper does not give the kernel widths h_k of eq 7 (ours: set by how much neighbours overlap)"})
    cycle_harmonics: Int = Field(10, ge=1, le=50, description="Fourier harmonics of the mean demo cycle (periodic derivatives)",
        json_schema_extra={"assumption": "the paper does not say how the demonstration's derivatives for f_target (eq 8) were obtained"})


class LWRConfig(_Strict):
    method: Literal["batch", "incremental"] = Field(
        "batch", description="batch weighted least squares, or the incremental update of eq 9",
        json_schema_extra={"assumption": "the paper learns incrementally (eq 9); batch least squares gives the same "
                           "weights for lambda = 1 (tested) and is our default"})
    forgetting: Float = Field(1.0, ge=0.1, le=1, description="lambda of eq 9 (incremental only)",
        json_schema_extra={"assumption": "the paper does not give the forgetting factor lambda of eq 9"})
    epochs: Int = Field(20, ge=1, le=10000, description="passes over the demo cycle (incremental only)",
        json_schema_extra={"assumption": "the paper does not say how often the incremental regression saw the demonstration"})
    p0: Float = Field(1e6, le=1e12, ge=1e-6, description="initial P_k = p0 * I (incremental only)",
        json_schema_extra={"assumption": "the paper does not give the initial P_k of eq 9"})
    samples: Int = Field(400, ge=20, le=100000, description="samples of the demo cycle the regression sees",
        json_schema_extra={"assumption": "the paper does not say how densely the demonstration cycle was sampled for the regression"})


# --------------------------------------------------------------------------- robot, CPG, walk
class CPGConfig(_Strict):
    omega0_rad_s: Float = Field(4.83, ge=0.1, le=50, description="initial CPG frequency (paper: 4.83 rad/s, period 1.3 s)",
        json_schema_extra={"paper": "Sec. 5: the initial CPG frequency", "paper_value": "OMEGA0_RAD_S"})
    adaptation: Bool = Field(True, description="frequency adaptation of eq 18-19",
        json_schema_extra={"paper": "Sec. 4.2: frequency adaptation at heel strike (eq 18-19)"})
    adaptation_gain: Float = Field(0.5, ge=0, le=1, description="K of eq 18 (paper: 0.2, 0.5, 0.8)",
        json_schema_extra={"paper": "Sec. 5, Fig. 5: the adaptation gain K of eq 18", "paper_value": "ADAPTATION_GAINS"})
    anneal: Bool = Field(False, description="K = anneal_k0 / n (the paper's experiment) instead of a constant K",
        json_schema_extra={"paper": "Sec. 5 keeps K constant; the annealed K = K0 / n is the experiment's (Sec. 6)"})
    anneal_k0: Float = Field(0.05, ge=1e-4, le=1, description="K0 of the annealed gain (paper: 0.05)",
        json_schema_extra={"paper": "Sec. 6: K0 of the annealed gain", "paper_value": "EXPERIMENT_K0"})
    phase_reset: Bool = Field(True, description="phase resetting at heel strike (eq 17)",
        json_schema_extra={"paper": "Sec. 4.2: phase resetting at heel strike (eq 17)"})
    reset_offset_rad: Float = Field(0.0, ge=-3.15, le=3.15, description="alpha of eq 20: phi_ref <- phi_robot + alpha "
                                    "(paper's simulation: eq 17, no offset; its real robot: 0.8, configs/experiment.yaml)",
        json_schema_extra={"paper": "Sec. 4.2, eq 17: the simulation resets phi_ref to phi_robot without offset (alpha = 0.8 of eq 20 is the real robot's)",
                           "paper_value": "SIMULATION_RESET_OFFSET_RAD"})
    reset_gain: Float = Field(1.0, ge=0, le=1, description="partial phase resetting: phi_ref <- phi_ref + k "
                              "(phi_robot + alpha - phi_ref) at heel strike (1 = the paper's reset, 0 = none)",
        json_schema_extra={"paper": "eq 17: phi_ref is reset to phi_robot (k = 1); k < 1 is our extension",
                           "paper_value": "RESET_GAIN"})
    amplitude_r0: Float = Field(0.7, ge=0.01, le=2, description="r0 of eq 2 (paper: 0.7)",
        json_schema_extra={"paper": "Sec. 5: the amplitude r0 of eq 2", "paper_value": "R0"})
    knee_offset_rad: Float = Field(0.375, ge=-3.2, le=3.2, description="y_m of the knees (paper: 0.375 rad)",
        json_schema_extra={"paper": "Sec. 5: the knees' offset y_m", "paper_value": "KNEE_OFFSET_RAD"})
    hip_offset_rad: Float | None = Field(-0.2, ge=-3.2, le=3.2, description="y_m of the hips; null = the demo's mean (paper: not given)",
        json_schema_extra={"assumption": "the paper gives the offset y_m of the knees only, not of the hips"})
    ankle_offset_rad: Float | None = Field(None, ge=-3.2, le=3.2, description="y_m of the ankles (dorsiflexion "
                                           "positive; a robot with ankles only); null = the demo's mean",
        json_schema_extra={"assumption": "the paper's robot has no ankles: a robot with ankles takes the demonstration's "
                           "mean ankle angle as its offset unless given"})
    coupling_gain: Float = Field(2.5, le=1000, ge=0, description="kappa of eq 10; paper: not given",
        json_schema_extra={"assumption": "the paper does not give the coupling gain kappa of eq 10"})
    reference_gain: Float = Field(11.4346, le=1000, ge=0, description="coupling of each limb oscillator to phi_ref; paper: not given",
        json_schema_extra={"assumption": "the paper does not say how (or how strongly) the limb oscillators follow phi_ref"})


class HeelStrikeConfig(_Strict):
    """Heel strike from the foot's touch sensor, with hysteresis and a refractory time (contact chatters)."""

    on_threshold_n: Float = Field(1.81823, le=1e4, ge=0.01, description="contact when the normal force exceeds this",
        json_schema_extra={"assumption": "the paper's foot switches have no threshold given: contact above this force"})
    off_threshold_n: Float = Field(0.2, le=1e4, ge=0, description="no contact when it falls below this",
        json_schema_extra={"assumption": "the paper's foot switches have no threshold given: lift-off below this force"})
    min_air_s: Float = Field(0.0478836, le=2, ge=0, description="a heel strike needs this much air time before it",
        json_schema_extra={"assumption": "the paper does not say how a chattering contact is told from a heel strike (air time before it)"})
    refractory_s: Float = Field(0.15205, le=2, ge=0, description="no second heel strike (either leg) within this time",
        json_schema_extra={"assumption": "the paper does not say how a chattering contact is told from a heel strike (dead time after it)"})
    must_lead: Bool = Field(True, description="only a foot landing ahead of the other foot counts",
        json_schema_extra={"assumption": "the paper does not say whether a trailing foot's touch-down counts as a heel strike"})

    @model_validator(mode="after")
    def _hyst(self) -> "HeelStrikeConfig":
        if self.off_threshold_n >= self.on_threshold_n:
            raise ValueError("heel_strike.off_threshold_n must be below on_threshold_n")
        return self


class FirstStepConfig(_Strict):
    """The hand-designed first step from standing (paper, Section 5; its shape is not given)."""

    front_hip_rad: Float = Field(0.347651, ge=-0.8, le=0.8, description="initial double support: front (left) hip",
        json_schema_extra={"assumption": "the paper's first step is hand-designed and not given: the front hip of the initial posture"})
    front_knee_rad: Float = Field(0.0930189, ge=0, le=1.0, description="initial front knee",
        json_schema_extra={"assumption": "the paper's first step is not given: the front knee of the initial posture"})
    rear_hip_rad: Float = Field(-0.011367, ge=-0.8, le=0.8, description="initial rear (right) hip",
        json_schema_extra={"assumption": "the paper's first step is not given: the rear hip of the initial posture"})
    rear_knee_rad: Float = Field(0.0190723, ge=0, le=1.0, description="initial rear knee",
        json_schema_extra={"assumption": "the paper's first step is not given: the rear knee of the initial posture"})
    settle_s: Float = Field(0.122431, le=10, ge=0, description="hold the initial posture",
        json_schema_extra={"assumption": "the paper's first step is not given: how long the initial posture is held"})
    shift_front_hip_rad: Float = Field(-0.296497, ge=-0.8, le=0.8, description="front hip at the end of the shift",
        json_schema_extra={"assumption": "the paper's first step is not given: the front hip after the weight shift"})
    shift_rear_hip_rad: Float = Field(-0.142444, ge=-1.2, le=0.5, description="rear hip at the end of the shift",
        json_schema_extra={"assumption": "the paper's first step is not given: the rear hip after the weight shift"})
    shift_rear_knee_rad: Float = Field(0.260126, ge=0, le=1.0, description="rear knee at the end of the shift (it flexes and lifts the rear foot)",
        json_schema_extra={"assumption": "the paper's first step is not given: the rear knee's flexion during the weight shift"})
    shift_s: Float = Field(0.163803, le=10, ge=0.01, description="roll the body forward over the front foot while the rear foot lifts",
        json_schema_extra={"assumption": "the paper's first step is not given: the length of the weight shift"})
    swing_s: Float = Field(0.105053, le=10, ge=0.01, description="swing the rear leg forward into the CPG's hand-over posture",
        json_schema_extra={"assumption": "the paper's first step is not given: the length of the rear leg's swing"})
    swing_knee_rad: Float = Field(0.655572, ge=0, le=2.0, description="peak knee flexion of the swing leg",
        json_schema_extra={"assumption": "the paper's first step is not given: the swing knee's peak flexion"})
    front_ankle_rad: Float | None = Field(None, ge=-1.0, le=1.0, description="a robot with ankles: the front ankle, "
                                          "held through the settle and the shift; null = the sole flat (initial and shifted posture)",
        json_schema_extra={"assumption": "the paper's robot has no ankles: the front ankle of the first step (default: the sole flat on the ground)"})
    rear_ankle_rad: Float | None = Field(None, ge=-1.0, le=1.0, description="a robot with ankles: the rear ankle, held "
                                         "until the swing; null = the sole flat (initial and shifted posture)",
        json_schema_extra={"assumption": "the paper's robot has no ankles: the rear ankle of the first step (default: the sole flat on the ground)"})
    torso_pitch_rad: Float = Field(0.0, ge=-0.8, le=0.8, description="the torso's pitch in the initial posture "
                                   "(positive = forward lean)",
        json_schema_extra={"assumption": "the paper's first step is not given: its robot starts upright (0); Walker2d's hips "
                           "cannot flex ahead of its torso, so it starts leaning back"})
    timeout_s: Float = Field(1.0, le=10, ge=0.01, description="after the script, wait this long for the first heel strike",
        json_schema_extra={"assumption": "the paper's first step is not given: how long to wait for its heel strike"})


class SimConfig(_Strict):
    duration_s: Float = Field(20.0, ge=0.01, le=3600, description="simulated time (s)",
        json_schema_extra={"assumption": "the paper shows 100 steps (Fig. 5), not a simulated time"})
    timestep_s: Float | None = Field(0.001, ge=1e-4, le=0.01, description="physics step (paper: 1 ms); null = the "
                                     "model's own (its integrator is always the model's)",
        json_schema_extra={"paper": "Sec. 5: the integration step (MuJoCo's implicitfast integrator here, the paper's Runge-Kutta)", "paper_value": "TIMESTEP_S"})
    log_every: Int = Field(5, ge=1, le=1000, description="log one row every this many steps",
        json_schema_extra={"assumption": "the paper does not give a logging rate (output only, the walk is the same)"})
    fall_height_m: Float = Field(0.25, le=2, ge=0.01, description="a fall: torso (hip) height below this",
        json_schema_extra={"assumption": "the paper does not define a fall: torso height"})
    fall_pitch_rad: Float = Field(1.2, le=3.2, ge=0.01, description="a fall: torso pitch beyond this",
        json_schema_extra={"assumption": "the paper does not define a fall: torso pitch"})
    init_noise_rad: Float = Field(0.02, ge=0, le=0.2, description="std of the initial-posture perturbation for seed > 0",
        json_schema_extra={"assumption": "the paper starts from one posture; the perturbation for seeds above 0 is ours"})
    stop_at_s: Float | None = Field(None, ge=0.01, le=3600, description="from this time the CPG brings the robot to rest "
                                    "standing (from the next heel strike: r0 -> 0 by eq 2, the offsets move with r to a double "
                                    "support, hips +-0.25 rad about their offset); the walk then lasts at least until this "
                                    "+ 6 s; null = walk on",
        json_schema_extra={"assumption": "the paper names walking termination as future work: our stop (eq 2 with r0 = 0 from a heel strike, the offsets of eq 4 moved with r to a double-support posture)"})


class TerrainConfig(_Strict):
    """The ground ahead of the robot (bipedcli.robot.terrain builds it into the MJCF; x = 0 is the torso's start).

    The paper's experiment (Sec. 6) walked over carpet, cork sheet and a seesaw-like metal plate (centre
    7 mm high); its simulation on flat ground. Heights are from the start's floor, positive up."""

    kind: Literal["flat", "seesaw", "slope", "step", "rough"] = Field("flat", description="flat; seesaw: a rigid "
        "plate on a pivot, free to tilt; slope: a ramp then level ground; step: a level change; rough: a random "
        "height profile",
        json_schema_extra={"paper": "Sec. 5 simulates flat ground; Sec. 6 walked the real robot over a seesaw-like metal plate (the other kinds are ours)"})
    surface: Literal["default", "carpet", "cork", "metal"] = Field("default", description="friction and contact "
        "softness of feet and ground: default = robot.foot_friction and robot.contact_timeconst_s; carpet, cork, "
        "metal: presets (bipedcli.robot.terrain.SURFACES, values and sources there)",
        json_schema_extra={"assumption": "the paper names carpet, cork sheet and a metal plate without friction or stiffness: the presets are our estimates"})
    feature_x_m: Float = Field(1.0, ge=0.2, le=100, description="where the feature starts, ahead of the torso's start (m)",
        json_schema_extra={"assumption": "the paper does not say where the seesaw lay: far enough for the gait to settle first"})
    plate_length_m: Float = Field(0.6, gt=0.05, le=10, description="seesaw: plate length along the walk (m)",
        json_schema_extra={"assumption": "the paper does not give the seesaw plate's size"})
    plate_width_m: Float = Field(0.3, gt=0.09, le=10, description="seesaw: plate width (m)",
        json_schema_extra={"assumption": "the paper does not give the seesaw plate's size"})
    plate_thickness_m: Float = Field(0.002, ge=0.0005, le=0.1, description="seesaw: plate thickness (paper: 2 mm)",
        json_schema_extra={"paper": "Sec. 6: the seesaw-like metal plate is 2 mm thick", "paper_value": "SEESAW_PLATE_THICKNESS_M"})
    plate_density_kg_m3: Float = Field(7850.0, ge=100, le=25000, description="seesaw: plate density (steel: 7850)",
        json_schema_extra={"assumption": "the paper says a metal plate: steel assumed"})
    pivot_height_m: Float = Field(0.007, ge=0.001, le=0.2, description="seesaw: the pivot's top above the floor, at the "
                                  "plate's centre (paper: 7 mm)",
        json_schema_extra={"paper": "Sec. 6: the seesaw-like plate's centre is 7 mm high", "paper_value": "SEESAW_CENTRE_HEIGHT_M"})
    slope_deg: Float = Field(0.0, ge=-20, le=20, description="slope: inclination, positive uphill (deg)",
        json_schema_extra={"assumption": "the paper walks no slopes: a test of ours"})
    slope_length_m: Float = Field(2.0, ge=0.1, le=100, description="slope: horizontal length of the ramp, level ground after it (m)",
        json_schema_extra={"assumption": "the paper walks no slopes: a test of ours"})
    step_height_m: Float = Field(0.0, ge=-0.1, le=0.1, description="step: the level change at feature_x_m, positive up (m)",
        json_schema_extra={"assumption": "the paper walks no steps: a test of ours"})
    rough_rms_m: Float = Field(0.003, ge=0, le=0.05, description="rough: RMS height of the profile (m)",
        json_schema_extra={"assumption": "the paper walks no rough ground: a test of ours"})
    rough_correlation_m: Float = Field(0.05, ge=0.01, le=2, description="rough: correlation length (Gaussian) of the profile (m)",
        json_schema_extra={"assumption": "the paper walks no rough ground: a test of ours"})
    rough_length_m: Float = Field(3.0, ge=0.1, le=100, description="rough: length of the rough stretch (m)",
        json_schema_extra={"assumption": "the paper walks no rough ground: a test of ours"})
    rough_seed: Int = Field(0, ge=0, le=2**31 - 1, description="rough: seed of the random profile",
        json_schema_extra={"assumption": "the paper walks no rough ground: a test of ours"})


class SweepConfig(_Strict):
    """The push test of the paper's Section 5: force on the torso for 0.1 s at each reference phase."""

    phase_step_rad: Float = Field(0.1, ge=0.01, le=3.2, description="phases 0, step, 2 step, ... < 2 pi (paper: 0.1)",
        json_schema_extra={"paper": "Sec. 5: pushes at an interval of this many rad of the reference phase", "paper_value": "PUSH_PHASE_STEP_RAD"})
    push_duration_s: Float = Field(0.1, ge=0.01, le=2, description="push length (paper: 0.1 s)",
        json_schema_extra={"paper": "Sec. 5: the push's length", "paper_value": "PUSH_DURATION_S"})
    force_max_n: Float = Field(20.0, ge=0.1, le=500, description="largest force tried",
        json_schema_extra={"assumption": "the paper does not say how the largest tolerated force was searched: the largest force tried"})
    coarse_step_n: Float = Field(2.0, ge=0.01, description="coarse scan step before bisection",
        json_schema_extra={"assumption": "the paper does not say how the largest tolerated force was searched: the coarse scan's step"})
    resolution_n: Float = Field(0.1, ge=0.001, description="bisection resolution (N)",
        json_schema_extra={"assumption": "the paper does not say how the largest tolerated force was searched: the bisection's resolution"})
    scan_past_failure: Int = Field(2, ge=0, le=100, description="coarse forces tried past the first failure "
                                   "(a later survivor flags the series as non-monotonic)",
        json_schema_extra={"assumption": "the paper does not say whether a force above a failing one was tried"})
    judge_s: Float = Field(2.0, ge=0.1, le=30, description="time after the push start over which survival is judged",
        json_schema_extra={"assumption": "the paper does not define 'could cope with': survival is judged over this time from the push"})
    progress_window_s: Float = Field(1.5, le=30, ge=0.1, description="survival: forward progress over the last this many s",
        json_schema_extra={"assumption": "the paper does not define 'could cope with': forward progress is measured over this last window"})
    min_progress_m: Float = Field(0.3, le=10, ge=0, description="survival: at least this much forward progress in that window",
        json_schema_extra={"assumption": "the paper does not define 'could cope with': at least this much forward progress in that window"})
    warmup_s: Float = Field(20.0, ge=0.1, le=600, description="walk this long before the snapshot (gait converged)",
        json_schema_extra={"assumption": "the paper does not say how long the robot walked before it was pushed"})
    warmup_tolerance: Float | None = Field(0.002, ge=1e-6, le=1, description="after warmup_s, walk on until omega's "
                                           "relative change over the last 20 steps is below this; null = a fixed warmup_s",
        json_schema_extra={"assumption": "the paper pushes the converged gait without saying how converged"})
    warmup_max_s: Float = Field(150.0, ge=0.1, le=3600, description="give up (an error) if omega has not converged by then",
        json_schema_extra={"assumption": "a time limit of ours: a gait that never converges is an error, not a sweep"})
    bracket: Literal["scan", "neighbour"] = Field("scan", description="scan: every series scans up from 0 N; "
                                                  "neighbour: a series starts from the previous phase's result (30% "
                                                  "fewer trials; the same within the resolution on monotonic series, "
                                                  "but it can report the upper edge of a survival window elsewhere)",
        json_schema_extra={"assumption": "the paper does not say how the largest tolerated force was searched: where the bracket starts"})
    bracket_step_n: Float = Field(0.5, ge=0.001, le=100, description="neighbour bracket: step from the neighbour's "
                                  "result until the first failure / survivor",
        json_schema_extra={"assumption": "the paper does not say how the largest tolerated force was searched: the step from the neighbour's result"})
    bracket_segment: Int = Field(16, ge=1, le=10000, description="neighbour bracket: every this-many-th phase scans "
                                 "from 0 N and starts a chain (more: fewer trials, fewer series in parallel)",
        json_schema_extra={"assumption": "the paper does not say how the largest tolerated force was searched: phases searched from 0 N"})
    directions: list[Literal["forward", "backward"]] = ["forward", "backward"]
    conditions: list[Literal["phase_reset", "no_phase_reset"]] = ["phase_reset", "no_phase_reset"]

    @model_validator(mode="after")
    def _windows(self) -> "SweepConfig":
        if self.warmup_max_s < self.warmup_s:
            raise ValueError("sweep.warmup_max_s must not be below sweep.warmup_s")
        if self.progress_window_s > self.judge_s:
            raise ValueError("sweep.progress_window_s must not exceed sweep.judge_s")
        if self.force_max_n / self.coarse_step_n > 1000:
            raise ValueError("sweep.force_max_n / sweep.coarse_step_n must be at most 1000 coarse steps")
        if self.resolution_n > self.coarse_step_n:
            raise ValueError("sweep.resolution_n must not exceed sweep.coarse_step_n")
        if not self.directions or not self.conditions:
            raise ValueError("sweep.directions and sweep.conditions must not be empty")
        for name in ("directions", "conditions"):
            items = getattr(self, name)
            if len(set(items)) != len(items):
                raise ValueError(f"sweep.{name} lists a value twice: {items}")
        return self


LEARN_SECTIONS = ("demo", "period", "dmp", "lwr")  # the sections learning depends on (weights.json records them)


def flatten(values: dict) -> dict:
    """Dotted keys; a mapping value sets those keys of its section (``cpg: {phase_reset: false}``, ``cpg: {}``)."""
    out: dict[str, Any] = {}
    for k, v in values.items():
        if isinstance(v, dict):
            for kk, vv in flatten(v).items():
                out[f"{k}.{kk}"] = vv
        else:
            out[k] = v
    return out


class Config(_Strict):
    """The whole pipeline's configuration (one YAML file, one section per stage)."""

    seed: Int = Field(0, ge=0, description="random seed (initial-posture perturbation, sweeps); 0 = unperturbed")
    demo: DemoConfig = DemoConfig()
    period: PeriodConfig = PeriodConfig()
    dmp: DMPConfig = DMPConfig()
    lwr: LWRConfig = LWRConfig()
    robot: RobotConfig = RobotConfig()
    pd: PDConfig = PDConfig()
    cpg: CPGConfig = CPGConfig()
    heel_strike: HeelStrikeConfig = HeelStrikeConfig()
    first_step: FirstStepConfig = FirstStepConfig()
    sim: SimConfig = SimConfig()
    sweep: SweepConfig = SweepConfig()
    terrain: TerrainConfig = TerrainConfig()


# --------------------------------------------------------------------------- loading
MAX_MESSAGE = 300  # characters of one error line


class _NoAliasLoader(yaml.SafeLoader):
    """YAML without anchors/aliases: a few bytes of aliases can expand to gigabytes (a 'YAML bomb')."""

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.YAMLError(f"YAML aliases (*{event.anchor}) are not accepted in configs")
        return super().compose_node(parent, index)


def safe_yaml(text: str) -> Any:
    """``yaml.safe_load`` without aliases (raises yaml.YAMLError)."""
    return yaml.load(text, Loader=_NoAliasLoader)  # noqa: S506 (a SafeLoader subclass)


def short(value: Any) -> str:
    """A value for an error line: numbers as %.4g, long text cut."""
    if isinstance(value, bool) or value is None:
        return repr(value)
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, int):
        return f"{value:.4g}" if abs(value) >= 10**6 else str(value)
    text = repr(value)
    if isinstance(value, str) and "\\udc" in text:  # the bytes of a file name that is not UTF-8: shown as \xNN
        text = "'" + shown(value) + "'"
    return text if len(text) <= 60 else text[:57] + "..."


def clip(message: str, limit: int = MAX_MESSAGE) -> str:
    """One line of at most ``limit`` characters."""
    line = " ".join(shown(str(message)).split())
    return line if len(line) <= limit else line[: limit - 3] + "..."


def _set_dotted(tree: dict[str, Any], dotted: str, value: Any) -> None:
    keys = dotted.split(".")
    node = tree
    for k in keys[:-1]:
        nxt = node.setdefault(k, {})
        if not isinstance(nxt, dict):
            raise BipedError(f"--set {clip(dotted, 80)}: '{clip(k, 40)}' is not a section")
        node = nxt
    node[keys[-1]] = value


def parse_override(item: str) -> tuple[str, Any]:
    """``"a.b=value"`` -> ``("a.b", YAML-parsed value)`` (a value YAML cannot read stays a string)."""
    if "=" not in item:
        raise BipedError(f"--set expects key=value, got {short(item)}")
    key, raw = item.split("=", 1)
    key = key.strip()
    if not key or any(not part for part in key.split(".")):
        raise BipedError(f"--set expects key=value, got {short(item)}")
    try:
        value = safe_yaml(raw) if raw.strip() else None
    except yaml.YAMLError:
        value = raw
    return key, value


def check_stop_within(cfg: "Config", duration: float | None) -> None:
    """A stop (sim.stop_at_s) must come before the end of an explicit ``--duration``; without one the walk is
    lengthened to the stop plus its settling time (simulation.walk_duration; also over a config's sim.duration_s)."""
    if duration is not None and cfg.sim.stop_at_s is not None and cfg.sim.stop_at_s >= cfg.sim.duration_s:
        raise BipedError(f"--stop-at {cfg.sim.stop_at_s:g} s is not before the end of the walk (--duration "
                         f"{cfg.sim.duration_s:g} s); stop earlier, or give no duration to walk until the stop + 6 s")


def config_keys(model: type[BaseModel] | None = None, prefix: str = "") -> list[str]:
    """Every leaf key of the config, dotted (as --set takes them), in the config's order."""
    model = model or Config
    out = []
    for name, info in model.model_fields.items():
        sub = info.annotation if isinstance(info.annotation, type) and issubclass(info.annotation, BaseModel) else None
        out += config_keys(sub, f"{prefix}{name}.") if sub is not None else [f"{prefix}{name}"]
    return out


def nearest_key(key: str) -> str | None:
    """The config key closest to a mistyped one (difflib), or None when nothing is close."""
    keys = config_keys()
    got = difflib.get_close_matches(key, keys, n=1, cutoff=0.75)
    if not got:  # the last part alone, within the section it names
        section, _, leaf = key.rpartition(".")
        same = [k for k in keys if k.rpartition(".")[0] == section]
        leaf_hit = difflib.get_close_matches(leaf, [k.rpartition(".")[2] for k in same], n=1, cutoff=0.6)
        got = [f"{section}.{leaf_hit[0]}"] if leaf_hit and section else []
    return got[0] if got else None


def format_validation_error(err: ValidationError) -> str:
    """One line naming the first bad key and why."""
    e = err.errors()[0]
    loc = ".".join(str(p) for p in e["loc"]) or "config"
    if e["type"] == "extra_forbidden":
        near = nearest_key(loc)
        return clip(f"unknown config key '{loc}'" + (f"; did you mean '{near}'? (biped config lists every key)"
                                                      if near else "; biped config lists every key"))
    msg = e["msg"].removeprefix("Value error, ")
    if "input" in e and e["type"] != "missing" and not isinstance(e["input"], dict):
        return clip(f"config key '{loc}': {msg} (got {short(e['input'])})")
    return clip(f"config key '{loc}': {msg}")


#: a config, study or calibration file is a few KB; a larger one would take the YAML parser long (about 7 s per MB)
MAX_YAML_BYTES = 256 * 1024


def check_yaml_size(src: Path, what: str) -> None:
    size = os.stat(src).st_size
    if size > MAX_YAML_BYTES:
        raise BipedError(f"{what} {src} is {size:,} bytes; at most {MAX_YAML_BYTES // 1024} KiB are read")


def read_yaml_file(src: Path, what: str = "config file") -> Any:
    """A YAML file's content, or a one-line BipedError."""
    check_input(src, what)
    check_yaml_size(src, what)
    try:
        return safe_yaml(read_text(src))
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise BipedError(clip(f"{what} {src} is not valid YAML: {first}")) from None
    except OSError as exc:
        raise BipedError(f"cannot read {what} {src}: {exc.strerror}") from None


def bundled_config(path: str | Path) -> Path:
    """``path`` itself if it exists, else the bundled config of that name (``experiment.yaml`` or
    ``configs/experiment.yaml`` from any folder, the installed package's copy), else ``path``."""

    p = Path(path)
    if p.exists() or p.is_absolute():  # an absolute path is the user's file, found or not
        return p
    parts = p.parts
    if len(parts) == 1 or (len(parts) >= 2 and parts[-2] in ("configs", "studies")):
        rel = Path(*parts[-2:]) if len(parts) >= 2 and parts[-2] == "studies" else Path(parts[-1])
        for name in (rel, rel.with_suffix(".yaml")):
            if (CONFIGS / name).is_file():
                return CONFIGS / name
    return p


def load_config(path: str | Path | None = None, overrides: list[str] | None = None,
                values: dict[str, Any] | None = None) -> Config:
    """Read a YAML config (or the bundled default), apply ``--set`` overrides, then typed
    ``values`` (dotted key -> value, not parsed: CLI options such as a file path), validate."""

    src = bundled_config(path) if path is not None else DEFAULT_CONFIG
    loaded = read_yaml_file(src)
    if loaded is None:
        loaded = {}
    if not isinstance(loaded, dict):
        raise BipedError(f"config file {src} must hold a mapping of sections")
    tree: dict[str, Any] = loaded
    for item in overrides or []:
        key, value = parse_override(item)
        _set_dotted(tree, key, value)
    for key, value in (values or {}).items():
        _set_dotted(tree, key, value)
    try:
        return Config.model_validate(tree)
    except ValidationError as err:
        raise BipedError(format_validation_error(err)) from None


def config_to_yaml(cfg: BaseModel) -> str:
    return yaml.safe_dump(cfg.model_dump(mode="json"), sort_keys=False)

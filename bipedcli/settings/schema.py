"""The configuration's schema: every section of every stage as a strict pydantic model, in one place.

The defaults are the paper's values where the paper gives one; where it is silent the default is our
choice. Every leaf field carries its mark (``settings.assumptions`` reads them): ``json_schema_extra``
with ``"paper"`` (where the paper gives it, and ``"paper_value"``, the constant of ``settings.paper``) or
``"assumption"`` (one sentence: what the paper does not say). Reading files, ``--set`` and error
lines: ``settings.loading``.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import (
    Field,
    model_validator,
)

from bipedcli.settings.base import Bool, Float, Int, _Strict
from bipedcli.settings.robot_section import (
    PDConfig,
    RobotConfig,
)
from bipedcli.settings.stumble_section import StumbleConfig


#: the marks shared by the demonstration readers' fields (the layout of the user's file, not the method)
_ANGLES = "the paper's recording is not available: how an angle table is read (its columns, signs and units) is the file's"
_MARKERS = "the paper's recording is not available: marker and force names as in the bundled Moore et al. (2015) recording"
_C3D = "the paper's recording is not available: how a C3D file's lab axes, force channel and leg map onto the sagittal plane"
_TRC = "the paper's recording is not available: how a .trc file's lab axes map onto the sagittal plane"


# --------------------------------------------------------------------------- demonstration
class WalkDemoConfig(_Strict):
    """A walk of the robot as the demonstration (``biped walk``'s folder: ``bipedcli.inputs.robot_walk``)."""

    leg: str = Field("R", min_length=1, max_length=16, description="the leg whose joints (hip, knee, ankle if any) and "
                     "measured heel strikes are read: R, as a human recording gives the right leg",
        json_schema_extra={"assumption": "the paper does not say which leg of its robot's recorded walk it learned from "
                           "(ours: the right, the leg the human recordings give)"})
    from_s: Float = Field(30.0, ge=0, le=1e6, description="the walk before this time (s) is left out: its first step "
                          "and the frequency's convergence (the default walk's omega settles within about 30 s)",
        json_schema_extra={"assumption": "the paper does not say which part of the recorded walk it learned from "
                           "(ours: the converged gait, from 30 s on)"})
    angles: Literal["measured", "commanded"] = Field("measured", description="the joints' measured angles (q_*), or "
                                                    "the angles the controller commanded (des_*: the learned trajectory "
                                                    "the walk ran, not what the robot did)",
        json_schema_extra={"assumption": "the paper's 'trajectory recorded from ... successful walking' may be the measured "
                           "or the commanded angles (ours: measured)"})


class AngleColumns(_Strict):
    """Column names and signs of a joint-angle table (flexion, ankle dorsiflexion, positive after the sign)."""

    time_column: str = Field(...,
        json_schema_extra={"assumption": _ANGLES})
    hip_column: str = Field(...,
        json_schema_extra={"assumption": _ANGLES})
    knee_column: str = Field(...,
        json_schema_extra={"assumption": _ANGLES})
    hip_sign: Literal[-1, 1] = Field(1,
        json_schema_extra={"assumption": _ANGLES})
    knee_sign: Literal[-1, 1] = Field(1,
        json_schema_extra={"assumption": _ANGLES})
    ankle_column: str | list[str] | None = Field(None, description="ankle dorsiflexion column (optional): a name, or "
        "names tried in order; the first present is read, none present = no ankle (hip and knee only); null = never",
        json_schema_extra={"assumption": _ANGLES})
    ankle_sign: Literal[-1, 1] = Field(1, description="sign that makes the ankle column dorsiflexion positive",
        json_schema_extra={"assumption": _ANGLES})
    units: Literal["deg", "rad"] = Field("deg",
        json_schema_extra={"assumption": _ANGLES})


class MarkerColumns(_Strict):
    """Sagittal marker table (e.g. Moore et al. 2015): X forward, Y up, one column per coordinate.

    Segment angle phi = atan2(dx, -dy) of the proximal-to-distal vector; hip flexion =
    phi(thigh) - phi(trunk), knee flexion = phi(thigh) - phi(shank), ankle = phi(heel -> toe) - phi(shank) - pi/2.
    """

    time_column: str = Field("TimeStamp",
        json_schema_extra={"assumption": _MARKERS})
    x_suffix: str = Field(".PosX",
        json_schema_extra={"assumption": _MARKERS})
    y_suffix: str = Field(".PosY",
        json_schema_extra={"assumption": _MARKERS})
    trunk: str = Field("RSHO", description="marker at the top of the trunk (shoulder)",
        json_schema_extra={"assumption": _MARKERS})
    hip: str = Field("RGTRO", description="hip joint marker (greater trochanter)",
        json_schema_extra={"assumption": _MARKERS})
    knee: str = Field("RLEK", description="knee joint marker (lateral epicondyle)",
        json_schema_extra={"assumption": _MARKERS})
    ankle: str = Field("RLM", description="ankle marker (lateral malleolus)",
        json_schema_extra={"assumption": _MARKERS})
    heel: str | None = Field("RHEE", description="heel marker, for kinematic heel strikes (optional)",
        json_schema_extra={"assumption": _MARKERS})
    toe: str | None = Field("RMT5", description="toe marker (5th metatarsal): with the heel marker, the foot heel -> toe "
                            "and the ankle angle (0 = foot perpendicular to the shank, dorsiflexion positive); absent or null = no ankle",
        json_schema_extra={"assumption": _MARKERS})
    vertical_force: str | None = Field("FP2.ForY", description="force-plate vertical force under the same leg (optional)",
        json_schema_extra={"assumption": _MARKERS})
    force_threshold: Float = Field(0.1, ge=0.01, lt=1, description="heel strike when the force rises through this fraction of its peak",
        json_schema_extra={"assumption": "the paper does not say how its heel strikes were found: the force-plate rule's threshold"})


Axis = Literal["x", "-x", "y", "-y", "z", "-z"]


def _distinct_axes(section, name: str):
    """A marker section's forward and vertical lab axes must differ (demo.c3d, demo.trc)."""
    if section.forward_axis.lstrip("-") == section.vertical_axis.lstrip("-"):
        raise ValueError(f"demo.{name}.forward_axis and vertical_axis must be different axes")
    return section


class C3DConfig(_Strict):
    """How a C3D file's 3-D points map onto the sagittal plane (marker names come from ``demo.markers``)."""

    forward_axis: Axis = Field("x", description="the lab axis the subject walks along (sagittal forward)",
        json_schema_extra={"assumption": _C3D})
    vertical_axis: Axis = Field("z", description="the lab's up axis",
        json_schema_extra={"assumption": _C3D})
    vertical_force: str | None = Field(None, description="analog channel of the vertical force under the demonstrated "
                                       "leg (resampled to the point rate; its sign is normalised so that the load is positive, force plates often give -Fz); null = none (then C3D events 'Foot Strike' "
                                       "of demo.c3d.side, else the kinematic rule)",
        json_schema_extra={"assumption": _C3D})
    side: Literal["Right", "Left"] = Field("Right", description="the demonstrated leg, for C3D EVENT contexts",
        json_schema_extra={"assumption": _C3D})

    @model_validator(mode="after")
    def _axes(self) -> "C3DConfig":
        return _distinct_axes(self, "c3d")


class TRCConfig(_Strict):
    """How a .trc marker file's 3-D points map onto the sagittal plane (marker names come from ``demo.markers``)."""

    forward_axis: Axis = Field("x", description="the lab axis the subject walks along (OpenSim: x)",
        json_schema_extra={"assumption": _TRC})
    vertical_axis: Axis = Field("y", description="the lab's up axis (OpenSim: y)",
        json_schema_extra={"assumption": _TRC})

    @model_validator(mode="after")
    def _axes(self) -> "TRCConfig":
        return _distinct_axes(self, "trc")


class DemoConfig(_Strict):
    path: str | None = Field(None, description="demonstration file; null = the bundled Moore et al. (2015) subject-7 recording",
        json_schema_extra={"assumption": "the paper's recording (a 29-year-old male, its Ref. 35) is not available: the bundled Moore et al. (2015) subject 7 stands in"})
    format: Literal["auto", "csv", "mot", "markers", "c3d", "trc", "walk"] = Field("auto",
        json_schema_extra={"assumption": "the paper does not say how its demonstration was stored: auto = the reader chosen by the file's suffix"})
    csv: AngleColumns = AngleColumns(time_column="time_s", hip_column="hip_flexion_deg", knee_column="knee_flexion_deg", ankle_column=["ankle_dorsiflexion_deg", "ankle_flexion_deg"])
    mot: AngleColumns = AngleColumns(time_column="time", hip_column="hip_flexion_r", knee_column="knee_angle_r", knee_sign=-1, ankle_column="ankle_angle_r")  # OpenSim: ankle dorsiflexion positive
    markers: MarkerColumns = MarkerColumns()
    c3d: C3DConfig = C3DConfig()
    trc: TRCConfig = TRCConfig()
    walk: WalkDemoConfig = WalkDemoConfig()
    resample_hz: Float | None = Field(None, ge=1, le=10000, description="uniform resampling rate; null = the file's median rate",
        json_schema_extra={"assumption": "the paper does not say at what rate its motion capture was sampled or resampled"})
    max_gap_s: Float = Field(0.1, ge=0, le=2, description="NaN gaps up to this long are interpolated; longer ones are refused",
        json_schema_extra={"assumption": "the paper does not say how gaps in its motion capture were handled"})
    lowpass_hz: Float | None = Field(6.0, le=1000, ge=0.1, description="zero-phase Butterworth low-pass cut-off; null = off (our choice: 6 Hz)",
        json_schema_extra={"assumption": "the paper does not say how (or whether) its motion capture was filtered"})
    min_cycles: Float = Field(2.0, le=1000, ge=1.0, description="refuse recordings with fewer gait cycles than this",
        json_schema_extra={"assumption": "the paper does not say how many gait cycles a demonstration needs"})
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
_PER_KIND_AMPLITUDE = ("the paper scales every joint by one r0 (eq 2): a factor per joint kind (a recording's larger "
                       "hip swing scaled down) is ours, 1 by default")


_PER_KIND_RANGE = ("the paper scales a learned pattern by r0 only: normalising a joint kind's pattern first to a given "
                   "peak-to-peak, whatever the recording's swing, is ours")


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
    hip_amplitude: Float = Field(1.0, ge=0, le=5, description="the hips' amplitude as a multiple of r0: their "
                                 "learned pattern is scaled by r0 times this (1 = the paper's one r0 for every joint)",
        json_schema_extra={"assumption": _PER_KIND_AMPLITUDE})
    knee_amplitude: Float = Field(1.0, ge=0, le=5, description="the knees' amplitude as a multiple of r0 (1 = the paper's)",
        json_schema_extra={"assumption": _PER_KIND_AMPLITUDE})
    ankle_amplitude: Float = Field(1.0, ge=0, le=5, description="the ankles' amplitude as a multiple of r0 (1 = the paper's)",
        json_schema_extra={"assumption": _PER_KIND_AMPLITUDE})
    hip_range_rad: Float | None = Field(None, ge=0.01, le=3.2, description="the hips' learned pattern scaled to this "
                                        "peak-to-peak (rad, at r = 1) before r0 and hip_amplitude; null = the recording's own",
        json_schema_extra={"assumption": _PER_KIND_RANGE})
    knee_range_rad: Float | None = Field(None, ge=0.01, le=3.2, description="the knees' pattern scaled to this peak-to-peak "
                                         "(rad, at r = 1); null = the recording's own", json_schema_extra={"assumption": _PER_KIND_RANGE})
    ankle_range_rad: Float | None = Field(None, ge=0.01, le=3.2, description="the ankles' pattern scaled to this peak-to-peak "
                                          "(rad, at r = 1); null = the recording's own", json_schema_extra={"assumption": _PER_KIND_RANGE})
    knee_offset_rad: Float = Field(0.375, ge=-3.2, le=3.2, description="y_m of the knees (paper: 0.375 rad)",
        json_schema_extra={"paper": "Sec. 5: the knees' offset y_m", "paper_value": "KNEE_OFFSET_RAD"})
    hip_offset_rad: Float | None = Field(-0.1, ge=-3.2, le=3.2, description="y_m of the hips; null = the demo's mean (paper: not given)",
        json_schema_extra={"assumption": "the paper gives the offset y_m of the knees only, not of the hips"})
    ankle_offset_rad: Float | None = Field(None, ge=-3.2, le=3.2, description="y_m of the ankles (dorsiflexion "
                                           "positive; a robot with ankles only); null = the demo's mean",
        json_schema_extra={"assumption": "the paper's robot has no ankles: a robot with ankles takes the demonstration's "
                           "mean ankle angle as its offset unless given"})
    ankle_without_primitive: Literal["refuse", "hold"] = Field("refuse", description="a robot with ankles and weights "
                                                               "without an ankle primitive (a recording of hips and knees only): "
                                                               "refuse (one line), or hold the ankles at cpg.ankle_offset_rad "
                                                               "(then required) through the gait",
        json_schema_extra={"assumption": "the paper's robot has no ankles: holding them at a fixed angle when the recording has "
                           "none is ours (off by default)"})
    coupling_gain: Float = Field(2.3, le=1000, ge=0, description="kappa of eq 10; paper: not given",
        json_schema_extra={"assumption": "the paper does not give the coupling gain kappa of eq 10"})
    reference_gain: Float = Field(12.5, le=1000, ge=0, description="coupling of each limb oscillator to phi_ref; paper: not given",
        json_schema_extra={"assumption": "the paper does not say how (or how strongly) the limb oscillators follow phi_ref"})


class HeelStrikeConfig(_Strict):
    """Heel strike from the foot's touch sensor, with hysteresis and a refractory time (contact chatters)."""

    on_threshold_n: Float = Field(1.8, le=1e4, ge=0.01, description="contact when the normal force exceeds this",
        json_schema_extra={"assumption": "the paper's foot switches have no threshold given: contact above this force"})
    off_threshold_n: Float = Field(0.2, le=1e4, ge=0, description="no contact when it falls below this",
        json_schema_extra={"assumption": "the paper's foot switches have no threshold given: lift-off below this force"})
    min_air_s: Float = Field(0.05, le=2, ge=0, description="a heel strike needs this much air time before it",
        json_schema_extra={"assumption": "the paper does not say how a chattering contact is told from a heel strike (air time before it)"})
    refractory_s: Float = Field(0.15, le=2, ge=0, description="no second heel strike (either leg) within this time",
        json_schema_extra={"assumption": "the paper does not say how a chattering contact is told from a heel strike (dead time after it)"})
    alternate: Bool = Field(False, description="a leg's strike counts only after the other leg's (a heel that bounces "
                            "past min_air_s and refractory_s does not reset the phase again)",
        json_schema_extra={"assumption": "the paper does not say whether a foot's second touch-down without the other "
                           "foot's between them is a heel strike (off: it is)"})
    must_lead: Bool = Field(True, description="only a foot landing ahead of the other foot counts",
        json_schema_extra={"assumption": "the paper does not say whether a trailing foot's touch-down counts as a heel strike"})

    @model_validator(mode="after")
    def _hyst(self) -> "HeelStrikeConfig":
        if self.off_threshold_n >= self.on_threshold_n:
            raise ValueError("heel_strike.off_threshold_n must be below on_threshold_n")
        return self


class FirstStepConfig(_Strict):
    """The hand-designed first step from standing (paper, Section 5; its shape is not given)."""

    front_hip_rad: Float = Field(0.34, ge=-1.2, le=0.8, description="initial double support: front (left) hip",
        json_schema_extra={"assumption": "the paper's first step is hand-designed and not given: the front hip of the initial posture"})
    front_knee_rad: Float = Field(0.07, ge=0, le=1.0, description="initial front knee",
        json_schema_extra={"assumption": "the paper's first step is not given: the front knee of the initial posture"})
    rear_hip_rad: Float = Field(-0.01, ge=-1.2, le=0.8, description="initial rear (right) hip",
        json_schema_extra={"assumption": "the paper's first step is not given: the rear hip of the initial posture"})
    rear_knee_rad: Float = Field(0.0, ge=0, le=1.0, description="initial rear knee",
        json_schema_extra={"assumption": "the paper's first step is not given: the rear knee of the initial posture"})
    settle_s: Float = Field(0.18, le=10, ge=0, description="hold the initial posture",
        json_schema_extra={"assumption": "the paper's first step is not given: how long the initial posture is held"})
    shift_front_hip_rad: Float = Field(-0.35, ge=-1.2, le=0.8, description="front hip at the end of the shift",
        json_schema_extra={"assumption": "the paper's first step is not given: the front hip after the weight shift"})
    shift_rear_hip_rad: Float = Field(-0.3, ge=-1.2, le=0.5, description="rear hip at the end of the shift",
        json_schema_extra={"assumption": "the paper's first step is not given: the rear hip after the weight shift"})
    shift_rear_knee_rad: Float = Field(0.29, ge=0, le=1.0, description="rear knee at the end of the shift (it flexes and lifts the rear foot)",
        json_schema_extra={"assumption": "the paper's first step is not given: the rear knee's flexion during the weight shift"})
    shift_s: Float = Field(0.17, le=10, ge=0.01, description="roll the body forward over the front foot while the rear foot lifts",
        json_schema_extra={"assumption": "the paper's first step is not given: the length of the weight shift"})
    swing_s: Float = Field(0.06, le=10, ge=0.01, description="swing the rear leg forward into the CPG's hand-over posture",
        json_schema_extra={"assumption": "the paper's first step is not given: the length of the rear leg's swing"})
    swing_knee_rad: Float = Field(0.68, ge=0, le=2.0, description="peak knee flexion of the swing leg",
        json_schema_extra={"assumption": "the paper's first step is not given: the swing knee's peak flexion"})
    front_ankle_rad: Float | None = Field(None, ge=-1.0, le=1.0, description="a robot with ankles: the front ankle, "
                                          "held through the settle and the shift; null = the sole flat (initial and shifted posture)",
        json_schema_extra={"assumption": "the paper's robot has no ankles: the front ankle of the first step (default: the sole flat on the ground)"})
    rear_ankle_rad: Float | None = Field(None, ge=-1.0, le=1.0, description="a robot with ankles: the rear ankle, held "
                                         "until the swing; null = the sole flat (initial and shifted posture)",
        json_schema_extra={"assumption": "the paper's robot has no ankles: the rear ankle of the first step (default: the sole flat on the ground)"})
    mode: Literal["script", "trajectory"] = Field("script", description="script: the hand-designed keyframes above; "
                                                  "trajectory: derived from the learned gait - stand in the CPG's posture at the left "
                                                  "heel strike (phi_ref = alpha; the rear knee that puts both feet level), hold it "
                                                  "settle_s, then play the CPG's own trajectory from phi_ref = alpha to the hand-over "
                                                  "pi + alpha over step_s (minimum jerk) and hold the hand-over posture",
        json_schema_extra={"assumption": "the paper's first step is hand-designed and not given: ours either keyframes or the learned "
                           "trajectory itself played once from standing"})
    step_s: Float = Field(0.5, le=10, ge=0.05, description="mode trajectory: how long the played first step lasts (s)",
        json_schema_extra={"assumption": "the paper's first step is not given: the duration of the played first step"})
    lean_gain: Float = Field(1.0, ge=0, le=2, description="mode trajectory, boom pitch not locked: the initial torso pitch as "
                             "this fraction of the pitch that puts both thighs symmetric about the vertical (1 = symmetric)",
        json_schema_extra={"assumption": "the paper's first step is not given: the initial lean of the torso"})
    torso_pitch_rad: Float = Field(0.0, ge=-0.8, le=0.8, description="the torso's pitch in the initial posture "
                                   "(positive = forward lean)",
        json_schema_extra={"assumption": "the paper's first step is not given: its robot starts upright (0); Walker2d's hips "
                           "cannot flex ahead of its torso, so it starts leaning back"})
    kp_ankle: Float | None = Field(None, ge=0, le=1e4, description="torque motors: the ankles' kp during the first "
                                   "step (as long as first_step.ankle_gains_until says; null = pd.kp_ankle throughout)",
        json_schema_extra={"assumption": "the paper's robot has no ankles: stiffer first-step ankles hold a standing start "
                           "that the gait's compliant ones let tip (off by default)"})
    kd_ankle: Float | None = Field(None, ge=0, le=1e3, description="torque motors: the ankles' kd during the first "
                                   "step (null = pd.kd_ankle)",
        json_schema_extra={"assumption": "the paper's first step's gains are not given: the ankles' damping during it"})
    ankle_gains_until: Literal["hand_over", "shift"] = Field("hand_over", description="how long first_step.kp_ankle / "
                                                            "kd_ankle hold: hand_over = the whole script, until the CPG starts; shift = "
                                                            "through the settle only (from the shift on, the gait's pd gains)",
        json_schema_extra={"assumption": "the paper's first step is not given: stand still on a stiff ankle (a statically "
                           "stable start), step off on the gait's compliant one"})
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
                                    "support, sim.stop_posture); the walk then lasts at least until this + 6 s; null = walk on",
        json_schema_extra={"assumption": "the paper names walking termination as future work: our stop (eq 2 with r0 = 0 from a heel strike, the offsets of eq 4 moved with r to a double-support posture)"})
    stop_posture: Literal["last_step", "strike_ahead"] = Field("last_step", description="the double support a stop "
        "ends in. last_step: the leg swinging at the stop's heel strike takes a last step and ends ahead, hips at y_m "
        "+-sim.stop_hip_split_rad (from its heel strike +-sim.stop_stance_split_rad), the front knee "
        "sim.stop_knee_split_rad straighter than its offset, the rear one as much more flexed; strike_ahead (the former stop): the leg that struck ends ahead, hips at y_m +-0.25 rad, "
        "knees at their offset",
        json_schema_extra={"assumption": "the paper names walking termination as future work: on the free boom last_step comes to rest (40 of 40), strike_ahead tips over its front foot (0 of 10)"})
    stop_hip_split_rad: Float = Field(0.4, ge=0.0, le=1.0, description="stop_posture last_step: the hips end this "
                                      "far either side of their offset y_m (the front leg flexed)",
        json_schema_extra={"assumption": "the paper names walking termination as future work: measured on the defaults (--stop-at 20, seeds 1..10, knees 0.15): 0.25, 0.4 to 0.55 rad rest 10 of 10, 0.3 8"})
    stop_stance_split_rad: Float | None = Field(0.25, ge=0.0, le=1.0, description="stop_posture last_step: from the "
        "heel strike of the last step the hips' target narrows to this either side of y_m (the feet stay where they "
        "landed); null = stay at sim.stop_hip_split_rad",
        json_schema_extra={"assumption": "the paper names walking termination as future work: standing, the feet creep apart on soft contacts, the slower the narrower the hips' target (measured)"})
    stop_knee_split_rad: Float = Field(0.16, ge=-0.5, le=0.5, description="stop_posture last_step: the front knee "
                                       "ends this much straighter than its offset y_m, the rear knee this much more flexed",
        json_schema_extra={"assumption": "the paper names walking termination as future work: measured on the defaults (--stop-at 20, seeds 1..10): 0.15 to 0.175 rest 10 of 10, 0.125 7, 0.1 and 0.2 fall"})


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
    directions: list[Literal["forward", "backward"]] = Field(["forward", "backward"],
        json_schema_extra={"paper": "Sec. 5: pushes forward and backward"})
    conditions: list[Literal["phase_reset", "no_phase_reset"]] = Field(["phase_reset", "no_phase_reset"],
        json_schema_extra={"paper": "Sec. 5: the pushes with and without phase resetting"})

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

    seed: Int = Field(0, ge=0, description="random seed (initial-posture perturbation, sweeps); 0 = unperturbed",
        json_schema_extra={"assumption": "the paper starts from one posture: seeds 1..N perturb it for our robustness checks, 0 = unperturbed"})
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
    stumble: StumbleConfig = StumbleConfig()
    terrain: TerrainConfig = TerrainConfig()

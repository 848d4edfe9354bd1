"""The robot's section of the config: the model, its boom and torso, the motors, the contact, the PD servo.

Every field is marked as the paper's or our assumption (``settings.assumptions`` reads the marks)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from bipedcli.settings.base import Float, _Strict


class BoomConfig(_Strict):
    """The tether boom (paper, Sec. 2: "constrained within the sagittal plane by a tether boom"): three joints on
    the torso, slide x, slide z and pitch (rooty). The paper gives no parameter of it."""

    pitch: Literal["free", "spring", "locked"] = Field("free", description="free: the boom keeps the sagittal plane only, torso pitch is free (the paper's mechanism as "
        "stated); spring: a pitch spring-damper to the world (pitch_stiffness, pitch_damping: NOT the paper's, a named "
        "variant, configs/spring_boom.yaml); locked: the boom holds the torso's pitch at 0 (a variant)",
        json_schema_extra={"assumption": "the paper says the boom keeps the robot in the sagittal plane and nothing "
                           "about pitch; a plane-keeping boom (the same group's, RABBIT's) leaves pitch free"})
    pitch_stiffness: Float = Field(
        10.0, le=1e4, ge=0, description="pitch spring to the world (Nm/rad), used only with pitch = spring",
        json_schema_extra={"assumption": "not the paper's mechanism: the spring variant's torso-pitch spring (the "
                           "former default, with which the free-pitch model of that time never walked)"})
    pitch_damping: Float = Field(
        0.5, le=1e3, ge=0, description="pitch damper to the world (Nms/rad), used only with pitch = spring",
        json_schema_extra={"assumption": "not the paper's mechanism: the spring variant's torso-pitch damper"})
    bearing_friction_nm: Float = Field(0.0, le=1, ge=0, description="dry friction of the boom's pitch bearing (Nm; MuJoCo frictionloss on rooty)",
        json_schema_extra={"assumption": "the paper gives no boom bearing: no dry friction (0 Nm; 0.02 Nm also walks, but its stick-slip makes the walk rougher than its linearisation: issue 17 research)"})
    bearing_damping: Float = Field(0.01, le=0.1, ge=0, description="viscous friction of the boom's pitch bearing (Nms/rad), small by its bound",
        json_schema_extra={"assumption": "the paper gives no boom bearing: a small viscous friction of its pitch bearing (searched with the gait)"})
    mass_x_kg: Float = Field(1.6, le=10, ge=0, description="the boom's effective mass for the hip's horizontal motion (kg; armature on rootx: "
        "inertia without weight, the boom's rotation about its pivot seen at the robot)",
        json_schema_extra={"assumption": "the paper gives no boom inertia (RABBIT's makers modelled theirs): its effective mass along the walk, "
                           "searched (no boom mass: no walk found)"})
    mass_z_kg: Float = Field(0.9, le=10, ge=0, description="the boom's effective mass for the hip's vertical motion (kg; armature on rootz: "
        "inertia without weight, a counterbalanced boom)",
        json_schema_extra={"assumption": "the paper gives no boom inertia: its effective mass for vertical motion, searched (counterbalanced: no "
                           "weight added)"})


class TorsoConfig(_Strict):
    """The torso's mass distribution (paper, Sec. 2: mass 1.0 kg only; the robot is 0.4 m tall with 0.2 m leg links,
    so the torso hardly rises above the hips)."""

    com_x_m: Float = Field(0.014, ge=-0.1, le=0.1, description="torso centre of mass ahead of the hip axis (m)",
        json_schema_extra={"assumption": "the paper gives the torso's mass only: its centre of mass slightly ahead of the hip axis (searched)"})
    com_z_m: Float = Field(-0.005, ge=-0.1, le=0.2, description="torso centre of mass above the hip axis (m; negative = "
                           "below: motors and electronics hanging at hip level)",
        json_schema_extra={"assumption": "the paper gives the torso's mass only; the robot (0.4 m tall, 0.2 m leg links) leaves little torso above "
                           "the hips: at the hip axis (searched at or below it)"})
    inertia_kgm2: Float = Field(0.021, ge=1e-5, le=0.1, description="torso pitch inertia about its centre of mass (kg m^2)",
        json_schema_extra={"assumption": "the paper gives the torso's mass only, not its inertia (searched: a wide torso, radius of gyration 0.14 m)"})


class RobotConfig(_Strict):
    model: str | None = Field(None, description="MJCF file; null = models/biped5.xml (the paper's 5-link biped)",
        json_schema_extra={"paper": "Sec. 2: the planar 5-link biped's masses and link lengths (inertias, soles and joint friction are ours)"})
    legs: str | None = Field(None, max_length=2000, description="the legs' joints by kind and feet, "
                             "'L: hip=J knee=J foot=F; R: ...' (see robot/description.py); null = the model's "
                             "bipedcli.legs text, else joints <kind>_l / <kind>_r and feet foot_l / foot_r",
        json_schema_extra={"paper": "Sec. 2: each leg of the 5-link biped has a hip and a knee (the model's names for them)"})
    root: Literal["boom", "free"] = Field("boom", description="boom: the root joints are the tether boom of "
        "robot.boom (its masses, bearing, pitch spring) and the torso's mass distribution is robot.torso's; free: the "
        "model's root joints and torso as the model has them (a robot without a boom: Gymnasium's Walker2d)",
        json_schema_extra={"paper": "Sec. 2: a tether boom holds the robot in the sagittal plane (free: a model without one)"})
    signs: dict[str, float] | None = Field(None, description="each joint's sign against the paper's convention "
        "(hip and knee flexion, ankle dorsiflexion positive), by kind or joint name: {knee: -1}; null = the model's "
        "bipedcli.signs text, else 1 (robot/actuation.py)",
        json_schema_extra={"paper": "Sec. 5, Fig. 2: the paper's joint angles (hip and knee flexion positive)"})
    zeros: dict[str, float] | None = Field(None, description="each joint's model angle (rad) at the paper's 0, by kind "
        "or joint name; null = the model's bipedcli.zeros text, else 0",
        json_schema_extra={"paper": "Sec. 5, Fig. 2: the paper's joint angles (0 = the leg straight under the torso)"})
    boom: BoomConfig = BoomConfig()
    torso: TorsoConfig = TorsoConfig()
    knee_gear: Float = Field(2.0, le=100, ge=0.1, description="knee transmission ratio (paper: 2.0)",
        json_schema_extra={"paper": "Sec. 2: the knees' wire transmission ratio", "paper_value": "KNEE_GEAR"})
    motor_torque_limit_nm: Float = Field(1.5, le=100, ge=0.01, description="motor torque limit (paper's experiment: 1.5 Nm)",
        json_schema_extra={"paper": "Sec. 6: the real robot's torque command limit (applied in our simulation as well)", "paper_value": "TORQUE_LIMIT_NM"})
    foot_friction: Float | None = Field(1.0, le=10, ge=0.01, description="foot-floor friction coefficient (null = the "
                                        "model's own); paper: not given",
        json_schema_extra={"assumption": "the paper does not give the friction between foot and floor"})
    contact_timeconst_s: Float | None = Field(0.004, ge=0.0005, le=0.1, description="MuJoCo contact stiffness as a time "
                                              "constant (null = the model's own; paper: linear spring-damper, constants not given)",
        json_schema_extra={"assumption": "the paper's ground contact is a linear spring-damper without constants; MuJoCo's soft contact stands in"})
    contact_dmin: Float | None = Field(None, ge=0.0001, le=0.9999, description="MuJoCo contact impedance at zero "
                                       "penetration (solimp's dmin) of the feet and the ground; it rises to 0.95 over "
                                       "1 mm; null = the model's own (MuJoCo's default 0.9)",
        json_schema_extra={"assumption": "the paper's ground contact is a linear spring-damper without constants: "
                           "a contact that is soft at first touch (a low dmin) is a foot pad's compliance, ours"})
    foot_radius_m: Float | None = Field(0.025, ge=0.005, le=0.3, description="radius of each round (sphere) foot (m), "
                                        "its lowest point kept where the model has it (the leg's length unchanged): "
                                        "a larger radius rolls the contact forward with the shank; null = the model's own "
                                        "(biped5.xml: 0.02 m)",
        json_schema_extra={"assumption": "the paper gives no foot shape (its group's Humanoids 2004 paper: 'point or round "
                           "feet without ankle joints'): a round foot's radius, ours"})


class PDConfig(_Strict):
    """Low-gain PD tracking of the DMP outputs (paper: 'low-gain PD', gains not given)."""

    kp_hip: Float = Field(5.0, le=1e4, ge=0, description="Nm/rad",
        json_schema_extra={"assumption": "the paper says 'low-gain PD' only: hip stiffness tuned by us"})
    kd_hip: Float = Field(0.09, le=1e3, ge=0, description="Nms/rad",
        json_schema_extra={"assumption": "the paper says 'low-gain PD' only: hip damping tuned by us"})
    kp_knee: Float = Field(13.0, le=1e4, ge=0, description="Nm/rad (at the joint)",
        json_schema_extra={"assumption": "the paper says 'low-gain PD' only: knee stiffness tuned by us"})
    kd_knee: Float = Field(0.025, le=1e3, ge=0, description="Nms/rad (at the joint)",
        json_schema_extra={"assumption": "the paper says 'low-gain PD' only: knee damping tuned by us"})
    kp_ankle: Float = Field(2.0, le=1e4, ge=0, description="Nm/rad (a robot with ankles only)",
        json_schema_extra={"assumption": "the paper's robot has no ankles: a robot with ankles' ankle stiffness, low like "
                           "the others (a compliant ankle lets the sole settle flat)"})
    kd_ankle: Float = Field(0.02, le=1e3, ge=0, description="Nms/rad (a robot with ankles only)",
        json_schema_extra={"assumption": "the paper's robot has no ankles: the ankle damping of a robot with ankles, low like the others"})

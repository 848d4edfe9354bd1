"""The paper's numbers, in one place (Nakanishi et al. 2004; ``shared/paper/NOTES.md`` restates them).

Everything that compares with the paper (report, plots, the score D of ``score``, tests)
reads them from here. Forces are in N, positive forward; phases in rad of phi_ref.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PaperNumber:
    key: str
    value: float
    unit: str
    what: str
    where: str  # section / figure
    at_phase_rad: tuple[float, ...] = ()


def _n(key, value, unit, what, where, at=()):
    return PaperNumber(key, value, unit, what, where, tuple(at))


# ---------------------------------------------------------------- Section 5: simulation
DEMO_PERIOD_S = _n("demo_period_s", 1.17, "s", "demonstration period (FFT + autocorrelation)", "Sec. 5")
DEMO_FREQUENCY_HZ = _n("demo_frequency_hz", 0.855, "Hz", "demonstration frequency", "Sec. 5")
STEP_PERIOD_S = _n("step_period_s", 0.387, "s", "converged stepping period", "Fig. 5")
OMEGA_RAD_S = _n("omega_rad_s", 8.12, "rad/s", "converged CPG frequency", "Fig. 5")
FWD_RESET_MAX_N = _n("fwd_reset_max_n", 9.1, "N", "largest tolerated forward push, with phase resetting", "Sec. 5", (1.1,))
FWD_RESET_MIN_N = _n("fwd_reset_min_n", 2.2, "N", "smallest tolerated forward push, with phase resetting", "Sec. 5", (2.7,))
BWD_RESET_MAX_N = _n("bwd_reset_max_n", -2.4, "N", "largest tolerated backward push, with phase resetting", "Sec. 5", (4.9,))
BWD_RESET_MIN_N = _n("bwd_reset_min_n", -1.0, "N", "smallest tolerated backward push, with phase resetting", "Sec. 5",
                     (0.4, 0.5))
FWD_NO_RESET_AT_1_1_N = _n("fwd_no_reset_at_1.1_n", 3.9, "N", "largest tolerated forward push without phase "
                           "resetting (at phi = 1.1)", "Sec. 5", (1.1,))

#: the seven numbers of the score D (issue 11): magnitudes are compared for the backward pushes
SCORE_NUMBERS = (STEP_PERIOD_S, OMEGA_RAD_S, FWD_RESET_MAX_N, FWD_RESET_MIN_N, BWD_RESET_MAX_N, BWD_RESET_MIN_N,
                 FWD_NO_RESET_AT_1_1_N)
#: every result number of Section 5 (the report's paper-vs-ours table holds each)
SECTION_5_RESULTS = (DEMO_PERIOD_S, DEMO_FREQUENCY_HZ, *SCORE_NUMBERS)
#: the push numbers by the sweep's (condition, direction)
PUSH_NUMBERS = {
    ("phase_reset", "forward"): (FWD_RESET_MAX_N, FWD_RESET_MIN_N),
    ("phase_reset", "backward"): (BWD_RESET_MAX_N, BWD_RESET_MIN_N),
    ("no_phase_reset", "forward"): (FWD_NO_RESET_AT_1_1_N,),
}

# set-up values the paper gives (the config's defaults use them)
R0 = 0.7
KNEE_OFFSET_RAD = 0.375
OMEGA0_RAD_S = 4.83
ADAPTATION_GAINS = (0.2, 0.5, 0.8)
RESET_GAIN = 1.0  # eq 17: a full reset of phi_ref at heel strike
SIMULATION_RESET_OFFSET_RAD = 0.0  # eq 17: the simulation resets phi_ref to phi_robot, no offset (alpha is eq 20's, the robot's)
PUSH_DURATION_S = 0.1
PUSH_PHASE_STEP_RAD = 0.1
TORQUE_LIMIT_NM = 1.5  # the real robot's (Sec. 6)
KNEE_GEAR = 2.0  # Sec. 2
TIMESTEP_S = 0.001  # SD/FAST, Runge-Kutta at 1 ms

# ---------------------------------------------------------------- Section 6: the real robot
EXPERIMENT_OMEGA0_RAD_S = 5.71  # period 1.1 s
EXPERIMENT_K0 = 0.05  # K = K0 / n
EXPERIMENT_RESET_OFFSET_RAD = 0.8  # alpha of eq 20
EXPERIMENT_STEP_PERIOD_S = _n("experiment_step_period_s", 0.37, "s", "stepping period on the real robot "
                              "('about 0.37 s')", "Sec. 6")
SEESAW_CENTRE_HEIGHT_M = 0.007
SEESAW_PLATE_THICKNESS_M = 0.002
CORK_SHEET_THICKNESS_M = 0.003

"""The score D (issue 11): RMS of ln(ours / paper) over the paper's seven Section 5 numbers."""

import math

import pandas as pd
import pytest

from bipedcli.experiments import score as sc
from bipedcli.settings.paper import SCORE_NUMBERS


def paper_numbers():
    return {n.key: n.value for n in SCORE_NUMBERS}


def test_the_papers_own_numbers_score_zero_and_backward_is_by_magnitude():
    s = sc.score(paper_numbers())
    assert s["D"] == pytest.approx(0.0) and s["complete"] and s["n_terms"] == 7
    assert s["paper"]["bwd_reset_max_n"] == 2.4 and s["paper"]["bwd_reset_min_n"] == 1.0


def test_terms_and_rms():
    ours = paper_numbers()
    ours["fwd_reset_min_n"] = 2.2 * math.e  # ln ratio 1
    ours["bwd_reset_min_n"] = -1.0 / math.e  # -1 (the sign of a backward force does not matter)
    s = sc.score(ours)
    assert s["terms"]["fwd_reset_min_n"] == pytest.approx(1.0)
    assert s["terms"]["bwd_reset_min_n"] == pytest.approx(-1.0)
    assert s["D"] == pytest.approx(math.sqrt(2 / 7))


def test_zero_force_is_floored_and_missing_numbers_are_left_out():
    ours = paper_numbers()
    ours["fwd_reset_min_n"] = 0.0
    ours["omega_rad_s"] = None
    s = sc.score(ours, floor_n=0.1)
    assert s["terms"]["fwd_reset_min_n"] == pytest.approx(math.log(0.1 / 2.2))
    assert s["terms"]["omega_rad_s"] is None and not s["complete"] and s["n_terms"] == 6
    assert sc.score({})["D"] is None
    assert sc.describe(s)[0].startswith("score    D =")


def test_numbers_from_a_sweep_table_and_the_no_reset_value_interpolated_at_1_1():
    rows = []
    for reset in (True, False):
        for d, sign in (("forward", 1), ("backward", -1)):
            for ph, f in ((0.0, 3.0), (1.0, 5.0), (2.0, 7.0), (3.0, 2.0)):
                rows.append({"phase_rad": ph, "direction": d, "phase_reset": reset, "max_force_n": sign * f})
    df = pd.DataFrame(rows)
    n = sc.numbers({"fell": False, "step_period_s": 0.4, "omega_final_rad_s": 8.0}, df)
    assert n["fwd_reset_max_n"] == 7.0 and n["fwd_reset_min_n"] == 2.0
    assert n["bwd_reset_max_n"] == 7.0 and n["bwd_reset_min_n"] == 2.0
    assert n["fwd_no_reset_at_1.1_n"] == pytest.approx(5.2)
    assert n["step_period_s"] == 0.4 and n["omega_rad_s"] == 8.0
    # without a walk, the sweep's warm-up gives period and omega; a fallen walk gives none
    assert sc.numbers(None, df, {"step_period_s": 0.39, "omega_rad_s": 8.4})["omega_rad_s"] == 8.4
    assert sc.numbers({"fell": True, "step_period_s": 0.4}, df)["step_period_s"] is None
    # on the grid: exact
    assert sc.force_at_phase([0.0, 1.1, 2.0], [1.0, 4.0, 2.0], 1.1) == 4.0

"""The Floquet core (bipedcli.experiments.stability.numerics) on systems whose multipliers are known."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bipedcli.experiments.stability.numerics import (
    dominant,
    eig_sorted,
    fixed_point,
    floquet,
    jacobian,
    predict,
    relative_error,
    steps,
)

E = math.exp(-4 * math.pi)  # the Hopf normal form's radial multiplier over one turn


def hopf_r(r0: float, t: float) -> float:
    """r(t) of r' = r (1 - r^2) (closed form)."""
    return 1.0 / math.sqrt(1.0 + (1.0 / r0**2 - 1.0) * math.exp(-2.0 * t))


def hopf_section(x):
    """The return map of r' = r(1 - r^2), theta' = 1 on the section theta = 0: r -> r(2 pi)."""
    return np.array([hopf_r(float(x[0]), 2 * math.pi)])


def hopf_cartesian(p):
    """The same flow from any point (x, y) near the section to its next crossing of theta = 0:
    a map of the full state, whose output lies on the section (y = 0)."""
    x, y = p
    r0, th0 = math.hypot(x, y), math.atan2(y, x)
    t = 2 * math.pi - th0
    return np.array([hopf_r(r0, t), 0.0])


def hopf_integrated(p):
    """The Cartesian map by numerical integration with event location (what a simulation does)."""
    def f(t, s):
        x, y = s
        q = 1 - x * x - y * y
        return [x * q - y, y * q + x]

    def section(t, s):
        return s[1]

    section.direction = 1.0
    section.terminal = True
    # start past the section: integrate a quarter turn first so that the start is not an event
    sol = solve_ivp(f, (0, 0.5), p, rtol=1e-12, atol=1e-13, method="DOP853")
    sol = solve_ivp(f, (0.5, 20), sol.y[:, -1], rtol=1e-12, atol=1e-13, method="DOP853", events=section)
    return sol.y_events[0][0]


def test_hopf_section_multiplier_from_a_rough_guess():
    res = floquet(hopf_section, np.array([1.3]), eps=1e-6, tol=1e-13)
    assert res.fixed.converged and res.x_star[0] == pytest.approx(1.0, abs=1e-12)
    assert res.multipliers[0].real == pytest.approx(E, rel=1e-5) and res.multipliers[0].imag == 0
    assert res.stable and res.max_abs == pytest.approx(E, rel=1e-5)


def test_hopf_full_state_map_has_the_radial_multiplier_and_a_zero_along_the_flow():
    res = floquet(hopf_cartesian, np.array([0.8, 0.05]), eps=1e-6, tol=1e-13)
    assert np.allclose(res.x_star, [1.0, 0.0], atol=1e-10)
    mags = sorted(np.abs(res.multipliers))
    assert mags[0] < 1e-9 and mags[1] == pytest.approx(E, rel=1e-4)


def test_hopf_integrated_with_event_location_and_the_effect_of_eps():
    x_star = np.array([1.0, 0.0])
    errs = {}
    for eps in (1e-2, 1e-4, 1e-6):
        res = floquet(hopf_integrated, x_star, eps=eps, find_fixed_point=False)
        errs[eps] = abs(res.max_abs - E)
    # the solver's tolerance (1e-12) is the map's noise: eps = 1e-4 is within 1e-9 of exp(-4 pi)
    assert errs[1e-4] < 1e-8
    # too small a step amplifies the noise (error ~ noise / eps), too large a step the curvature (~ eps^2)
    assert errs[1e-6] > errs[1e-4] and errs[1e-2] > errs[1e-4]


def test_linear_map_exact_for_any_eps_fixed_point_in_one_newton_step():
    th = 0.7
    A = np.array([[0.6 * math.cos(th), -0.6 * math.sin(th), 0.0],
                  [0.6 * math.sin(th), 0.6 * math.cos(th), 0.0],
                  [0.0, 0.0, -0.3]])
    b = np.array([1.0, -2.0, 0.5])

    def P(x):
        return A @ x + b

    x_true = np.linalg.solve(np.eye(3) - A, b)
    for eps in (1e-8, 1e-4, 1.0):
        res = floquet(P, np.zeros(3), eps=eps, tol=1e-12)
        assert np.allclose(res.jacobian, A, atol=1e-7)
        assert np.allclose(res.x_star, x_true, atol=1e-10)
        mult = sorted(res.multipliers, key=lambda z: (abs(z), z.imag))
        assert mult[0] == pytest.approx(-0.3)
        assert sorted(z.imag for z in mult[1:]) == pytest.approx([-0.6 * math.sin(th), 0.6 * math.sin(th)])
        assert [z.real for z in mult[1:]] == pytest.approx([0.6 * math.cos(th)] * 2)
        assert res.max_abs == pytest.approx(0.6)
        assert res.fixed.iterations <= 2  # Newton on an affine map: one step (plus none)
    # plain iteration converges at the rate of the largest multiplier
    fp = fixed_point(P, np.zeros(3), method="iterate", tol=1e-10, max_iter=200)
    assert fp.converged and np.allclose(fp.x, x_true, atol=1e-9) and 30 < fp.iterations < 80


def test_eps_truncation_and_noise():
    # a smooth nonlinear map with a known Jacobian at x0
    def P(x):
        return np.array([0.5 * math.sin(x[0]) + 0.2 * x[1] + x[1] ** 3, -0.4 * math.tan(x[1]) + x[0] ** 2])

    x0 = np.array([0.3, 0.2])
    J0 = np.array([[0.5 * math.cos(0.3), 0.2 + 3 * 0.2**2], [2 * 0.3, -0.4 / math.cos(0.2) ** 2]])
    e = {eps: np.abs(jacobian(P, x0, eps, scale=np.ones(2)) - J0).max() for eps in (1e-1, 1e-2, 1e-12)}
    assert e[1e-2] < e[1e-1] / 50  # O(eps^2)
    assert e[1e-12] > 1e-6 * e[1e-2]  # round-off: 1e-16 / 1e-12 is no longer small

    def noisy(x, noise=1e-9):
        return P(x) + noise * np.sin(1e7 * (x[0] + 2 * x[1]) + 1.0)

    a = np.abs(jacobian(noisy, x0, 1e-6, scale=np.ones(2)) - J0).max()
    b = np.abs(jacobian(noisy, x0, 1e-3, scale=np.ones(2)) - J0).max()
    assert a > 1e-5 and b < a / 10  # a noisy map needs a larger eps


def test_batch_evaluation_and_steps():
    calls = []

    def many(xs):
        calls.append(len(xs))
        return [2 * x for x in xs]

    J = jacobian(None, np.array([3.0, 0.1]), 1e-6, map_many=many)
    assert calls == [4] and np.allclose(J, 2 * np.eye(2))
    assert np.allclose(steps(np.array([3.0, 0.1, -20.0]), 1e-6), [3e-6, 1e-6, 2e-5])
    with pytest.raises(ValueError):
        steps(np.zeros(2), 0.0)
    with pytest.raises(ValueError):
        steps(np.zeros(2), float("nan"))


def test_helpers():
    w, V = eig_sorted(np.diag([0.1, -0.9, 0.5]))
    assert np.allclose(w, [-0.9, 0.5, 0.1]) and np.allclose(np.abs(V[:, 0]), [0, 1, 0])
    top = dominant(np.array([0.1, 3.0, -1.0]), ["a", "b", "c"], k=2)
    assert [t["name"] for t in top] == ["b", "c"] and top[0]["weight"] == pytest.approx(9 / 10.01)
    A = np.array([[0.5, 1.0], [0.0, 0.5]])
    assert np.allclose(predict(A, [1.0, 1.0], 2), A @ A @ [1.0, 1.0])
    assert relative_error(np.array([1.0, 0.0]), np.array([1.0, 0.1])) == pytest.approx(0.1)
    assert relative_error(np.zeros(2), np.zeros(2)) == float("inf")


def test_newton_reports_non_convergence():
    fp = fixed_point(lambda x: x + 1.0, np.zeros(1), max_iter=3)  # no fixed point
    assert not fp.converged and 1 <= fp.iterations <= 3 and fp.residual == pytest.approx(1.0)


@pytest.mark.slow
def test_the_walks_decay_and_the_agreement_rule():
    """The check of floquet.json against the walk: a decay fitted as exp(slope of ln |d_k|), the agreement
    within 0.05 (issue 17, 6). The end-to-end value on the defaults is in tests/test_analyze.py."""
    from bipedcli.experiments.stability.decay import agreement

    assert agreement(0.886, {"decay_per_stride": 0.887}) == {
        "difference": pytest.approx(0.001), "agrees": True, "tolerance": 0.05, "compared_with": "max |lambda|",
        "max_abs_difference": pytest.approx(0.001)}
    assert agreement(0.76, {"decay_per_stride": 0.84})["agrees"] is False
    # with the Jacobian's prediction of the same fit: compared with that, max |lambda|'s difference kept beside
    a = agreement(0.731, {"decay_per_stride": 0.781}, predicted={"decay_per_stride": 0.798})
    assert a["difference"] == pytest.approx(0.017) and a["agrees"] and a["max_abs_difference"] == pytest.approx(0.05)
    assert a["compared_with"] == "the stride map's prediction of the fit"
    # J^k's prediction beside the map's own (issue 28): its difference and whether the push is in the linear range
    a = agreement(0.757, {"decay_per_stride": 0.837}, predicted={"decay_per_stride": 0.822,
                                                                  "jacobian_decay_per_stride": 0.761, "linear": False})
    assert a["agrees"] and a["jacobian_difference"] == pytest.approx(0.076) and a["linear"] is False
    assert agreement(0.731, {"decay_per_stride": 0.90}, predicted={"decay_per_stride": 0.798})["agrees"] is False
    assert agreement(None, {"decay_per_stride": 0.8})["agrees"] is None


def test_the_figure_draws_a_result_where_one_condition_has_no_multipliers():
    """A condition whose self-check failed has max_abs None: the figure names it and draws the other
    (it raised a TypeError in a study of the 7-link's contact impedance)."""
    from bipedcli.experiments.stability.floquet import _no_result, floquet_figure
    from bipedcli.settings.config import load_config

    cfg = load_config()
    good = {"multipliers_re": [0.5, -0.2], "multipliers_im": [0.1, 0.0], "max_abs": 0.51,
            "multipliers_abs_eps2": [0.51, 0.2]}
    result = {"eps": 1e-6, "eps2": 1e-5, "conditions": {
        "phase_reset": good, "no_phase_reset": _no_result(cfg, "no_phase_reset", "the self-check failed", True)}}
    png = floquet_figure(result)
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    result["conditions"] = {k: _no_result(cfg, k, "fell", False) for k in ("phase_reset", "no_phase_reset")}
    assert floquet_figure(result)[:4] == b"\x89PNG"


def test_multipliers_at_eps_and_eps2_that_disagree_are_not_claimed():
    """The 7-link with a chattering toe passed the self-check at one eps with max |lambda| 1.28 and gave 0.74 at
    eps2: a map rough at those scales. Beyond analyze.eps_max_rel_diff no multipliers are claimed."""
    from bipedcli.experiments.stability.floquet import _claimed
    from bipedcli.experiments.stability.options import AnalyzeConfig
    from bipedcli.settings.config import load_config

    cfg, acfg = load_config(), AnalyzeConfig()
    rough = {"max_abs": 1.278, "max_abs_eps2": 0.738, "eps_rel_diff": abs(1.278 - 0.738) / 1.278,
             "selfcheck_rel_error": 0.3, "stable": False}
    out = _claimed(cfg, "phase_reset", rough, acfg)
    assert out["max_abs"] is None and "disagree" in out["error"] and "analyze.eps_max_rel_diff" in out["error"]
    assert out["rejected_max_abs"] == 1.278 and out["rejected_max_abs_eps2"] == 0.738 and not out["stable"]
    smooth = dict(rough, max_abs=0.7863, max_abs_eps2=0.7863, eps_rel_diff=2e-5)
    assert _claimed(cfg, "phase_reset", smooth, acfg) is smooth
    quick = dict(rough, max_abs_eps2=None, eps_rel_diff=None)  # reproduce --quick: no eps2, nothing to compare
    assert _claimed(cfg, "phase_reset", quick, acfg) is quick


@pytest.mark.slow
def test_the_map_agrees_with_the_walk_on_the_spring_boom_at_alpha_0_3(tmp_path):
    """Issue 28 item 5: on the spring boom with cpg.reset_offset_rad 0.3 the dominant multiplier is 0.757 but the
    walk's push decays at 0.837. The map is right (its forks' own strides after the walk's push decay at 0.82) but
    nonlinear at that push size: J^k predicted 0.761 and the check failed. Compared with the map's own strides it
    agrees; J^k's fit is kept beside, flagged as outside the linear range."""
    import json

    from typer.testing import CliRunner

    from bipedcli.cli.app import app

    out = tmp_path / "floquet"
    res = CliRunner().invoke(app, ["analyze", "floquet", "--config", "spring_boom.yaml", "--set",
                                   "cpg.reset_offset_rad=0.3", "--workers", "2", "--out", str(out)])
    assert res.exit_code == 0, res.output
    c = json.loads((out / "floquet.json").read_text())["conditions"]["phase_reset"]
    d, p, a = c["walk_decay"], c["walk_decay_predicted"], c["walk_agreement"]
    assert a["agrees"], (c["max_abs"], d["decay_per_stride"], p)
    assert a["difference"] == pytest.approx(abs(p["decay_per_stride"] - d["decay_per_stride"]))
    # J^k reads the multiplier (one real, isolated mode) and misses the walk: the push is past the linear range
    assert abs(p["jacobian_decay_per_stride"] - c["max_abs"]) < 0.02
    assert p["decay_per_stride"] > p["jacobian_decay_per_stride"] + 0.04 and a["linear"] is False


def test_the_report_flags_multipliers_that_do_not_describe_the_walks_push():
    """Issue 28: where the map's own strides agree with the walk but J^k does not (linear: false), the report
    says so (flagged), and where both agree it does not."""
    from bipedcli.experiments.stability.decay import agreement
    from bipedcli.report.stability import _walk_check_html

    def conds(jac):
        pred = {"decay_per_stride": 0.822, "jacobian_decay_per_stride": jac, "linear": abs(jac - 0.822) <= 0.05}
        decay = {"decay_per_stride": 0.837, "push_n": 0.5, "fitted_strides": 7}
        return {"phase_reset": {"max_abs": jac, "walk_decay": decay, "walk_decay_predicted": pred,
                                "walk_agreement": agreement(jac, decay, predicted=pred)}}

    flagged = _walk_check_html(conds(0.761))
    assert "class='missing'" in flagged and "J^k predicts 0.761" in flagged and "own strides predict 0.822" in flagged
    fine = _walk_check_html(conds(0.83))
    assert "missing" not in fine and "J^k" not in fine and "within 0.05" in fine


def test_the_prc_summary_of_a_direction_whose_pushes_all_fell_says_so():
    """prc.json for a condition that walks but whose every backward push fell: that direction's shift is None
    with the reason (not a crash on an all-NaN column), the other direction measured; the CLI line prints it."""
    import pandas as pd

    from bipedcli.cli.analyze import _shift
    from bipedcli.experiments.stability.prc import prc_summary

    nan = float("nan")
    rows = []
    for reset in (True, False):
        for d, shifts in (("forward", [0.1, -0.3]), ("backward", [nan, nan])):
            for ph, x in zip((0.0, 1.0), shifts):
                rows.append({"phase_reset": reset, "direction": d, "phase_rad": ph, "phase_shift_rad": x,
                             "phase_shift_half_rad": x / 2, "phase_shift_next_rad": x, "phase_shift_next_half_rad": x / 2,
                             "gsn": abs(x), "gsn_half": abs(x) / 2})
    s = prc_summary(pd.DataFrame(rows), {})
    c = s["conditions"]["phase_reset"]
    assert c["walking"] and c["pushes_fallen"] == 2 and c["max_abs_phase_shift_rad"] == pytest.approx(0.3)
    assert c["forward"]["max_abs_at_phase_rad"] == 1.0 and c["forward"]["mean_phase_shift_rad"] == pytest.approx(-0.1)
    assert c["backward"]["mean_phase_shift_rad"] is None and c["backward"]["error"] == "every push fell"
    assert _shift(c, "backward") == "n/a (every push fell)" and _shift(c, "forward") == "-0.1000 rad"


def test_the_walk_checks_mean_over_starts_sees_a_wrong_map():
    """Issue 28: one walk's deviation after a push carries the grid's noise, driven through the slow mode (on the
    defaults at K 0.2 a 1 mN push moves a detected step period by 1-6 ms within two strides, and single walks'
    rates spread from 0.85 to 1.03), so the check averages over starts (decay.mean_decay). On a model of that
    (a slow complex pair 0.94 +- 0.096i as at K 0.2, each walk with its own noise of that size: 16 walks, ten
    seeds) the mean's rate agrees with the true map's prediction, and is told from a map whose J is 1.1 times too
    large; a single walk's rate is off by more than the mean's standard error."""
    from bipedcli.experiments.stability.decay import agreement, fit_decay, mean_decay

    J = np.array([[0.94, -0.0962], [0.0962, 0.94]])
    x0 = np.array([0.054, -0.12])  # omega_ref's deviation rises to 0.08 rad/s at stride 7 and decays, as at K 0.2

    def curve(A, n=30):
        out, x = [], x0.copy()
        for _ in range(n):
            out.append(x[0])
            x = A @ x
        return np.array(out)

    def walk(rng):  # the true map's response plus a noise that the slow mode integrates (one per walk)
        e, y = np.zeros(2), []
        for _ in range(30):
            y.append(e[0])
            e = J @ e + rng.normal(0.0, 0.015, 2)
        return curve(J) + np.array(y)

    right, wrong, single = [], [], []
    for seed in range(10):
        rng = np.random.default_rng(seed)
        D = np.array([walk(rng) for _ in range(16)])
        fit = mean_decay(D, 0.0)
        assert fit["rate"] is not None and len(fit["at"]) >= 6 and 0 < fit["rate_se"] < 0.025
        decay = {"decay_per_stride": fit["rate"], "decay_se": fit["rate_se"]}
        for A, out in ((J, right), (1.1 * J, wrong)):
            out.append(agreement(0.945, decay, predicted={"decay_per_stride": fit_decay(curve(A), 0.0,
                                                                                        at=fit["at"])[0]}))
        single.append(np.std([fit_decay(d, 0.0, at=fit["at"])[0] for d in D]) / fit["rate_se"])
    assert all(a["agrees"] for a in right)
    assert sum(a["agrees"] is False for a in wrong) >= 8
    assert np.median([a["difference_in_se"] for a in wrong]) > 3 > np.median([a["difference_in_se"] for a in right])
    assert np.median(single) > 2  # why one walk was not enough


def test_the_walk_checks_next_push_is_scaled_by_what_the_last_lacked():
    """decay.next_push: the deviation grows with the push and the walk's noise does not, so a fit whose rate is
    known to 2 se = 0.08 (1.6 times the tolerance) asks for about 1.6 times the push, and a mean whose sixth largest
    deviation is two thirds of its floor for about 1.5 times; never less than sqrt 2, never more than twice,
    and the largest push is tried once."""
    from bipedcli.experiments.stability.decay import JUMP_MARGIN, MAX_PUSH_N, PUSH_STEP, next_push

    fitted = {"rate": 0.9, "rate_se": 0.05, "floor": 0.01, "mean": np.zeros(30)}
    assert next_push(0.2, dict(fitted, rate_se=0.04)) == pytest.approx(0.2 * 1.6 * JUMP_MARGIN)
    assert next_push(0.2, dict(fitted, rate_se=0.013)) == pytest.approx(0.2 * PUSH_STEP)  # nearly there: one step
    mean = np.r_[0.0, 0.0, np.full(6, 0.01 / 1.5), np.zeros(22)]  # six strides at two thirds of the floor
    unfitted = {"rate": None, "rate_se": None, "floor": 0.01, "mean": mean}
    assert next_push(0.2, unfitted) == pytest.approx(0.2 * 1.5 * JUMP_MARGIN)
    assert next_push(0.2, dict(unfitted, mean=np.zeros(30))) == pytest.approx(0.4)  # nothing seen: at most twice
    assert next_push(0.2, dict(fitted, rate_se=0.1)) == pytest.approx(0.4)
    assert next_push(10.0, unfitted) == MAX_PUSH_N and next_push(MAX_PUSH_N, unfitted) > MAX_PUSH_N

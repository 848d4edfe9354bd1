"""The loop's typed records (sim/records.py, robot/terrain.TerrainSummary): what they hold and write."""

from types import SimpleNamespace

import pytest

from bipedcli.robot.terrain import CROSS_MARGIN_M, TerrainSummary
from bipedcli.settings.config import load_config
from bipedcli.sim.records import NO_PUSH, Push, StopSummary, Strike, TrialCondition


def test_a_push_is_the_start_end_force_triple_the_kernel_unpacks():
    p = Push.starting(1.25, 0.1, -3.0)
    start, end, force = p
    assert (start, end, force) == (1.25, 1.25 + 0.1, -3.0) and p.force_n == -3.0
    assert NO_PUSH == (0.0, 0.0, 0.0) and NO_PUSH.end_s == 0.0


def test_a_condition_sets_resetting_and_adaptation_together():
    ctrl = SimpleNamespace(phase_reset=True, adaptation=True)
    TrialCondition.named("no_phase_reset").apply(ctrl)
    assert (ctrl.phase_reset, ctrl.adaptation) == (False, False)
    TrialCondition.named("phase_reset").apply(ctrl)
    assert (ctrl.phase_reset, ctrl.adaptation) == (True, True)
    with pytest.raises(ValueError, match="phase_reset"):
        TrialCondition.named("reset")


def test_the_stop_record_writes_summary_json_s_keys_in_order():
    d = StopSummary(8.0, 8.2, "L", stopped=True, stopping_time_s=1.5).to_dict()
    assert list(d) == ["stop_at_s", "stop_strike_s", "stop_strike_leg", "stopped", "stopping_time_s",
                       "stopping_distance_m", "final_speed_m_s"]
    assert d["stop_strike_leg"] == "L" and d["stopped"] is True and d["stopping_distance_m"] is None


def test_the_terrain_record_counts_the_strikes_on_and_past_the_feature():
    flat = TerrainSummary.of(load_config(), [], 3.0).to_dict()
    assert flat["terrain_kind"] == "flat" and flat["crossed_feature"] is None and flat["steps_on_feature"] is None
    cfg = load_config(overrides=["terrain.kind=step", "terrain.step_height_m=0.004"])
    rec = TerrainSummary.of(cfg, [], 0.0)
    a, b = rec.feature_start_x_m, rec.feature_end_x_m
    strike = lambda x, leg: Strike(0.0, leg, None, 8.0, 0.0, x)  # noqa: E731
    past = b + CROSS_MARGIN_M + 0.01
    rec = TerrainSummary.of(cfg, [strike(a, "L"), *(strike(past, leg) for leg in "LRLR")], past + 0.2)
    assert rec.steps_on_feature == 1 and rec.crossed_feature is True
    assert rec.torso_x_past_feature_m == pytest.approx(past + 0.2 - b)
    assert not TerrainSummary.of(cfg, [strike(past, "L")] * 4, past).crossed_feature  # one foot only


def test_a_tables_phase_reset_column_and_the_condition_names_map_both_ways():
    from bipedcli.sim.records import CONDITIONS, condition_name, resets

    assert [condition_name(resets(c)) for c in CONDITIONS] == list(CONDITIONS)
    assert resets("phase_reset") is True and resets("no_phase_reset") is False
    with pytest.raises(ValueError):
        resets("resetting")


def test_the_walk_summary_writes_its_keys_then_the_warnings_terrain_and_stop():
    from dataclasses import fields

    from bipedcli.experiments.walk_summary import WalkSummary

    own = [f.name for f in fields(WalkSummary)][:-3]
    rec = WalkSummary(**{k: None for k in own}, terrain=TerrainSummary("flat", "default"))
    d = rec.to_dict()
    assert list(d)[:len(own)] == own and own[0] == "fell" and own[-1] == "assumptions"
    assert "joint_limit_warnings" not in d and "stop_at_s" not in d and list(d)[len(own)] == "terrain_kind"
    rec.joint_limit_warnings, rec.stop = ["hip beyond its range"], StopSummary(8.0, None, None)
    d = rec.to_dict()
    assert list(d)[len(own)] == "joint_limit_warnings" and list(d)[-7:] == list(rec.stop.to_dict())


def test_the_sweeps_tolerance_is_signed_by_direction_and_lists_ties_by_phase():
    from bipedcli.experiments.sweep_summary import summarise, tolerances

    cfg = load_config()
    rows = [{"key": f"{i:03d}_backward_phase_reset", "direction": "backward", "phase_reset": True,
             "phase_rad": p, "max_force_n": f, "n_trials": n, "monotonic": p != 0.5}
            for i, (p, f, n) in enumerate([(0.0, -3.0, 6), (0.5, -1.0, 8), (1.0, -3.0, 4)])]
    t = tolerances(rows[::-1], cfg)["phase_reset.backward"]  # any completion order
    assert (t.max_force_n, t.min_force_n, t.mean_force_n) == (-3.0, -1.0, pytest.approx(-7.0 / 3))
    assert t.max_at_phase_rad == [0.0, 1.0] and t.min_at_phase_rad == [0.5] and t.n_phases == 3
    assert t.trials_per_series == 6.0 and t.non_monotonic_phases_rad == [0.5]
    assert list(summarise(rows, cfg)) == ["phase_reset.backward"]

"""The config fields' metadata: the paper's values and our assumptions, and what is made from it."""

import re
from pathlib import Path

import pytest

from bipedcli.experiments.walk_summary import assumptions as walk_assumptions
from bipedcli.settings import assumptions, paper
from bipedcli.settings.assumptions import (
    leaves,
    markdown_table,
    marked,
    rows,
    show,
    summary,
    values,
)
from bipedcli.settings.config import Config, load_config

README = Path(__file__).resolve().parents[1] / "README.md"
#: every section of the config (and the top-level seed): every leaf of each is marked as the paper's or ours
SECTIONS = tuple(Config.model_fields)


def extra(info) -> dict:
    return info.json_schema_extra if isinstance(info.json_schema_extra, dict) else {}


def test_every_field_of_every_section_is_the_papers_or_ours():
    keys = []
    for key, info in leaves():
        kinds = [k for k in ("assumption", "paper") if k in extra(info)]
        assert len(kinds) == 1, f"{key}: mark it with json_schema_extra 'assumption' or 'paper' (exactly one)"
        keys.append(key)
    assert {k.split(".")[0] for k in keys} == set(SECTIONS) and len(SECTIONS) >= 13
    assert {m.section for m in marked()} == set(SECTIONS) and len(marked()) == len(keys)


def test_the_papers_values_are_the_defaults_and_live_in_paper_py():
    defaults = Config().model_dump(mode="json")
    linked = [m for m in marked("paper") if m.paper_value]
    assert {m.key for m in linked} >= {"cpg.amplitude_r0", "cpg.knee_offset_rad", "cpg.omega0_rad_s",
                                       "cpg.adaptation_gain", "sweep.push_duration_s", "sweep.phase_step_rad",
                                       "robot.knee_gear", "robot.motor_torque_limit_nm", "sim.timestep_s"}
    for m in linked:
        value = getattr(paper, m.paper_value)
        default = assumptions.value_at(defaults, m.key)
        assert default in value if isinstance(value, tuple) else default == value, m.key
    assert marked("paper")[0].source()  # where, without a number
    r0 = next(m for m in linked if m.key == "cpg.amplitude_r0")
    assert r0.source() == f"Sec. 5: the amplitude r0 of eq 2 = {paper.R0:g}"


def test_each_assumption_is_one_sentence():
    for m in marked():
        assert m.text and "\n" not in m.text and not m.text.endswith(".") and len(m.text) <= 160, m.key
        assert not m.text[0].isupper() or m.text.startswith(("Sec.", "MuJoCo")), m.key
    for m in marked("assumption"):
        assert m.paper_value is None, m.key


def test_summary_holds_each_assumption_with_the_value_used():
    cfg = load_config(overrides=["robot.boom.pitch_stiffness=4", "cpg.hip_offset_rad=null"])
    s = summary(cfg)
    assert s["robot.boom.pitch_stiffness"] == {"value": 4.0, "assumption": next(
        m.text for m in marked("assumption") if m.key == "robot.boom.pitch_stiffness")}
    assert s["cpg.hip_offset_rad"]["value"] is None
    assert set(s) == {m.key for m in marked("assumption")}
    assert "cpg.amplitude_r0" not in s  # the paper's
    walk = walk_assumptions(cfg)  # summary.json of a walk: no sweep section, no stumble section
    assert set(walk) == {k for k in s if not k.startswith(("sweep.", "stumble."))} and walk["pd.kp_hip"]["value"] == cfg.pd.kp_hip


def test_report_rows_show_each_stages_value():
    a = values(Config().model_dump(mode="json"), ["pd", "sweep"])
    b = dict(a, **{"pd.kp_hip": 9.0})
    by_key = {r.key: r for r in rows({"learn": {}, "walk_K0.5": b, "sweep": a})}
    assert by_key["pd.kp_hip"].value == f"9 (walk_K0.5); {Config().pd.kp_hip:g} (sweep)" and not by_key["pd.kp_hip"].uniform
    assert by_key["pd.kp_hip"].to_json()["value"] is None
    kd = Config().pd.kd_hip  # one value in every stage: shown once, as a number
    assert by_key["pd.kd_hip"].value == f"{kd:g}" and by_key["pd.kd_hip"].to_json()["value"] == kd
    assert "dmp.n_kernels" not in by_key  # no stage gave a value
    assert list(by_key) == [m.key for m in marked("assumption") if m.key in by_key]  # the config's order


@pytest.mark.parametrize("value,text", [(None, "null"), (True, "true"), (0.25, "0.25"), (30, "30"),
                                        (["forward", "backward"], "[forward, backward]"), ("auto", "auto")])
def test_show(value, text):
    assert show(value) == text


def test_the_readme_holds_the_current_table():
    """Regenerate with `python -m bipedcli.settings.assumptions` and paste it between the markers."""
    text = README.read_text()
    m = re.search(r"<!-- assumptions:start -->\n(.*?)<!-- assumptions:end -->", text, re.S)
    assert m, "README.md lacks the <!-- assumptions:start --> ... <!-- assumptions:end --> markers"
    assert m.group(1) == markdown_table(), "README's assumptions table is stale: python -m bipedcli.settings.assumptions"
    table = markdown_table().splitlines()
    assert len(table) == 2 + len(marked("assumption")) and "`robot.boom.pitch_stiffness` | `10` |" in table[2 + [
        m.key for m in marked("assumption")].index("robot.boom.pitch_stiffness")]


def test_the_sections_each_stage_runs_with():
    assert assumptions.sections_of("learn") == ["demo", "period", "dmp", "lwr"]
    assert "sweep" not in assumptions.sections_of("walk") and "robot" in assumptions.sections_of("walk")
    assert assumptions.sections_of("sweep") == list(Config.model_fields)

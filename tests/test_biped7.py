"""Bring your own robot (issue 19): the bundled 7-link biped with ankles (models/biped7.xml, configs/biped7.yaml),
ankles in the controller, the first step and the log, and other planar MJCFs given by --set robot.model=PATH."""

import json
import os
import re

import mujoco
import numpy as np
import pytest
from typer.testing import CliRunner

from bipedcli.cli.app import app
from bipedcli.core.controller import CPGController
from bipedcli.core.first_step import FirstStep, flat_ankle, initial_ankles, shifted_ankles
from bipedcli.infra.errors import BipedError
from bipedcli.infra.paths import MODELS
from bipedcli.robot.model import DEFAULT_MODEL, Biped, build_model, describe_config, model_path
from bipedcli.settings.config import load_config

runner = CliRunner()
SEVEN = MODELS / "biped7.xml"


@pytest.fixture(scope="module")
def weights():
    from bipedcli.runs.stages import weights_and_inputs

    return weights_and_inputs(None, load_config())[0]


def seven(*sets):
    return load_config("biped7.yaml", list(sets))


def test_the_bundled_seven_link_model_is_described_with_ankles():
    d = describe_config(seven().robot)
    assert d.nj == 6 and d.kinds == ("hip", "knee", "ankle") * 2
    assert [[j.kind for j in leg.joints] for leg in d.legs] == [["hip", "knee", "ankle"]] * 2
    assert d.joint_names == ("hip_l", "knee_l", "ankle_l", "hip_r", "knee_r", "ankle_r")
    assert d.labels[2] == "L_ANKLE" and "q_R_ANKLE" in d.log_columns and "tau_L_ANKLE" in d.log_columns
    bot = Biped(build_model(seven().robot))
    m = bot.model
    mass = {b: m.body(b).mass[0] for b in ("torso", "thigh_l", "shank_l", "foot_l")}
    assert mass == pytest.approx({"torso": 1.0, "thigh_l": 0.43, "shank_l": 0.05, "foot_l": 0.05})
    assert list(bot.torque_limit) == [1.5, 3.0, 1.5] * 2  # ankles direct drive at the motor's limit
    lo, hi = m.jnt_range[m.joint("ankle_l").id]
    assert -0.7 < lo < -0.5 and 0.5 < hi < 0.7


def test_six_joints_couple_in_phase_within_a_leg_and_anti_phase_across():
    d = describe_config(seven().robot)
    c = d.coupling
    for i in range(6):
        for j in range(6):
            want = 0 if i == j else (1 if d.leg_of[i] == d.leg_of[j] else -1)
            assert c[i, j] == want
    assert list(d.offsets) == [0.0] * 3 + [np.pi] * 3


def test_a_bundled_model_is_found_by_name_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for name in ("biped7.xml", "biped7", "models/biped7.xml"):
        assert model_path(name) == SEVEN
    assert model_path(None) == DEFAULT_MODEL
    assert load_config("biped7.yaml").robot.model == "biped7.xml"
    with pytest.raises(BipedError, match="robot model .*nope.xml"):
        build_model(load_config(None, ["robot.model=nope.xml"]).robot)


@pytest.mark.slow
def test_ankles_take_their_gains_offset_and_primitive_by_kind(weights):
    cfg = seven("pd.kp_ankle=1.25", "pd.kd_ankle=0.015")
    bot = Biped(build_model(cfg.robot, pd=cfg.pd))
    assert list(bot.joint_kp[[2, 5]]) == [1.25, 1.25] and list(bot.joint_kd[[2, 5]]) == pytest.approx([0.015] * 2)
    c = CPGController(cfg, weights, bot.torque_limit, 0.001, layout=bot.desc)
    ym = cfg.cpg.ankle_offset_rad if cfg.cpg.ankle_offset_rad is not None else weights.joints["ankle"].y_m
    assert c.y_m[2] == c.y_m[5] == ym
    assert c.g[2] == c.tables.g["ankle"] and c.g[2] != c.tables.g["knee"]
    c2 = CPGController(seven("cpg.ankle_offset_rad=0.1"), weights, bot.torque_limit, 0.001, layout=bot.desc)
    assert c2.y_m[2] == 0.1
    c3 = CPGController(seven("cpg.ankle_offset_rad=null"), weights, bot.torque_limit, 0.001, layout=bot.desc)
    assert c3.y_m[2] == weights.joints["ankle"].y_m  # null: the demonstration's mean


@pytest.mark.slow
def test_weights_without_an_ankle_are_a_one_line_error_naming_the_fix(weights):
    cfg = seven()
    no_ankle = weights.model_copy(update={"joints": {k: v for k, v in weights.joints.items() if k != "ankle"}})
    bot = Biped(build_model(cfg.robot))
    with pytest.raises(BipedError, match="no ankle primitive.*recording with ankle markers") as e:
        CPGController(cfg, no_ankle, bot.torque_limit, 0.001, layout=bot.desc)
    assert "\n" not in str(e.value)


@pytest.mark.slow
def test_weights_without_an_ankle_can_hold_the_ankles_at_their_offset_when_asked(weights):
    """cpg.ankle_without_primitive: hold (our assumption) - the ankles at cpg.ankle_offset_rad at every phase, the hips
    and knees as learned; without the offset, one line."""
    no_ankle = weights.model_copy(update={"joints": {k: v for k, v in weights.joints.items() if k != "ankle"}})
    bot = Biped(build_model(seven().robot))
    held = CPGController(seven("cpg.ankle_without_primitive=hold", "cpg.ankle_offset_rad=0.05"), no_ankle,
                         bot.torque_limit, 0.001, layout=bot.desc)
    learned = CPGController(seven(), weights, bot.torque_limit, 0.001, layout=bot.desc)
    ankles = [i for i, k in enumerate(bot.desc.kinds) if k == "ankle"]
    others = [i for i, k in enumerate(bot.desc.kinds) if k != "ankle"]
    for phi in np.linspace(0, 2 * np.pi, 9):
        y, y_learned = held.desired_at(phi), learned.desired_at(phi)
        assert all(abs(y[i] - 0.05) < 1e-12 for i in ankles)
        assert all(abs(y[i] - y_learned[i]) < 1e-12 for i in others)
    assert np.ptp([learned.desired_at(phi)[ankles[0]] for phi in np.linspace(0, 6, 7)]) > 0.05  # learned: it moves
    with pytest.raises(BipedError, match="hold needs cpg.ankle_offset_rad") as e:
        CPGController(seven("cpg.ankle_without_primitive=hold", "cpg.ankle_offset_rad=null"), no_ankle, bot.torque_limit, 0.001, layout=bot.desc)
    assert "\n" not in str(e.value)


def test_a_joint_kinds_amplitude_factor_scales_its_cycle_about_its_offset_and_leaves_the_others(weights):
    """cpg.hip_amplitude / knee_amplitude / ankle_amplitude (ours, 1 by default): the kind's desired trajectory about
    its offset y_m is that factor times the learned one (eq 4-6 are linear in f); the other kinds are unchanged; the
    defaults are the paper's one r0, the same tables bit for bit."""
    bot = Biped(build_model(seven().robot))
    learned = CPGController(seven(), weights, bot.torque_limit, 0.001, layout=bot.desc)
    scaled = CPGController(seven("cpg.hip_amplitude=0.5", "cpg.ankle_amplitude=2"), weights, bot.torque_limit, 0.001,
                           layout=bot.desc)
    ones = CPGController(seven("cpg.hip_amplitude=1", "cpg.knee_amplitude=1.0"), weights, bot.torque_limit, 0.001,
                         layout=bot.desc)
    factor = {"hip": 0.5, "knee": 1.0, "ankle": 2.0}
    for phi in np.linspace(0, 2 * np.pi, 13):
        y, y0, y1 = scaled.desired_at(phi), learned.desired_at(phi), ones.desired_at(phi)
        for i, k in enumerate(bot.desc.kinds):
            m = learned.y_m[i]
            assert abs((y[i] - m) - factor[k] * (y0[i] - m)) < 1e-9, (k, phi)
        assert y1 == y0
    assert learned.g == ones.g and scaled.g != learned.g


def test_a_joint_kinds_range_normalises_its_learned_cycle_to_that_peak_to_peak(weights):
    """cpg.<kind>_range_rad (ours, null by default): the kind's learned cycle (r = 1) scaled to that peak-to-peak before
    r0, whatever the recording's own swing (two recordings of different swing give the same range); the other kinds and
    the shape unchanged; null is the learned pattern bit for bit."""
    bot = Biped(build_model(seven().robot))
    r0 = seven().cpg.amplitude_r0
    grid = np.linspace(0, 2 * np.pi, 721)
    learned = CPGController(seven(), weights, bot.torque_limit, 0.001, layout=bot.desc)
    bigger = weights.model_copy(deep=True)  # a recording whose hip swings twice as far
    bigger.joints["hip"].weights = [(2 * a, 2 * b) for a, b in weights.joints["hip"].weights]
    hip = bot.desc.kinds.index("hip")
    spans = []
    for w in (weights, bigger):
        ctrl = CPGController(seven("cpg.hip_range_rad=0.8"), w, bot.torque_limit, 0.001, layout=bot.desc)
        y = np.array([ctrl.desired_at(phi) for phi in grid])
        y0 = np.array([learned.desired_at(phi) for phi in grid])
        spans.append(np.ptp(y[:, hip]))
        for i, k in enumerate(bot.desc.kinds):
            if k != "hip":
                assert np.array_equal(y[:, i], y0[:, i]), k
        m = learned.y_m[hip]  # the same shape about y_m, one factor
        factor = (y[:, hip] - m) / np.where(abs(y0[:, hip] - m) > 1e-3, y0[:, hip] - m, np.nan)
        assert np.nanmax(factor) - np.nanmin(factor) < 1e-6
    assert abs(spans[0] - r0 * 0.8) < 0.01 and abs(spans[1] - spans[0]) < 1e-9
    assert abs(np.ptp([learned.desired_at(phi)[hip] for phi in grid]) - r0 * 0.8) > 0.05  # the recording's own differs
    off = CPGController(seven("cpg.hip_range_rad=null", "cpg.knee_range_rad=null"), weights, bot.torque_limit, 0.001,
                        layout=bot.desc)
    assert off.g == learned.g


@pytest.mark.slow
def test_the_first_step_holds_the_ankles_with_the_soles_flat(weights):
    cfg = seven()
    fs = cfg.first_step
    bot = Biped(build_model(cfg.robot))
    c = CPGController(cfg, weights, bot.torque_limit, 0.001, layout=bot.desc)
    handover = c.desired_at(np.pi)
    script = FirstStep(fs, handover, layout=bot.desc)
    fa, ra = initial_ankles(fs)
    assert script.initial[2] == fa and script.initial[5] == ra
    if fs.front_ankle_rad is None:
        assert fa == flat_ankle(fs.front_hip_rad, fs.front_knee_rad)
    for t in (0.0, fs.settle_s):  # held through the settle
        y, _ = script.target(t)
        assert y[2] == pytest.approx(fa) and y[5] == pytest.approx(ra)
    sfa, sra = shifted_ankles(fs)  # the soles still flat after the shift (or the config's angles, held)
    y, _ = script.target(script.lift_s)
    assert y[2] == pytest.approx(sfa) and y[5] == pytest.approx(sra)
    if fs.front_ankle_rad is None:
        assert sfa == flat_ankle(fs.shift_front_hip_rad, fs.front_knee_rad)
    held = FirstStep(fs.model_copy(update={"front_ankle_rad": 0.1, "rear_ankle_rad": -0.05}), handover, bot.desc)
    for t in (0.0, fs.settle_s, held.lift_s):
        y, _ = held.target(t)
        assert y[2] == pytest.approx(0.1) and y[5] == pytest.approx(-0.05)
    assert script.target(script.end_s)[0] == pytest.approx(handover)
    # the flat ankle puts the sole level: the foot's x axis horizontal at zero pitch
    bot.set_posture(0.3, 0.2, flat_ankle(0.3, 0.2), -0.1, 0.4, flat_ankle(-0.1, 0.4))
    for foot in ("foot_l", "foot_r"):
        assert abs(bot.data.xmat[bot.model.body(foot).id][6]) < 1e-12  # R[2, 0]: the sole's slope
    assert min(bot.sole_heights()) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.slow
@pytest.mark.skipif(os.environ.get("BIPEDCLI_PURE_PYTHON") == "1", reason="the C kernel is off")
def test_the_c_kernel_and_the_python_loop_are_bit_identical_on_the_seven_link(weights):
    from bipedcli.sim.loop import KERNEL, WalkSimulation

    if KERNEL is None:
        pytest.skip("the C kernel is not built")
    cfg = seven("seed=1")
    logs, strikes = [], []
    for step in ("c", "python"):
        sim = WalkSimulation(cfg, weights, step=step)
        sim.run(3.0, log_every=5)
        logs.append(sim.log_array())
        strikes.append([(s.time_s, s.leg, s.x_m) for s in sim.strikes])
        assert sim.columns[4:10] == ["phi_L_HIP", "phi_L_KNEE", "phi_L_ANKLE", "phi_R_HIP", "phi_R_KNEE",
                                     "phi_R_ANKLE"]
    assert logs[0].shape == logs[1].shape and np.array_equal(logs[0], logs[1], equal_nan=True)
    assert strikes[0] == strikes[1]


def _other_planar_model(tmp_path):
    """biped5.xml with other link lengths (thigh 0.22 m, shank 0.16 m + its sole) and masses."""
    xml = DEFAULT_MODEL.read_text()
    xml = xml.replace('fromto="0 0 0 0 0 -0.2" size="0.015"', 'fromto="0 0 0 0 0 -0.22" size="0.015"')
    xml = xml.replace('<body name="shank_l" pos="0 0 -0.2">', '<body name="shank_l" pos="0 0 -0.22">')
    xml = xml.replace('<body name="shank_r" pos="0 0 -0.2">', '<body name="shank_r" pos="0 0 -0.22">')
    xml = xml.replace("-0.18", "-0.16").replace('mass="0.43"', 'mass="0.5"').replace('mass="0.05"', 'mass="0.08"')
    path = tmp_path / "other5.xml"
    path.write_text(xml)
    assert re.search(r'mass="0.5"', xml) and "-0.16" in xml
    return path


@pytest.mark.slow
def test_another_planar_model_walks_or_fails_with_one_line(tmp_path):
    path = _other_planar_model(tmp_path)
    out = tmp_path / "walk"
    res = runner.invoke(app, ["walk", "-q", "--duration", "4", "--set", f"robot.model={path}", "--out", str(out)])
    assert res.exit_code in (0, 2), res.output
    assert "Traceback" not in res.output
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    if res.exit_code == 0:
        s = json.loads((out / "summary.json").read_text())
        assert s["sim_time_s"] > 0 and isinstance(s["fell"], bool)
    else:
        assert len(res.output.strip().splitlines()) == 1


def test_a_model_missing_an_ankle_actuator_is_named(tmp_path):
    xml = SEVEN.read_text()
    xml = re.sub(r'\s*<general name="ankle_r"[^>]*/>', "", xml)
    path = tmp_path / "no_ankle_actuator.xml"
    path.write_text(xml)
    with pytest.raises(BipedError, match="actuator 'ankle_r'") as e:
        build_model(seven(f"robot.model={path}").robot)
    assert "\n" not in str(e.value)
    res = runner.invoke(app, ["walk", "-q", "--duration", "1", "--config", "biped7.yaml", "--set",
                              f"robot.model={path}", "--out", str(tmp_path / "w")])
    assert res.exit_code == 2 and "actuator 'ankle_r'" in res.output and "Traceback" not in res.output


@pytest.mark.parametrize("model", [SEVEN, DEFAULT_MODEL])
def test_a_model_whose_feet_have_no_ground_to_collide_with_is_named(tmp_path, model):
    """Without a floor (or with one the feet do not collide with) the robot would fall through the world:
    one line instead; the feet colliding with each other do not count as ground."""
    xml = model.read_text()
    for name, edit in (("nofloor", lambda x: re.sub(r'\s*<geom name="floor"[^>]*/>', "", x)),
                       ("ghost", lambda x: re.sub(r'(<geom name="floor"[^>]*?)contype="1" conaffinity="1"',
                                                  r'\1contype="0" conaffinity="0"', x))):
        path = tmp_path / f"{name}.xml"
        path.write_text(edit(xml))
        assert path.read_text() != xml
        with pytest.raises(BipedError, match="a ground geom the feet collide with") as e:
            build_model(load_config(None, [f"robot.model={path}", "robot.foot_radius_m=null"]).robot)
        assert "\n" not in str(e.value)
    build_model(load_config(None, [f"robot.model={model}", "robot.foot_radius_m=null"]).robot)  # the model as it is has its ground


def test_a_sole_that_is_not_a_sphere_stands_on_the_ground():
    bot = Biped(build_model(seven().robot))
    bot.set_posture(0.2, 0.1, 0.3, -0.1, 0.2, 0.3)  # tilted soles: the lowest point (a toe or heel) on the floor
    assert min(bot.sole_heights()) == pytest.approx(0.0, abs=1e-12)
    g = bot.model.geom("foot_l").id
    assert bot.model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE


@pytest.mark.slow
def test_reproduce_of_a_robot_that_falls_ends_with_a_report_that_says_so(tmp_path):
    out = tmp_path / "r"
    res = runner.invoke(app, ["reproduce", "--quick", "--config", "biped7.yaml", "--set", "pd.kp_knee=1", "--set",
                              "sim.duration_s=3", "--workers", "1", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "sweep      not computed: the robot fell" in res.output and "Traceback" not in res.output
    html = (out / "report" / "report.html").read_text()
    assert "(the robot fell)" in html and "missing" in html


def test_the_stride_map_meets_every_contact_point_of_the_soles_aligned(weights):
    """Issue 19: a sole makes and breaks contact at several points a stance (heel strike, forefoot slap, heel lift,
    toe-off); the forks step one by one and meet each crossing half a step before a grid point (a step shortened),
    as the heel strike's. Point feet (the 5-link) keep the heel-strike window only."""
    from bipedcli.experiments.stability.options import AnalyzeConfig, Condition
    from bipedcli.experiments.stability.walker import Walker, first_template
    from bipedcli.experiments.sweep import make_snapshot

    assert not Walker(load_config(), weights, AnalyzeConfig()).many_points
    cfg = seven()
    w = Walker(cfg, weights, AnalyzeConfig())
    assert w.many_points
    tm = first_template(w, make_snapshot(cfg, weights))
    shortened = []
    step = w.sim.partial_step
    w.sim.partial_step = lambda frac: (shortened.append(frac), step(frac))
    u0 = w.unaligned_contacts
    xs = w.strides(tm, tm.x, Condition.of("phase_reset", cfg), 2)
    assert len(xs) == 2 and all(np.all(np.isfinite(x)) for x in xs)
    assert w.unaligned == 0 and all(e.aligned for e in w.events)  # the heel strikes
    # per stride at least both heel strikes, both forefoot slaps, heel lifts and toe-offs, each within a step
    assert len(shortened) >= 2 * 8 and all(0 < f < w.dt for f in shortened)
    assert w.unaligned_contacts - u0 <= 2
    assert abs(w.sim.time - (w.events[-1].detected_s + (w.n_delay - 1) * w.dt)) < 1e-9  # the section, exactly


@pytest.mark.slow
def test_the_seven_links_stride_map_is_smooth_on_its_defaults_not_with_a_chattering_toe(weights):
    """Multipliers need a smooth stride map: along torso height, pitch and a hip angle, P's second difference at
    eps = 1e-6 is small against its first on the defaults (robot.contact_dmin 0.01); with MuJoCo's default
    impedance (0.9) the trailing toe chatters and the map jumps by more than its slope (issue 19)."""
    from bipedcli.experiments.stability.options import AnalyzeConfig, Condition
    from bipedcli.experiments.stability.walker import Walker, first_template
    from bipedcli.experiments.sweep import make_snapshot

    def roughness(cfg):
        walker, cond = Walker(cfg, weights, AnalyzeConfig()), Condition.of("phase_reset", cfg)
        tm = first_template(walker, make_snapshot(cfg, weights), cond)
        scale = np.maximum(np.abs(tm.x), 1.0)
        out = {}
        for name in ("torso_z", "torso_pitch", "q_L_HIP"):
            e = np.zeros_like(tm.x)
            j = cond.names.index(name)
            e[j] = 1e-6 * scale[j]
            up, down, mid = (walker.stride(tm, tm.x + s * e, cond) for s in (1.0, -1.0, 0.0))
            out[name] = np.linalg.norm((up + down - 2 * mid) / scale) / np.linalg.norm((up - down) / scale)
        return out

    smooth = roughness(seven())
    assert seven().robot.contact_dmin == 0.01 and max(smooth.values()) < 0.05, smooth
    chatter = roughness(seven("robot.contact_dmin=0.9"))
    assert chatter["torso_z"] > 0.1, chatter


def test_the_contact_impedance_reaches_feet_floor_and_terrain_or_is_left_as_the_model_has_it():
    """robot.contact_dmin sets solimp's dmin of the feet, the floor and every terrain geom; null leaves the
    model's own (the 5-link's defaults: MuJoCo's 0.9)."""
    cfg = seven("terrain.kind=step", "terrain.step_height_m=0.01")
    m = build_model(cfg.robot, terrain=cfg.terrain)
    ground = [i for i in range(m.ngeom) if m.geom_contype[i] or m.geom_conaffinity[i]]
    assert len(ground) > 3 and all(m.geom_solimp[i][0] == 0.01 for i in ground)
    base = build_model(load_config().robot)
    assert load_config().robot.contact_dmin is None
    assert all(base.geom_solimp[i][0] == 0.9 for i in range(base.ngeom) if base.geom_contype[i])


@pytest.mark.slow
def test_the_seven_link_walks_60_s_from_seeds_1_to_10_with_phase_resetting(weights):
    """Issue 19's acceptance on configs/biped7.yaml: every seed 1..10 walks 60 s, resetting and adapting."""
    from bipedcli.sim.loop import WalkSimulation

    falls, periods = [], []
    for seed in range(1, 11):
        cfg = seven(f"seed={seed}")
        assert cfg.cpg.phase_reset and cfg.cpg.adaptation
        sim = WalkSimulation(cfg, weights)
        sim.run(60.0)
        if sim.fell or sim.t_cpg is None or sim.forward_speed() < 0.2:
            falls.append((seed, sim.fall_time, sim.fall_reason))
        times = [s.time_s for s in sim.strikes]
        periods.append(float(np.median(np.diff(times[-20:]))))
    assert falls == []
    assert all(0.25 < p < 0.35 for p in periods), periods


def test_a_model_edited_in_place_is_not_taken_for_its_former_self(tmp_path, weights):
    """The model file's sha256 is in the walk's and the sweep's fingerprints (and so the analyses') and in the
    provenance: a cached result of the former file is not reused for the edited one."""
    from bipedcli.experiments.sweep import fingerprint
    from bipedcli.robot.model import robot_inputs
    from bipedcli.runs.stages import walk_fp

    path = tmp_path / "mine.xml"
    path.write_text(DEFAULT_MODEL.read_text())
    cfg = load_config(None, [f"robot.model={path}"])
    before = fingerprint(cfg, weights), walk_fp(cfg, {"weights_sha256": "w"}), robot_inputs(cfg)
    path.write_text(DEFAULT_MODEL.read_text().replace("</mujoco>", "<!-- edited -->\n</mujoco>"))
    after = fingerprint(cfg, weights), walk_fp(cfg, {"weights_sha256": "w"}), robot_inputs(cfg)
    assert before[0] != after[0] and before[1] != after[1]
    assert before[2]["robot_model"] == after[2]["robot_model"] == str(path)
    assert before[2]["robot_model_sha256"] != after[2]["robot_model_sha256"]


def test_the_report_names_each_robot_and_its_model_files_hash(tmp_path):
    from bipedcli.report.data import ReportData, Stage
    from bipedcli.report.report import _robot_line

    def stage(name, model, sha):
        got = {"summary": {"provenance": {"inputs": {"robot_model": model, "robot_model_sha256": sha}}}}
        return Stage(name, "walk", tmp_path / name, got, None, "n/a")

    data = ReportData(tmp_path, None, [stage("a", "/x/biped7.xml", "ab" * 32), stage("b", "/y/biped7.xml", "ab" * 32),
                                       stage("c", "/z/mine.xml", "cd" * 32)], [])
    assert data.robots == [("biped7.xml", "ab" * 32), ("mine.xml", "cd" * 32)]
    line = _robot_line(data)
    assert "biped7.xml" in line and "ab" * 8 in line and "mine.xml" in line
    assert _robot_line(ReportData(tmp_path, None, [], [])) == ""


def test_a_results_provenance_names_its_own_robot_when_the_learning_is_shared(tmp_path):
    """Studies and `biped variants` learn once per demo and hand the same inputs to every config: the robot in
    each walk's provenance is that config's own (write_walk adds it), not the first config's."""
    from bipedcli.runs.stages import write_walk

    shared = {"weights": "learned from demo", "demo_sha256": "d" * 64}
    for cfg, name in ((load_config(), "biped5.xml"), (seven(), "biped7.xml")):
        summary = write_walk(cfg, shared, tmp_path / name, {}, {}, None)
        inputs = summary["provenance"]["inputs"]
        assert inputs["robot_model"].endswith(name) and inputs["weights"] == "learned from demo"
        assert json.loads((tmp_path / name / "summary.json").read_text())["provenance"]["inputs"] == inputs
    assert "robot_model" not in shared

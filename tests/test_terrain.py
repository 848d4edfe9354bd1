"""The terrain section: ground built into the MJCF, surfaces, the seesaw, falls judged above the ground."""

import json
import math
import shutil

import numpy as np
import pytest
from conftest import bundled_weights
from typer.testing import CliRunner

from bipedcli.cli.app import app
from bipedcli.infra.paths import CONFIGS
from bipedcli.robot.model import Biped, build_model
from bipedcli.robot.terrain import SURFACES, Terrain, rough_profile
from bipedcli.settings.config import TerrainConfig, load_config
from bipedcli.sim.loop import LOG_COLUMNS, WalkSimulation

runner = CliRunner()


@pytest.fixture(scope="module")
def weights():
    cfg = load_config()
    return bundled_weights(cfg)


# the spring-boom variant (configs/spring_boom.yaml, the former defaults, bit for bit): the seesaw and the slopes are walked works there; on
# the free-boom defaults of issue 17 it does not yet (the seesaw and the slopes are not walked; the closing note)
SPRING = "spring_boom.yaml"


def _model(*sets):
    cfg = load_config(None, list(sets))
    return build_model(cfg.robot, cfg.sim.timestep_s, cfg.pd, terrain=cfg.terrain)


def test_flat_default_terrain_is_the_file_model():
    cfg = load_config()
    a, b = build_model(cfg.robot, 0.001, cfg.pd), build_model(cfg.robot, 0.001, cfg.pd, terrain=cfg.terrain)
    assert a.ngeom == b.ngeom and a.nq == b.nq == 7
    assert np.array_equal(a.geom_friction, b.geom_friction) and np.array_equal(a.geom_solref, b.geom_solref)


@pytest.mark.parametrize("surface", sorted(SURFACES))
def test_surfaces_set_feet_and_ground(surface):
    m = _model(f"terrain.surface={surface}", "terrain.kind=step", "terrain.step_height_m=0.01")
    s = SURFACES[surface]
    for g in ("foot_l", "foot_r", "floor", "terrain_0"):
        assert m.geom_friction[m.geom(g).id, 0] == s.friction and m.geom_solref[m.geom(g).id, 0] == s.timeconst_s
    assert s.source


def test_profiles_and_heights():
    slope = Terrain.of(TerrainConfig(kind="slope", slope_deg=3.0, feature_x_m=1.0, slope_length_m=2.0))
    assert slope.height_at(0.5) == 0.0 and slope.height_at(2.0) == pytest.approx(math.tan(math.radians(3)))
    assert slope.height_at(10.0) == pytest.approx(2 * math.tan(math.radians(3))) and slope.feature == (1.0, 3.0)
    down = Terrain.of(TerrainConfig(kind="step", step_height_m=-0.02, feature_x_m=1.5))
    assert down.height_at(1.49) == 0.0 and down.height_at(1.5) == -0.02 and down.feature == (1.5, 1.5)
    x, z = rough_profile(TerrainConfig(kind="rough", rough_rms_m=0.004, rough_correlation_m=0.05))
    assert np.sqrt(np.mean(z**2)) == pytest.approx(0.004) and z[0] == z[-1] == 0.0
    assert np.array_equal(z, rough_profile(TerrainConfig(kind="rough", rough_rms_m=0.004))[1])  # seeded
    assert not np.array_equal(z, rough_profile(TerrainConfig(kind="rough", rough_rms_m=0.004, rough_seed=1))[1])


@pytest.mark.parametrize("sets", [("terrain.kind=slope", "terrain.slope_deg=4"),
                                  ("terrain.kind=slope", "terrain.slope_deg=-4"),
                                  ("terrain.kind=step", "terrain.step_height_m=0.02"),
                                  ("terrain.kind=step", "terrain.step_height_m=-0.02"),
                                  ("terrain.kind=rough",)])
def test_the_ground_top_is_the_profile(sets):
    """A sphere dropped anywhere on the terrain comes to rest on the profile (boxes' top faces = the profile)."""
    import mujoco

    cfg = load_config(None, list(sets))
    m = build_model(cfg.robot, 0.001, cfg.pd, terrain=cfg.terrain)
    terrain = Terrain.of(cfg.terrain)
    d = mujoco.MjData(m)
    r = m.geom_size[m.geom("foot_l").id, 0]
    bot = Biped(m)
    tol = 3e-3 if cfg.terrain.kind == "rough" else 1e-3  # a 2 cm sphere over a rough profile touches its crests
    for x in (0.5, 1.1, 1.7, 2.6, 3.5):  # clear of the edges by more than the foot's radius
        d.qpos[:] = 0.0
        d.qpos[bot.qpos_x] = x
        mujoco.mj_kinematics(m, d)
        foot = d.site_xpos[bot.foot_site[0]].copy()
        ground = terrain.height_at(foot[0])
        d.qpos[bot.qpos_z] += ground + r - foot[2] + 1e-4
        d.qpos[bot.joint_qpos[2]] = 1.0  # the other foot out of the way
        mujoco.mj_forward(m, d)
        assert d.ncon == 0 or all(d.contact.dist[:d.ncon] > -tol), (sets, x)
        d.qpos[bot.qpos_z] -= 2 * tol
        mujoco.mj_forward(m, d)
        assert d.ncon >= 1 and min(d.contact.dist[:d.ncon]) < 0, (sets, x)


def test_seesaw_plate_rests_on_its_near_end_and_tilts(weights):
    m = _model("terrain.kind=seesaw")
    assert m.nq == 8 and m.body("seesaw").mass[0] == pytest.approx(0.6 * 0.3 * 0.002 * 7850)
    sim = WalkSimulation(load_config(SPRING, ["terrain.kind=seesaw"]), weights)
    sim.run(20.0)
    s = sim.terrain_summary()
    assert not sim.fell and s["crossed_feature"] and s["steps_on_feature"] >= 3
    assert s["feature_start_x_m"] == 1.0 and s["feature_end_x_m"] == pytest.approx(1.6)
    assert sim.d.qpos[7] > 0.01  # the far end went down under the robot's weight and stayed there


@pytest.mark.slow
def test_seesaw_ten_seeds_with_phase_resetting(weights):
    """Seeds 1..10 walk onto, across and off the plate with phase resetting (issue 13's acceptance), as the
    crossing task (sim/crossing.py): its verdict is summary.json's, and it notes when the crossing completed."""
    from bipedcli.sim.crossing import Crossing
    from bipedcli.sim.task import run_task

    crossed = []
    for seed in range(1, 11):
        sim = WalkSimulation(load_config(SPRING, ["terrain.kind=seesaw", f"seed={seed}"]), weights)
        task = Crossing(20.0)
        verdict = run_task(sim, task)
        s = sim.terrain_summary()
        assert verdict.to_dict() == s
        assert (task.crossed_at_s is not None) == bool(s["crossed_feature"])
        if s["crossed_feature"]:
            beyond = [k for k in sim.strikes if k.x_m > s["feature_end_x_m"] + 0.05 and k.time_s <= task.crossed_at_s]
            assert len(beyond) >= 4 and {k.leg for k in beyond} == {"L", "R"} and beyond[-1].time_s == task.crossed_at_s
        if s["crossed_feature"] and not sim.fell and s["steps_on_feature"] >= 2:
            crossed.append(seed)
    assert crossed == list(range(1, 11))


def test_fall_is_judged_above_the_ground(weights):
    """Down a 5 degree ramp of 3 m the torso ends 0.26 m below its start: walking on, not a fall."""
    sim = WalkSimulation(load_config(SPRING, ["terrain.kind=slope", "terrain.slope_deg=-5",
                                            "terrain.slope_length_m=3"]), weights)
    sim.run(20.0, log_every=5)
    assert not sim.fell and sim.terrain_summary()["crossed_feature"]
    assert sim.log_array()[-1, LOG_COLUMNS.index("torso_z")] < sim.cfg.sim.fall_height_m  # torso_z: from the start


@pytest.mark.parametrize("sets", [("terrain.kind=seesaw",), ("terrain.kind=rough", "terrain.rough_rms_m=0.004"),
                                  ("terrain.kind=step", "terrain.step_height_m=0.01", "sim.fall_height_m=0.3")])
def test_terrain_in_c_equals_python(weights, monkeypatch, sets):
    import bipedcli.sim.loop as simulation

    if simulation.KERNEL is None:
        pytest.skip("the C kernel was not built on this machine (pure-Python loop in use)")
    cfg = load_config(None, list(sets))
    runs = []
    for step in ("c", "python"):
        sim = WalkSimulation(cfg, weights, step=step)
        sim.run(9.0, log_every=3)
        runs.append(sim)
    a, b = runs
    assert np.array_equal(a.log_array(), b.log_array(), equal_nan=True) and np.array_equal(a.d.qpos, b.d.qpos)
    assert a.fell == b.fell and a.fall_time == b.fall_time


@pytest.mark.slow
def test_walk_cli_on_the_seesaw(tmp_path):
    from rerun.chunk import RrdReader

    out = tmp_path / "seesaw"
    res = runner.invoke(app, ["walk", "--config", SPRING, "--duration", "12", "--set", "terrain.kind=seesaw", "--set",
                              "terrain.surface=metal", "--out", str(out)])
    assert res.exit_code == 0, res.output
    s = json.loads((out / "summary.json").read_text())
    assert s["terrain_kind"] == "seesaw" and s["terrain_surface"] == "metal"
    assert s["crossed_feature"] is True and s["feature_end_x_m"] == pytest.approx(1.6)
    entities = {c.entity_path for c in RrdReader(str(out / "walk.rrd")).stream().to_chunks()}
    assert "/world/terrain" in entities
    res = runner.invoke(app, ["walk", "--set", "terrain.kind=hill", "--out", str(tmp_path / "bad")])
    assert res.exit_code == 2 and "terrain.kind" in res.output


@pytest.mark.slow
def test_the_terrain_study_file_and_its_table():
    """configs/studies/terrain.yaml is a study file (surfaces, seesaw, slopes in 0.5 deg, steps in 2 mm, with and
    without phase resetting); the table's limits are the largest values walked with every smaller one walked."""
    from pathlib import Path

    from bipedcli.experiments.terrain_table import terrain_table
    from bipedcli.runs.study_design import load_study, make_points

    pts = make_points(load_study(Path(__file__).resolve().parents[1] / "configs" / "studies" / "terrain.yaml"))
    # flat ground is the 0 of both
    slopes = sorted({p.cfg.terrain.slope_deg for p in pts if p.cfg.terrain.kind == "slope"} | {0.0})
    steps = sorted({p.cfg.terrain.step_height_m for p in pts if p.cfg.terrain.kind == "step"} | {0.0})
    assert np.allclose(np.diff(slopes), 0.5) and min(slopes) < 0 < max(slopes)
    assert np.allclose(np.diff(steps), 0.002) and min(steps) < 0 < max(steps)
    assert {p.cfg.terrain.surface for p in pts} == {"default", "carpet", "cork", "metal"}
    assert {p.cfg.cpg.phase_reset for p in pts} == {True, False} and any(p.cfg.terrain.kind == "seesaw" for p in pts)

    def row(kind, seed, ok, **kw):
        r = {"kind": kind, "surface": "default", "slope_deg": 0.0, "step_height_m": 0.0, "rough": None,
             "condition": "with phase resetting", "seed": seed, "fell": not ok, "fall_time_s": None,
             "crossed_feature": None if kind == "flat" else ok, "step_period_s": 0.4}
        r.update(kw)
        return r

    rows = [row("flat", 1, True), row("flat", 2, True), row("flat", 3, False)]
    for v, ok in ((0.5, True), (1.0, True), (1.5, False), (2.0, True), (-0.5, True)):
        rows += [row("slope", s, ok or s == 3, slope_deg=v) for s in (1, 2, 3)]
    rows += [row("step", s, True, step_height_m=0.002) for s in (1, 2)]
    res, md = terrain_table(rows)
    c = res["conditions"]["with phase resetting"]
    assert c["seeds_walking_flat"] == [1, 2] and c["seeds_falling_on_flat"] == [3]
    assert c["slope_limits"] == {"up": 1.0, "up_tried_to": 2.0, "down": -0.5, "down_tried_to": -0.5}
    assert c["step_limits"]["up"] == 0.002 and c["step_limits"]["down_tried_to"] is None
    assert "Largest slope walked: up 1 deg" in md


def test_table_reads_back_from_its_json():
    """The report renders the table from terrain_table.json (keys turned to text): the same rows as in memory."""
    from bipedcli.experiments.terrain_table import table_rows, terrain_table

    rows = [{"kind": "flat", "surface": "default", "slope_deg": 0.0, "step_height_m": 0.0, "rough": None,
             "condition": c, "seed": 1, "fell": False, "fall_time_s": None, "crossed_feature": None,
             "step_period_s": 0.4} for c in ("with phase resetting", "without phase resetting")]
    rows += [dict(rows[0], kind="slope", slope_deg=v, crossed_feature=v < 1.5) for v in (-1.0, 0.5, 1.5)]
    rows += [dict(rows[1], kind="step", step_height_m=0.004, fell=True, crossed_feature=False)]
    res, md = terrain_table(rows)
    back = json.loads(json.dumps(res, default=str))
    assert table_rows(back) == table_rows(res)
    header, body = table_rows(res)
    assert [r[0] for r in body] == ["flat, default", "slope +0.5 deg", "slope +1.5 deg", "slope -1 deg",
                                    "step +4 mm"]
    # slope 1.5: not fallen, not over it by the end: counted apart; the step: fell
    assert body[2][1] == "0/1 (1 not over it in time)" and body[4][4] == "0/1" and body[4][1] == "-"
    assert res["conditions"]["with phase resetting"]["slope_limits"]["up"] == 0.5


@pytest.mark.slow
def test_terrain_study_end_to_end(tmp_path):
    """`biped study` on a small terrain study (its walks keep summaries only) writes the terrain table; the
    report on the results folder has "Terrain (Section 6)" with the table and figure; a rerun reuses every walk."""
    study = tmp_path / "terrain.yaml"
    study.write_text(
        f"name: terrain-small\ndescription: seesaw and a slope\nconfig: {CONFIGS / SPRING}\n"
        "base: {sim.duration_s: 20, sim.log_every: 20}\n"
        "stages: [walk]\nwalk_files: summary\nseeds: 2\ndesign:\n  kind: grid\n  keys:\n    terrain:\n"
        "      - {kind: flat}\n      - {kind: seesaw}\n      - {kind: slope, slope_deg: 1.0}\n"
        "      - {kind: slope, slope_deg: 9.0}\n    cpg:\n      - {}\n"
        "      - {phase_reset: false, adaptation: false}\n")
    results = tmp_path / "results"
    res = runner.invoke(app, ["study", str(study), "--out", str(results / "terrain"), "--workers", "2"])
    assert res.exit_code == 0, res.output
    assert "terrain  with phase resetting: Largest slope walked: up 1 deg (tried to 9)" in res.output
    out = json.loads((results / "terrain" / "terrain_table.json").read_text())
    with_reset = out["conditions"]["with phase resetting"]
    assert with_reset["seeds_walking_flat"] == [1, 2] and with_reset["seesaw"]["walked"] == 2
    assert set(out["conditions"]) == {"with phase resetting", "without phase resetting"}
    walks = sorted(p for p in (results / "terrain" / "walks").iterdir() if p.is_dir() and not p.name.startswith("."))
    assert len(walks) == 16
    assert {p.name for p in walks[0].iterdir()} == {"summary.json", "config.yaml", "steps.parquet", "stage.json"}
    res = runner.invoke(app, ["study", str(study), "--out", str(results / "terrain"), "--json"])
    assert res.exit_code == 0
    summary = json.loads(res.stdout)
    assert summary["computed_now"]["walks_reused"] == 16
    assert summary["terrain"]["with phase resetting"]["slope_limits"]["up"] == 1.0
    # the table is a function of the walks: made again from them (in another folder, on one worker), the same bytes
    # (a study's walks computed again on another number of workers are equal: test_study's dask and killed tests)
    again = shutil.copytree(results / "terrain", tmp_path / "again", symlinks=True)
    for name in ("terrain_table.json", "terrain_table.md"):
        (again / name).unlink()
    res = runner.invoke(app, ["study", str(study), "--out", str(again), "--workers", "1", "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["computed_now"]["walks_reused"] == 16
    for name in ("terrain_table.json", "terrain_table.md"):
        assert (again / name).read_bytes() == (results / "terrain" / name).read_bytes()
    # the report: its Terrain section (the study is not repeated among the assumption studies)
    res = runner.invoke(app, ["walk", "--duration", "3", "--out", str(results / "walk_K0.5")])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["report", "--results", str(results), "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["skipped"] == []  # the study folder is a study, not a damaged stage folder
    page = (results / "report" / "report.html").read_text()
    assert "<h2>Terrain (Section 6)</h2>" in page and "seesaw (plate on a pivot)" in page
    assert "data:image/png;base64" in page.split("Terrain (Section 6)")[1].split("<h2>")[0]
    assert (results / "report" / "terrain_terrain.png").is_file()
    assert "What the silent assumptions do" not in page
    # a study folder alone makes a report of its sections (partial: no learn, walk or sweep)
    res = runner.invoke(app, ["report", "--results", str(results / "terrain"), "--out", str(tmp_path / "r2")])
    assert res.exit_code == 0, res.output
    assert "partial" in res.output and "<h2>Terrain (Section 6)</h2>" in (tmp_path / "r2" / "report.html").read_text()


@pytest.mark.parametrize("content", ["{not json", "[1, 2]", '{"conditions": {"with phase resetting": {"surfaces": 3}}}',
                                     '{"conditions": []}'])
def test_report_skips_a_damaged_terrain_table(tmp_path, content):
    """A terrain study folder whose table is damaged is named as skipped (the report lists it with the skipped
    folders), never a traceback; the figure is drawn from the table, so no terrain.png is needed."""
    from bipedcli.report.terrain import terrain_html

    folder = tmp_path / "terrain"
    folder.mkdir()
    (folder / "terrain_table.json").write_text(content)
    (folder / "summary.json").write_text('{"study": "terrain", "seeds": [1]}')
    text, figs, skipped = terrain_html(tmp_path)
    assert text == "" and figs == {} and [name for name, _ in skipped] == ["terrain"]
    assert "terrain" in skipped[0][1]


def test_table_separates_conditions_surfaces_and_rough_ground():
    """Other design keys make conditions of their own; features on another surface and rough ground get rows of
    their own; a condition in which no seed walks flat ground has no limits (not a measured 0)."""
    from bipedcli.experiments.terrain_table import (
        condition_of,
        table_rows,
        terrain_table,
    )

    assert condition_of(load_config()) == "with phase resetting"
    assert condition_of(load_config(None, ["cpg.phase_reset=false", "cpg.adaptation=false"]),
                        {"cpg": {"phase_reset": False, "adaptation": False}, "terrain": {"kind": "seesaw"}}) \
        == "without phase resetting"
    assert condition_of(load_config(None, ["cpg.phase_reset=false"])) == "without phase resetting (adaptation on)"
    assert condition_of(load_config(None, ["cpg.hip_offset_rad=0.4"]), {"cpg.hip_offset_rad": 0.4,
                                                                       "terrain.kind": "flat"}) \
        == "with phase resetting, cpg.hip_offset_rad=0.4"

    a, b = "with phase resetting", "with phase resetting, cpg.hip_offset_rad=0.4"

    def row(cond, kind, seed, fell, crossed=None, **kw):
        r = {"kind": kind, "surface": "default", "slope_deg": 0.0, "step_height_m": 0.0, "rough": None,
             "condition": cond, "seed": seed, "fell": fell, "fall_time_s": None, "crossed_feature": crossed,
             "step_period_s": 0.4}
        r.update(kw)
        return r

    rows = [row(a, "flat", s, False) for s in (1, 2)] + [row(b, "flat", s, True) for s in (1, 2)]
    rows += [row(a, "seesaw", s, False, True) for s in (1, 2)] + [row(b, "seesaw", s, True, False) for s in (1, 2)]
    rows += [row(a, "slope", 1, False, True, slope_deg=1.0, surface="cork"),
             row(a, "slope", 2, True, False, slope_deg=1.0, surface="cork"),
             row(a, "rough", 1, False, True, rough="3 mm rms, 5 cm, seed 0"),
             row(a, "rough", 2, False, True, rough="3 mm rms, 5 cm, seed 0")]
    res, md = terrain_table(rows)
    assert list(res["conditions"]) == [a, b]
    ca, cb = res["conditions"][a], res["conditions"][b]
    assert ca["seeds_walking_flat"] == [1, 2] and ca["seesaw"]["walked"] == 2 and ca["slopes"] == {}
    assert ca["other_surfaces"]["cork"]["slopes"][1.0] == {"walked": 1, "of": 2, "fell": 1, "not_over": 0}
    assert ca["rough"]["3 mm rms, 5 cm, seed 0"]["walked"] == 2
    assert cb["seeds_walking_flat"] == [] and cb["seeds_falling_on_flat"] == [1, 2] and cb["slope_limits"] is None
    assert cb["surfaces"]["default"]["walked"] == 0 and cb["surfaces"]["default"]["of"] == 2
    assert "no seed walks flat ground under this condition: no limits" in md and "On cork: Largest slope" in md
    header, body = table_rows(res)
    labels = [r[0] for r in body]
    assert labels == ["flat, default", "seesaw (plate on a pivot)", "3 mm rms, 5 cm, seed 0", "slope +1 deg (cork)"]
    assert body[0][1] == "2/2" and body[0][4] == "0/2" and body[3][1] == "1/2" and body[3][4] == "-"


@pytest.mark.slow
def test_stale_terrain_files_do_not_pass_for_a_study_s_own(tmp_path):
    """A study that varies no terrain, run into a folder holding terrain files of another run, removes them (the
    folder is one run) and says nothing of terrain; --walk-files takes all or summary only."""
    out = tmp_path / "s"
    out.mkdir()
    for name in ("terrain_table.json", "terrain_table.md", "terrain.png"):
        (out / name).write_text("{}")
    res = runner.invoke(app, ["study", "--stages", "walk", "--set", "sim.duration_s=2", "--walk-files", "summary",
                              "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert not any(line.startswith("terrain") for line in res.output.splitlines())
    assert not any((out / n).exists() for n in ("terrain_table.json", "terrain_table.md", "terrain.png"))
    res = runner.invoke(app, ["study", "--stages", "walk", "--set", "sim.duration_s=2", "--walk-files", "some",
                              "--out", str(tmp_path / "t")])
    assert res.exit_code == 2 and "--walk-files must be all or summary" in res.output
    assert len(res.output.strip().splitlines()) == 1

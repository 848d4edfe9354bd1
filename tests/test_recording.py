"""walk.rrd (blueprint, capsule links, floor, units in the paths) and the units of the walk's parquet files."""

import io

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
from conftest import bundled_weights
from rerun.chunk import RrdReader

from bipedcli.experiments import walk
from bipedcli.experiments.walk import (
    STEPS_FIELDS,
    TIMESERIES_FIELDS,
    artefacts,
    qpos_rows,
    read_units,
    run_walk,
)
from bipedcli.graphics.recording import LINKS, signals, write_rrd
from bipedcli.robot.description import default_description
from bipedcli.robot.model import skeleton
from bipedcli.settings.config import load_config
from bipedcli.sim.loop import LOG_COLUMNS

JOINTS = default_description().labels
SIGNALS = signals(JOINTS)


@pytest.fixture(scope="module")
def weights():
    cfg = load_config()
    return bundled_weights(cfg)


@pytest.fixture(scope="module")
def outputs(weights, tmp_path_factory):
    """A 2.5 s walk (a few heel strikes) and its files, written once for the module."""
    res = run_walk(load_config(), weights, duration=2.5)
    out = tmp_path_factory.mktemp("walk")
    for name, data in artefacts(res).items():
        (out / name).write_bytes(data)
    return res, out


def _columns(path, entity: str, static: bool | None = None) -> dict[str, list]:
    """Every column of an entity's chunks in walk.rrd, rows concatenated (static and/or temporal)."""
    cols: dict[str, list] = {}
    for chunk in RrdReader(str(path)).stream().to_chunks():
        if chunk.entity_path != entity or (static is not None and chunk.is_static != static):
            continue
        rb = chunk.to_record_batch()
        for name in rb.schema.names:
            cols.setdefault(name, []).extend(rb.column(name).to_pylist())
    return cols


def _views(path) -> list[tuple[str, str]]:
    """(class, name) of every view in the blueprint stored in the file."""
    reader = RrdReader(str(path))
    stores = reader.blueprints()
    assert stores, "walk.rrd holds no blueprint"
    views = []
    for chunk in reader.stream(store=stores[0]).to_chunks():
        rb = chunk.to_record_batch()
        if "ViewBlueprint:class_identifier" in rb.schema.names:
            for cls, name in zip(rb.column("ViewBlueprint:class_identifier").to_pylist(),
                                 rb.column("ViewBlueprint:display_name").to_pylist()):
                views.append((cls[0], name[0] if name else ""))
    return views


@pytest.mark.slow
def test_rrd_has_a_blueprint_with_the_robot_beside_the_joint_signals(outputs):
    _, out = outputs
    views = _views(out / "walk.rrd")
    classes = [c for c, _ in views]
    assert classes.count("3D") == 1
    names = [n for c, n in views if c == "TimeSeries"]
    for j in JOINTS:  # desired vs actual, one view per joint (the paper's Fig. 2-3)
        assert any(n.startswith(j) and "desired vs actual" in n for n in names), names
    assert any("torque" in n and "N m" in n for n in names)
    assert any("omega" in n for n in names) and any("phase" in n for n in names)


@pytest.mark.slow
def test_links_are_capsules_at_every_logged_time(outputs):
    res, out = outputs
    ts = res.timeseries
    links = _columns(out / "walk.rrd", "/robot/links", static=False)
    times = np.array([t.total_seconds() for t in links["time"]])
    assert np.allclose(np.sort(times), ts["time_s"].to_numpy(), atol=1e-9)
    k = len(LINKS)
    for comp in ("lengths", "radii", "quaternions", "translations"):
        assert all(len(row) == k for row in links[f"Capsules3D:{comp}"]), comp
    static = _columns(out / "walk.rrd", "/robot/links", static=True)
    assert len(static["Capsules3D:colors"][0]) == k
    # the capsules are the model's links: start + rotation(0, 0, length) + the robot frame's x = the skeleton's points
    order = np.argsort(times)
    start = np.array(links["Capsules3D:translations"])[order]
    quat = np.array(links["Capsules3D:quaternions"])[order]
    length = np.array(links["Capsules3D:lengths"])[order]
    frame = _columns(out / "walk.rrd", "/robot", static=False)
    fx = np.array(frame["Transform3D:translation"])[np.argsort([t.total_seconds() for t in frame["time"]])][:, 0, 0]
    x, y, z, w = (quat[..., i] for i in range(4))
    axis = np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], axis=-1)
    end = start + axis * length[..., None] + np.stack([fx, 0 * fx, 0 * fx], axis=-1)[:, None, :]
    points = skeleton(res.sim.m, qpos_rows(ts, res.sim.z0))
    assert np.allclose(end, points[:, [e for *_, e in LINKS]], atol=1e-4)
    foot_r = res.sim.bot.model.geom(res.sim.bot.desc.feet[0]).size[0]  # the shank's capsule ends at the foot's centre
    assert np.allclose(length[:, 1], 0.2, atol=1e-4) and np.allclose(length[:, 2], 0.2 - foot_r, atol=1e-4)
    assert np.allclose(np.array(links["Capsules3D:radii"])[0], [0.03, 0.015, 0.01, 0.015, 0.01])


@pytest.mark.slow
def test_joints_floor_and_units_in_the_signal_paths(outputs):
    res, out = outputs
    rrd = out / "walk.rrd"
    assert "Points3D:positions" in _columns(rrd, "/robot/joints", static=False)
    floor = _columns(rrd, "/world/floor")
    assert len(floor["Boxes3D:centers"][0]) > 4
    angle = _columns(rrd, "/signals/L_HIP/angle_rad/actual", static=True)
    assert angle["unit"] == [["rad"]] and angle["column"] == [["q_L_HIP"]]
    values = _columns(rrd, "/signals/L_HIP/angle_rad/actual", static=False)["Scalars:scalars"]
    assert np.allclose([v[0] for v in values], res.timeseries["q_L_HIP"])
    torque = _columns(rrd, "/signals/R_KNEE/torque_Nm", static=True)
    assert torque["unit"] == [["N m"]] and "(N m)" in torque["SeriesLines:names"][0][0]
    assert _columns(rrd, "/cpg/omega_ref_rad_s", static=True)["unit"] == [["rad/s"]]
    assert _columns(rrd, "/contact/touch_L_N", static=True)["unit"] == [["N"]]
    for ent, (col, unit, _, _) in SIGNALS.items():  # the unit in the path matches the parquet column's unit
        assert TIMESERIES_FIELDS[col][0] == unit, ent
    strikes = _columns(rrd, "/events/heel_strike")
    assert len(strikes["TextLog:text"]) == len(res.steps) > 0


@pytest.mark.slow
def test_parquet_columns_carry_units(outputs):
    res, out = outputs
    ts_units, st_units = read_units(out / "timeseries.parquet"), read_units(out / "steps.parquet")
    assert list(ts_units) == list(LOG_COLUMNS) and all(ts_units.values())
    assert list(st_units) == list(res.steps.columns) and all(st_units.values())
    assert ts_units["time_s"] == "s" and ts_units["q_L_HIP"] == "rad" and ts_units["tau_L_HIP"] == "N m"
    assert ts_units["touch_L"] == "N" and ts_units["torso_x"] == "m" and ts_units["omega_ref"] == "rad/s"
    assert st_units["step_period_s"] == "s" and st_units["foot_x_m"] == "m"
    schema = pq.read_schema(out / "timeseries.parquet")
    assert all(schema.field(c).metadata[b"description"] for c in schema.names)
    # the tables read back as before (names, dtypes, values)
    pd.testing.assert_frame_equal(pd.read_parquet(out / "timeseries.parquet"), res.timeseries)
    pd.testing.assert_frame_equal(pd.read_parquet(out / "steps.parquet"), res.steps)


def _docstring_units(doc: str) -> dict[str, str]:
    """column -> unit from the reST tables of a docstring (fixed-width cells; <J> and ", _R" expanded)."""
    units, spans, inside = {}, None, False
    for line in doc.splitlines():
        text = line.strip()
        if text and set(text) <= {"=", " "}:
            indent = len(line) - len(line.lstrip())
            starts = [i for i, ch in enumerate(text) if ch == "=" and (i == 0 or text[i - 1] == " ")]
            spans = [indent + i for i in starts]
            inside = not inside if spans else inside
            continue
        if not spans or not text or text.startswith("column "):
            continue
        names, unit = line[spans[0]:spans[1]].strip(), line[spans[1]:spans[2]].strip()
        first = None
        for name in (x.strip() for x in names.split(",")):
            if name.startswith("_") and first:
                name = first.rsplit("_", 1)[0] + name
            first = first or name
            for j in JOINTS if "<J>" in name else ("",):
                units[name.replace("<J>", j)] = unit
    return units


def test_the_units_table_in_the_docstring_matches_the_metadata():
    units = _docstring_units(walk.parquet_with_units.__doc__)
    for fields in (TIMESERIES_FIELDS, STEPS_FIELDS):
        for col, (unit, _) in fields.items():
            assert units.get(col) == unit, col


def test_parquet_with_units_refuses_a_column_without_a_unit():
    with pytest.raises(ValueError, match="no unit"):
        walk.parquet_with_units(pd.DataFrame({"time_s": [0.0], "mystery": [1.0]}), TIMESERIES_FIELDS)
    data = walk.parquet_with_units(pd.DataFrame({"time_s": [0.0, 0.1]}), TIMESERIES_FIELDS)
    assert read_units(io.BytesIO(data)) == {"time_s": "s"}


def test_a_60_s_walk_writes_fast(tmp_path):
    """12000 rows (60 s logged at 200 Hz): all bulk data goes through send_columns."""
    rng = np.random.default_rng(0)
    n = 12000
    ts = pd.DataFrame(rng.standard_normal((n, len(LOG_COLUMNS))), columns=list(LOG_COLUMNS))
    ts["time_s"] = np.arange(n) * 0.005
    points = rng.standard_normal((n, 6, 3)) * 0.1 + [0, 0, 0.3]
    steps = pd.DataFrame({"time_s": 0.5 + 0.4 * np.arange(140), "leg": ["L", "R"] * 70,
                          "step_period_s": np.full(140, 0.4)})
    write_rrd(tmp_path / "warm.rrd", ts.iloc[:10], points[:10], steps.iloc[:2])
    write_rrd(tmp_path / "walk.rrd", ts, points, steps)
    links = _columns(tmp_path / "walk.rrd", "/robot/links", static=False)
    assert len(links["time"]) == n


def test_a_sole_is_drawn_from_its_heel_to_its_toe_from_the_model(tmp_path):
    """The 7-link's feet (capsule soles): skeleton() appends each sole's heel and toe (the foot geom's ends),
    skeleton_links() a capsule between them with the geom's radius; the 5-link's sphere feet add nothing."""
    import mujoco

    from bipedcli.graphics.recording import capsules, link_style
    from bipedcli.robot.model import Biped, build_model, skeleton_links, soles

    m = build_model(load_config("biped7.yaml").robot)
    bot = Biped(m)
    assert [m.geom(g).name for g, *_ in soles(m)] == ["foot_l", "foot_r"]
    links = skeleton_links(m)
    assert [n for n, *_ in links][-2:] == ["foot_l sole", "foot_r sole"]
    rng = np.random.default_rng(1)
    q = np.column_stack([rng.uniform(-1, 1, 4), rng.uniform(0.3, 0.4, 4), rng.uniform(-0.2, 0.2, 4),
                         rng.uniform(-0.5, 0.5, (4, bot.desc.nj))])
    points = skeleton(m, q)
    assert points.shape == (4, 8 + 4, 3)
    d = mujoco.MjData(m)
    adr = [m.jnt_qposadr[m.joint(n).id] for n in bot.desc.qpos_names]
    start, quat, length = capsules(points, links)
    for i, row in enumerate(q):
        d.qpos[adr] = row
        mujoco.mj_kinematics(m, d)
        for k, foot in enumerate(("foot_l", "foot_r")):
            g = m.geom(foot).id
            axis = d.geom_xmat[g].reshape(3, 3)[:, 2] * m.geom_size[g, 1]
            ends = sorted([d.geom_xpos[g] - axis, d.geom_xpos[g] + axis],
                          key=lambda p: (d.xmat[m.geom_bodyid[g]].reshape(3, 3)[:, 0] @ p))
            heel, toe = points[i, 8 + 2 * k], points[i, 9 + 2 * k]
            assert np.allclose([heel, toe], ends, atol=1e-12)
            assert np.allclose(start[i, 7 + k], heel) and length[i, 7 + k] == pytest.approx(0.07)
    # the model's bare pose: the sole from 0.02 m behind the ankle to 0.05 m ahead, 0.01 m above the floor (its axis)
    p0 = skeleton(m, np.array([[0.0, 0.0, 0.0] + [0.0] * bot.desc.nj]))[0]
    assert np.allclose(p0[8], [-0.02, 0.04, 0.01]) and np.allclose(p0[9], [0.05, 0.04, 0.01])
    radii, _ = link_style(m, links)
    assert radii[-1] == pytest.approx(0.01)
    five = build_model(load_config().robot)
    assert soles(five) == [] and len(skeleton_links(five)) == len(LINKS)
    assert skeleton(five, np.zeros((1, 7))).shape == (1, 6, 3)

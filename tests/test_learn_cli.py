"""`biped learn` end to end: outputs, the bundled demo's period, shared recordings, bad input."""

import json
import shutil

import numpy as np
import pytest
import yaml
from conftest import BUNDLED_DEMO, gait_signals, shared, write_csv, write_synthetic_csv
from typer.testing import CliRunner

from bipedcli.cli.app import app

runner = CliRunner()
OUTPUTS = ("weights.json", "summary.json", "config.yaml", "learn.png")


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def learned(tmp_path_factory):
    """`biped learn` of the bundled demo on the defaults, once for the module (its folder; no test writes in it)."""
    out = tmp_path_factory.mktemp("learned") / "learn"
    res = run("learn", "--out", out)
    assert res.exit_code == 0, res.output
    return out


@pytest.fixture(scope="module")
def synthetic_learned(tmp_path_factory):
    """`biped learn` of conftest's synthetic demo (the one of ``synthetic_csv``), once for the module: its folder."""
    folder = tmp_path_factory.mktemp("synthetic")
    out = folder / "o"
    res = run("learn", "--demo", write_synthetic_csv(folder / "demo.csv"), "--out", out)
    assert res.exit_code == 0, res.output
    return out


@pytest.mark.slow
def test_learn_bundled_demo_writes_everything(tmp_path):
    out = tmp_path / "learn"
    res = run("learn", "--out", out, "--set", "dmp.n_kernels=25")
    assert res.exit_code == 0, res.output
    for name in OUTPUTS:
        assert (out / name).stat().st_size > 0
    s = json.loads((out / "summary.json").read_text())
    assert s["heel_strike_source"] == "force"
    # the bundled demo's period agrees with its force-plate stride time within 3%
    assert abs(s["period_s"] - s["reference_stride_s"]) / s["reference_stride_s"] < 0.03
    assert abs(s["frequency_hz"] * s["period_s"] - 1) < 1e-12
    assert set(s["period_estimates"]) >= {"fft", "autocorrelation"}
    assert s["fit_nrmse"]["hip"] <= 0.03 and s["fit_nrmse"]["knee"] <= 0.03
    cfg = yaml.safe_load((out / "config.yaml").read_text())
    assert cfg["dmp"]["n_kernels"] == 25
    w = json.loads((out / "weights.json").read_text())
    assert w["version"] == 1 and len(w["joints"]["hip"]["weights"]) == 25
    assert w["provenance"]["inputs"]["demo"] == s["demo"]["sha256"]
    assert "period" in res.output and "NRMSE" in res.output


@pytest.mark.slow
def test_same_config_same_numbers(tmp_path, learned):
    a, b = learned, tmp_path / "b"  # two runs of learn
    assert run("learn", "--out", b).exit_code == 0
    wa, wb = (json.loads((d / "weights.json").read_text()) for d in (a, b))
    assert wa["joints"] == wb["joints"] and wa["period_s"] == wb["period_s"]


@pytest.mark.slow
def test_weights_regenerate_the_demo_cycle(learned):
    """The weight file alone regenerates the trajectory (DMP module, eq 1-7)."""
    from bipedcli.core.weights import load_weights

    w = load_weights(learned / "weights.json")
    grid = np.array(w.cycle_phase)
    for joint in ("hip", "knee"):
        y = w.primitive(joint).steady_cycle(grid, w.omega_rad_s)
        demo = np.array(w.joints[joint].demo_cycle)
        assert np.sqrt(np.mean((y - demo) ** 2)) / np.ptp(demo) <= 0.03


@pytest.mark.slow
def test_synthetic_csv_kinematic_phase_zero(synthetic_learned):
    s = json.loads((synthetic_learned / "summary.json").read_text())
    assert s["heel_strike_source"] == "kinematic"
    assert abs(s["period_s"] - 1.1) / 1.1 < 0.005


@pytest.mark.slow
def test_mot_with_configured_columns(tmp_path):
    t, hip, knee = gait_signals(1.05, 6.0, rate=60)
    header = ["Coordinates", "version=1", f"nRows={t.size}", "nColumns=3", "inDegrees=yes", "endheader"]
    rows = ["time\thip_flexion_l\tknee_angle_l"] + [f"{a:.5f}\t{b:.5f}\t{-c:.5f}" for a, b, c in zip(t, hip, knee)]
    p = tmp_path / "walk.mot"
    p.write_text("\n".join(header + rows) + "\n")
    out = tmp_path / "o"
    res = run("learn", "--demo", p, "--out", out,
              "--set", "demo.mot.hip_column=hip_flexion_l", "--set", "demo.mot.knee_column=knee_angle_l")
    assert res.exit_code == 0, res.output
    w = json.loads((out / "weights.json").read_text())
    # knee_angle is flexion-negative in OpenSim: after the configured sign the knee is positive
    assert np.mean(w["joints"]["knee"]["demo_cycle"]) > 0.3


@pytest.mark.slow
def test_opensim_recordings_period():
    """The OpenSim subject01 trial: stride time 1.23 s from the heel marker (shared data README)."""
    from bipedcli.inputs.demonstration import load_demonstration
    from bipedcli.inputs.learn import learn
    from bipedcli.settings.config import Config

    cfg = Config()
    for name in ("opensim-subject01/subject01_walk1_15s_angles.csv", "opensim-subject01/subject01_walk1_ik.mot"):
        res = learn(cfg, load_demonstration(shared(name), cfg.demo))
        assert abs(res.summary["period_s"] - 1.23) / 1.23 < 0.03, name
        assert res.summary["fit_nrmse"]["hip"] <= 0.03 and res.summary["fit_nrmse"]["knee"] <= 0.03


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["mot", "csv"])
def test_another_recording_is_learned_in_its_own_format_and_period(other_recordings, kind, learned):
    """A second recording (made from the bundled one, 12% faster, as OpenSim .mot and as CSV): its period is
    found to 1%, the fit is as good, and the knee of the .mot (flexion negative) comes out flexion positive."""
    from bipedcli.inputs.demonstration import load_demonstration
    from bipedcli.inputs.learn import learn
    from bipedcli.settings.config import Config

    cfg = Config()  # the defaults (test_bundled_default_config_is_the_models_defaults), as `learned` was learned
    base = json.loads((learned / "summary.json").read_text())["period_s"]  # the bundled recording's
    res = learn(cfg, load_demonstration(other_recordings[kind], cfg.demo))
    assert abs(res.summary["period_s"] - base / 1.12) / (base / 1.12) < 0.01
    assert res.summary["fit_nrmse"]["hip"] <= 0.03 and res.summary["fit_nrmse"]["knee"] <= 0.03
    assert res.summary["y_m_rad"]["knee"] > 0.2 and res.summary["warnings"] == []


def test_shared_moore_file_equals_bundled():
    from bipedcli.inputs.demonstration import file_sha256

    assert file_sha256(shared("moore2015-subject7/rawdata.txt")) == file_sha256(BUNDLED_DEMO)


# --------------------------------------------------------------------------- bad input
def _bad_csv(tmp_path, kind):
    t, hip, knee = gait_signals(1.1, 8.0)
    p = tmp_path / "bad.csv"
    if kind == "missing_column":
        return write_csv(p, t, hip, knee, header=("time_s", "hip_deg", "knee_flexion_deg"))
    if kind == "long_nan":
        hip = hip.copy()
        hip[100:150] = np.nan
        rows = ["time_s,hip_flexion_deg,knee_flexion_deg"] + [f"{a},{b},{c}" for a, b, c in zip(t, hip, knee)]
        p.write_text("\n".join(rows).replace("nan", "") + "\n")
        return p
    if kind == "short":
        n = int(1.5 * 1.1 * 100)
        return write_csv(p, t[:n], hip[:n], knee[:n])
    if kind == "constant":
        return write_csv(p, t, np.full_like(hip, 5.0), knee)
    if kind == "non_monotonic":
        t = t.copy()
        t[300] = t[298]
        return write_csv(p, t, hip, knee)
    if kind == "radians":
        return write_csv(p, t, np.deg2rad(hip), np.deg2rad(knee))
    if kind == "unknown_format":
        p = tmp_path / "walk.xyz"
        p.write_text("a b c\n1 2 3\n")
        return p
    if kind == "text_garbage":
        p.write_text("time_s,hip_flexion_deg,knee_flexion_deg\n0,a,b\n")
        return p
    raise AssertionError(kind)


@pytest.mark.parametrize("kind,message", [
    ("missing_column", "missing angle column 'hip_flexion_deg'"),
    ("long_nan", "too long to fill"),
    ("short", "gait cycles"),
    ("constant", "is constant"),
    ("non_monotonic", "not strictly increasing"),
    ("radians", "looks like radians"),
    ("unknown_format", "unknown demonstration format"),
    ("text_garbage", "non-numeric"),
])
def test_bad_demo_one_line_exit_2_no_output(tmp_path, kind, message):
    out = tmp_path / "out"
    res = run("learn", "--demo", _bad_csv(tmp_path, kind), "--out", out)
    assert res.exit_code == 2, res.output
    assert message in res.output
    assert "Traceback" not in res.output
    assert len(res.output.strip().splitlines()) == 1
    assert not out.exists()


@pytest.mark.slow
def test_short_nan_gap_is_filled(tmp_path):
    t, hip, knee = gait_signals(1.1, 8.0)
    hip[100:104] = np.nan
    p = tmp_path / "gap.csv"
    rows = ["time_s,hip_flexion_deg,knee_flexion_deg"] + [f"{a},{b},{c}" for a, b, c in zip(t, hip, knee)]
    p.write_text("\n".join(rows).replace("nan", "NaN") + "\n")
    assert run("learn", "--demo", p, "--out", tmp_path / "o").exit_code == 0


@pytest.mark.parametrize("args,message", [
    (["--demo", "does/not/exist.csv"], "demonstration file not found"),
    (["--set", "dmp.n_kernel=30"], "unknown config key 'dmp.n_kernel'"),
    (["--set", "bogus=1"], "unknown config key 'bogus'"),
    (["--set", "dmp.n_kernels=1"], "dmp.n_kernels"),
    (["--set", "lwr.forgetting=1.5"], "lwr.forgetting"),
    (["--set", "lwr.method=magic"], "lwr.method"),
    (["--set", "novalue"], "key=value"),
    (["--config", "nope.yaml"], "config file not found"),
])
def test_bad_config_one_line_exit_2(tmp_path, args, message):
    out = tmp_path / "out"
    res = run("learn", *args, "--out", out)
    assert res.exit_code == 2, res.output
    assert message in res.output and "Traceback" not in res.output
    assert len(res.output.strip().splitlines()) == 1
    assert not out.exists()


def test_bad_config_file_contents(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text("dmp:\n  n_kernels: [1, 2\n")
    res = run("learn", "--config", p, "--out", tmp_path / "o")
    assert res.exit_code == 2 and "not valid YAML" in res.output
    p.write_text("dmp:\n  alpha_z: -3\n")
    res = run("learn", "--config", p, "--out", tmp_path / "o")
    assert res.exit_code == 2 and "dmp.alpha_z" in res.output


@pytest.mark.slow
def test_failed_run_keeps_previous_outputs(tmp_path, synthetic_learned):
    out = shutil.copytree(synthetic_learned, tmp_path / "out")  # a finished learn's folder
    before = {n: (out / n).read_bytes() for n in OUTPUTS}
    res = run("learn", "--demo", _bad_csv(tmp_path, "constant"), "--out", out)
    assert res.exit_code == 2
    assert {n: (out / n).read_bytes() for n in OUTPUTS} == before
    assert sorted(p.name for p in out.iterdir()) == sorted(OUTPUTS)


@pytest.mark.parametrize("content,message", [
    ("{not json", "corrupt"),
    ('{"format": "bipedcli.weights", "version": 99}', "version 99"),
    ('{"format": "something.else", "version": 1}', "not a bipedcli weight file"),
])
def test_bad_weight_file(tmp_path, content, message):
    p = tmp_path / "w.json"
    p.write_text(content)
    res = run("inspect", p)
    assert res.exit_code == 2 and message in res.output and "Traceback" not in res.output


@pytest.mark.slow
def test_weight_file_with_inconsistent_lengths(tmp_path, learned):
    w = json.loads((learned / "weights.json").read_text())
    w["joints"]["hip"]["weights"] = w["joints"]["hip"]["weights"][:-1]
    (tmp_path / "bad.json").write_text(json.dumps(w))
    res = run("inspect", tmp_path / "bad.json")
    assert res.exit_code == 2 and "weight pairs" in res.output
    assert run("inspect", learned / "weights.json").exit_code == 0


@pytest.mark.slow
def test_console_script_exit_code_and_stderr(tmp_path):
    """The real process: one line on stderr, exit status 2, nothing on stdout."""
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-m", "bipedcli", "learn", "--demo", tmp_path / "missing.csv",
                           "--out", tmp_path / "o"], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"error: demonstration file not found: {tmp_path / 'missing.csv'}"
    assert proc.stdout == ""


def test_bundled_default_config_is_the_models_defaults():
    from bipedcli.infra.paths import DEFAULT_CONFIG
    from bipedcli.settings.config import Config, load_config

    assert load_config(DEFAULT_CONFIG) == Config()


def test_kinematic_heel_strikes_agree_with_the_force_plate():
    """On the bundled recording (both kinds of events) the delayed kinematic rules land within 15 ms."""
    import numpy as np

    from bipedcli.inputs.demonstration import load_demonstration
    from bipedcli.inputs.events import heel_strikes
    from bipedcli.settings.config import Config

    cfg = Config()
    demo = load_demonstration(BUNDLED_DEMO, cfg.demo)
    force, _ = heel_strikes(demo, 1.19, "force", 0.1)
    for src in ("heel_marker", "kinematic"):
        raw, _ = heel_strikes(demo, 1.19, src, 0.1)
        fixed, _ = heel_strikes(demo, 1.19, src, 0.1, cfg.demo.kinematic_delay_cycle)
        assert np.all(raw < force)  # the raw rule comes early
        assert np.max(np.abs(fixed - force)) < 0.015

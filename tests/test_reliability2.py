"""Promises under faults, second round: symbolic links at lock paths, user files that look like debris,
names that escape their folder, inputs that are not regular files, huge grids, values out of reach."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from bipedcli.cli.app import app
from bipedcli.infra.errors import BipedError
from bipedcli.infra.outputs import (
    clean_stale,
    folder_lock,
    is_debris,
    lock_path,
    write_set,
)
from bipedcli.infra.paths import CONFIGS

runner = CliRunner()


def dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def one_line_error(res, *needles):
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output and len(res.output.strip().splitlines()) == 1, res.output
    for n in needles:
        assert n in res.output, res.output


# --------------------------------------------------------------------------- 1. lock paths
def test_a_lock_path_that_is_a_symbolic_link_is_refused_and_its_target_untouched(tmp_path):
    out = tmp_path / "out"
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    lock_path(out).symlink_to(victim)
    with pytest.raises(BipedError, match="is a symbolic link"):
        with folder_lock(out, "aaaa"):
            pass
    assert victim.read_text() == "precious"
    lock_path(out).unlink()
    lock_path(out).symlink_to(tmp_path / "elsewhere" / "created")  # dangling
    (tmp_path / "elsewhere").mkdir()
    with pytest.raises(BipedError, match="is a symbolic link"):
        with folder_lock(out, "aaaa"):
            pass
    assert not (tmp_path / "elsewhere" / "created").exists()


def test_a_lock_path_that_is_not_a_regular_file_is_refused(tmp_path):
    out = tmp_path / "out"
    os.mkfifo(lock_path(out))
    with pytest.raises(BipedError, match="not a regular file"):
        with folder_lock(out, "aaaa"):
            pass
    os.unlink(lock_path(out))
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    os.link(victim, lock_path(out))  # a hard link to a user's file
    with pytest.raises(BipedError, match="other hard links"):
        with folder_lock(out, "aaaa"):
            pass
    assert victim.read_text() == "precious"


@pytest.mark.slow
def test_a_command_with_a_linked_lock_says_one_line(tmp_path):
    out = tmp_path / "learn"
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    lock_path(out).symlink_to(victim)
    res = runner.invoke(app, ["learn", "--out", str(out)])
    one_line_error(res, "symbolic link")
    assert victim.read_text() == "precious" and not out.exists()


def test_the_lock_parent_is_not_created_through_a_dangling_link(tmp_path):
    (tmp_path / "link").symlink_to(tmp_path / "nowhere")
    with pytest.raises(BipedError):
        with folder_lock(tmp_path / "link" / "sub" / "out", "aaaa"):
            pass
    assert not (tmp_path / "nowhere").exists()


# --------------------------------------------------------------------------- 2. only our own debris
def test_user_files_that_look_like_temporaries_are_never_removed(tmp_path):
    out = tmp_path / "out"
    (out / "series").mkdir(parents=True)
    dead = dead_pid()
    user = [".notes.v2.tmp", ".a.b.tmp", f".x.{dead}-zz.tmp", f".x.{dead}-abcd.tmp"]
    for name in user:
        (out / name).write_text("the user's")
        (out / "series" / name).write_text("the user's")
        assert not is_debris(name)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / f".k.json.{dead}-0123abcd.tmp").write_text("in a folder series links to")
    ours = f".summary.json.{dead}-0123abcd.tmp"
    (out / ours).write_text("debris")
    (out / f".linked.{dead}-0123abcd.tmp").symlink_to(elsewhere / f".k.json.{dead}-0123abcd.tmp")
    assert is_debris(ours)
    clean_stale(out)
    assert sorted(p.name for p in out.iterdir()) == sorted(user + ["series", f".linked.{dead}-0123abcd.tmp"])
    assert sorted(p.name for p in (out / "series").iterdir()) == sorted(user)
    # a series folder that is a link to a user's folder: nothing in it is touched
    (out / "series2").symlink_to(elsewhere)
    os.rename(out / "series", out / "series.real")
    os.rename(out / "series2", out / "series")
    clean_stale(out)
    assert (elsewhere / f".k.json.{dead}-0123abcd.tmp").exists()


def test_a_write_over_a_folder_with_a_user_tmp_file_refuses_and_keeps_it(tmp_path):
    out = tmp_path / "out"
    write_set(out, {"a.json": "a"})
    (out / ".draft.final.tmp").write_text("the user's")
    with pytest.raises(BipedError, match="holds .draft.final.tmp, which is not an output of this command"):
        write_set(out, {"a.json": "b"})
    assert (out / ".draft.final.tmp").read_text() == "the user's" and (out / "a.json").read_text() == "a"


def test_a_staging_folder_of_a_dead_pid_that_is_a_link_is_not_followed(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    victim = tmp_path / "victim"
    victim.mkdir()
    (victim / "keep.txt").write_text("precious")
    (tmp_path / f".out.tmp-{dead_pid()}-0a0b0c0d").symlink_to(victim)
    clean_stale(out)
    assert (victim / "keep.txt").read_text() == "precious"


# --------------------------------------------------------------------------- 3. names that escape their folder
@pytest.mark.parametrize("name", ["../../../x", "a/b", "/tmp/x", ".hidden", "..", "x" * 101, "a b", "é"])
def test_a_study_or_calibration_name_that_is_not_one_plain_folder_name_is_refused(tmp_path, monkeypatch, name):
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    study = work / "s.yaml"
    study.write_text(f"name: {json.dumps(name)}\nstages: [walk]\n")
    res = runner.invoke(app, ["study", str(study), "--workers", "1"])
    one_line_error(res, "name")
    calib = work / "c.yaml"
    calib.write_text(f"name: {json.dumps(name)}\nparameters: {{robot.boom.mass_x_kg: [1.2, 1.5]}}\n"
                     f"targets: [step_period_s]\n")
    res = runner.invoke(app, ["calibrate", str(calib), "--workers", "1"])
    one_line_error(res, "name")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["work"]
    assert sorted(p.name for p in work.iterdir()) == ["c.yaml", "s.yaml"]


def test_plain_names_and_stems_pass(tmp_path):
    from bipedcli.runs.calibrate import load_calibration
    from bipedcli.runs.study_design import load_study

    p = tmp_path / "my-study_1.v2.yaml"
    p.write_text("stages: [walk]\n")
    assert load_study(p).name == "my-study_1.v2"
    p = tmp_path / ".hidden.yaml"  # a stem that is not a plain name: refused like a name
    p.write_text("stages: [walk]\n")
    with pytest.raises(BipedError, match="name"):
        load_study(p)
    p = tmp_path / "c.yaml"
    p.write_text("name: fit-1\nparameters: {robot.boom.mass_x_kg: [1.2, 1.5]}\ntargets: [step_period_s]\n")
    assert load_calibration(p).name == "fit-1"


# --------------------------------------------------------------------------- 4. inputs must be regular files
@pytest.fixture
def alarm():
    """Fail (instead of hanging) if a command blocks: a FIFO opened, /dev/zero read."""
    import signal

    def boom(*_):
        raise AssertionError("blocked on an input that is not a regular file")

    old = signal.signal(signal.SIGALRM, boom)
    signal.alarm(20)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, old)


@pytest.fixture
def fifo(tmp_path):
    p = tmp_path / "fifo.csv"
    os.mkfifo(p)
    return p


def quick(args, *needles):
    """Refused in one line without the input being read (the alarm fixture fails a call that blocks on it;
    how fast the refusal is stands in benchmarks, not here)."""
    one_line_error(runner.invoke(app, args), *needles)


def test_a_demo_that_is_a_device_or_fifo_is_refused_at_once(tmp_path, fifo, alarm):
    for demo in ("/dev/zero", str(fifo)):
        quick(["learn", "--demo", demo, "--out", str(tmp_path / "l")], "is not a regular file")
        quick(["learn", "--set", f"demo.path={demo}", "--out", str(tmp_path / "l")], "is not a regular file")
    quick(["learn", "--demo", str(tmp_path), "--out", str(tmp_path / "l")], "is not a regular file (a folder)")


def test_weights_config_study_and_model_that_are_fifos_are_refused(tmp_path, fifo, alarm):
    quick(["walk", "--weights", str(fifo), "--out", str(tmp_path / "w")], "weight file", "FIFO")
    quick(["walk", "--weights", "/dev/zero", "--out", str(tmp_path / "w")], "weight file", "character device")
    quick(["learn", "--config", str(fifo), "--out", str(tmp_path / "l")], "config file", "FIFO")
    quick(["study", str(fifo), "--out", str(tmp_path / "s")], "study file", "FIFO")
    quick(["calibrate", str(fifo), "--out", str(tmp_path / "c")], "calibration file", "FIFO")
    from bipedcli.robot.model import build_model
    from bipedcli.settings.robot_section import RobotConfig

    with pytest.raises(BipedError, match="robot model .* is not a regular file"):
        build_model(RobotConfig(model=str(fifo)))


def test_the_hash_and_readers_never_open_a_fifo(tmp_path, fifo, alarm):
    from bipedcli.infra.files import NotRegularFile, read_text
    from bipedcli.infra.outputs import sha256_file

    assert sha256_file(fifo) is None and sha256_file(Path("/dev/zero")) is None
    with pytest.raises(NotRegularFile):
        read_text(fifo)


def test_a_report_over_results_with_a_fifo_for_a_json_file_does_not_block(tmp_path, alarm):
    res = tmp_path / "results"
    (res / "walk_K1").mkdir(parents=True)
    os.mkfifo(res / "walk_K1" / "summary.json")
    (res / "sweep").mkdir()
    os.mkfifo(res / "sweep" / "summary.json")
    out = runner.invoke(app, ["report", "--results", str(res), "--out", str(tmp_path / "rep")])
    assert "Traceback" not in out.output and out.exit_code in (0, 2), out.output


# --------------------------------------------------------------------------- 5. sizes counted before expanding
@pytest.mark.slow
def test_a_huge_study_grid_or_seed_list_is_refused_before_expansion(tmp_path, alarm):

    keys = ", ".join(f"k{i}.x: [{', '.join(str(v) for v in range(10))}]" for i in range(6))
    p = tmp_path / "big.yaml"
    p.write_text(f"design: {{kind: grid, keys: {{{keys}}}}}\nseeds: 10\n")
    quick(["study", str(p), "--out", str(tmp_path / "s")], "10,000,000 points", "at most 10,000")
    p.write_text("seeds: [" + ", ".join(str(i) for i in range(200000)) + "]\n")
    quick(["study", str(p), "--out", str(tmp_path / "s")], "at most 256 KiB")  # too long a file to parse
    p.write_text("seeds: [" + ", ".join(str(i) for i in range(20000)) + "]\n")
    quick(["study", str(p), "--out", str(tmp_path / "s")], "20,000 points")
    p.write_text("design: {kind: one_at_a_time, keys: {k.x: [1, 2]}}\nseeds: 10000\n")
    quick(["study", str(p), "--out", str(tmp_path / "s")], "30,000 points")
    quick(["study", "--set", "robot.foot_friction=" + ",".join(f"0.{i + 1}" for i in range(9)),
           "--set", "robot.knee_gear=" + ",".join(str(i + 1) for i in range(9)), "--seeds", "200",
           "--out", str(tmp_path / "s")], "16,200 points")
    assert not (tmp_path / "s").exists()


def test_a_huge_calibration_is_refused(tmp_path, alarm):
    params = ", ".join(f"robot.p{i}: [0, 1]" for i in range(50))
    p = tmp_path / "c.yaml"
    p.write_text(f"parameters: {{{params}}}\ntargets: [step_period_s]\noptimizer: {{popsize: 100, maxiter: 1000}}\n")
    quick(["calibrate", str(p), "--out", str(tmp_path / "c")], "5,005,000 evaluations")


# --------------------------------------------------------------------------- 6. a stop after an explicit end
def test_a_stop_after_the_end_of_an_explicit_duration_is_refused(tmp_path, monkeypatch):
    import bipedcli.experiments.walk

    def no(*a, **k):
        raise AssertionError("simulated before refusing")

    monkeypatch.setattr(bipedcli.experiments.walk, "run_walk", no)
    for stop, dur in (("1000", "2"), ("2", "2"), ("5", "4")):
        quick(["walk", "--stop-at", stop, "--duration", dur, "--out", str(tmp_path / "w")], "--stop-at", "--duration")
    quick(["walk", "--set", "sim.stop_at_s=1000", "--duration", "2", "--out", str(tmp_path / "w")], "--stop-at")
    assert not (tmp_path / "w").exists()


# --------------------------------------------------------------------------- 7. file names that are not UTF-8
def test_a_demo_named_with_bytes_that_are_not_utf8_is_one_line(tmp_path, monkeypatch):
    from bipedcli.infra.paths import DEFAULT_DEMO

    monkeypatch.chdir(tmp_path)
    demo = os.fsdecode(b"demo\xff" + os.fsencode(DEFAULT_DEMO.suffix))
    Path(demo).write_bytes(DEFAULT_DEMO.read_bytes())
    for args in (["--demo", demo], ["--set", f"demo.path={demo}"]):
        res = runner.invoke(app, ["learn", *args, "--out", str(tmp_path / "l")])
        one_line_error(res, "not valid UTF-8", "demo\\xff")
    folder = Path(os.fsdecode(b"r\xff"))
    folder.mkdir()
    (folder / "s.yaml").write_text("config: default.yaml\nstages: [walk]\n")
    (folder / "default.yaml").write_text("{}\n")
    res = runner.invoke(app, ["study", str(folder / "s.yaml"), "--out", str(tmp_path / "s")])
    one_line_error(res, "not valid UTF-8", "r\\xff")


@pytest.mark.slow
def test_outputs_and_a_report_under_a_folder_not_named_in_utf8(tmp_path):
    from bipedcli.infra.outputs import sha256_bytes, text_bytes

    results = Path(os.fsdecode(os.fsencode(tmp_path) + b"/res\xff"))
    res = runner.invoke(app, ["learn", "--out", str(results / "learn")])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["report", "--results", str(results), "--out", str(tmp_path / "rep")])
    assert res.exit_code == 0 and "Traceback" not in res.output, res.output
    assert (tmp_path / "rep" / "report.html").is_file()
    assert text_bytes("a\udcffb") == b"a\\udcffb" and sha256_bytes("a\udcff") != sha256_bytes("a\udcfe")


# --------------------------------------------------------------------------- 8. meaningful lower bounds
@pytest.mark.parametrize("key", ["terrain.plate_density_kg_m3", "robot.knee_gear", "sim.timestep_s",
                                 "robot.foot_friction", "robot.contact_timeconst_s", "sweep.push_duration_s",
                                 "cpg.omega0_rad_s", "demo.resample_hz", "dmp.alpha_z", "sim.duration_s"])
def test_tiny_positive_physical_values_are_refused(key):
    from bipedcli.settings.config import load_config

    with pytest.raises(BipedError, match=key.replace(".", r"\.") + ".*greater than or equal"):
        load_config(None, [f"{key}=1e-300"])


def test_every_positive_float_field_has_a_lower_bound_above_zero_and_the_defaults_pass():
    import annotated_types

    from bipedcli.settings import config

    config.Config.model_validate(config.Config().model_dump(mode="json"))  # defaults are not validated otherwise
    for f in ("default.yaml", "experiment.yaml"):
        config.load_config(CONFIGS / f)
    loose = []
    for model in (config.DemoConfig, config.PeriodConfig, config.DMPConfig, config.LWRConfig, config.RobotConfig,
                  config.CPGConfig, config.HeelStrikeConfig, config.FirstStepConfig, config.SimConfig,
                  config.TerrainConfig, config.SweepConfig, config.StumbleConfig, config.MarkerColumns):
        for name, info in model.model_fields.items():
            for m in info.metadata:
                if isinstance(m, annotated_types.Gt) and m.gt == 0:
                    loose.append(f"{model.__name__}.{name}")
    assert not loose, loose


# --------------------------------------------------------------------------- 9. booleans are not numbers
@pytest.mark.parametrize("item", ["analyze.newton_max_iter=false", "analyze.eps=true", "analyze.seed=true",
                                  "analyze.prc_force_n=true"])
def test_analyze_settings_refuse_booleans_as_numbers(tmp_path, item):
    res = runner.invoke(app, ["analyze", "floquet", "--set", item, "--out", str(tmp_path / "f")])
    one_line_error(res, "analyze." + item.split(".")[1].split("=")[0], "not true/false")


def test_numbers_stay_numbers_and_other_models_refuse_booleans(tmp_path):
    from bipedcli.core.weights import load_weights
    from bipedcli.experiments.stability.options import analyze_config
    from bipedcli.runs.study_design import load_study

    a = analyze_config({"newton_max_iter": 3, "prc_default_force_n": 1, "prc_force_n": 2})  # YAML 1 is a float here
    assert a.prc_default_force_n == 1.0 and isinstance(a.prc_force_n, float) and a.newton_max_iter == 3
    with pytest.raises(BipedError, match="analyze.eps: .*greater than or equal"):
        analyze_config({"eps": 1e-300})
    p = tmp_path / "s.yaml"
    p.write_text("design: {kind: random, bounds: {robot.foot_friction: [true, 2]}, n: 2}\n")
    with pytest.raises(BipedError, match="not true/false"):
        load_study(p)
    learn = tmp_path / "learn"
    assert runner.invoke(app, ["learn", "--out", str(learn)]).exit_code == 0
    raw = json.loads((learn / "weights.json").read_text())
    raw["period_s"] = True
    (tmp_path / "w.json").write_text(json.dumps(raw))
    with pytest.raises(BipedError, match="period_s"):
        load_weights(tmp_path / "w.json")


# --------------------------------------------------------------------------- 6-7. JSON of the wrong shape
def test_a_study_record_or_prc_of_the_wrong_shape_is_one_line(tmp_path):
    out = tmp_path / "st"
    out.mkdir()
    (out / "study.json").write_text("[]")
    one_line_error(runner.invoke(app, ["study", "--set", "cpg.adaptation_gain=0.2,0.5", "--stages", "walk",
                                       "-q", "--out", str(out)]), "study.json is corrupt")
    prc = tmp_path / "prc"
    prc.mkdir()
    (prc / "prc.json").write_text("[]")
    (prc / "prc.parquet").write_bytes(b"")
    res = runner.invoke(app, ["analyze", "gsn", "--prc", str(prc), "--out", str(tmp_path / "g")])
    one_line_error(res, "--prc")


@pytest.mark.parametrize("name,content", [("floquet.json", '{"conditions": {"phase_reset": {"max_abs": 0.5'),
                                          ("floquet.json", "[]"), ("prc.json", '{"conditions": []}'),
                                          ("prc.json", "[1, 2]")])
def test_a_report_skips_a_damaged_analysis_with_its_reason(tmp_path, name, content):
    from bipedcli.report.stability import stability_html

    (tmp_path / "an").mkdir()
    (tmp_path / "an" / name).write_text(content)
    skipped: list = []
    html, figs = stability_html(tmp_path, skipped)
    assert skipped and skipped[0][0] == "an" and name in skipped[0][1] and "unreadable" in html


def test_a_report_skips_a_study_or_calibration_of_the_wrong_shape(tmp_path):
    import pandas as pd

    from bipedcli.report.studies import studies_html

    st = tmp_path / "st"
    st.mkdir()
    pd.DataFrame({"point": [0]}).to_parquet(st / "study.parquet")
    (st / "summary.json").write_text("[]")
    cal = tmp_path / "cal"
    cal.mkdir()
    pd.DataFrame({"x": [0]}).to_parquet(cal / "calibration.parquet")
    (cal / "calibration.json").write_text('{"check": null, "targets": []}')
    html, _ = studies_html(tmp_path)
    assert "study" in html and "calibration" in html and html.count("skipped") == 2


# --------------------------------------------------------------------------- 10, 12. the command line itself
def test_python_m_bipedcli_cli_has_every_command():
    res = subprocess.run([sys.executable, "-m", "bipedcli.cli", "-h"], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0
    for cmd in ("learn", "walk", "reproduce", "study", "calibrate", "analyze", "perturb", "report"):
        assert f"  {cmd} " in res.stdout, res.stdout


@pytest.mark.parametrize("argv", [["walk", "--bogus"], ["nope"], ["walk", "--seed", "x"], ["study", "--workers", "0"]])
def test_a_usage_error_is_one_line_and_exit_2(argv, capsys):
    from bipedcli.cli.app import main

    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and err.startswith("error: ") and " -h)" in err, err


# --------------------------------------------------------------------------- 13-14. silent wrong results
def _sweep_summary(folder: Path, results: dict) -> Path:
    folder.mkdir()
    (folder / "summary.json").write_text(json.dumps({"results": results}))
    return folder


def test_a_derived_prc_force_is_finite_and_capped(tmp_path):
    from bipedcli.experiments.stability.options import AnalyzeConfig
    from bipedcli.experiments.stability.prc import MAX_PRC_FORCE_N, push_force

    nan = _sweep_summary(tmp_path / "nan", {"a": {"min_force_n": 2.0}, "b": {"min_force_n": float("nan")}})
    with pytest.raises(BipedError, match="non-finite"):
        push_force(AnalyzeConfig(), nan)
    big = _sweep_summary(tmp_path / "big", {"a": {"min_force_n": 5000.0}})
    with pytest.raises(BipedError, match=f"{MAX_PRC_FORCE_N:g} N"):
        push_force(AnalyzeConfig(prc_force_fraction=0.5), big)
    ok = _sweep_summary(tmp_path / "ok", {"a": {"min_force_n": -4.0}, "b": {"min_force_n": 2.0}})
    assert push_force(AnalyzeConfig(), ok)[0] == pytest.approx(0.2)


def test_a_failed_floquet_self_check_fails_the_result(tmp_path):
    """A Jacobian that does not predict the map claims no multipliers (issue 21, 14): a step so small that the
    differences are rounding is refused (the bound), and the self-check's own limit is enforced."""
    one_line_error(runner.invoke(app, ["analyze", "floquet", "--eps", "1e-300", "--out", str(tmp_path / "f")]),
                   "eps")
    from bipedcli.experiments.stability.options import AnalyzeConfig

    assert AnalyzeConfig().selfcheck_max_error == 0.5
    with pytest.raises(Exception):
        AnalyzeConfig(selfcheck_max_error=0)


# --------------------------------------------------------------------------- 11. Ctrl-C and the pool's workers
def test_pool_workers_leave_ctrl_c_to_the_command():
    """A worker ignores SIGINT (the command turns Ctrl-C into 'interrupted' and kills its workers), so one still
    importing when Ctrl-C comes prints no traceback of its own; the command keeps its own handler."""
    import signal

    from bipedcli.infra.pool import process_pool, start_method, stop_pool

    with pytest.raises(ValueError, match="not 'fork'"):  # never a plain fork of the command (the EGL hang)
        process_pool(1, method="fork")
    ex = process_pool(1)
    try:
        assert ex._mp_context.get_start_method() == start_method()
        assert ex.submit(signal.getsignal, signal.SIGINT).result(timeout=120) == signal.SIG_IGN
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        stop_pool(ex)


def _blocked_signals() -> set:
    import signal

    return set(signal.pthread_sigmask(signal.SIG_BLOCK, []))


def test_a_worker_started_from_another_thread_outlives_it_and_leaves_ctrl_c_to_the_command():
    """``biped reproduce`` runs stages in threads, and a worker starts from whichever submits first. Linux sends
    PR_SET_PDEATHSIG when the *thread* that started the worker ends: such a worker must not get it (it would die
    with the stage's thread and break the pool), and it cannot inherit SIG_IGN from a thread (it gets SIGINT
    blocked instead)."""
    import os
    import signal
    import threading

    from bipedcli.infra.pool import process_pool, stop_pool

    ex = process_pool(1)
    try:
        got = {}
        t = threading.Thread(target=lambda: got.update(pid=ex.submit(os.getpid).result(timeout=120)))
        t.start()
        t.join()
        assert got["pid"] != os.getpid()
        assert ex.submit(os.getpid).result(timeout=60) == got["pid"]  # the thread is gone, the worker is not
        # the worker does not take Ctrl-C: blocked (inherited from the thread) or ignored (its initializer)
        assert (signal.SIGINT in ex.submit(_blocked_signals).result(timeout=60)
                or ex.submit(signal.getsignal, signal.SIGINT).result(timeout=60) == signal.SIG_IGN)
        assert signal.SIGINT not in _blocked_signals()  # the command still gets Ctrl-C
    finally:
        stop_pool(ex)


# --------------------------------------------------------------------------- 17, 18, 20. checks before computing
CAL = """name: c
parameters: {robot.foot_friction: [0.5, 1.5]}
targets: [step_period_s]
"""


def test_a_calibration_folder_with_foreign_files_or_bounds_out_of_range_is_refused_first(tmp_path, monkeypatch):
    from bipedcli.runs import calibrate as cal

    def no(*_a, **_k):
        raise AssertionError("learned or simulated before the checks")
    monkeypatch.setattr(cal, "_run", no)
    f = tmp_path / "c.yaml"
    f.write_text(CAL)
    out = tmp_path / "out"
    out.mkdir()
    (out / "thesis.tex").write_text("mine")
    one_line_error(runner.invoke(app, ["calibrate", str(f), "--out", str(out)]), "thesis.tex")
    assert (out / "thesis.tex").read_text() == "mine"
    f.write_text(CAL.replace("[0.5, 1.5]", "[0.5, 99]"))
    one_line_error(runner.invoke(app, ["calibrate", str(f), "--out", str(tmp_path / "o2")]),
                   "robot.foot_friction", "high bound 99")


def test_an_out_with_foreign_files_or_a_name_too_long_is_refused_before_simulating(tmp_path, monkeypatch):
    import bipedcli.runs.stages as stages

    def no(*_a, **_k):
        raise AssertionError("simulated before the checks")
    monkeypatch.setattr(stages, "run_walk", no)
    monkeypatch.setattr(stages, "run_sweep", no)
    out = tmp_path / "w"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    for cmd in (["walk"], ["perturb", "sweep"]):
        one_line_error(runner.invoke(app, [*cmd, "--out", str(out)]), "notes.txt")
    one_line_error(runner.invoke(app, ["walk", "--out", str(tmp_path / ("x" * 240))]), "too long")
    assert (out / "notes.txt").read_text() == "mine" and sorted(p.name for p in out.iterdir()) == ["notes.txt"]

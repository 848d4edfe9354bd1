"""Promises under faults, third round (issue 29): folders inside --out that lead out of it, concurrent runs,
every file a robot model reads, models and weight files too large or not what the robot section says, the
stage options, the Python API, the viewer's input."""

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from bipedcli.cli.app import app

runner = CliRunner()
MODEL = Path(__file__).resolve().parents[1] / "models" / "biped5.xml"
WEIGHTS = Path(__file__).resolve().parent / "data" / "weights_hip_knee_55a1577.json"  # no learning before a refusal


def one_line_error(res, *needles):
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output and len(res.output.strip().splitlines()) == 1, res.output
    for n in needles:
        assert n in res.output, res.output


def snapshot(folder: Path) -> dict:
    """Every entry under ``folder`` with its inode and content: what must not change."""
    out = {}
    for p in sorted(folder.rglob("*")):
        st = os.lstat(p)
        out[str(p.relative_to(folder))] = (st.st_ino, p.read_bytes() if p.is_file() else None)
    return out | {".": os.lstat(folder).st_ino}


def linked_out(out, outside, link: str) -> dict:
    """OUT with ``link`` inside it a symbolic link to ``outside``, which holds a file of the user's; its snapshot."""
    outside.mkdir()
    (outside / "mine.txt").write_text("precious")
    out.mkdir()
    (out / link).symlink_to(outside)
    return snapshot(outside)


# --------------------------------------------------------------------------- 1, 3. biped variants' folders
def test_variants_refuse_a_variant_folder_that_links_outside_out(tmp_path):
    out, outside = tmp_path / "out", tmp_path / "outside"
    before = linked_out(out, outside, "locked")
    res = runner.invoke(app, ["variants", "--quick", "--seeds", "1", "--only", "locked", "--workers", "1",
                              "--out", str(out)])
    one_line_error(res, "symbolic link", "locked")
    assert snapshot(outside) == before and sorted(p.name for p in tmp_path.iterdir()) == ["out", "outside"]
    assert sorted(p.name for p in out.iterdir()) == ["locked"]


def test_variants_refuse_a_foreign_file_in_a_variant_folder_before_computing(tmp_path):
    out = tmp_path / "out"
    (out / "free").mkdir(parents=True)
    (out / "free" / "notes.txt").write_text("mine")
    res = runner.invoke(app, ["variants", "--quick", "--seeds", "1", "--only", "free", "--workers", "1",
                              "--out", str(out)])
    one_line_error(res, "notes.txt", "nothing was written")
    assert sorted(p.name for p in (out / "free").iterdir()) == ["notes.txt"]  # no sweep/ written before
    (out / "free" / "notes.txt").unlink()
    (out / "free" / "sweep").mkdir()
    (out / "free" / "sweep" / "notes.txt").write_text("mine")
    res = runner.invoke(app, ["variants", "--quick", "--seeds", "1", "--only", "free", "--workers", "1",
                              "--out", str(out)])
    one_line_error(res, "notes.txt", "nothing was written")
    assert sorted(p.name for p in (out / "free" / "sweep").iterdir()) == ["notes.txt"]


# --------------------------------------------------------------------------- 2. one reproduce run per --out
HOLD = """
import sys, time
from bipedcli.infra.outputs import folder_lock
with folder_lock(sys.argv[1], sys.argv[2]):
    print("held", flush=True)
    time.sleep(60)
"""


def holder(out: Path, fp: str) -> subprocess.Popen:
    p = subprocess.Popen([sys.executable, "-c", HOLD, str(out), fp], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "held"
    return p


def test_a_second_reproduce_on_a_busy_out_is_refused_naming_the_holder(tmp_path):
    out = tmp_path / "out"
    p = holder(out, "another-config")
    try:
        res = runner.invoke(app, ["reproduce", "--quick", "--only", "learn,walk", "--workers", "1",
                                  "--out", str(out)])
        one_line_error(res, f"PID {p.pid}", "in use")
    finally:
        p.kill()
        p.wait()
    assert not out.exists()  # nothing learned or walked beside the holder


@pytest.mark.slow
def test_two_reproduce_runs_with_one_config_run_once(tmp_path):
    """The second waits for the first and then finds every stage up to date (it recomputed them before)."""
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "bipedcli", "reproduce", "--quick", "--only", "learn,walk", "--workers", "1",
           "--set", "sim.duration_s=3", "--out", str(out)]
    first = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lock, t0 = tmp_path / ".out.lock", time.perf_counter()
    while f'"pid": {first.pid}' not in (lock.read_text() if lock.is_file() else ""):  # the first holds OUT
        assert time.perf_counter() - t0 < 60 and first.poll() is None
        time.sleep(0.05)
    second = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    o1, e1 = first.communicate(timeout=300)
    assert first.returncode == 0 and second.returncode == 0, (e1, second.stderr)
    assert f"waiting for PID {first.pid}" in second.stderr, second.stderr
    assert "computed" in o1 and "computed" not in second.stdout and second.stdout.count("up to date") == 4


# --------------------------------------------------------------------------- 5. the lock before the foreign-file check
def test_a_calibration_beside_a_running_one_names_its_pid_not_its_staging_files(tmp_path):
    out = tmp_path / "calib"
    out.mkdir()
    p = holder(out, "another-calibration")
    try:
        staged = out / f".learn.tmp-{p.pid}-0a0b0c0d"  # the holder's learn stage, being written
        staged.mkdir()
        calib = tmp_path / "c.yaml"
        calib.write_text("name: c\nparameters: {robot.boom.mass_x_kg: [1.2, 1.5]}\ntargets: [step_period_s]\n")
        res = runner.invoke(app, ["calibrate", str(calib), "--workers", "1", "--out", str(out)])
        one_line_error(res, f"PID {p.pid}", "in use")
        assert staged.is_dir()
        (out / "notes.txt").write_text("mine")  # with a foreign file too: the holder is named first
        res = runner.invoke(app, ["calibrate", str(calib), "--workers", "1", "--out", str(out)])
        one_line_error(res, f"PID {p.pid}", "in use")
    finally:
        p.kill()
        p.wait()


# --------------------------------------------------------------------------- 4, 6. every file a model reads
def split_model(folder: Path) -> tuple[Path, Path]:
    """biped5.xml with its worldbody's floor moved into an included file, and a mesh asset beside it."""
    folder.mkdir(parents=True, exist_ok=True)
    text = MODEL.read_text()
    floor = next(line for line in text.splitlines() if 'name="floor"' in line)
    (folder / "parts").mkdir(exist_ok=True)
    (folder / "parts" / "floor.xml").write_text(f"<mujoco>\n{floor}\n</mujoco>\n")
    (folder / "meshes").mkdir(exist_ok=True)
    (folder / "meshes" / "tet.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\n"
                                               "f 2 3 4\n")
    text = text.replace(floor, '    <include file="parts/floor.xml"/>')
    text = text.replace('<compiler ', '<compiler meshdir="meshes" ')
    text = text.replace("<asset>", '<asset>\n    <mesh name="tet" file="tet.obj" scale="0.01 0.01 0.01"/>')
    main = folder / "robot.xml"
    main.write_text(text)
    return main, folder / "parts" / "floor.xml"


def test_the_model_hash_covers_included_files_and_meshes(tmp_path):
    from bipedcli.robot.model import robot_inputs
    from bipedcli.settings.config import load_config

    main, floor = split_model(tmp_path / "m")
    cfg = load_config(None, [f"robot.model={main}"])
    first = robot_inputs(cfg)
    assert sorted(first["robot_model_files"]) == ["meshes/tet.obj", "parts/floor.xml", "robot.xml"]
    floor.write_text(floor.read_text().replace('friction="1.0', 'friction="0.7'))  # edited in place
    second = robot_inputs(cfg)
    assert second["robot_model_sha256"] != first["robot_model_sha256"]
    (tmp_path / "m" / "meshes" / "tet.obj").write_text("v 0 0 0\nv 2 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\n"
                                                       "f 1 4 3\nf 2 3 4\n")
    assert robot_inputs(cfg)["robot_model_sha256"] not in (first["robot_model_sha256"],
                                                           second["robot_model_sha256"])
    plain = robot_inputs(load_config(None, []))  # a model that reads no other file: its own sha256, as before
    assert list(plain["robot_model_files"]) == ["biped5.xml"]
    assert plain["robot_model_sha256"] == plain["robot_model_files"]["biped5.xml"]


def test_an_edited_included_file_is_walked_again_by_reproduce(tmp_path):
    from bipedcli.runs.stages import _stage_fp
    from bipedcli.settings.config import load_config

    main, floor = split_model(tmp_path / "m")
    cfg = load_config(None, [f"robot.model={main}"])
    before = _stage_fp("walk", cfg, {"weights": "w"})
    floor.write_text(floor.read_text().replace('friction="1.0', 'friction="0.7'))
    assert _stage_fp("walk", cfg, {"weights": "w"}) != before


@pytest.mark.slow  # a process of its own
def test_a_model_including_a_fifo_is_refused_without_hanging(tmp_path):
    main, floor = split_model(tmp_path / "m")
    floor.unlink()
    os.mkfifo(floor)
    res = subprocess.run([sys.executable, "-m", "bipedcli", "walk", "--weights", str(WEIGHTS), "--duration", "1",
                          "--set",
                          f"robot.model={main}", "--out", str(tmp_path / "walk")],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert "FIFO" in res.stderr and "floor.xml" in res.stderr
    assert not (tmp_path / "walk").exists()


# --------------------------------------------------------------------------- 7, 9-13. models that cannot walk
def model_variant(tmp_path: Path, *edits: tuple[str, str], extra: str = "") -> Path:
    text = MODEL.read_text()
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new, 1)
    path = tmp_path / "robot.xml"
    path.write_text(text.replace("</worldbody>", extra + "</worldbody>"))
    return path


def walk(tmp_path: Path, setting: str):
    return runner.invoke(app, ["walk", "--weights", str(WEIGHTS), "--duration", "1", "--set", setting, "--out",
                               str(tmp_path / "walk")])


def walk_stderr(tmp_path: Path, model: Path) -> str:
    """``biped walk`` on ``model`` in its own process: its stderr, after checking it refused in one line."""
    res = subprocess.run([sys.executable, "-m", "bipedcli", "walk", "--weights", str(WEIGHTS), "--duration", "1",
                          "--set",
                          f"robot.model={model}", "--out", str(tmp_path / "walk")],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert "Traceback" not in res.stderr and not (tmp_path / "walk").exists()
    return res.stderr


@pytest.mark.slow  # a process of its own
def test_a_model_of_twenty_thousand_bodies_is_one_line(tmp_path):
    bodies = "".join(f'<body name="x{i}" pos="{i * 0.01} 2 0.5"><geom type="sphere" size="0.001" mass="0.001"/>'
                     f"</body>" for i in range(20000))
    err = walk_stderr(tmp_path, model_variant(tmp_path, extra=bodies))
    assert "20,005 bodies; at most 100" in err


@pytest.mark.slow  # a process of its own
def test_a_nan_mass_is_one_line_with_mujocos_warning_in_it(tmp_path):
    err = walk_stderr(tmp_path, model_variant(tmp_path, ('mass="0.43"', 'mass="nan"')))
    assert "NaN" in err and err.startswith("error: ")


@pytest.mark.parametrize("value", ["inf", "-inf"])
def test_an_infinite_mass_or_inertia_is_refused(tmp_path, value):
    model = model_variant(tmp_path, ('mass="0.43"', f'mass="{value}"'))
    res = walk(tmp_path, f"robot.model={model}")
    one_line_error(res, *(["thigh_l", "non-finite mass"] if value == "inf" else ["mass"]))  # -inf: MuJoCo's own
    model = model_variant(tmp_path, ('diaginertia="0.0015 0.0015 0.0001"', 'diaginertia="0.0015 inf 0.0001"'))
    res = walk(tmp_path, f"robot.model={model}")
    one_line_error(res, "inertia")
    assert not (tmp_path / "walk").exists()


def test_a_slide_joint_as_a_knee_is_refused_naming_it(tmp_path):
    model = model_variant(tmp_path, ('<joint name="knee_l" type="hinge" axis="0 1 0" range="0 2.5"/>',
                                     '<joint name="knee_l" type="slide" axis="0 0 1" range="0 0.1"/>'))
    res = walk(tmp_path, f"robot.model={model}")
    one_line_error(res, "knee_l", "slide", "hinge")


@pytest.mark.parametrize("legs, needle", [
    ("L: hip=hip_l knee=knee_l foot=foot_l; R: hip=hip_l knee=knee_r foot=foot_r", "hip_l"),
    ("L: hip=hip_l knee=knee_l foot=foot_l; R: hip=hip_r knee=knee_r foot=foot_l", "foot_l"),
    ("L: hip=rooty knee=knee_l foot=foot_l; R: hip=hip_r knee=knee_r foot=foot_r", "rooty"),
])
def test_a_joint_or_foot_named_twice_is_refused(tmp_path, legs, needle):
    res = walk(tmp_path, f"robot.legs={legs}")
    one_line_error(res, needle)
    assert not (tmp_path / "walk").exists()


def test_one_free_joint_as_the_planar_root_is_refused(tmp_path):
    root = ('<joint name="rootx" type="slide" axis="1 0 0" damping="0"/>\n'
            '      <joint name="rootz" type="slide" axis="0 0 1" damping="0"/>\n'
            '      <joint name="rooty" type="hinge" axis="0 1 0" damping="0"/>')
    model = model_variant(tmp_path, (root, '<freejoint name="free"/>'),
                          ("x=rootx z=rootz pitch=rooty", "x=free z=free pitch=free"))
    res = walk(tmp_path, f"robot.model={model}")
    one_line_error(res, "free joint", "planar root")


# --------------------------------------------------------------------------- 8. weight files within the config's limits
def test_a_weight_file_with_too_many_kernels_is_refused_before_it_is_built(tmp_path):
    import json

    w = json.loads(WEIGHTS.read_text())
    k = 20000  # consistent (every list of that length), small on disk: refused by its kernel count
    w["centres"], w["widths"] = [0.0] * k, [1.0] * k
    for j in w["joints"].values():
        j["weights"] = [[0, 0]] * k
    big = tmp_path / "big.json"
    big.write_text(json.dumps(w, separators=(",", ":")))
    assert big.stat().st_size < 4 * 1024 * 1024
    res = runner.invoke(app, ["walk", "--weights", str(big), "--duration", "1", "--out", str(tmp_path / "w")])
    one_line_error(res, "20,000 kernels", "at most 500")
    huge = tmp_path / "huge.json"  # 1.5 million kernels: refused by its size, before it is read
    huge.write_text(json.dumps(w | {"centres": [0.123456789] * 500000}))
    res = runner.invoke(app, ["inspect", str(huge)])
    one_line_error(res, "bytes", "MiB")
    stiff = tmp_path / "stiff.json"  # a DMP constant beyond the config's bound for it
    stiff.write_text(json.dumps(json.loads(WEIGHTS.read_text()) | {"alpha_z": 1e9}))
    one_line_error(runner.invoke(app, ["inspect", str(stiff)]), "alpha_z", "dmp.alpha_z")
    assert not (tmp_path / "w").exists()


# --------------------------------------------------------------------------- 14, 15. the stage options
def test_an_empty_stage_selection_is_refused(tmp_path):
    res = runner.invoke(app, ["reproduce", "--only", "walk", "--skip", "walk", "--out", str(tmp_path / "r")])
    one_line_error(res, "no stage")
    res = runner.invoke(app, ["reproduce", "--only", ",", "--out", str(tmp_path / "r")])  # names nothing
    one_line_error(res, "no stage")
    assert not (tmp_path / "r").exists()


def test_a_skipped_stage_checks_nothing_and_a_zero_push_sweep_leaves_the_prc_not_computed(tmp_path):
    import json

    from bipedcli.experiments.stability.options import AnalyzeConfig
    from bipedcli.runs.reproduce import _Chain
    from bipedcli.settings.config import load_config

    sweep = tmp_path / "out" / "sweep"
    sweep.mkdir(parents=True)
    (sweep / "summary.json").write_text(json.dumps({"results": {"a": {"min_force_n": 0.0}}}))
    said = []
    chain = _Chain(load_config(None, []), tmp_path / "out", 1, ["learn", "walk", "sweep", "report"], said.append,
                   AnalyzeConfig())
    chain.responses(None, sweep)  # the PRC's push size is not its business: no error
    assert said == []
    chain.stages = ["sweep", "prc", "gsn", "report"]
    chain.responses(None, sweep)
    assert [line.split()[:3] for line in said] == [["prc", "not", "computed:"], ["gsn", "not", "computed:"]]
    assert "0 N" in said[0] and not (tmp_path / "out" / "prc").exists()


# --------------------------------------------------------------------------- 17. biped view's input
def test_view_refuses_a_file_that_is_not_a_recording(tmp_path):
    fake = tmp_path / "walk.rrd"
    fake.write_text("not a recording\n")
    res = runner.invoke(app, ["view", str(fake), "--dry-run"])
    one_line_error(res, "not a rerun recording")
    res = runner.invoke(app, ["view", str(tmp_path), "--dry-run"])  # a folder holding it
    one_line_error(res, "not a rerun recording")
    fake.write_bytes(b"")
    one_line_error(runner.invoke(app, ["view", str(fake), "--dry-run"]), "not a rerun recording")


# --------------------------------------------------------------------------- 16. the Python API's arguments
def test_the_api_reads_a_weight_file_path_and_a_dict_of_dotted_keys():
    from bipedcli import api

    res = api.walk(str(WEIGHTS), {"sim.duration_s": 0.3})
    assert res.timeseries["time_s"].iloc[-1] == pytest.approx(0.3, abs=0.01)
    res = api.walk(WEIGHTS, duration=0.2, seed=2)
    assert res.timeseries["time_s"].iloc[-1] == pytest.approx(0.2, abs=0.01)


@pytest.mark.parametrize("call, needle", [
    (lambda api, w: api.walk(42), "weights must be"),
    (lambda api, w: api.walk(w, 42), "cfg must be"),
    (lambda api, w: api.walk(w, {"sim.duration": 1}), "sim.duration"),
    (lambda api, w: api.walk(w, duration=-1), "duration"),
    (lambda api, w: api.walk(w, duration="1"), "duration"),
    (lambda api, w: api.walk(w, duration=float("nan")), "duration"),
    (lambda api, w: api.walk(w, seed=-3), "seed"),
    (lambda api, w: api.walk(w, seed=1.5), "seed"),
    (lambda api, w: api.walk(str(WEIGHTS) + ".missing"), "not found"),
    (lambda api, w: api.sweep(w, workers=-1), "workers"),
    (lambda api, w: api.sweep(w, out=3), "out"),
    (lambda api, w: api.learn(42), "cfg must be"),
    (lambda api, w: api.config(42), "path must be"),
    (lambda api, w: api.report(42), "results"),
    (lambda api, w: api.reproduce(workers=0), "workers"),
])
def test_bad_api_arguments_raise_biped_error_with_one_line(call, needle, tmp_path, monkeypatch):
    from bipedcli import api

    monkeypatch.chdir(tmp_path)
    w = api.load_weights(WEIGHTS)
    with pytest.raises(api.BipedError) as exc:
        call(api, w)
    assert needle in str(exc.value) and "\n" not in str(exc.value)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("command, inside", [
    (["reproduce", "--quick", "--only", "learn,walk", "--workers", "1"], "learn"),
    (["reproduce", "--quick", "--only", "walk", "--workers", "1"], "walk_K0.5"),
    (["calibrate", "CALIB", "--workers", "1"], "evals"),
    (["study", "STUDY", "--workers", "1"], "walks"),
])
def test_a_stage_folder_inside_out_that_links_outside_it_is_refused(tmp_path, command, inside):
    out, outside = tmp_path / "out", tmp_path / "outside"
    before = linked_out(out, outside, inside)
    calib, study = tmp_path / "c.yaml", tmp_path / "s.yaml"
    calib.write_text("name: c\nparameters: {robot.boom.mass_x_kg: [1.2, 1.5]}\ntargets: [step_period_s]\n")
    study.write_text("name: s\nstages: [walk]\n")
    args = [{"CALIB": str(calib), "STUDY": str(study)}.get(a, a) for a in command]
    res = runner.invoke(app, args + ["--out", str(out)])
    one_line_error(res, "symbolic link", inside)
    assert snapshot(outside) == before and sorted(p.name for p in out.iterdir()) == [inside]


def test_a_sweep_whose_store_links_outside_out_is_refused(tmp_path):
    out, outside = tmp_path / "sweep", tmp_path / "outside"
    before = linked_out(out, outside, "series")
    res = runner.invoke(app, ["perturb", "sweep", "--weights", str(WEIGHTS), "--set", "sweep.phase_step_rad=2.0",
                              "--workers", "1", "--out", str(out)])
    one_line_error(res, "symbolic link", "series")
    assert snapshot(outside) == before and sorted(p.name for p in out.iterdir()) == ["series"]


# --------------------------------------------------------------------------- 6. an unguarded script of the Python API
@pytest.mark.slow
def test_a_script_calling_main_without_a_main_guard_finishes_and_says_why(tmp_path):
    """Each pool worker imports the user's script again (spawn, fork server): main() called there unguarded ran the
    command a second time and waited for its own parent's lock (a hang). Now it says why in one line and returns."""
    out = tmp_path / "s"
    script = tmp_path / "unguarded.py"
    script.write_text("from bipedcli.cli.app import main\n"
                      f"main(['perturb', 'sweep', '--workers', '2', '--out', {str(out)!r}, '-q', '--set', "
                      "'sweep.phase_step_rad=3.0', '--set', 'sweep.warmup_s=8', '--set', 'sweep.force_max_n=4', "
                      "'--set', 'sweep.coarse_step_n=1', '--set', 'sweep.resolution_n=0.5'])\n")
    res = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=180, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert (out / "sweep.parquet").is_file()
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert lines and all('put the call under if __name__ == "__main__":' in ln for ln in lines), res.stderr
    assert "Traceback" not in res.stderr


@pytest.mark.slow
def test_a_command_ended_by_a_signal_exits_even_if_its_shutdown_hangs():
    """The console script after a signal's exit code: the interpreter's own shutdown (here an atexit handler that
    never returns, as a join of a pool's thread once did after Ctrl-C in CI) ends within the grace, with the code;
    a normal exit code arms nothing (that process would hang: it is killed here after the grace)."""
    import subprocess
    import time

    script = ("import atexit, threading, sys\nimport bipedcli.cli.app as a\n"
              "atexit.register(threading.Event().wait)\n"
              "a.main = lambda: int(sys.argv[1])\nsys.exit(a.console())\n")
    t0 = time.monotonic()
    done = subprocess.run([sys.executable, "-c", script, "130"], capture_output=True, timeout=60)
    assert done.returncode == 130 and time.monotonic() - t0 < 30
    hung = subprocess.Popen([sys.executable, "-c", script, "0"])
    with pytest.raises(subprocess.TimeoutExpired):
        hung.wait(12)
    hung.kill()
    hung.wait()


@pytest.mark.slow
def test_pool_workers_import_the_commands_bipedcli_not_one_in_the_working_directory(tmp_path, monkeypatch):
    """Python 3.11's fork server imports its preload with the working directory first on its path: run from a
    checkout's root with the package installed elsewhere (the README's quick start after a plain `pip install .`),
    a preloaded bipedcli came from the source tree and every worker died. Here a working directory whose bipedcli/
    is another package: the workers import the command's bipedcli."""
    import bipedcli
    from bipedcli.infra.pool import release, started_pool
    from bipedcli.runs.plan import WORKER_MODULES

    (tmp_path / "bipedcli").mkdir()
    (tmp_path / "bipedcli" / "__init__.py").write_text("")  # a package without our modules, as the source tree lacks configs/
    monkeypatch.chdir(tmp_path)
    pool = started_pool(2, WORKER_MODULES)
    try:
        found = [pool.submit(eval, "__import__('bipedcli').__file__").result(timeout=120) for _ in range(4)]
    finally:
        release(pool, [], True, True)
    assert found == [bipedcli.__file__] * 4

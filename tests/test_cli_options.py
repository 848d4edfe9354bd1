"""The command line as a user meets it: --json, -q, -h, typed paths, bad configs and schedulers."""

import json
import shutil
import socket
import subprocess
import sys
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest
from conftest import BUNDLED_DEMO
from typer.testing import CliRunner

from bipedcli.cli import common as cli
from bipedcli.cli.app import app
from bipedcli.infra.errors import BipedError
from bipedcli.settings.config import MAX_MESSAGE, load_config, parse_override

runner = CliRunner()


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_dash_h_is_help_everywhere():
    for args in ([], ["learn"], ["walk"], ["perturb", "sweep"], ["reproduce"]):
        res = run(*args, "-h")
        assert res.exit_code == 0 and "Usage:" in res.output and "--help" in res.output


@pytest.mark.slow
def test_learn_json_prints_one_object_and_quiet_prints_nothing_else(tmp_path):
    res = runner.invoke(app, ["learn", "--out", str(tmp_path / "a"), "--json", "-q"])
    assert res.exit_code == 0, res.output
    summary = json.loads(res.stdout)
    assert summary["period_s"] == json.loads((tmp_path / "a" / "summary.json").read_text())["period_s"]
    quiet = runner.invoke(app, ["learn", "--out", str(tmp_path / "b"), "-q"])
    assert quiet.exit_code == 0 and quiet.stdout == ""


@pytest.mark.slow
def test_walk_json_has_the_summary_keys(tmp_path):
    res = runner.invoke(app, ["walk", "--duration", "2", "--out", str(tmp_path / "w"), "--json"])
    assert res.exit_code == 0, res.output
    s = json.loads(res.stdout)
    assert {"fell", "n_steps", "step_period_s", "provenance"} <= set(s)
    assert "physics steps/s" not in res.stdout  # the human lines went to stderr


@pytest.mark.slow
@pytest.mark.parametrize("name", ["null", "walk #2.txt", "true", "[a].txt"])
def test_demo_paths_are_strings_not_yaml(tmp_path, name):
    """--demo null is a file named null, and '#' starts no YAML comment."""
    demo = tmp_path / name
    shutil.copy(BUNDLED_DEMO, demo)
    res = run("learn", "--demo", demo, "--out", tmp_path / "out", "--json", "-q")
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["demo"]["path"] == str(demo)
    missing = run("learn", "--demo", tmp_path / ("no " + name), "--out", tmp_path / "o2")
    assert missing.exit_code == 2 and "not found" in missing.output


@pytest.mark.parametrize("override, message", [
    ("cpg.knee_offset_rad=.nan", "finite"),
    ("pd.kp_hip=.inf", "finite"),
    ("lwr.p0=.inf", "finite"),
    ("period.max_period_s=.inf", "finite"),
    ("sweep.phase_step_rad=1e-9", "greater than or equal to 0.01"),
    ("sweep.coarse_step_n=1e-9", "greater than or equal to 0.01"),
    ("seed=true", "not true/false"),
    ("cpg.phase_reset=1", "valid boolean"),
    ("sweep.directions=[forward,forward]", "twice"),
    ("sweep.conditions=[phase_reset,phase_reset]", "twice"),
    ("cpg.knee_offset_rad=1e300", "less than or equal"),
])
def test_bad_values_are_one_line_errors(tmp_path, override, message):
    res = run("learn", "--set", override, "--out", tmp_path / "x")
    assert res.exit_code == 2
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], res.output
    assert len(lines[0]) <= MAX_MESSAGE + len("error: ")
    assert not (tmp_path / "x").exists()


def test_huge_numbers_print_short():
    with pytest.raises(BipedError) as err:
        load_config(None, ["sim.duration_s=1" + "0" * 300])
    assert len(str(err.value)) < 200 and "1e+300" in str(err.value)


def test_yaml_alias_bomb_is_refused(tmp_path):
    lines = ["a: &a [x, x, x, x, x, x, x, x, x]"]
    lines += [f"{chr(98 + i)}: &{chr(98 + i)} [*{chr(97 + i)}, *{chr(97 + i)}, *{chr(97 + i)}, *{chr(97 + i)}]"
              for i in range(8)]
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text("\n".join(lines) + "\n")
    res = run("learn", "--config", bomb, "--out", tmp_path / "x")
    assert res.exit_code == 2 and "aliases" in res.output and len(res.output) < 400
    key, value = parse_override("demo.path=*a")  # not YAML then: kept as the string
    assert value == "*a"


@pytest.mark.parametrize("address", ["foo", "http://127.0.0.1:8786", "tcp://127.0.0.1", "tcp://h:99999", "tcp://a b:1"])
def test_scheduler_addresses_are_checked_before_work(tmp_path, address, monkeypatch):
    import bipedcli.runs.stages as stages

    def no(*_a, **_k):
        raise AssertionError("learned before checking the address")
    monkeypatch.setattr(stages, "weights_and_inputs", no)
    res = run("perturb", "sweep", "--scheduler", address, "--out", tmp_path / "s")
    assert res.exit_code == 2 and "tcp://HOST:8786" in res.output


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
def test_an_http_server_is_not_a_scheduler(monkeypatch):
    """A port where an HTTP server answers: a clear line within the connect timeout, not a hang."""
    pytest.importorskip("distributed")

    class Quiet(BaseHTTPRequestHandler):
        timeout = 1.0  # Dask's binary handshake never ends a request line: give up on it

        def do_GET(self):  # noqa: N802
            self.send_response(200)
            self.end_headers()

        def log_message(self, *args):
            pass

    server = ThreadingHTTPServer(("127.0.0.1", 0), Quiet)
    server.daemon_threads = True
    threading.Thread(target=server.serve_forever, daemon=True).start()
    monkeypatch.setattr(cli, "CONNECT_TIMEOUT_S", 2.0)
    try:
        with pytest.raises(BipedError, match="cannot reach a Dask scheduler"):  # returns: the limit holds
            cli.dask_client(f"tcp://127.0.0.1:{server.server_address[1]}")
    finally:
        server.shutdown()


@pytest.mark.slow
def test_a_scheduler_without_workers_is_an_error(monkeypatch):
    pytest.importorskip("distributed")
    port = _free_port()
    sched = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                              "--port", str(port), "--dashboard-address", ":0"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    monkeypatch.setattr(cli, "WORKERS_TIMEOUT_S", 1.0)
    monkeypatch.setattr(cli, "CONNECT_TIMEOUT_S", 20.0)
    try:
        with pytest.raises(BipedError, match="has no workers"):
            cli.dask_client(f"tcp://127.0.0.1:{port}")
    finally:
        sched.terminate()
        sched.wait(10)


@pytest.mark.slow
def test_a_walk_on_a_weight_file_records_the_weights_learning_config(tmp_path):
    """config.yaml beside a walk describes its weights (40 kernels), not the defaults (30)."""
    import yaml

    assert run("learn", "--set", "dmp.n_kernels=40", "--out", tmp_path / "l", "-q").exit_code == 0
    res = run("walk", "--weights", tmp_path / "l" / "weights.json", "--duration", "1", "--out", tmp_path / "w", "-q")
    assert res.exit_code == 0, res.output
    cfg = yaml.safe_load((tmp_path / "w" / "config.yaml").read_text())
    assert cfg["dmp"]["n_kernels"] == 40


def test_out_that_is_a_file_is_refused_before_simulating(tmp_path, monkeypatch):
    import bipedcli.runs.stages as stages

    def no(*_a, **_k):
        raise AssertionError("learned or simulated before refusing")
    monkeypatch.setattr(stages, "weights_and_inputs", no)
    target = tmp_path / "taken"
    target.write_text("not a folder")
    res = run("walk", "--duration", "600", "--out", target)
    assert res.exit_code == 2 and "taken" in res.output
    assert target.read_text() == "not a folder"

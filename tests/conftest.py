"""Shared helpers: synthetic gait-like demonstrations and the optional shared recordings."""

from __future__ import annotations

import errno
import os
import signal
import warnings
from pathlib import Path

from bipedcli.infra.threads import single_threaded_blas

single_threaded_blas()  # as the command line does, before numpy is imported: the workers' BLAS threads would spin

if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    # a suite started in the background by a non-interactive shell inherits SIGINT ignored, and so would every
    # command it starts: the Ctrl-C tests send SIGINT to those commands and check that they end
    signal.signal(signal.SIGINT, signal.default_int_handler)

import numpy as np  # noqa: E402
import pytest  # noqa: E402

# --------------------------------------------------------------------------- the order xdist hands modules out in
# Seconds of each module in the full suite on the 2-core machine (2026-12-24, issue 28's item 7: the sum of
# its tests' setup, call and teardown times of `pytest -n 2 --dist loadfile --durations=0`, idle). Only the order
# matters: with --dist loadfile a worker takes whole modules, heaviest first, so a long module never starts last
# while the other worker idles (longest-processing-time-first list scheduling). A module not named here weighs 0
# and comes last; a weight that is off only changes the order, never what runs.
MODULE_CPU_S = {
    "test_study": 65, "test_sweep": 63, "test_reproduce": 49, "test_analyze": 26, "test_reliability3": 24,
    "test_first_step": 23, "test_terrain": 22, "test_report": 21, "test_study_analyses": 20, "test_outputs": 17,
    "test_first_contact": 17, "test_cli_options": 16, "test_calibrate": 16, "test_biped7": 16, "test_stop": 15,
    "test_robot_walk": 13, "test_experiment": 13, "test_walk": 12, "test_robustness": 12, "test_walker2d": 23,
    "test_learn_cli": 10, "test_variants": 9, "test_reliability2": 9, "test_floquet": 8, "test_c3d": 8,
    "test_stumble": 6, "test_recording": 4, "test_demonstration": 3, "test_ankle": 3, "test_robot": 2,
    "test_config": 2, "test_api": 2, "test_viewer": 1, "test_threads": 1, "test_task": 1, "test_period": 1,
    "test_lwr": 1, "test_description": 1, "test_cpg": 1, "test_bundled_studies": 1,
}


def pytest_configure(config):
    # xdist's own reordering (modules with the most tests first) would undo the order of pytest_collection_modifyitems
    if hasattr(config.option, "loadscopereorder"):
        config.option.loadscopereorder = False


def pytest_collection_modifyitems(config, items):
    """In an xdist worker: the modules heaviest first (MODULE_CPU_S); a stable sort, so each module's tests stay
    together and in their order. A run in one process keeps pytest's order."""
    if hasattr(config, "workerinput"):
        items.sort(key=lambda item: -MODULE_CPU_S.get(Path(str(item.fspath)).stem, 0))

ROOT = Path(__file__).resolve().parent.parent
SHARED_DATA = ROOT.parent / "shared" / "data"
BUNDLED_DEMO = ROOT / "demos" / "moore2015_subject7_rawdata.txt"


def gait_signals(period: float, duration: float, rate: float = 100.0, noise: float = 0.0, drift: float = 0.0,
                 seed: int = 0, phase0: float = 0.3):
    """Hip- and knee-like angles (deg) with harmonics, white noise and a linear drift."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration, 1.0 / rate)
    w = 2 * np.pi * t / period + phase0
    hip = 18 * np.cos(w) + 4 * np.sin(2 * w + 0.4) + 1.5 * np.cos(3 * w) + 10
    knee = 30 - 25 * np.cos(w + 0.9) + 12 * np.cos(2 * w - 0.7) + 3 * np.sin(3 * w + 1.1) + 4 * np.cos(4 * w)
    hip = hip + drift * t + noise * rng.standard_normal(t.size)
    knee = knee + 0.5 * drift * t + noise * rng.standard_normal(t.size)
    return t, hip, knee


def write_csv(path: Path, t, hip, knee, header=("time_s", "hip_flexion_deg", "knee_flexion_deg")) -> Path:
    rows = [",".join(header)] + [f"{a:.5f},{b:.5f},{c:.5f}" for a, b, c in zip(t, hip, knee)]
    path.write_text("\n".join(rows) + "\n")
    return path


def write_synthetic_csv(path: Path) -> Path:
    """The synthetic demonstration of ``synthetic_csv``: a period of 1.1 s, 8 s, noise 0.3 deg."""
    t, hip, knee = gait_signals(1.1, 8.0, noise=0.3)
    return write_csv(path, t, hip, knee)


@pytest.fixture
def synthetic_csv(tmp_path):
    return write_synthetic_csv(tmp_path / "demo.csv")


def shared(path: str) -> Path:
    p = SHARED_DATA / path
    if not p.is_file():
        pytest.skip(f"shared recording {p} not present")
    return p


# --------------------------------------------------------------------------- C3D and marker fixtures
def write_c3d(path: Path, labels, xyz, rate: float, units: str = "mm", residual=None, analog_labels=(),
              analog=None, analog_rate: float | None = None, events=(), first_frame: int = 1) -> Path:
    """Write a C3D file with ``c3d.Writer``.

    ``xyz``: (frames, points, 3) in ``units``; ``residual``: (frames, points), negative = invalid
    (default 1); ``analog``: (channels, frames * per_frame) at ``analog_rate``; ``events``:
    (label, context, time_s) with time 0 at frame 1.
    """
    import c3d

    xyz = np.asarray(xyz, dtype=float)
    n, p, _ = xyz.shape
    res = np.ones((n, p)) if residual is None else np.asarray(residual, dtype=float)
    analog = np.zeros((0, n)) if analog is None else np.asarray(analog, dtype=float)
    per = int(round((analog_rate or rate) / rate)) if analog.shape[0] else 1
    w = c3d.Writer(point_rate=float(rate), analog_rate=float(analog_rate or rate) if analog.shape[0] else 0.0,
                   point_units=units.ljust(4))
    w.set_point_labels(list(labels))
    if analog.shape[0]:
        w.set_analog_labels(list(analog_labels))
    for k in range(n):
        pts = np.zeros((p, 5), dtype=np.float32)
        pts[:, :3] = np.nan_to_num(xyz[k])
        pts[:, 3] = np.where(np.isfinite(xyz[k]).all(axis=1), res[k], -1.0)
        w.add_frames((pts, analog[:, k * per:(k + 1) * per].astype(np.float32)))
    if first_frame != 1:
        w.set_start_frame(first_frame)
    if events:
        g = w.add_group(w.numeric_key_next, "EVENT", "events")
        m = len(events)
        g.add("USED", "number of events", 2, "<h", m)
        g.add_str("LABELS", "labels", "".join(e[0].ljust(32) for e in events), 32, m)
        g.add_str("CONTEXTS", "contexts", "".join(e[1].ljust(16) for e in events), 16, m)
        times = np.array([[t // 60, t - 60 * (t // 60)] for _, _, t in events], dtype="<f4")
        g.add("TIMES", "minutes, seconds", 4, None, times.tobytes(), 2, m)
    with open(path, "wb") as fh, warnings.catch_warnings():
        warnings.simplefilter("ignore")  # c3d.Writer warns when a file has no analog channels
        w.write(fh)
    return path


def planar_walker(t, hip_deg, knee_deg, speed: float = 1.2, trunk_lean_deg: float = 4.0):
    """Sagittal (forward, up) positions in m of shoulder, hip, knee, ankle and heel for the given
    hip and knee flexion (deg): thigh 0.45 m, shank 0.43 m, trunk 0.5 m, walking at ``speed``."""
    lean = np.deg2rad(trunk_lean_deg) * (1 + 0.2 * np.sin(2 * np.pi * t / 0.55))
    tau = -lean  # phi of the shoulder -> hip direction (0 = hanging down); leaning forward is negative
    hip_pt = np.stack([speed * t, 0.93 + 0.02 * np.cos(4 * np.pi * t / 1.1)], axis=1)
    shoulder = hip_pt + 0.5 * np.stack([-np.sin(tau), np.cos(tau)], axis=1)
    thigh = np.deg2rad(hip_deg) + tau
    knee = hip_pt + 0.45 * np.stack([np.sin(thigh), -np.cos(thigh)], axis=1)
    shank = thigh - np.deg2rad(knee_deg)
    ankle = knee + 0.43 * np.stack([np.sin(shank), -np.cos(shank)], axis=1)
    heel = ankle + 0.06 * np.stack([-np.cos(shank), -np.sin(shank)], axis=1)
    return {"RSHO": shoulder, "RGTRO": hip_pt, "RLEK": knee, "RLM": ankle, "RHEE": heel}


def lab_points(sagittal: dict, forward: str = "x", up: str = "z", lateral_mm: float = 120.0, scale: float = 1000.0):
    """(frames, points, 3) lab coordinates of sagittal positions: forward and up along the given
    signed axes (``-y`` ...), the remaining axis a constant lateral offset; times ``scale``."""
    names = list(sagittal)
    n = len(next(iter(sagittal.values())))
    out = np.zeros((n, len(names), 3))
    axes = {"x": 0, "y": 1, "z": 2}
    fi, vi = axes[forward.lstrip("-")], axes[up.lstrip("-")]
    li = 3 - fi - vi
    for j, name in enumerate(names):
        f, u = sagittal[name][:, 0], sagittal[name][:, 1]
        out[:, j, fi] = (-1 if forward.startswith("-") else 1) * f * scale
        out[:, j, vi] = (-1 if up.startswith("-") else 1) * u * scale
        out[:, j, li] = lateral_mm * (1 + 0.1 * j) * scale / 1000.0
    return names, out


def disk_full(monkeypatch) -> None:
    """Until ``monkeypatch.undo()``: every ``os.write`` to a file (a descriptor above stderr) fails with ENOSPC."""
    real = os.write

    def full(fd, data):
        if fd > 2:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd, data)

    monkeypatch.setattr(os, "write", full)


# --------------------------------------------------------------------------- another recording, made here
def _other_recording(folder: Path) -> dict[str, Path]:
    """The bundled recording made into another one: 12% faster (a period of about 1.05 s), the hip's swing 10%
    larger, written as an OpenSim .mot (degrees, knee flexion negative) and as the canonical CSV; the
    recordings of ../shared/data may not be committed, so the tests that need a second recording use these."""
    from bipedcli.inputs.demonstration import load_demonstration
    from bipedcli.settings.config import Config

    d = load_demonstration(BUNDLED_DEMO, Config().demo)
    t = d.t / 1.12
    hip = np.rad2deg(d.hip.mean() + 1.1 * (d.hip - d.hip.mean()))
    knee = np.rad2deg(d.knee)
    folder.mkdir(parents=True, exist_ok=True)
    mot = folder / "other_walk.mot"
    lines = ["other_walk", "version=1", f"nRows={t.size}", "nColumns=3", "inDegrees=yes", "endheader",
             "time\thip_flexion_r\tknee_angle_r"] + [f"{a:.5f}\t{b:.5f}\t{c:.5f}" for a, b, c in zip(t, hip, -knee)]
    mot.write_text("\n".join(lines) + "\n")
    return {"mot": mot, "csv": write_csv(folder / "other_walk.csv", t, hip, knee)}


@pytest.fixture(scope="session")
def other_recordings(tmp_path_factory) -> dict[str, Path]:
    return _other_recording(tmp_path_factory.mktemp("other"))


_LEARNED: dict = {}


def bundled_weights(cfg):
    """The bundled recording learned under ``cfg``: once per test process for each config (the modules that walk
    on it share it; a copy each time, so no test changes another's)."""
    from bipedcli.inputs.demonstration import load_demonstration
    from bipedcli.inputs.learn import learn

    key = cfg.model_dump_json()
    if key not in _LEARNED:
        _LEARNED[key] = learn(cfg, load_demonstration(BUNDLED_DEMO, cfg.demo)).weights
    return _LEARNED[key].model_copy(deep=True)

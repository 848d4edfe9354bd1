"""`biped walk --view`: watch the walk in MuJoCo's interactive viewer, in real time.

``check_display()`` first (cheap, before anything is learned or simulated), then
``view_walk()``, which returns the same ``WalkResult`` as ``walk.run_walk`` so that the
caller writes the usual outputs.

MUJOCO_GL: the passive viewer (``mujoco.viewer.launch_passive``) always opens a GLFW
window (GLX on X11), whatever MUJOCO_GL says; that variable only matters when mujoco is
first imported, where ``MUJOCO_GL=egl`` (set by ``bipedcli/__init__.py`` for the headless
filmstrip) makes ``mujoco.Renderer`` use EGL and so loads libEGL into the process.
libmujoco then resolves OpenGL's functions once per process, through
``eglGetProcAddress`` when libEGL is loaded; with GLVND's libGL (Mesa, current NVIDIA drivers)
those serve the viewer's GLX context as well. Checked under Xvfb with Mesa: the viewer
and then the EGL filmstrip in one process. Setting MUJOCO_GL later (in this module) has
no effect. Where that combination fails, ``MUJOCO_GL=glfw biped walk --view`` (the
variable is only defaulted) uses GLFW for both.
"""

from __future__ import annotations

import os
import queue
import sys
import threading
import time

from bipedcli.core.weights import WeightFile
from bipedcli.infra.errors import BipedError
from bipedcli.settings.config import Config

FPS = 60.0
OPEN_TIMEOUT_S = 30.0
HOLD_AFTER_FALL_S = 1.5


def check_display() -> None:
    """Raise BipedError (one line) unless a window can be opened here: a display, GLFW, an OpenGL window."""
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise BipedError("--view needs a display: neither DISPLAY nor WAYLAND_DISPLAY is set "
                         "(run without --view and open walk.rrd with `rerun` instead)")
    try:
        import glfw
    except ImportError:
        raise BipedError("--view needs the glfw package: pip install glfw") from None
    if sys.platform == "darwin":
        try:
            from mujoco import viewer
        except (ImportError, RuntimeError) as exc:
            raise BipedError(f"--view: the MuJoCo viewer cannot be loaded ({exc})") from None
        if viewer._MJPYTHON is None:  # launch_passive needs the main thread on macOS
            raise BipedError("--view on macOS must run under mjpython: mjpython -m bipedcli walk --view")
    if not getattr(glfw, "_glfw", None):
        raise BipedError("--view: the GLFW library cannot be loaded")
    errors: list[str] = []
    glfw.set_error_callback(lambda code, msg: errors.append(msg.decode() if isinstance(msg, bytes) else str(msg)))
    try:
        if not glfw.init():
            raise BipedError(f"--view: cannot open a window ({errors[-1] if errors else 'GLFW did not initialise'})")
        try:
            glfw.window_hint(glfw.VISIBLE, glfw.FALSE)
            win = glfw.create_window(16, 16, "bipedcli display check", None, None)
            if not win:
                raise BipedError("--view: cannot open an OpenGL window "
                                 f"({errors[-1] if errors else 'GLFW could not create one'})")
            glfw.destroy_window(win)
        finally:
            glfw.default_window_hints()
            glfw.terminate()
    finally:
        glfw.set_error_callback(None)


def _launch(m, d):
    """mujoco.viewer.launch_passive, but an error instead of a hang when the window never opens.

    (launch_passive waits for its GUI thread without a timeout; if that thread fails, it waits
    forever.) Returns the viewer's handle and the threads it started, to be joined after close():
    a GUI thread still swapping buffers when the interpreter exits (and GLFW terminates) makes
    Xlib abort the process with GLXBadDrawable.
    """
    import mujoco.viewer

    box: queue.Queue = queue.Queue(1)
    before = set(threading.enumerate())

    def go():
        try:
            box.put(mujoco.viewer.launch_passive(m, d, show_left_ui=False, show_right_ui=False))
        except Exception as exc:  # noqa: BLE001 - reported to the caller as one line
            box.put(exc)

    threading.Thread(target=go, daemon=True).start()
    try:
        handle = box.get(timeout=OPEN_TIMEOUT_S)
    except queue.Empty:
        raise BipedError(f"--view: the MuJoCo viewer did not open within {OPEN_TIMEOUT_S:.0f} s") from None
    if isinstance(handle, Exception):
        raise BipedError(f"--view: the MuJoCo viewer failed: {handle}") from None
    return handle, [t for t in threading.enumerate() if t not in before]


def _side_camera(viewer, sim) -> None:
    """Look at the robot from its right side (walking to the right), following the torso; the user can still orbit."""
    import mujoco

    with viewer.lock():
        cam = viewer.cam
        cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        cam.trackbodyid = sim.physics.torso_body
        cam.distance = 1.4
        cam.azimuth = 90.0
        cam.elevation = -8.0


def view_walk(cfg: Config, weights: WeightFile, duration: float | None = None, progress=None):
    """Simulate the walk in MuJoCo's viewer in real time; return its ``walk.WalkResult``.

    Advances ``sim.run`` a frame (about 1/60 s, a whole number of log intervals so that the
    timeseries is logged exactly as by ``run_walk``) at a time, syncs the viewer and sleeps to
    keep wall-clock time equal to simulated time. Stops when the window is closed, the
    duration is reached or the robot falls (the fallen robot stays on screen a moment).
    ``summary["viewer"]`` says which, and how far the loop fell behind real time.
    """
    from bipedcli.experiments.walk import walk_result
    from bipedcli.sim.loop import WalkSimulation, walk_duration

    duration = walk_duration(cfg) if duration is None else duration
    sim = WalkSimulation(cfg, weights)
    t0 = time.perf_counter()
    viewer, threads = _launch(sim.m, sim.d)
    try:
        _side_camera(viewer, sim)
        stopped, behind = _run_in_real_time(viewer, sim, duration, cfg.sim.log_every, progress)
    finally:
        viewer.close()
        for t in threads:
            t.join(timeout=5.0)
    result = walk_result(cfg, sim, time.perf_counter() - t0)
    result.summary["viewer"] = {"stopped": stopped, "requested_s": duration, "behind_real_time_s": behind}
    return result


def _run_in_real_time(viewer, sim, duration: float, log_every: int, progress) -> tuple[str, float]:
    """The frame loop of ``view_walk``: (why it stopped, seconds it fell behind real time)."""
    per_frame = log_every * max(1, round(1.0 / (FPS * sim.dt * log_every)))
    total = int(round(duration / sim.dt))
    done, behind = 0, 0.0
    viewer.sync()
    start, t_sim0 = time.perf_counter(), sim.time
    while done < total:
        if not viewer.is_running():
            return "window closed", behind
        n = min(per_frame, total - done)
        sim.run(n * sim.dt, log_every=log_every)
        done += n
        viewer.sync()
        if progress is not None:
            progress(sim.time)
        if sim.fell:
            until = time.perf_counter() + HOLD_AFTER_FALL_S
            while viewer.is_running() and time.perf_counter() < until:
                time.sleep(1.0 / FPS)
                viewer.sync()
            return "fell", behind
        lag = (sim.time - t_sim0) - (time.perf_counter() - start)
        if lag > 0:
            time.sleep(lag)
        elif lag < -0.25:  # cannot keep up: go on at the speed we get rather than catch up in bursts
            behind -= lag
            start -= lag
    return "duration", behind

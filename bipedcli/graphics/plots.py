"""Figures (matplotlib, headless), returned as PNG bytes so outputs are written atomically.

The stages' figures (``learn_figure``, ``walk_figure``, ``sweep_figure``) and the report's
(``fig2``, ``fig3``, ``fig5``; the report's push figure is ``sweep_figure``). The paper's
points come from ``bipedcli.settings.paper``.
"""

from __future__ import annotations

import contextlib
import contextvars
import io

import matplotlib

from bipedcli.robot.description import joint_labels
from bipedcli.settings import paper

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


#: the formats a figure can be written in (``biped report --figure-format``)
FIGURE_FORMATS = ("png", "svg", "pdf")
_FORMAT: contextvars.ContextVar[str] = contextvars.ContextVar("figure_format", default="png")


@contextlib.contextmanager
def figure_format(fmt: str):
    """Figures drawn inside are written as ``fmt`` (png, svg or pdf) instead of PNG."""
    if fmt not in FIGURE_FORMATS:
        raise ValueError(f"figure format {fmt!r} is not one of {', '.join(FIGURE_FORMATS)}")
    token = _FORMAT.set(fmt)
    try:
        yield
    finally:
        _FORMAT.reset(token)


def image_format(data: bytes) -> str:
    """png, svg or pdf, from a figure's first bytes."""
    head = data[:256].lstrip()
    return "pdf" if head.startswith(b"%PDF") else "svg" if head.startswith((b"<?xml", b"<svg")) else "png"


def to_png(fig, dpi: int = 110) -> bytes:
    """The figure as PNG (or, inside ``figure_format``, as SVG or PDF), closed."""
    buf = io.BytesIO()
    fmt = _FORMAT.get()
    meta = {"Date": None} if fmt == "svg" else {"CreationDate": None} if fmt == "pdf" else {}
    with matplotlib.rc_context({"svg.hashsalt": "bipedcli"}):  # with no date: the same figure, the same bytes
        fig.savefig(buf, format=fmt, dpi=dpi, bbox_inches="tight", metadata=meta)
    plt.close(fig)
    return buf.getvalue()


def outside_legend(ax, **kw) -> None:
    """A legend beside the axes (right of it), never over the data; ``to_png`` keeps it in the picture."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=kw.pop("fontsize", 7), **kw)


def learn_figure(result) -> bytes:
    """Demo vs DMP reproduction (hip, knee), the recording with heel strikes, and the power spectrum."""
    demo, est, w = result.demo, result.estimate, result.weights
    grid = np.rad2deg(np.array(w.cycle_phase))
    fig, ax = plt.subplots(2, 2, figsize=(11, 7))
    wrapped = np.rad2deg(np.mod(result.phase, 2 * np.pi))
    for a, name, y in ((ax[0, 0], "hip", demo.hip), (ax[0, 1], "knee", demo.knee)):
        j = w.joints[name]
        a.plot(wrapped, np.rad2deg(y), ".", ms=2, color="0.65", label="demo samples")
        a.plot(grid, np.rad2deg(j.demo_cycle), "k-", lw=2, label="demo mean cycle")
        a.plot(grid, np.rad2deg(j.dmp_cycle), "--", color="tab:red", lw=1.6, label="DMP reproduction")
        a.set_title(f"{name}: fit NRMSE = {j.fit_nrmse:.4f}")
        a.set_xlabel("phase (deg), 0 = heel strike")
        a.set_ylabel(f"{name} flexion (deg)")
        a.set_xlim(0, 360)
        outside_legend(a)
    a = ax[1, 0]
    a.plot(demo.t, np.rad2deg(demo.hip), label="hip")
    a.plot(demo.t, np.rad2deg(demo.knee), label="knee")
    for s in result.strikes:
        a.axvline(s - 0.0, color="k", lw=0.8, ls=":")
    a.set_title(f"demonstration ({demo.format}); dotted: heel strikes ({result.strike_source})")
    a.set_xlabel("time (s)")
    a.set_ylabel("angle (deg)")
    outside_legend(a)
    a = ax[1, 1]
    band = est.freqs_hz <= 4.0
    a.semilogy(est.freqs_hz[band], est.power[band] + 1e-12, color="tab:blue")
    a.axvline(1 / est.fft_s, color="tab:green", ls="--", label=f"FFT peak {1 / est.fft_s:.3f} Hz")
    a.axvline(1 / est.autocorrelation_s, color="tab:orange", ls=":", label=f"autocorr. {1 / est.autocorrelation_s:.3f} Hz")
    a.axvline(est.frequency_hz, color="tab:red", lw=1, label=f"reported {est.frequency_hz:.3f} Hz (T = {est.period_s:.3f} s)")
    a.set_title("power spectrum (hip + knee, standardised)")
    a.set_xlabel("frequency (Hz)")
    a.set_ylabel("power (standardised signals, log scale)")
    outside_legend(a)
    fig.tight_layout()
    return to_png(fig)


def last_periods_window(ts, steps, n_steps: int = 8) -> tuple[float, float]:
    """The last ``n_steps`` steps (four periods, as the paper's Fig. 2), or the whole run."""
    t = steps["time_s"].to_numpy()
    end = float(ts["time_s"].iloc[-1])
    if t.size > n_steps:
        return float(t[-n_steps - 1]), float(t[-1])
    return float(ts["time_s"].iloc[0]), end


def _strike_marks(ax, steps, a, b):
    for leg, style in (("L", dict(color="tab:blue", ls=":")), ("R", dict(color="tab:red", ls="--"))):
        tt = steps.loc[(steps["leg"] == leg) & (steps["time_s"] >= a) & (steps["time_s"] <= b), "time_s"]
        for k, x in enumerate(tt):
            ax.axvline(x, lw=0.8, label=f"{leg} heel strike" if k == 0 else None, **style)


def joint_tracking(ax, ts, steps, joint: str, a: float, b: float) -> None:
    """Desired vs actual angle of one joint with heel strikes (the paper's Fig. 2)."""
    w = (ts["time_s"] >= a) & (ts["time_s"] <= b)
    ax.plot(ts["time_s"][w], ts[f"q_{joint}"][w], "k-", lw=1.4, label=joint)
    ax.plot(ts["time_s"][w], ts[f"des_{joint}"][w], "--", color="tab:green", lw=1.2, label=f"{joint} des")
    _strike_marks(ax, steps, a, b)
    ax.set_ylabel("angle (rad)")
    outside_legend(ax)


def joint_torque(ax, ts, steps, joint: str, a: float, b: float) -> None:
    """Torque command of one joint (the paper's Fig. 3)."""
    w = (ts["time_s"] >= a) & (ts["time_s"] <= b)
    ax.plot(ts["time_s"][w], ts[f"tau_{joint}"][w], "k-", lw=1.2, label=f"{joint} torque")
    _strike_marks(ax, steps, a, b)
    ax.set_ylabel("torque (Nm)")
    outside_legend(ax)


def adaptation_curves(ax_period, ax_omega, steps, label: str | None = None) -> None:
    """Half period (stepping period) and omega against step number (the paper's Fig. 5)."""
    s = steps.dropna(subset=["step_period_s"])
    ax_period.plot(s["step"], s["step_period_s"], "-", lw=1.2, label=label)
    ax_omega.plot(steps["step"], steps["omega_after_rad_s"], "-", lw=1.2, label=label)
    ax_period.set_xlabel("step number")
    ax_period.set_ylabel("half period (s)")
    ax_omega.set_xlabel("step number")
    ax_omega.set_ylabel("omega (rad/s)")


def left_leg(ts) -> list[str]:
    """The labels of the first (left) leg's joints in a timeseries table, from the torso down."""
    labels = joint_labels(ts.columns)
    return joint_labels(ts.columns, labels[0].split("_", 1)[0]) if labels else []


def walk_figure(ts, steps) -> bytes:
    """Fig. 2, 3 and 5 of the paper for one run (the left leg's joints, one column each)."""
    a, b = last_periods_window(ts, steps)
    joints = left_leg(ts)
    n = max(2, len(joints))
    fig, ax = plt.subplots(3, n, figsize=(6 * n, 9), squeeze=False)
    for k, j in enumerate(joints):
        joint_tracking(ax[0, k], ts, steps, j, a, b)
        joint_torque(ax[1, k], ts, steps, j, a, b)
    adaptation_curves(ax[2, 0], ax[2, 1], steps)
    for x in ax[:2].ravel():
        x.set_xlabel("time (s)")
    ax[0, 0].set_title("desired and actual joint angles, last four periods (cf. Fig. 2)")
    ax[1, 0].set_title("torque commands (cf. Fig. 3)")
    ax[2, 0].set_title("stepping period and CPG frequency (cf. Fig. 5)")
    fig.tight_layout()
    return to_png(fig)


def _left_leg(ts, steps, draw, title: str) -> bytes:
    """The left leg's joints one over the other (hip over knee), the last four periods, drawn by ``draw``
    (joint_tracking or joint_torque)."""
    a, b = last_periods_window(ts, steps)
    joints = left_leg(ts)
    fig, ax = plt.subplots(len(joints), 1, figsize=(10, 3 * len(joints)), sharex=True, squeeze=False)
    ax = ax[:, 0]
    for k, j in enumerate(joints):
        draw(ax[k], ts, steps, j, a, b)
    ax[-1].set_xlabel("time (s)")
    ax[0].set_title(title)
    return to_png(fig)


def fig2(ts, steps, run: str) -> bytes:
    """The paper's Fig. 2: desired and actual joint angles of the left leg over four periods."""
    return _left_leg(ts, steps, joint_tracking, f"Fig. 2: desired and actual joint angles, left leg, four periods ({run})")


def fig3(ts, steps) -> bytes:
    """The paper's Fig. 3: torque commands of the left leg."""
    return _left_leg(ts, steps, joint_torque, "Fig. 3: torque commands, left leg (the knee swings almost passively)")


def fig5(runs) -> bytes:
    """The paper's Fig. 5: stepping period and omega against step number, one curve per (label, steps)."""
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for label, steps in runs:
        adaptation_curves(ax[0], ax[1], steps, label=label)
    ax[0].axhline(paper.STEP_PERIOD_S.value, color="k", ls="--", lw=1,
                  label=f"paper: {paper.STEP_PERIOD_S.value:g} s")
    ax[1].axhline(paper.OMEGA_RAD_S.value, color="k", ls="--", lw=1, label=f"paper: {paper.OMEGA_RAD_S.value:g} rad/s")
    for a, title in zip(ax, ("Fig. 5: stepping (half) period", "Fig. 5: CPG frequency omega")):
        outside_legend(a)
        a.set_title(title)
    fig.tight_layout()
    return to_png(fig)


#: the paper's push results as (phase, force) points by (condition, direction)
PAPER_PUSH = {series: [(phase, n.value) for n in numbers for phase in n.at_phase_rad]
              for series, numbers in paper.PUSH_NUMBERS.items()}


def push_curves(ax, df) -> None:
    """Tolerated push force against reference phase (forward/backward, with/without phase resetting) over the
    paper's points, on ``ax``."""
    styles = {("phase_reset", "forward"): ("tab:red", "-"), ("no_phase_reset", "forward"): ("tab:red", "--"),
              ("phase_reset", "backward"): ("tab:blue", "-"), ("no_phase_reset", "backward"): ("tab:blue", "--")}
    for (cond, d), (color, ls) in styles.items():
        sel = df[(df["phase_reset"] == (cond == "phase_reset")) & (df["direction"] == d)].sort_values("phase_rad")
        if len(sel):
            label = f"{d}, {'with' if cond == 'phase_reset' else 'without'} phase resetting"
            ax.plot(sel["phase_rad"], sel["max_force_n"], ls, color=color, lw=1.5, label=label)
            nm = sel[~sel["monotonic"]]
            ax.plot(nm["phase_rad"], nm["max_force_n"], "o", mfc="none", color=color, ms=5)
        for k, (ph, f) in enumerate(PAPER_PUSH.get((cond, d), [])):
            ax.plot(ph, f, "*" if cond == "phase_reset" else "x", color=color, ms=11, mec="k",
                    label=f"paper, {d} {'with' if cond == 'phase_reset' else 'without'} reset" if k == 0 else None)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("reference phase at push (rad)")
    ax.set_ylabel("largest tolerated force (N); backward < 0")
    ax.set_xlim(0, 2 * np.pi)


def sweep_figure(df) -> bytes:
    """Tolerated push force against reference phase: forward/backward, with/without phase resetting."""
    fig, ax = plt.subplots(figsize=(9, 5))
    push_curves(ax, df)
    ax.set_title("push test (0.1 s on the torso); open circles: a larger force also survived")
    ax.legend(fontsize=7, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.13))
    fig.tight_layout()
    return to_png(fig)


def variants_figure(panels: list[tuple[str, object]]) -> bytes:
    """One push-curve panel per (title, sweep table or None: not swept), the paper's points on each."""
    fig, ax = plt.subplots(1, len(panels), figsize=(5.5 * len(panels), 4.5), squeeze=False, sharey=True)
    for a, (title, df) in zip(ax[0], panels):
        if df is None:
            a.text(0.5, 0.5, "no sweep (the robot falls)", ha="center", va="center", transform=a.transAxes)
            a.set_xlabel("reference phase at push (rad)")
            a.set_xlim(0, 2 * np.pi)
        else:
            push_curves(a, df)
        a.set_title(title)
    handles, labels = next(((h, lab) for h, lab in (a.get_legend_handles_labels() for a in ax[0]) if h), ([], []))
    if handles:
        fig.legend(handles, labels, fontsize=7, ncol=4, loc="upper center", bbox_to_anchor=(0.5, 0.0))
    fig.tight_layout()
    return to_png(fig)

"""The sections of the paper's Section 5: the demonstration (Fig. 1), the walk (Fig. 2-5), the push test, the hardware settings (Section 6)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from bipedcli.experiments.score import force_at_phase
from bipedcli.graphics import plots
from bipedcli.graphics.plots import sweep_figure
from bipedcli.report.data import (
    MAIN_GAIN,
    Figure,
    PaperRow,
    ReportData,
    Section,
    Stage,
    Table,
    WalkRow,
)
from bipedcli.report.html import esc, fmt, phase_list
from bipedcli.settings import paper


# --------------------------------------------------------------------------- the sections
def demo_section(data: ReportData) -> Section:
    learn = data.of_kind("learn")
    if not learn:
        return Section("1. Demonstration", missing="no learn results.")
    st = learn[0]
    s = st.summary
    pe = s.get("period_estimates", {})
    nrmse = s.get("fit_nrmse", {})
    text = (f"<p>{esc(s.get('demo', {}).get('path'))} ({fmt(s.get('n_cycles'), 1)} cycles). "
            f"Period {fmt(s.get('period_s'), 4)} s: FFT {fmt(pe.get('fft'), 4)} s, autocorrelation "
            f"{fmt(pe.get('autocorrelation'), 4)} s, reported ({esc(pe.get('reported'))}) "
            f"{fmt(s.get('period_s'), 4)} s; heel-strike reference {fmt(s.get('reference_stride_s'), 4)} s "
            f"({esc(s.get('heel_strike_source'))}). DMP fit NRMSE hip {fmt(nrmse.get('hip'), 4)}, knee "
            f"{fmt(nrmse.get('knee'), 4)} ({s.get('n_kernels')} kernels, {esc(s.get('lwr_method'))} LWR).</p>")
    rows = [PaperRow.vs("demo gait period T (s)", paper.DEMO_PERIOD_S.value, s.get("period_s"),
                        "different subjects: the paper's 29-year-old male vs the bundled Moore et al. (2015) subject 7"),
            PaperRow.vs("demo frequency f (Hz)", paper.DEMO_FREQUENCY_HZ.value, s.get("frequency_hz"))]
    png = st.got["learn.png"]
    return Section("1. Demonstration, power spectrum and DMP fit", text, paper_rows=rows,
                   figures=[Figure("fig_demo.png", "demonstration, spectrum and fit", lambda: png)])


def _converging(summary: dict) -> str:
    """A warning where omega still moved by more than 0.5% over the last 20 steps."""
    d = summary.get("omega_change_last_steps")
    if d is None or abs(d) <= 0.005:
        return ""
    return f"; still converging: omega changed {100 * d:+.1f}% over the last 20 steps (run longer)"


def _annealed_k0(st: Stage) -> float | None:
    """K0 when this walk ran with the annealed gain K = K0 / n (the paper's hardware setting), else None."""
    cpg = (st.config or {}).get("cpg") or {}
    return cpg.get("anneal_k0") if cpg.get("anneal") else None


def _gain_label(st: Stage) -> str:
    k0 = _annealed_k0(st)
    return f"K = {k0:g}/n" if k0 is not None else f"K = {st.summary.get('adaptation_gain'):g}"


def _walk_paper_rows(s: dict, folder: str | None = None) -> list[PaperRow]:
    k = s.get("adaptation_gain")
    where = f", {folder}" if folder else ""
    period_note = "fell" if s.get("fell") else f"mean of the last 20 steps; cv {fmt(s.get('step_period_cv'), 4)}"
    return [PaperRow.vs(f"stepping period, K = {k:g}{where} (s)", paper.STEP_PERIOD_S.value, s.get("step_period_s"),
                        period_note),
            PaperRow.vs(f"CPG frequency omega, K = {k:g}{where} (rad/s)", paper.OMEGA_RAD_S.value, s.get("omega_final_rad_s"),
                        f"pi/omega = {fmt(s.get('pi_over_omega_s'), 4)} s" + _converging(s))]


def _walk_row(st: Stage) -> WalkRow:
    s = st.summary
    return WalkRow(st.name, s.get("adaptation_gain"), s.get("fell"), s.get("sim_time_s"), s.get("n_steps"),
                   s.get("step_period_s"), s.get("omega_final_rad_s"), s.get("mean_speed_m_s"))


def walk_section(data: ReportData) -> Section:
    walks = data.of_kind("walk")
    if not walks:
        return Section("2. Walking", missing="no walk results (Fig. 2-5).")
    constant = [w for w in walks if _annealed_k0(w) is None]  # Section 5's runs; annealed ones are Section 6's
    main = next((w for w in constant if abs(w.summary.get("adaptation_gain", -1) - MAIN_GAIN) < 1e-9), walks[0])
    ts, steps, film = main.got["ts"], main.got["steps"], main.got["filmstrip.png"]
    runs = [(_gain_label(w), w.got["steps"]) for w in walks]
    figs = [Figure("fig2.png", "Fig. 2", lambda: plots.fig2(ts, steps, main.name)),
            Figure("fig3.png", "Fig. 3", lambda: plots.fig3(ts, steps)),
            Figure("fig4.png", "Fig. 4 filmstrip", lambda: film, heading="Fig. 4: one step at 15 fps"),
            Figure("fig5.png", "Fig. 5", lambda: plots.fig5(runs))]
    title = "2. Walking (Fig. 2-5)" if constant else "2. Walking with the hardware settings (Fig. 6-8 analogues)"
    # a fallen walk is in the table but not in the comparison; a K walked in several folders names its folder
    standing = [w for w in constant if not w.summary.get("fell")]
    gains = [w.summary.get("adaptation_gain") for w in standing]
    rows = [r for w in standing for r in _walk_paper_rows(w.summary, w.name if gains.count(
        w.summary.get("adaptation_gain")) > 1 else None)]
    fell = [w.name for w in constant if w.summary.get("fell")]
    text = (f"<p>Left out of the comparison with the paper (the robot fell): {esc(', '.join(fell))}.</p>"
            if fell else "")
    return Section(title, text, tables=[Table("walks", [_walk_row(w) for w in walks])], figures=figs,
                   paper_rows=rows)


def experiment_section(data: ReportData) -> Section | None:
    """Section 6: walks with the paper's hardware settings (annealed K = K0/n); absent without such a walk."""
    walks = [w for w in data.of_kind("walk") if _annealed_k0(w) is not None]
    if not walks:
        return None
    rows, notes = [], []
    for w in walks:
        s, k0 = w.summary, _annealed_k0(w)
        n = int(s.get("n_steps") or 0)
        rows.append(PaperRow.vs(f"stepping period, hardware settings, {w.name} (s)",
                                paper.EXPERIMENT_STEP_PERIOD_S.value, s.get("step_period_s"),
                                "fell" if s.get("fell") else f"mean of the last 20 of {n} steps"))
        if n > 1 and s.get("step_period_s"):
            gap_left = float(np.prod(1.0 - k0 / np.arange(1, n + 1)))  # eq 18 with K = K0/k at step k
            notes.append(
                f"<p>{esc(w.name)}: after {n} steps omega is {fmt(s.get('omega_final_rad_s'))} rad/s, so pi/omega = "
                f"{fmt(s.get('pi_over_omega_s'), 3)} s while the robot steps every {fmt(s.get('step_period_s'), 3)} "
                f"s. With K = K0/n the gains add up only as K0 ln n = {k0 * np.log(n):.3f} (K0 = {k0:g}): eq 18 has "
                f"closed only {1 - gap_left:.0%} of the initial gap between omega and pi/T, so the stepping rhythm is "
                f"set by phase resetting and the mechanics, not by omega. The paper reports 'about {paper.EXPERIMENT_STEP_PERIOD_S.value:g} s' for the real robot.</p>")
    text = (f"<p>The paper's hardware settings (Section 6): omega0 = {paper.EXPERIMENT_OMEGA0_RAD_S:g} rad/s, "
            f"K = K0/n with K0 = {paper.EXPERIMENT_K0:g}, reset offset alpha = {paper.EXPERIMENT_RESET_OFFSET_RAD:g} rad "
            "(<code>configs/experiment.yaml</code>), on the simulated robot.</p>") + "".join(notes)
    return Section("Section 6: the hardware settings in simulation", text, paper_rows=rows)


RESET_PUSHES = ((paper.FWD_RESET_MAX_N, "forward", "max"), (paper.FWD_RESET_MIN_N, "forward", "min"),
                (paper.BWD_RESET_MAX_N, "backward", "max"), (paper.BWD_RESET_MIN_N, "backward", "min"))


def _sweep_value_at(df: pd.DataFrame, reset: bool, direction: str, phase: float) -> float | None:
    """The tolerated force at ``phase`` (magnitude), by the score's rule (``score.force_at_phase``: linear between
    the grid's phases), so that the report and the CLI show one value for each number."""
    sel = df[(df["phase_reset"] == reset) & (df["direction"] == direction)]
    if not len(sel):
        return None
    return force_at_phase(sel["phase_rad"].to_numpy(float), sel["max_force_n"].to_numpy(float), phase)


def _sweep_paper_rows(summary: dict, df: pd.DataFrame) -> list[PaperRow]:
    r = summary.get("results", {})
    rows = []
    for number, direction, which in RESET_PUSHES:
        series = r.get(f"phase_reset.{direction}", {})
        rows.append(PaperRow.vs(f"push, {direction}, with reset: {which} (N)", number.value,
                                series.get(f"{which}_force_n"),
                                f"paper at phi = {phase_list(number.at_phase_rad)}; ours at "
                                f"{phase_list(series.get(f'{which}_at_phase_rad'))}"))
    no_reset = paper.FWD_NO_RESET_AT_1_1_N
    phase = no_reset.at_phase_rad[0]
    without = _sweep_value_at(df, False, "forward", phase)
    with_ = _sweep_value_at(df, True, "forward", phase)
    ours_max = r.get("no_phase_reset.forward", {})
    rows += [PaperRow.vs(f"push, forward, without reset, at phi = {phase:g} (N)", no_reset.value, without,
                         f"interpolated between the grid's phases; our maximum without reset: "
                         f"{fmt(ours_max.get('max_force_n'), 1)} N at "
                         f"{phase_list(ours_max.get('max_at_phase_rad'))}"),
             PaperRow(f"push, forward at phi = {phase:g}: with / without reset",
                      round(paper.FWD_RESET_MAX_N.value / no_reset.value, 2),
                      with_ / without if with_ and without else None, "",
                      "the paper's headline: phase resetting roughly doubles the tolerated forward push")]
    return rows


def _backward_text(df: pd.DataFrame) -> str:
    """Does phase resetting help backward pushes? The mean and range of the backward tolerance with and without
    it, over the grid's phases (the paper's conclusion: resetting helps)."""
    stats = {}
    for reset in (True, False):
        f = df[(df["phase_reset"] == reset) & (df["direction"] == "backward")]["max_force_n"].abs().to_numpy(float)
        if f.size:
            stats[reset] = (float(f.mean()), float(f.min()), float(f.max()), int((f > 0).sum()), int(f.size))
    if len(stats) < 2:
        return ""
    (m1, lo1, hi1, *_), (m0, lo0, hi0, *_) = stats[True], stats[False]
    better = sum(1 for ph in sorted(set(df["phase_rad"])) if _sweep_value_at(df, True, "backward", ph) is not None
                 and (_sweep_value_at(df, True, "backward", ph) or 0) > (_sweep_value_at(df, False, "backward", ph) or 0))
    n = len(set(df["phase_rad"]))
    verdict = "helps" if m1 > m0 else "does not help"
    return (f"<p><b>Backward pushes:</b> phase resetting {verdict} (the paper: it does): with it the robot copes with "
            f"{m1:.2f} N on average ({lo1:.2f}-{hi1:.2f} N over the phases), without it {m0:.2f} N ({lo0:.2f}-"
            f"{hi0:.2f} N); resetting tolerates more at {better} of {n} phases.</p>")


def _unpushed(flags) -> str:
    """{"phase_reset": true, "no_phase_reset": false} as words."""
    if not isinstance(flags, dict):
        return "not recorded"
    said = {"phase_reset": "with phase resetting", "no_phase_reset": "without"}
    return "; ".join(f"{said.get(k, k)}: {'yes' if v else 'no'}" for k, v in flags.items())


def sweep_section(data: ReportData) -> Section:
    sweep = data.of_kind("sweep")
    if not sweep:
        return Section("3. Push test", missing="no sweep results.")
    s, df = sweep[0].summary, sweep[0].got["df"]
    text = (f"<p>{esc(s.get('push'))}; {esc(s.get('search'))}. Survival: "
            f"{esc(s.get('survival_definition'))}. Unpushed, the robot keeps walking: "
            f"{esc(_unpushed(s.get('unpushed_survives')))}. {s.get('series')} series, "
            f"{s.get('trials_total')} pushes.</p>" + _backward_text(df))
    return Section("3. Push test", text, paper_rows=_sweep_paper_rows(s, df),
                   figures=[Figure("push.png", "push tolerance", lambda: sweep_figure(df))])

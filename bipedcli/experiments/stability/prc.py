"""Phase response curve and gait sensitivity norm (biped analyze prc | gsn): pushes of a small force at each phase."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np
import pandas as pd

from bipedcli.core.weights import WeightFile
from bipedcli.experiments.stability.forks import Payload, Runner, _template, _walker
from bipedcli.experiments.stability.gaits import converged_gaits
from bipedcli.experiments.stability.options import (
    CONDITIONS,
    TWO_PI,
    AnalyzeConfig,
    _cond,
)
from bipedcli.experiments.stability.walker import Fell, Walker
from bipedcli.experiments.sweep import phases as sweep_phases
from bipedcli.graphics.plots import outside_legend, plt, to_png
from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import read_text
from bipedcli.settings.config import Config
from bipedcli.sim.records import resets

# =========================================================================== phase response and gait sensitivity
PRC_FILES = ["prc.parquet", "prc.png", "prc.json", "config.yaml"]
GSN_FILES = ["gsn.json", "config.yaml"]
PRC_COLUMNS = ["phase_rad", "direction", "phase_reset", "force_n", "phase_shift_rad", "phase_shift_half_rad",
               "phase_shift_next_rad", "phase_shift_next_half_rad", "gsn", "gsn_half"]
NULL_PRC_REL = 1e-3  # asymptotic shifts all below this fraction of the next stride's: none (the CPG keeps time)


#: the largest PRC push, however it is derived (the limit of analyze.prc_force_n)
MAX_PRC_FORCE_N = 100.0


def push_force(acfg: AnalyzeConfig, sweep_dir: Path | None = None) -> tuple[float, str]:
    """The PRC's push: analyze.prc_force_n, else prc_force_fraction of the smallest tolerated push of
    the sweep in ``sweep_dir`` (its summary.json), else prc_default_force_n."""
    if acfg.prc_force_n is not None:
        return acfg.prc_force_n, "analyze.prc_force_n"
    if sweep_dir is not None:
        path = Path(sweep_dir) / "summary.json"
        try:
            res = json.loads(read_text(path))["results"]
            pushes = [abs(float(r["min_force_n"])) for r in res.values()]
            smallest = min(pushes)
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            raise BipedError(f"--sweep {sweep_dir}: no sweep results there (summary.json with results)") from None
        if not all(math.isfinite(f) for f in pushes):
            raise BipedError(f"--sweep {sweep_dir}: its summary.json holds a non-finite push; "
                             "rerun the sweep or give --force")
        if smallest <= 0:
            raise BipedError(f"--sweep {sweep_dir}: its smallest tolerated push is 0 N; give --force")
        force = acfg.prc_force_fraction * smallest
        if force > MAX_PRC_FORCE_N:
            raise BipedError(f"--sweep {sweep_dir}: {acfg.prc_force_fraction:g} x its smallest tolerated push "
                             f"({smallest:g} N) is {force:g} N, above the {MAX_PRC_FORCE_N:g} N a PRC push may be; "
                             "give --force")
        return force, (f"{acfg.prc_force_fraction:g} x the smallest tolerated push ({smallest:g} N) of {path}")
    return acfg.prc_default_force_n, "analyze.prc_default_force_n (no sweep given)"


#: the half push's response where it is not simulated (``analyze.prc_half_push`` off): no linearity check
NOT_PUSHED = {"phase_shift": math.nan, "next": math.nan, "gsn": math.nan, "extrapolated": 0.0}


def task_push(p: Payload, tmpl: dict, cond: str, phase: float, forces: list, duration: float, n_strides: int) -> list:
    """Executor task: one push fork per force; each as (events [(leg, t, x)], push start)."""
    w, t, c = _walker(p), _template(tmpl), _cond(cond)
    out = []
    for f in forces:
        ev, t0 = w.push_fork(t, t.x, c, phase, f, duration, n_strides)
        out.append(([(e.leg, e.time_s, e.x_m) for e in ev], t0))
    return out


def asymptote(d: np.ndarray) -> tuple[float, float]:
    """The limit of a geometrically converging sequence (Aitken's delta^2 on its last terms, when they
    converge geometrically with one ratio; else the last term) and the correction applied."""
    d = np.asarray(d, float)
    if d.size >= 4:
        a, b, c = d[-3] - d[-4], d[-2] - d[-3], d[-1] - d[-2]
        if a != 0 and b != 0 and abs(c) > 1e-12:
            r1, r2 = b / a, c / b
            if 0 < r2 < 0.999 and abs(r1 - r2) < 0.1 * r2:
                corr = c * r2 / (1 - r2)
                return float(d[-1] + corr), float(corr)
    return float(d[-1]), 0.0


def response(ref: list, pushed: list, t0: float, impulse: float, omega: float) -> dict:
    """Phase shift (asymptotic and at the first left heel strike after the push) and gait
    sensitivity from the heel strikes of a pushed fork against the unpushed one."""
    n = min(len(ref), len(pushed))
    if [e[0] for e in ref[:n]] != [e[0] for e in pushed[:n]]:
        return {"phase_shift": math.nan, "next": math.nan, "gsn": math.nan, "extrapolated": 0.0}
    dt = np.array([pushed[i][1] - ref[i][1] for i in range(n)])
    dx = np.array([pushed[i][2] - ref[i][2] for i in range(n)])
    left = np.array([ref[i][0] == "L" for i in range(n)])
    d_inf, corr = asymptote(dt[left])
    after = [i for i in range(n) if left[i] and ref[i][1] > t0]
    nxt = dt[after[0]] if after else math.nan
    steps_t = np.diff(np.concatenate([[0.0], dt]))  # step time deviations (the fork diverges at the push)
    steps_x = np.diff(np.concatenate([[0.0], dx]))
    gsn = math.sqrt(float(np.sum(steps_t ** 2) + np.sum(steps_x ** 2))) / impulse
    return {"phase_shift": -omega * d_inf, "next": -omega * nxt, "gsn": gsn, "extrapolated": -omega * corr}


def push_responses(cfg: Config, weights: WeightFile, acfg: AnalyzeConfig | None = None, executor=None,
                   workers: int | None = None, sweep_dir: Path | None = None, echo=None):
    """The PRC and GSN forks: (table with PRC_COLUMNS, meta)."""


    acfg = acfg or AnalyzeConfig()
    say = echo or (lambda s: None)
    t0 = time.perf_counter()
    force, source = push_force(acfg, sweep_dir)
    duration = acfg.prc_duration_s or cfg.sweep.push_duration_s
    grid_cfg = cfg.model_copy(deep=True)
    if acfg.prc_phase_step_rad is not None:
        grid_cfg.sweep.phase_step_rad = acfg.prc_phase_step_rad
    grid = [float(x) for x in sweep_phases(grid_cfg)]
    n = acfg.prc_strides
    local = Walker(cfg, weights, acfg)
    rows, extrap = [], {}
    with Runner(Payload.of(cfg, weights, acfg), executor, workers) as runner:
        gaits = converged_gaits(cfg, weights, acfg, runner, local)
        t_fixed = time.perf_counter() - t0
        say(f"fixed    points in {t_fixed:.1f} s; pushes of {force:.3g} N for {duration:g} s at {len(grid)} phases")
        failed = {k: v for k, v in gaits.items() if isinstance(v, str)}
        gaits = {k: v for k, v in gaits.items() if not isinstance(v, str)}
        jobs, tasks, ref_at = [], [], {}
        for name, g in gaits.items():
            ref_at[name] = len(tasks)
            tasks.append((task_push, g.tmpl.__dict__, g.cond, 0.0, [0.0], duration, n))  # the reference, unpushed
            for direction, sign in (("forward", 1.0), ("backward", -1.0)):
                for ph in grid:
                    forces = [sign * force, 0.5 * sign * force] if acfg.prc_half_push else [sign * force]
                    jobs.append((name, direction, ph, sign * force, len(tasks)))
                    tasks.append((task_push, g.tmpl.__dict__, g.cond, ph, forces, duration, n))
        results = runner.map(tasks, catch=(Fell,))  # every fork at once; a fork that falls: its Fell
        refs = {}
        for name, i in ref_at.items():
            if isinstance(results[i], Fell):
                raise results[i]  # the unpushed reference falls: no PRC (as before, not caught here)
            ev, _ = results[i][0]
            lefts = [e for e in ev if e[0] == "L"]
            stride = (lefts[-1][1] - lefts[0][1]) / max(len(lefts) - 1, 1)
            refs[name] = (ev, TWO_PI / stride)
        for name, direction, ph, f, i in jobs:
            forks = results[i]
            if isinstance(forks, Fell):
                forks = [([("fell", math.nan, math.nan)], math.nan)] * (2 if acfg.prc_half_push else 1)
            ref, omega = refs[name]
            ev1, ta = forks[0]
            r1 = response(ref, ev1, ta, abs(f) * duration, omega)
            r2 = response(ref, forks[1][0], ta, 0.5 * abs(f) * duration, omega) if len(forks) > 1 else NOT_PUSHED
            extrap[name] = max(extrap.get(name, 0.0), abs(r1["extrapolated"]))
            rows.append({"phase_rad": ph, "direction": direction, "phase_reset": resets(name), "force_n": f,
                         "phase_shift_rad": r1["phase_shift"], "phase_shift_half_rad": r2["phase_shift"],
                         "phase_shift_next_rad": r1["next"], "phase_shift_next_half_rad": r2["next"],
                         "gsn": r1["gsn"], "gsn_half": r2["gsn"]})
    df = pd.DataFrame(rows, columns=PRC_COLUMNS)
    df["direction"] = df["direction"].astype("str")
    df = df.sort_values(["phase_reset", "direction", "phase_rad"], ascending=[False, False, True]).reset_index(drop=True)
    meta = {"force_n": force, "force_source": source, "duration_s": duration, "impulse_ns": force * duration,
            "strides": n, "phases": len(grid), "phase_step_rad": grid_cfg.sweep.phase_step_rad,
            "half_push": acfg.prc_half_push,  # without it: no linearity check (n/a)
            "extrapolation_rad": extrap, "unaligned_touchdowns": local.unaligned,
            "fixed_points": {k: g.newton for k, g in gaits.items()}, "not_walking": failed,
            "fixed_points_s": t_fixed, "wall_time_s": time.perf_counter() - t0,
            "workers": "executor" if executor is not None else runner.workers}
    return df, meta


def _linearity(full: np.ndarray, half: np.ndarray) -> float | None:
    """max |full - 2 half| / max |full| (None if the curve is zero)."""
    full, half = np.asarray(full, float), np.asarray(half, float)
    ok = np.isfinite(full) & np.isfinite(half)
    top = float(np.max(np.abs(full[ok]))) if ok.any() else 0.0
    if top <= 0:
        return None
    return float(np.max(np.abs(full[ok] - 2 * half[ok])) / top)


def prc_summary(df, meta: dict) -> dict:
    """prc.json: per condition the largest phase shifts and the linearity checks."""
    out = {}
    for name in CONDITIONS:
        sel = df[df["phase_reset"] == resets(name)]
        s = sel["phase_shift_rad"].to_numpy()
        if not np.isfinite(s).any():
            out[name] = {"walking": False, "error": meta.get("not_walking", {}).get(name, "every push fell"),
                         "linearity_rel_error": None, "max_abs_phase_shift_rad": None}
            continue
        top = float(np.nanmax(np.abs(s)))
        c: dict = {"walking": True, "pushes_fallen": int((~np.isfinite(s)).sum()), "max_abs_phase_shift_rad": top,
                   "max_abs_phase_shift_next_rad": float(np.nanmax(np.abs(sel["phase_shift_next_rad"]))),
                   "linearity_next_rel_error": _linearity(sel["phase_shift_next_rad"], sel["phase_shift_next_half_rad"]),
                   "gsn_linearity_rel_error": _linearity(sel["gsn"], 0.5 * sel["gsn_half"])}
        if top >= NULL_PRC_REL * c["max_abs_phase_shift_next_rad"]:
            c["linearity_rel_error"] = _linearity(s, sel["phase_shift_half_rad"])
        else:
            c["linearity_rel_error"] = None
            c["null"] = (f"the asymptotic phase shift stays below {NULL_PRC_REL:g} of the next stride's at every "
                         "phase (it decays with the strides simulated): the CPG is a clock the push never reaches "
                         "(no phase resetting), and the robot returns to its phase")
        for d in ("forward", "backward"):
            sd = sel[sel["direction"] == d]
            v = sd["phase_shift_rad"].to_numpy(float)
            if not len(sd):
                continue
            if not np.isfinite(v).any():  # every push of this direction fell: no shift to measure
                c[d] = {"max_abs_at_phase_rad": None, "phase_shift_there_rad": None, "mean_phase_shift_rad": None,
                        "error": "every push fell"}
                continue
            i = int(np.nanargmax(np.abs(v)))
            c[d] = {"max_abs_at_phase_rad": float(sd["phase_rad"].iloc[i]), "phase_shift_there_rad": float(v[i]),
                    "mean_phase_shift_rad": float(np.nanmean(v))}
        out[name] = c
    return {"conditions": out, **meta,
            "phase_shift_meaning": ("asymptotic phase shift of the gait (rad of the stride cycle, positive = ahead): "
                                    "-2 pi / T_stride x the limit of the left heel strikes' time shift against an "
                                    "unpushed fork (Aitken-extrapolated over the last strides); phase_shift_next: the "
                                    "same at the first left heel strike after the push"),
            "linearity_meaning": "max |shift(F) - 2 shift(F/2)| / max |shift(F)| over the phases (GSN: |gsn(F) - "
                                 "gsn(F/2)| / max gsn(F))"}


def gsn_summary(df, meta: dict) -> dict:
    """gsn.json: the gait sensitivity norm per condition (RMS over the pushes of the phase grid)."""
    out: dict = {}
    detail = {}
    for name in CONDITIONS:
        sel = df[df["phase_reset"] == resets(name)]
        g = sel["gsn"].to_numpy()
        ok = np.isfinite(g)
        out[name] = float(np.sqrt(np.mean(g[ok] ** 2))) if ok.any() else None
        if not ok.any():
            detail[name] = {"rms": None, "error": meta.get("not_walking", {}).get(name, "every push fell")}
            continue
        d = {"rms": out[name], "max": float(np.max(g[ok])) if ok.any() else None,
             "max_at_phase_rad": float(sel["phase_rad"].to_numpy()[ok][np.argmax(g[ok])]) if ok.any() else None,
             "linearity_rel_error": _linearity(g, 0.5 * sel["gsn_half"].to_numpy())}
        for direction in ("forward", "backward"):
            gd = sel.loc[sel["direction"] == direction, "gsn"].to_numpy()
            gd = gd[np.isfinite(gd)]
            if gd.size:
                d[direction] = float(np.sqrt(np.mean(gd ** 2)))
        detail[name] = d
    out.update({
        "detail": detail,
        "definition": ("Hobbelen and Wisse (2007): sqrt(sum over every step k after the disturbance of dT_k^2 + "
                       "dL_k^2) / |disturbance|, dT the step time (s) and dL the step length (m) against an "
                       "unpushed fork, the disturbance the push's impulse (N s); RMS over the phase grid and both "
                       "directions"),
        "units": "sqrt(s^2 + m^2) / (N s)",
        "indicators": ["step time (s)", "step length (m)"],
        "force_n": meta["force_n"], "duration_s": meta["duration_s"], "strides": meta["strides"],
        "phases": meta["phases"], "wall_time_s": meta["wall_time_s"],
    })
    return out


def prc_figure(df, summary: dict) -> bytes:
    """Asymptotic and next-stride phase shift against the push's reference phase, both conditions."""

    fig, ax = plt.subplots(1, 2, figsize=(12, 4.6))
    colors = {"phase_reset": "tab:blue", "no_phase_reset": "tab:red"}
    for name in CONDITIONS:
        sel = df[df["phase_reset"] == resets(name)]
        for d, ls in (("forward", "-"), ("backward", "--")):
            sd = sel[sel["direction"] == d]
            if not len(sd):
                continue
            lab = f"{name.replace('_', ' ')}, {d}"
            ax[0].plot(sd["phase_rad"], sd["phase_shift_rad"], ls, color=colors[name], lw=1.4, label=lab)
            ax[0].plot(sd["phase_rad"], 2 * sd["phase_shift_half_rad"], ".", color=colors[name], ms=3)
            ax[1].plot(sd["phase_rad"], sd["phase_shift_next_rad"], ls, color=colors[name], lw=1.4, label=lab)
    f = summary.get("force_n", float("nan"))
    ax[0].set_title(f"asymptotic phase shift ({summary.get('strides')} strides), push +-{f:.3g} N for "
                    f"{summary.get('duration_s', float('nan')):g} s (dots: 2 x the shift at half the force)", fontsize=9)
    ax[1].set_title("phase shift at the first left heel strike after the push", fontsize=9)
    for a in ax:
        a.axhline(0, color="0.7", lw=0.6)
        a.set_xlabel("reference phase of the push (rad)")
        a.set_ylabel("phase shift (rad of the stride, + = ahead)")
        a.set_xlim(0, TWO_PI)
        outside_legend(a)
    fig.tight_layout()
    return to_png(fig)

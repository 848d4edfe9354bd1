"""A study's results as a table: one row per point (walk, sweep, analyses), the effects of one key at a time, and study.png."""

from __future__ import annotations

import io
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from bipedcli.experiments import score as sc
from bipedcli.graphics.plots import plt
from bipedcli.infra.files import read_text, regular
from bipedcli.report.studies import is_numeric
from bipedcli.runs.study_design import (
    GridDesign,
    OneAtATimeDesign,
    Point,
    RandomDesign,
    StudyFile,
    design_keys,
    get_key,
)


def _stats(col) -> dict:
    v = np.asarray(col.to_numpy(float, na_value=np.nan), dtype=float)
    ok = v[np.isfinite(v)]
    if not ok.size:
        return {"n": 0}
    return {"n": int(ok.size), "mean": float(ok.mean()), "std": float(ok.std(ddof=1)) if ok.size > 1 else 0.0,
            "min": float(ok.min()), "max": float(ok.max())}


# --------------------------------------------------------------------------- rows
WALK_METRICS = ["fell", "fall_time_s", "step_period_s", "step_period_cv", "omega_final_rad_s", "mean_speed_m_s"]
PUSH = [("phase_reset", "forward", "fwd_reset"), ("phase_reset", "backward", "bwd_reset"),
        ("no_phase_reset", "forward", "fwd_no_reset"), ("no_phase_reset", "backward", "bwd_no_reset")]
PUSH_METRICS = [f"{n}_{m}" for _, _, n in PUSH for m in ("max_n", "max_phase_rad", "min_n", "min_phase_rad")]
METRICS = (WALK_METRICS + ["warmup_omega_rad_s", "warmup_step_period_s"] + PUSH_METRICS +
           ["fwd_no_reset_at_1.1_n", "D"])
#: what each plotted metric is, with its unit (the figure's labels)
LABELS = {"step_period_s": "step period (s)", "omega_final_rad_s": "omega (rad/s)", "mean_speed_m_s": "speed (m/s)",
          "fwd_reset_max_n": "fwd push, reset: max (N)", "fwd_reset_min_n": "fwd push, reset: min (N)",
          "bwd_reset_max_n": "bwd push, reset: max (N)", "bwd_reset_min_n": "bwd push, reset: min (N)",
          "fwd_no_reset_at_1.1_n": "fwd push, no reset, phi 1.1 (N)", "D": "D (distance to the paper)",
          "max_abs_lambda_phase_reset": "max |lambda|, reset", "max_abs_lambda_no_phase_reset": "max |lambda|, no reset"}
PLOTTED = ["step_period_s", "omega_final_rad_s", "mean_speed_m_s", "fwd_reset_max_n", "fwd_reset_min_n",
           "bwd_reset_max_n", "bwd_reset_min_n", "fwd_no_reset_at_1.1_n", "D",
           "max_abs_lambda_phase_reset", "max_abs_lambda_no_phase_reset"]


def _read_json(path: Path) -> dict | None:
    try:
        return json.loads(read_text(path))
    except (OSError, ValueError):
        return None


def point_row(p: Point, walk: dict | None, sweep: dict | None, sweep_df, failed: dict | None, keys) -> dict:
    """One row of study.parquet from a point's stage outputs."""

    nan = float("nan")
    row: dict[str, Any] = {"point": p.index, "varied": p.varied}
    for k in keys:
        v = get_key(p.cfg, k)
        # a section-valued key (terrain: {kind: slope, ...}): the design's value as JSON text
        row[k] = json.dumps(p.values.get(k, {}), sort_keys=True) if not isinstance(v, (int, float, str, bool)) \
            and v is not None else v
    row["seed"] = p.seed
    row["walk_fp"], row["sweep_fp"] = p.walk_fp, p.sweep_fp
    for m in WALK_METRICS:
        v = (walk or {}).get(m)
        row[m] = (None if walk is None else bool(v)) if m == "fell" else (nan if v is None else float(v))
    row["crossed_feature"] = (walk or {}).get("crossed_feature")  # None without a terrain feature
    warm = (sweep or {}).get("warmup") or {}
    row["sweep_ok"] = None if sweep is None and failed is None else failed is None
    row["sweep_failure"] = (failed or {}).get("reason", "")
    row["warmup_omega_rad_s"] = float(warm.get("omega_rad_s") or nan)
    row["warmup_step_period_s"] = float(warm.get("step_period_s") or nan)
    res = (sweep or {}).get("results") or {}
    for cond, d, name in PUSH:
        r = res.get(f"{cond}.{d}") or {}
        for m, src in (("max_n", "max_force_n"), ("min_n", "min_force_n")):
            row[f"{name}_{m}"] = float(r[src]) if r.get(src) is not None else nan
            ph = r.get(src.replace("force_n", "at_phase_rad")) or []
            row[f"{name}_{m.replace('_n', '_phase_rad')}"] = float(ph[0]) if ph else nan
    nums = sc.numbers(walk, sweep_df, warm or None)
    row["fwd_no_reset_at_1.1_n"] = nums["fwd_no_reset_at_1.1_n"] if nums["fwd_no_reset_at_1.1_n"] is not None else nan
    floor = p.cfg.sweep.resolution_n
    s = sc.score(nums, floor_n=floor)
    row["D"] = nan if s["D"] is None else s["D"]
    row["D_complete"] = s["complete"]
    for k, t in s["terms"].items():
        row[f"term_{k}"] = nan if t is None else t
    return row


def _walk_check(c: dict, cond: str) -> dict:
    """floquet.json's check against the walk, for one condition: the walk's decay per stride, the stride map's
    prediction of it, whether they agree (1, 0; NaN: not checked) and the walk's own noise (rad/s)."""
    nan = float("nan")
    walk, pred, agree = c.get("walk_decay") or {}, c.get("walk_decay_predicted") or {}, c.get("walk_agreement") or {}

    def num(v):
        return nan if v is None else float(v)
    return {f"walk_decay_{cond}": num(walk.get("decay_per_stride")),
            f"map_decay_{cond}": num(pred.get("decay_per_stride")),
            f"walk_check_agrees_{cond}": num(agree.get("agrees")),
            f"walk_noise_{cond}_rad_s": num(walk.get("noise_rad_s"))}


def analysis_metrics(out: Path, study: StudyFile, p: Point) -> dict:
    """max |lambda| per condition (floquet) and the mean asymptotic phase shifts (prc) of a point, where run."""
    nan = float("nan")
    row: dict[str, Any] = {}
    if "floquet" in study.stages:
        fq = _read_json(out / "floquet" / p.sweep_fp / "floquet.json") or {}
        for cond in ("phase_reset", "no_phase_reset"):
            c = (fq.get("conditions") or {}).get(cond) or {}
            v = c.get("max_abs")
            row[f"max_abs_lambda_{cond}"] = nan if v is None else float(v)
            row.update(_walk_check(c, cond))
    if "prc" in study.stages:
        prc = _read_json(out / "prc" / p.sweep_fp / "prc.json") or {}
        for cond in ("phase_reset", "no_phase_reset"):
            for d in ("forward", "backward"):
                v = (((prc.get("conditions") or {}).get(cond) or {}).get(d) or {}).get("mean_phase_shift_rad")
                row[f"prc_mean_shift_{d}_{cond}_rad"] = nan if v is None else float(v)
    return row


def study_table(out: Path, study: StudyFile, points: list[Point]):
    keys = design_keys(study)
    rows = []
    for p in points:
        walk = _read_json(out / "walks" / p.walk_fp / "summary.json") if "walk" in study.stages else None
        sweep = sweep_df = failed = None
        if "sweep" in study.stages:
            failed = _read_json(out / "failed" / f"{p.sweep_fp}.json")
            if failed is None:
                sweep = _read_json(out / "sweeps" / p.sweep_fp / "summary.json")
                try:
                    sweep_df = pd.read_parquet(regular(out / "sweeps" / p.sweep_fp / "sweep.parquet"))
                except (OSError, ValueError):
                    sweep_df = None
        rows.append(point_row(p, walk, sweep, sweep_df, failed, keys) | analysis_metrics(out, study, p))
    df = pd.DataFrame(rows)
    for c in ("fell", "sweep_ok", "crossed_feature"):
        df[c] = df[c].astype("boolean")
    df["varied"] = df["varied"].astype(str)
    return df


def effects(df, keys) -> dict:
    """One at a time: for each key, each metric's range over the key's values, relative to the base point."""

    base = df[df["varied"] == "base"]
    out = {}
    for k in keys:
        sel = df[df["varied"] == k]
        out[k] = {}
        for m in (m for m in PLOTTED if m in df):
            b = float(np.nanmean(base[m].to_numpy(float))) if len(base) else float("nan")
            v = sel[m].to_numpy(float)
            out[k][m] = {"values": sel[k].tolist(), "metric": [None if not np.isfinite(x) else float(x) for x in v],
                         "base": None if not np.isfinite(b) else b}
    return out


# --------------------------------------------------------------------------- figures
def _seeds_figure(df, study: StudyFile, metrics: list[str]):
    fig, axs = plt.subplots(1, len(metrics), figsize=(2.2 * len(metrics), 3), squeeze=False)
    for a, m in zip(axs[0], metrics):
        v = df[m].to_numpy(float)
        a.scatter(np.zeros_like(v) + np.random.default_rng(0).uniform(-0.2, 0.2, v.size), v, s=16,
                  c=df["seed"].to_numpy(float), cmap="viridis")
        a.set_title(LABELS.get(m, m), fontsize=8)
        a.set_xticks([])
    fig.suptitle(f"{study.name}: {len(df)} points (seeds {sorted(df['seed'].unique().tolist())[:5]}...)")
    return fig


def _grid_figure(df, study: StudyFile, keys: list[str], metrics: list[str]):
    k1, k2 = keys
    v1 = list(dict.fromkeys(df[k1].tolist()))
    v2 = list(dict.fromkeys(df[k2].tolist()))
    ncol = 3
    nrow = math.ceil(len(metrics) / ncol)
    fig, axs = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.4 * nrow), squeeze=False)
    for a, m in zip(axs.flat, metrics):
        z = np.full((len(v2), len(v1)), np.nan)
        for i, a1 in enumerate(v1):
            for j, a2 in enumerate(v2):
                sel = df[(df[k1] == a1) & (df[k2] == a2)][m].to_numpy(float)
                if np.isfinite(sel).any():
                    z[j, i] = np.nanmean(sel)
        im = a.imshow(z, origin="lower", aspect="auto", cmap="viridis")
        a.set_xticks(range(len(v1)), [f"{x:g}" if is_numeric([x]) else str(x) for x in v1], fontsize=7)
        a.set_yticks(range(len(v2)), [f"{x:g}" if is_numeric([x]) else str(x) for x in v2], fontsize=7)
        a.set_xlabel(k1, fontsize=7)
        a.set_ylabel(k2, fontsize=7)
        a.set_title(LABELS.get(m, m), fontsize=8)
        for i in range(len(v1)):
            for j in range(len(v2)):
                if np.isfinite(z[j, i]):
                    a.text(i, j, f"{z[j, i]:.3g}", ha="center", va="center", fontsize=6, color="w")
        fig.colorbar(im, ax=a, shrink=0.8)
    for a in list(axs.flat)[len(metrics):]:
        a.axis("off")
    fig.suptitle(f"{study.name}: grid {k1} x {k2} (mean over seeds)")
    return fig


def _lines_figure(df, study: StudyFile, keys: list[str], metrics: list[str]):
    oat = isinstance(study.design, OneAtATimeDesign)
    fig, axs = plt.subplots(len(metrics), len(keys), figsize=(2.8 * len(keys) + 1, 1.9 * len(metrics)),
                            squeeze=False)
    base = df[df["varied"] == "base"] if oat else None
    for c, k in enumerate(keys):
        sel = df[df["varied"].isin([k, "base"])] if oat else df
        xs_all = sel[k].tolist()
        numeric = is_numeric(xs_all)
        for r, m in enumerate(metrics):
            a = axs[r, c]
            groups: dict = {}
            for x, y in zip(xs_all, sel[m].to_numpy(float)):
                groups.setdefault(x, []).append(y)
            xs = sorted(groups, key=lambda v: float(v) if numeric else str(v))
            mean = [np.nanmean(groups[x]) if np.isfinite(groups[x]).any() else np.nan for x in xs]
            sd = [np.nanstd(groups[x]) if np.isfinite(groups[x]).sum() > 1 else 0.0 for x in xs]
            xp = [float(x) for x in xs] if numeric else list(range(len(xs)))
            if isinstance(study.design, RandomDesign):
                a.plot([float(x) for x in xs_all], sel[m].to_numpy(float), "o", ms=3)
            else:
                a.errorbar(xp, mean, yerr=sd, fmt="o-", ms=3, lw=1, capsize=2)
            if oat and base is not None and len(base):
                bx = base[k].tolist()[0]
                by = np.nanmean(base[m].to_numpy(float)) if np.isfinite(base[m].to_numpy(float)).any() else np.nan
                a.plot([float(bx) if numeric else xs.index(bx) if bx in xs else 0], [by], "s", color="k", ms=5)
            if not numeric:
                a.set_xticks(xp, [str(x) for x in xs], fontsize=6)
            a.tick_params(labelsize=6)
            if r == len(metrics) - 1:
                a.set_xlabel(k, fontsize=7)
            if c == 0:
                a.set_ylabel(m, fontsize=7)
    fig.suptitle(f"{study.name}: each metric against each varied key"
                 + (" (black square: the base point)" if oat else ""), fontsize=9)
    return fig


def study_figure(df, study: StudyFile, keys: list[str]) -> bytes:
    """Each metric against each varied key (mean and spread over seeds); a heat map per metric for a 2-D grid."""
    # only metrics this study measured (a walk-only study has no pushes): no empty panels
    metrics = [m for m in PLOTTED if m in df and np.isfinite(df[m].to_numpy(float)).any()]
    if not keys:  # seeds only: the spread of every metric
        fig = _seeds_figure(df, study, metrics)
    elif isinstance(study.design, GridDesign) and len(keys) == 2:
        fig = _grid_figure(df, study, keys, metrics)
    else:
        fig = _lines_figure(df, study, keys, metrics)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return buf.getvalue()

"""The score D: how far our numbers are from the paper's Section 5 (issue 11).

D = sqrt(mean over the seven numbers of ln(ours / paper)^2), the seven of
``paper.SCORE_NUMBERS``: stepping period 0.387 s, omega 8.12 rad/s, with phase
resetting forward max 9.1 N and min 2.2 N, backward max |-2.4| N and min |-1.0| N
(magnitudes), and forward without phase resetting at phi = 1.1 rad: 3.9 N.

- Period and omega come from the walk (its last 20 steps and final omega), or, without a
  walk, from the sweep's warm-up (the gait the pushes fork from).
- The push numbers come from the sweep table: the largest and smallest tolerated magnitude
  over the phases; the no-reset value at 1.1 rad is interpolated (periodically, linearly)
  between the grid's phases when 1.1 is not on the grid.
- A tolerated force of 0 N (the robot fails the smallest push) is counted as ``floor_n``
  (the sweep's resolution) so that its term stays finite; a number that is missing (no sweep,
  a fall before the gait converged) leaves its term out: ``D`` is then over fewer numbers and
  ``complete`` is false.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from bipedcli.infra.files import read_text, regular
from bipedcli.settings.paper import SCORE_NUMBERS

KEYS = tuple(n.key for n in SCORE_NUMBERS)
PAPER = {n.key: abs(n.value) for n in SCORE_NUMBERS}
NO_RESET_PHASE_RAD = SCORE_NUMBERS[-1].at_phase_rad[0]  # 1.1
#: a short name for each number (table columns, plots)
SHORT = {"step_period_s": "period", "omega_rad_s": "omega", "fwd_reset_max_n": "fwd max", "fwd_reset_min_n": "fwd min",
         "bwd_reset_max_n": "bwd max", "bwd_reset_min_n": "bwd min", "fwd_no_reset_at_1.1_n": "no-reset fwd @1.1"}


def _num(x) -> float | None:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def force_at_phase(phase_rad, force_n, phase: float) -> float | None:
    """The tolerated force at ``phase``, linear between the grid's phases, periodic over 2 pi."""

    ph = np.asarray(phase_rad, dtype=float)
    f = np.abs(np.asarray(force_n, dtype=float))
    if ph.size == 0:
        return None
    order = np.argsort(ph)
    ph, f = ph[order], f[order]
    hit = np.isclose(ph, phase, atol=1e-9)
    if hit.any():
        return float(f[hit][0])
    return float(np.interp(phase, ph, f, period=2 * math.pi))


def sweep_numbers(df) -> dict[str, float | None]:
    """The five push numbers from a sweep table (columns phase_rad, direction, phase_reset, max_force_n)."""
    out: dict[str, float | None] = {k: None for k in KEYS[2:]}
    if df is None or len(df) == 0:
        return out

    def sel(direction, reset):
        s = df[(df["direction"] == direction) & (df["phase_reset"] == reset)]
        return s["phase_rad"].to_numpy(float), s["max_force_n"].abs().to_numpy(float)

    ph, f = sel("forward", True)
    if f.size:
        out["fwd_reset_max_n"], out["fwd_reset_min_n"] = float(f.max()), float(f.min())
    ph, f = sel("backward", True)
    if f.size:
        out["bwd_reset_max_n"], out["bwd_reset_min_n"] = float(f.max()), float(f.min())
    ph, f = sel("forward", False)
    if f.size:
        out["fwd_no_reset_at_1.1_n"] = force_at_phase(ph, f, NO_RESET_PHASE_RAD)
    return out


def numbers(walk: dict | None = None, sweep_df=None, warmup: dict | None = None) -> dict[str, float | None]:
    """Our seven numbers: period and omega from the walk summary (else the sweep's warm-up), pushes from the table."""
    out: dict[str, float | None] = {"step_period_s": None, "omega_rad_s": None}
    src = walk if walk else None
    if src is not None and not src.get("fell"):
        out["step_period_s"] = _num(src.get("step_period_s"))
        out["omega_rad_s"] = _num(src.get("omega_final_rad_s"))
    elif warmup:
        out["step_period_s"] = _num(warmup.get("step_period_s"))
        out["omega_rad_s"] = _num(warmup.get("omega_rad_s"))
    out.update(sweep_numbers(sweep_df))
    return out


def score(ours: dict, keys=KEYS, floor_n: float = 0.1) -> dict:
    """D over ``keys`` (default: all seven) and each term ln(ours / paper)."""
    terms: dict[str, float | None] = {}
    for k in keys:
        v = _num(ours.get(k))
        if v is None:
            terms[k] = None
            continue
        v = abs(v)
        if k.endswith("_n"):
            v = max(v, floor_n)
        terms[k] = math.log(v / PAPER[k]) if v > 0 else None
    have = [t for t in terms.values() if t is not None]
    d = math.sqrt(sum(t * t for t in have) / len(have)) if have else None
    return {"D": d, "terms": terms, "n_terms": len(have), "complete": len(have) == len(list(keys)),
            "ours": {k: _num(ours.get(k)) for k in keys}, "paper": {k: PAPER[k] for k in keys}}


def partial_warning(s: dict) -> str:
    """What a D over fewer than the seven numbers lacks, and how to get them."""
    missing = [SHORT.get(k, k) for k, t in s["terms"].items() if t is None]
    need = []
    if {"period", "omega"} & set(missing):
        need.append("a walk that does not fall (period, omega)")
    if set(missing) - {"period", "omega"}:
        need.append("a push sweep (the pushes)")
    return (f"D is over {s['n_terms']} of {len(s['terms'])} numbers only (missing: {', '.join(missing)}): not "
            f"comparable with a complete D; it needs {' and '.join(need)}")


def describe(s: dict) -> list[str]:
    """Lines for a summary printout: D, then each term with ours vs paper."""
    if s["D"] is None:
        return ["score    D n/a (no number to compare)"]
    part = "" if s["complete"] else f" (over {s['n_terms']} of {len(s['terms'])} numbers)"
    lines = [f"score    D = {s['D']:.3f}{part}: RMS of ln(ours / paper)"]
    if not s["complete"]:
        lines.append("warning  " + partial_warning(s))
    for k, t in s["terms"].items():
        o = s["ours"][k]
        lines.append(f"  {SHORT.get(k, k):<18} ours {'n/a' if o is None else f'{abs(o):.3f}':>7}  paper "
                     f"{s['paper'][k]:>6g}  ln ratio {'n/a' if t is None else f'{t:+.3f}'}")
    return lines


def results_score(results, cfg=None) -> dict | None:
    """The score of a reproduce folder: period and omega from ``walk_K<K>`` (K = the config's adaptation gain,
    else 0.5), the pushes from ``sweep/sweep.parquet``; None when neither is there."""


    results = Path(results)
    k = cfg.cpg.adaptation_gain if cfg is not None else 0.5
    walk = df = warm = None
    try:
        walk = json.loads(read_text(results / f"walk_K{k:g}" / "summary.json"))
    except (OSError, ValueError):
        pass
    try:
        df = pd.read_parquet(regular(results / "sweep" / "sweep.parquet"))
        warm = json.loads(read_text(results / "sweep" / "summary.json")).get("warmup")
    except (OSError, ValueError):
        pass
    if walk is None and df is None:
        return None
    floor = cfg.sweep.resolution_n if cfg is not None else 0.1
    return score(numbers(walk, df, warm), floor_n=floor)

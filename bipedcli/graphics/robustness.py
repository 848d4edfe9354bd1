"""The robustness grid (``biped robustness``): one row per condition, one column per seed; green = passed,
red = fell (the fall's time written in the cell), orange = walked but failed its check (not over the seesaw,
not at rest, period or omega off)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from bipedcli.graphics.plots import plt, to_png

GREEN, RED, ORANGE, GREY = "#3a9d4b", "#d23b3b", "#f0a23a", "#dddddd"


def robustness_figure(df: pd.DataFrame, title: str = "") -> bytes:
    """``df``: robustness.parquet's rows (condition, seed, walked, fall_time_s, check)."""
    conds = list(dict.fromkeys(df["condition"])) if len(df) else []
    seeds = sorted(set(int(s) for s in df["seed"])) if len(df) else []
    fig, ax = plt.subplots(figsize=(1.6 + 0.5 * max(len(seeds), 1), 0.8 + 0.32 * max(len(conds), 1)))
    rgb = np.full((max(len(conds), 1), max(len(seeds), 1)), GREY, dtype=object)
    for r in df.itertuples(index=False):
        i, j = conds.index(r.condition), seeds.index(int(r.seed))
        rgb[i, j] = GREEN if r.check == "passed" else RED if not r.walked else ORANGE
        if not r.walked and r.fall_time_s is not None and np.isfinite(r.fall_time_s):
            ax.text(j, i, f"{r.fall_time_s:.1f}", ha="center", va="center", fontsize=6.5, color="white")
    for i in range(rgb.shape[0]):
        for j in range(rgb.shape[1]):
            ax.add_patch(plt.Rectangle((j - 0.45, i - 0.42), 0.9, 0.84, color=rgb[i, j], lw=0))
    ax.set_xlim(-0.5, rgb.shape[1] - 0.5)
    ax.set_ylim(rgb.shape[0] - 0.5, -0.5)
    ax.set_xticks(range(len(seeds)), [str(s) for s in seeds], fontsize=7)
    ax.set_yticks(range(len(conds)), conds, fontsize=7)
    ax.set_xlabel("seed")
    for side in ("top", "right", "left", "bottom"):
        ax.spines[side].set_visible(False)
    ax.tick_params(length=0)
    n = len(df)
    passed = int((df["check"] == "passed").sum()) if n else 0
    ax.set_title((title + ": " if title else "") + f"{passed} of {n} passed (green); red: fell at t s; "
                 "orange: walked, check failed", fontsize=8)
    return to_png(fig)

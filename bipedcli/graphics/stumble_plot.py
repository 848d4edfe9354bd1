"""The stumble's figure: tolerated stumble force against reference phase, with and without phase resetting,
beside the push curves when a push sweep is given."""

from __future__ import annotations

import numpy as np

from bipedcli.graphics.plots import plt, push_curves, to_png


def stumble_curves(ax, df, body_weight_n: float | None = None) -> None:
    """|largest tolerated stumble force| against phase on ``ax``; open circles: a larger force also survived;
    grey crosses: the caught foot was on the ground (no foot off it at that phase)."""
    for reset, ls in ((True, "-"), (False, "--")):
        sel = df[df["phase_reset"] == reset].sort_values("phase_rad")
        if not len(sel):
            continue
        mag = sel["max_force_n"].abs()
        ax.plot(sel["phase_rad"], mag, ls, color="tab:green", lw=1.5,
                label=f"stumble, {'with' if reset else 'without'} phase resetting")
        nm = ~sel["monotonic"].astype(bool)
        ax.plot(sel["phase_rad"][nm], mag[nm], "o", mfc="none", color="tab:green", ms=5)
        if "foot_in_air" in sel:
            down = ~sel["foot_in_air"].fillna(False).astype(bool)
            ax.plot(sel["phase_rad"][down], mag[down], "x", color="0.4", ms=6)
    ax.set_xlabel("reference phase at the stumble (rad)")
    ax.set_ylabel("largest tolerated stumble force (N, against the walk)")
    ax.set_xlim(0, 2 * np.pi)
    ax.set_ylim(bottom=0)
    if body_weight_n:
        ax.secondary_yaxis("right", functions=(lambda f: f / body_weight_n, lambda b: b * body_weight_n)).set_ylabel(
            "body weights")


def stumble_figure(df, push_df=None, body_weight_n: float | None = None, duration_s: float | None = None) -> bytes:
    """The stumble curves; with ``push_df``, the push curves in a panel beside them."""
    panels = 2 if push_df is not None else 1
    fig, axes = plt.subplots(1, panels, figsize=(6.5 * panels, 4.8), squeeze=False)
    if push_df is not None:
        push_curves(axes[0][0], push_df)
        axes[0][0].set_title("push (on the torso)")
        axes[0][0].legend(fontsize=6, ncol=2, loc="upper center", bbox_to_anchor=(0.5, -0.14))
    ax = axes[0][-1]
    stumble_curves(ax, df, body_weight_n)
    held = f" for {duration_s:g} s" if duration_s else ""
    ax.set_title(f"stumble: swing foot held back{held}; x: foot on the ground", fontsize=9)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14))
    fig.tight_layout()
    return to_png(fig)

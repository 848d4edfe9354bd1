"""The terrain study (the paper's Section 6): what the robot walks over, measured as a table.

A study whose design varies the ``terrain`` section (``biped study configs/studies/terrain.yaml``)
walks every terrain from every seed, with and without phase resetting; its folder then also
holds this module's outputs (``FILES``): ``terrain_table.json`` (the numbers), ``terrain_table.md``
(the table) and ``terrain.png`` (the figure), and the report shows them as "Terrain (Section 6)".

A condition is phase resetting on or off plus every other non-terrain key the design varies
(``condition_of``): walks of one condition differ only in their terrain and seed. A walk "walked" a
terrain when it did not fall and, where there is a feature, got over it (``crossed_feature``,
``bipedcli.robot.terrain.TerrainSummary``); a walk still going when it ended short of that is counted
apart ("not over it in time": make ``sim.duration_s`` longer). A terrain counts as walked under a
condition by the seeds that walk flat ground (default surface) under that condition: a seed that
falls on flat ground too says nothing about the terrain (it is left out, and named); a study
without flat default ground counts every seed. Features on another surface are tabled apart. The
slope and step limits are the largest values walked by all those seeds with every smaller value
walked too (the first failure ends the search, as a user walking up ever steeper ramps would find).
"""

from __future__ import annotations

import io
import json

import numpy as np

from bipedcli.graphics.plots import outside_legend
from bipedcli.settings.config import flatten

FILES = ("terrain_table.md", "terrain_table.json", "terrain.png")
SURFACES = ("default", "carpet", "cork", "metal")


def is_terrain_study(keys: list[str]) -> bool:
    """Does a study with these design keys vary the ground?"""
    return any(k == "terrain" or k.startswith("terrain.") for k in keys)


def condition_of(cfg, values: dict | None = None) -> str:
    """The condition a walk belongs to: phase resetting on or off (with adaptation as the sweep's "without":
    both off) and every other non-terrain key the design sets at its point (``values``), e.g.
    "with phase resetting, cpg.hip_offset_rad=0.4". Walks of one condition differ only in terrain and seed."""

    c = cfg.cpg
    if c.phase_reset:
        label = "with phase resetting" + ("" if c.adaptation else " (adaptation off)")
    else:
        label = "without phase resetting" + (" (adaptation on)" if c.adaptation else "")
    others = {k: v for k, v in flatten(values or {}).items()
              if not (k == "terrain" or k.startswith("terrain.")) and k not in ("cpg.phase_reset", "cpg.adaptation")}
    return label + "".join(f", {k}={v}" for k, v in sorted(others.items()))


def _finite(x) -> float | None:
    return float(x) if isinstance(x, (int, float)) and not isinstance(x, bool) and np.isfinite(x) else None


def study_row(cfg, summary: dict, values: dict | None = None) -> dict:
    """One walk of the study (its config, summary.json and the design's values at its point) as a row."""
    t = cfg.terrain
    fell = summary.get("fell")
    return {"condition": condition_of(cfg, values), "kind": t.kind, "surface": t.surface, "slope_deg": t.slope_deg,
            "step_height_m": t.step_height_m,
            "rough": (f"{1000 * t.rough_rms_m:g} mm rms, {100 * t.rough_correlation_m:g} cm, seed {t.rough_seed}"
                      if t.kind == "rough" else None),
            "seed": cfg.seed, "fell": True if fell is None else bool(fell),  # no verdict is no success
            "fall_time_s": _finite(summary.get("fall_time_s")), "crossed_feature": summary.get("crossed_feature"),
            "step_period_s": _finite(summary.get("step_period_s"))}


def walked(r: dict) -> bool:
    """Not fallen, and over the feature where there is one."""
    return not r["fell"] and (r["crossed_feature"] is not False)


def _counts(g: list[dict]) -> dict:
    """walked / of, and of the rest: fell, or did not get over the feature within sim.duration_s."""
    fell = sum(bool(r["fell"]) for r in g)
    short = sum(not r["fell"] and r["crossed_feature"] is False for r in g)
    return {"walked": len(g) - fell - short, "of": len(g), "fell": fell, "not_over": short}


def _limits(counts: dict[float, dict]) -> dict:
    """The largest value up (> 0) and down (< 0) walked by every seed, every smaller one walked too."""
    values = sorted(counts)
    ok = {v for v, d in counts.items() if d["of"] and d["walked"] == d["of"]}
    lim: dict = {}
    for name, seq in (("up", [v for v in values if v > 0]), ("down", sorted((v for v in values if v < 0), reverse=True))):
        best = 0.0
        for v in seq:
            if v not in ok:
                break
            best = v
        lim[name] = best
        lim[f"{name}_tried_to"] = seq[-1] if seq else None
    return lim


def _features(rs: list[dict]) -> dict:
    """The seesaw, slopes, steps and rough ground among ``rs`` (one condition, one surface, counted seeds)."""
    def of(kind, key):
        vals = sorted({r[key] for r in rs if r["kind"] == kind})
        return {v: _counts([r for r in rs if r["kind"] == kind and r[key] == v]) for v in vals}

    seesaw = [r for r in rs if r["kind"] == "seesaw"]
    out = {"seesaw": _counts(seesaw) if seesaw else None, "slopes": of("slope", "slope_deg"),
           "steps": of("step", "step_height_m"), "rough": of("rough", "rough")}
    out["slope_limits"], out["step_limits"] = _limits(out["slopes"]), _limits(out["steps"])
    return out


def _condition(rs: list[dict]) -> dict:
    flat = {r["seed"]: r for r in rs if r["kind"] == "flat" and r["surface"] == "default"}
    good = sorted(s for s, r in flat.items() if walked(r))
    bad = sorted(s for s in flat if s not in good)
    if not flat:  # the study walks no flat default ground: every seed counts
        good = sorted({r["seed"] for r in rs})
    counted = [r for r in rs if r["seed"] in good]
    res: dict = {"seeds_walking_flat": good, "seeds_falling_on_flat": bad, "flat_ground_walked": bool(flat),
                 "surfaces": {}}

    def period(g):
        p = [r["step_period_s"] for r in g if walked(r) and r["step_period_s"] is not None]
        return float(np.mean(p)) if p else None

    base = period(list(flat.values()))
    for surf in SURFACES:
        g = [r for r in (rs if surf == "default" else counted) if r["kind"] == "flat" and r["surface"] == surf]
        per = period(g)
        res["surfaces"][surf] = dict(_counts(g), step_period_s=per,
                                     period_change_pct=None if per is None or not base else 100 * (per / base - 1))
    res.update(_features([r for r in counted if r["surface"] == "default"]))
    others = {surf: _features([r for r in counted if r["surface"] == surf]) for surf in SURFACES[1:]
              if any(r["surface"] == surf and r["kind"] != "flat" for r in counted)}
    if others:
        res["other_surfaces"] = others
    if not good:  # nothing to measure a limit with
        for f in [res, *others.values()]:
            f["slope_limits"] = f["step_limits"] = None
    return res


def _limit_text(d: dict, way: str, scale: float, unit: str) -> str:
    if d[f"{way}_tried_to"] is None:
        return f"{way}: not tried"
    return f"{way} {scale * d[way]:g} {unit} (tried to {scale * d[f'{way}_tried_to']:g})"


def _limits_text(f: dict) -> str:
    sl, st = f["slope_limits"], f["step_limits"]
    if sl is None or st is None:
        return "no seed walks flat ground under this condition: no limits"
    return (f"Largest slope walked: {_limit_text(sl, 'up', 1, 'deg')}, {_limit_text(sl, 'down', 1, 'deg')}; largest "
            f"step walked: {_limit_text(st, 'up', 1000, 'mm')}, {_limit_text(st, 'down', 1000, 'mm')}.")


def limits_line(res: dict) -> str:
    """One condition's slope and step limits (the default surface, then any other the study walked features on)."""
    extra = "".join(f" On {surf}: {_limits_text(f)}" for surf, f in (res.get("other_surfaces") or {}).items()
                    if f["slopes"] or f["steps"])
    return _limits_text(res) + extra


def headline(out: dict) -> dict:
    """What summary.json and the command's last lines say of a terrain study: per condition the limits and the seesaw."""
    return {label: {"limits": limits_line(r), "slope_limits": r["slope_limits"], "step_limits": r["step_limits"],
                    "seesaw": r["seesaw"], "seeds_falling_on_flat": r["seeds_falling_on_flat"]}
            for label, r in out["conditions"].items()}


def _cell(d: dict | None, what: str = "") -> str:
    if not d:
        return "-"
    text = f"{d['walked']}/{d['of']}{what}"
    return text + (f" ({d['not_over']} not over it in time)" if d.get("not_over") else "")


def _signed(values) -> list[float]:
    return sorted({float(v) for v in values}, key=lambda v: (v < 0, abs(v)))


def table_rows(out: dict) -> tuple[list[str], list[list[str]]]:
    """The table, the conditions side by side: header and rows of text cells (markdown and HTML alike)."""
    conds = list(out["conditions"].values())
    names = list(out["conditions"])
    header = ["terrain"] + [f"{n}: {c}" for n in names for c in ("walked", "step period (s)", "period change")]

    def surf_cells(res, s):
        d = res["surfaces"][s]
        return [_cell(d), "-" if d["step_period_s"] is None else f"{d['step_period_s']:.4f}",
                "-" if d["period_change_pct"] is None else f"{d['period_change_pct']:+.2f} %"]

    rows = [[f"flat, {s}"] + sum((surf_cells(r, s) for r in conds), []) for s in SURFACES
            if any(r["surfaces"][s]["of"] for r in conds)]

    def feature_rows(fs: list[dict | None], suffix: str):
        fs = [f or {"seesaw": None, "slopes": {}, "steps": {}, "rough": {}} for f in fs]
        if any(f["seesaw"] for f in fs):
            rows.append([f"seesaw (plate on a pivot){suffix}"] + sum(([_cell(f["seesaw"], " crossed"), "", ""]
                                                                      for f in fs), []))
        for store, label, scale, unit in (("slopes", "slope", 1, "deg"), ("steps", "step", 1000, "mm")):
            for v in _signed(k for f in fs for k in f[store]):
                cells = []
                for f in fs:
                    cells += [_cell({float(k): x for k, x in f[store].items()}.get(v)), "", ""]  # text keys from JSON
                rows.append([f"{label} {scale * v:+g} {unit}{suffix}"] + cells)
        for lab in sorted({k for f in fs for k in f["rough"]}):
            rows.append([f"{lab}{suffix}"] + sum(([_cell(f["rough"].get(lab)), "", ""] for f in fs), []))

    feature_rows(conds, "")
    for surf in SURFACES[1:]:
        if any(surf in (r.get("other_surfaces") or {}) for r in conds):
            feature_rows([(r.get("other_surfaces") or {}).get(surf) for r in conds], f" ({surf})")
    return header, rows


def terrain_table(rows: list[dict]) -> tuple[dict, str]:
    """The study's results (JSON-able) and its table (markdown); conditions in the order they first appear."""
    out: dict = {"conditions": {}}
    for label in dict.fromkeys(r["condition"] for r in rows):
        out["conditions"][label] = _condition([r for r in rows if r["condition"] == label])
    lines = []
    for label, res in out["conditions"].items():
        bad = res["seeds_falling_on_flat"]
        seeds = "seeds walking flat ground" if res["flat_ground_walked"] else "seeds (no walk on flat default ground)"
        lines += [f"{label}: {seeds} {res['seeds_walking_flat']}"
                  + (f"; falling on flat ground too (left out): {bad}" if bad else "") + ". " + limits_line(res)]
    header, body = table_rows(out)
    lines += ["", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in body]
    return out, "\n".join(lines)


def terrain_figure(out: dict) -> bytes:
    """Share of seeds walked against slope and step height (each condition, default surface), and the step
    period on each surface."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 3, figsize=(13, 3.6))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    conds = list(out["conditions"].items())
    for ax, store, scale, xlabel in ((axs[0], "slopes", 1, "slope (deg, + uphill)"),
                                     (axs[1], "steps", 1000, "step height (mm, + up)")):
        for k, (label, res) in enumerate(conds):
            items = sorted((float(v), d) for v, d in res[store].items())
            if items:
                ax.plot([scale * v for v, _ in items], [d["walked"] / d["of"] if d["of"] else np.nan for _, d in items],
                        "o-", ms=3, color=colours[k % len(colours)], label=label)
        ax.axvline(0, color="0.6", lw=0.6)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("share of seeds walked")
        ax.set_ylim(-0.05, 1.05)
        if ax.get_legend_handles_labels()[0]:
            outside_legend(ax)
    width = 0.8 / max(len(conds), 1)
    for k, (label, res) in enumerate(conds):
        per = [res["surfaces"][s]["step_period_s"] or np.nan for s in SURFACES]
        axs[2].bar(np.arange(len(SURFACES)) + (k - (len(conds) - 1) / 2) * width, per, width,
                   color=colours[k % len(colours)], label=label)
    axs[2].set_xticks(range(len(SURFACES)), SURFACES)
    axs[2].set_ylabel("step period (s)")
    finite = [r["surfaces"][s]["step_period_s"] for _, r in conds for s in SURFACES if r["surfaces"][s]["step_period_s"]]
    if finite:
        axs[2].set_ylim(0.9 * min(finite), 1.05 * max(finite))
    axs[0].set_title("slopes (a ramp, then level)", fontsize=9)
    axs[1].set_title("steps", fontsize=9)
    axs[2].set_title("flat ground: the surfaces", fontsize=9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()


def table_files(rows: list[dict]) -> tuple[dict[str, bytes], dict]:
    """``FILES`` as bytes, from the study's walks, and the results they hold."""
    res, md = terrain_table(rows)
    return {"terrain_table.md": (md + "\n").encode(),
            "terrain_table.json": (json.dumps(res, indent=1, allow_nan=False) + "\n").encode(),
            "terrain.png": terrain_figure(res)}, res

"""The terrain study (the paper's Section 6): what the robot walks over, measured as a table.

A study whose design varies the ``terrain`` section (``biped study configs/studies/terrain.yaml``)
walks every terrain from every seed, with and without phase resetting; its folder then also
holds this module's outputs (``FILES``): ``terrain_table.json`` (the numbers), ``terrain_table.md``
(the table) and ``terrain.png`` (the figure), and the report shows them as "Terrain (Section 6)".

A walk "walked" a terrain when it did not fall and, where there is a feature, got over it
(``crossed_feature``, ``bipedcli.terrain.feature_summary``). A terrain counts as walked under a
condition by the seeds that walk flat ground (default surface) under that condition: a seed that
falls on flat ground too says nothing about the terrain (it is left out, and named); a study without
flat ground counts every seed. The slope
and step limits are the largest values walked by all those seeds with every smaller value walked
too (the first failure ends the search, as a user walking up ever steeper ramps would find).
"""

from __future__ import annotations

import html
import io
import json
from pathlib import Path

import numpy as np

FILES = ("terrain_table.md", "terrain_table.json", "terrain.png")
SURFACES = ("default", "carpet", "cork", "metal")
CONDITIONS = ((True, "with phase resetting"), (False, "without phase resetting"))


def is_terrain_study(keys: list[str]) -> bool:
    """Does a study with these design keys vary the ground?"""
    return any(k == "terrain" or k.startswith("terrain.") for k in keys)


def study_row(cfg, summary: dict) -> dict:
    """One walk of the study (its config and summary.json) as a row of the table's input."""
    t = cfg.terrain
    return {"kind": t.kind, "surface": t.surface, "slope_deg": t.slope_deg, "step_height_m": t.step_height_m,
            "phase_reset": cfg.cpg.phase_reset, "seed": cfg.seed, "fell": bool(summary.get("fell")),
            "fall_time_s": summary.get("fall_time_s"), "crossed_feature": summary.get("crossed_feature"),
            "step_period_s": summary.get("step_period_s"), "omega_final_rad_s": summary.get("omega_final_rad_s")}


def walked(r: dict) -> bool:
    """Not fallen, and over the feature where there is one."""
    return not r["fell"] and (r["crossed_feature"] is not False)


def _condition(rs: list[dict]) -> dict:
    flat = {r["seed"]: r for r in rs if r["kind"] == "flat" and r["surface"] == "default"}
    good = sorted(s for s, r in flat.items() if walked(r))
    bad = sorted(s for s in flat if s not in good)
    if not flat:  # the study walks no flat ground: every seed counts
        good = sorted({r["seed"] for r in rs})

    def group(pred):
        g = [r for r in rs if pred(r) and r["seed"] in good]
        return g, sum(walked(r) for r in g)

    res: dict = {"seeds_walking_flat": good, "seeds_falling_on_flat": bad, "flat_ground_walked": bool(flat),
                 "surfaces": {}, "slopes": {}, "steps": {}}
    base = np.nanmean([flat[s]["step_period_s"] or np.nan for s in good if s in flat]) if flat and good else np.nan
    for surf in SURFACES:
        g, n = group(lambda r, s=surf: r["kind"] == "flat" and r["surface"] == s)
        per = np.nanmean([r["step_period_s"] or np.nan for r in g if walked(r)]) if n else np.nan
        res["surfaces"][surf] = {"walked": n, "of": len(g), "step_period_s": None if np.isnan(per) else float(per),
                                 "period_change_pct": None if np.isnan(per) or np.isnan(base)
                                 else float(100 * (per / base - 1))}
    g, n = group(lambda r: r["kind"] == "seesaw")
    res["seesaw"] = {"crossed": n, "of": len(g), "failed_seeds": sorted(r["seed"] for r in g if not walked(r))}
    for kind, key, store in (("slope", "slope_deg", "slopes"), ("step", "step_height_m", "steps")):
        values = sorted({r[key] for r in rs if r["kind"] == kind})
        for v in values:
            g, n = group(lambda r, v=v: r["kind"] == kind and r[key] == v)
            res[store][v] = {"walked": n, "of": len(g)}
        ok = {v for v, d in res[store].items() if d["of"] and d["walked"] == d["of"]}
        lim = {}
        for name, seq in (("up", [v for v in values if v > 0]), ("down", sorted((v for v in values if v < 0),
                                                                               reverse=True))):
            best = 0.0
            for v in seq:
                if v not in ok:
                    break
                best = v
            lim[name] = best
            lim[f"{name}_tried_to"] = seq[-1] if seq else None
        res[f"{kind}_limits"] = lim
    return res


def _limit_text(d: dict, way: str, scale: float, unit: str) -> str:
    if d[f"{way}_tried_to"] is None:
        return f"{way}: not tried"
    return f"{way} {scale * d[way]:g} {unit} (tried to {scale * d[f'{way}_tried_to']:g})"


def limits_line(res: dict) -> str:
    sl, st = res["slope_limits"], res["step_limits"]
    return (f"Largest slope walked: {_limit_text(sl, 'up', 1, 'deg')}, {_limit_text(sl, 'down', 1, 'deg')}; largest "
            f"step walked: {_limit_text(st, 'up', 1000, 'mm')}, {_limit_text(st, 'down', 1000, 'mm')}.")


def table_rows(out: dict) -> tuple[list[str], list[list[str]]]:
    """The table, both conditions side by side: header and rows of text cells (markdown and HTML alike)."""
    conds = list(out["conditions"].values())
    names = list(out["conditions"])
    header = ["terrain"] + [f"{n}: {c}" for n in names for c in ("walked", "step period (s)", "period change")]

    def surf_cells(res, s):
        d = res["surfaces"][s]
        return [f"{d['walked']}/{d['of']}", "-" if d["step_period_s"] is None else f"{d['step_period_s']:.4f}",
                "-" if d["period_change_pct"] is None else f"{d['period_change_pct']:+.2f} %"]

    rows = [[f"flat, {s}"] + sum((surf_cells(r, s) for r in conds), []) for s in SURFACES
            if any(r["surfaces"][s]["of"] for r in conds)]
    if any(r["seesaw"]["of"] for r in conds):
        rows.append(["seesaw (plate on a pivot)"] + sum(([f"{r['seesaw']['crossed']}/{r['seesaw']['of']} crossed", "",
                                                          ""] for r in conds), []))
    for store, label, scale, unit in (("slopes", "slope", 1, "deg"), ("steps", "step", 1000, "mm")):
        values = sorted({float(v) for r in conds for v in r[store]}, key=lambda v: (v < 0, abs(v)))
        for v in values:
            cells = []
            for r in conds:
                d = {float(k): x for k, x in r[store].items()}.get(v)  # keys are text once read from JSON
                cells += [f"{d['walked']}/{d['of']}" if d else "-", "", ""]
            rows.append([f"{label} {scale * v:+g} {unit}"] + cells)
    return header, rows


def terrain_table(rows: list[dict]) -> tuple[dict, str]:
    """The study's results (JSON-able) and its table (markdown)."""
    out: dict = {"conditions": {}}
    for cond, label in CONDITIONS:
        rs = [r for r in rows if r["phase_reset"] == cond]
        if rs:
            out["conditions"][label] = _condition(rs)
    lines = []
    for label, res in out["conditions"].items():
        bad = res["seeds_falling_on_flat"]
        seeds = "seeds walking flat ground" if res["flat_ground_walked"] else "seeds (no flat-ground walk to compare)"
        lines += [f"{label}: {seeds} {res['seeds_walking_flat']}"
                  + (f"; falling on flat ground too (left out): {bad}" if bad else "") + ". " + limits_line(res)]
    header, body = table_rows(out)
    lines += ["", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in body]
    return out, "\n".join(lines)


def terrain_figure(out: dict) -> bytes:
    """Share of seeds walked against slope and step height (with and without resetting), and the step period
    on each surface."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 3, figsize=(13, 3.6))
    colours = {"with phase resetting": "tab:blue", "without phase resetting": "tab:red"}
    for ax, store, scale, xlabel in ((axs[0], "slopes", 1, "slope (deg, + uphill)"),
                                     (axs[1], "steps", 1000, "step height (mm, + up)")):
        for label, res in out["conditions"].items():
            items = sorted((float(v), d) for v, d in res[store].items())
            if not items:
                continue
            x = [scale * v for v, _ in items]
            y = [d["walked"] / d["of"] if d["of"] else np.nan for _, d in items]
            ax.plot(x, y, "o-", ms=3, color=colours.get(label), label=label)
        ax.axvline(0, color="0.6", lw=0.6)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("share of seeds walked")
        ax.set_ylim(-0.05, 1.05)
    axs[0].legend(fontsize=7, loc="lower left")
    width = 0.38
    for k, (label, res) in enumerate(out["conditions"].items()):
        per = [res["surfaces"][s]["step_period_s"] or np.nan for s in SURFACES]
        axs[2].bar(np.arange(len(SURFACES)) + (k - 0.5) * width, per, width, color=colours.get(label), label=label)
    axs[2].set_xticks(range(len(SURFACES)), SURFACES)
    axs[2].set_ylabel("step period (s)")
    finite = [res["surfaces"][s]["step_period_s"] for res in out["conditions"].values() for s in SURFACES
              if res["surfaces"][s]["step_period_s"]]
    if finite:
        axs[2].set_ylim(0.9 * min(finite), 1.05 * max(finite))
    axs[0].set_title("slopes (a ramp, then level)", fontsize=9)
    axs[1].set_title("steps", fontsize=9)
    axs[2].set_title("flat ground: the surfaces", fontsize=9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return buf.getvalue()


def table_files(rows: list[dict]) -> dict[str, bytes]:
    """``FILES`` as bytes, from the study's walks."""
    res, md = terrain_table(rows)
    return {"terrain_table.md": (md + "\n").encode(),
            "terrain_table.json": (json.dumps(res, indent=1, default=str) + "\n").encode(),
            "terrain.png": terrain_figure(res)}


def report_section(results_dir: Path) -> tuple[str, dict[str, bytes]]:
    """HTML of "Terrain (Section 6)" and its figures (name -> PNG) for every terrain study under ``results_dir``;
    empty without one."""
    from .study import find_results

    parts, figs = [], {}
    for folder in find_results(results_dir, "terrain_table.json"):
        rel = folder.relative_to(results_dir).as_posix() or "."
        try:
            res = json.loads((folder / "terrain_table.json").read_text())
            summ = json.loads((folder / "summary.json").read_text())
            png = (folder / "terrain.png").read_bytes()
        except (OSError, ValueError) as exc:
            parts.append(f"<p>terrain study {html.escape(rel)}: unreadable ({html.escape(str(exc))}), skipped</p>")
            continue
        try:
            header, body = table_rows(res)
            limits = [(label, limits_line(r), r.get("seeds_falling_on_flat")) for label, r in res["conditions"].items()]
            seeds = summ.get("seeds") or []
        except (AttributeError, KeyError, TypeError, ValueError):
            parts.append(f"<p>terrain study {html.escape(rel)}: not a terrain table, skipped</p>")
            continue
        name = "terrain_" + (rel.replace("/", "_").strip(".") or "study") + ".png"
        figs[name] = png
        parts.append(
            f"<h3>{html.escape(str(summ.get('study', rel)))} ({html.escape(rel)})</h3>"
            f"<p>{html.escape(str(summ.get('description', '')))}; seeds {html.escape(str(seeds))}. A terrain is walked "
            "when the walk does not fall and gets over its feature; each condition counts the seeds that walk flat "
            "ground under it. 'Without phase resetting': resetting and frequency adaptation off.</p>"
            + "".join(f"<p><b>{html.escape(label)}</b>: {html.escape(line)}"
                      + (f" Seeds falling on flat ground too (left out): {html.escape(str(bad))}." if bad else "")
                      + "</p>" for label, line, bad in limits)
            + f'<img src="{name}" style="max-width:100%">'
            + "<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header) + "</tr>"
            + "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in body)
            + "</table>")
    return "\n".join(parts), figs

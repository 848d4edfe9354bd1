"""The report's "What the silent assumptions do": every study and calibration under the results folder
(``biped study``, ``biped calibrate``), their tables and figures."""

from __future__ import annotations

import html
import io
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from bipedcli.experiments import score as sc
from bipedcli.experiments.score import KEYS, SHORT
from bipedcli.graphics.plots import plt
from bipedcli.infra.files import read_bytes, read_text, regular
from bipedcli.report.data import DAMAGED, Figure, ReportData, Section

#: a score key's column in study.parquet where the names differ (the walk's final omega)
STUDY_COLUMN = {"omega_rad_s": "omega_final_rad_s"}


def is_numeric(vals) -> bool:
    """Values that are all numbers (booleans are not)."""
    try:
        [float(v) for v in vals]
        return not any(isinstance(v, bool) for v in vals)
    except (TypeError, ValueError):
        return False


def find_results(results_dir: Path, name: str) -> list[Path]:
    """Folders under ``results_dir`` holding ``name`` (study.parquet / calibration.parquet), hidden ones skipped."""
    out = []
    for p in sorted(Path(results_dir).rglob(name)):
        rel = p.relative_to(results_dir)
        if any(part.startswith(".") for part in rel.parts):
            continue
        if (p.parent.parent / "robustness.parquet").exists():  # a robustness run's walks: its own section
            continue
        out.append(p.parent)
    return out


def assumptions_figure(df, keys: list[str]) -> bytes:
    """For each paper number: a bar chart of ln(value / base value) at the lowest and highest value of each key."""
    cols = [(STUDY_COLUMN.get(k, k), k) for k in KEYS]  # (the study table's column, the score's key)
    base = df[df["varied"] == "base"]
    fig, axs = plt.subplots(1, len(cols), figsize=(3.0 * len(cols), 0.35 * len(keys) * 2 + 1.8), sharey=True)
    for a, (col, key) in zip(axs, cols):
        b = abs(float(np.nanmean(base[col].to_numpy(float)))) if len(base) else np.nan
        y = np.arange(len(keys))
        lo_v, hi_v, labels = [], [], []
        for k in keys:
            sel = df[df["varied"] == k].sort_values(k)
            v = np.abs(sel[col].to_numpy(float))
            lo_v.append(np.log(v[0] / b) if v.size and b > 0 and v[0] > 0 else np.nan)
            hi_v.append(np.log(v[-1] / b) if v.size and b > 0 and v[-1] > 0 else np.nan)
            xs = sel[k].tolist()
            labels.append(f"{k.split('.')[-1]} {xs[0]:g}..{xs[-1]:g}" if xs and is_numeric(xs) else k)
        a.barh(y - 0.2, lo_v, 0.4, color="tab:blue", label="lowest value")
        a.barh(y + 0.2, hi_v, 0.4, color="tab:red", label="highest value")
        paper = sc.PAPER[key]
        if b > 0:
            a.axvline(math.log(paper / b), color="k", ls="--", lw=1, label="paper")
        a.axvline(0, color="0.5", lw=0.6)
        a.set_title(f"{sc.SHORT[key]} (base {b:.3g})", fontsize=8)
        a.set_yticks(y, labels, fontsize=7)
        a.tick_params(axis="x", labelsize=7)
        a.set_xlabel("ln(value / base)", fontsize=7)
    axs[0].legend(fontsize=6, loc="lower left")
    fig.suptitle("What the silent assumptions do: each paper number's change when one assumption moves "
                 "(dashed: where the paper's value is)", fontsize=9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return buf.getvalue()


def _study_html(folder: Path, results_dir: Path) -> tuple[str, dict[str, bytes]]:
    """One study's part of the section: its figures and its table (a damaged folder raises one of DAMAGED)."""
    figs: dict[str, bytes] = {}
    parts: list[str] = []
    df = pd.read_parquet(regular(folder / "study.parquet"))
    summ = json.loads(read_text(folder / "summary.json"))
    if not isinstance(summ, dict):
        raise TypeError("summary.json is not a JSON object")
    rel = folder.relative_to(results_dir).as_posix() or "."
    stem = rel.replace("/", "_").strip(".") or "study"
    name = f"study_{stem}.png"
    keys = summ.get("keys") or []
    if summ.get("design") == "one_at_a_time" and keys:
        figs[f"assumptions_{stem}.png"] = assumptions_figure(df, keys)
        parts.append(f"<h3>{html.escape(summ.get('study', rel))} ({html.escape(rel)}): one assumption at a time"
                     f"</h3><p>{html.escape(summ.get('description', ''))}. Bars: ln(value / base value) at the "
                     f"lowest and the highest value tried; the push numbers' phases are phi_ref.</p>"
                     f'<img src="assumptions_{stem}.png" style="max-width:100%">')
    if (folder / "study.png").is_file():
        figs[name] = read_bytes(folder / "study.png")
        parts.append(f"<h4>{html.escape(summ.get('study', rel))}: every metric against every key</h4>"
                     f'<img src="{name}" style="max-width:100%">')
    cols = [c for c in ["point", "varied", *keys, "seed", "fell", *(STUDY_COLUMN.get(k, k) for k in KEYS), "D"]
            if c in df]
    parts.append(df[cols].to_html(index=False, float_format=lambda x: f"{x:.3g}", na_rep="-", border=0))
    return "\n".join(parts), figs


def studies_html(results_dir: Path) -> tuple[str, dict[str, bytes]]:
    """HTML of the section "What the silent assumptions do" (without its heading) and its figures (name -> PNG bytes).

    Takes every study (a folder with study.parquet) and calibration (calibration.parquet)
    under ``results_dir``; the HTML refers to the figures by name (``<img src="NAME">``),
    the report embeds or writes them. Empty HTML when there is neither.
    """
    figs: dict[str, bytes] = {}
    parts: list[str] = []
    for folder in find_results(results_dir, "study.parquet"):
        if (folder / "terrain_table.json").is_file():
            continue  # a terrain study: the report's "Terrain (Section 6)" shows it (report.terrain)
        try:
            h, f = _study_html(folder, results_dir)
        except DAMAGED as exc:
            parts.append(f"<p>study {html.escape(str(folder))}: unreadable ({html.escape(type(exc).__name__)}), "
                         "skipped</p>")
            continue
        parts.append(h)
        figs.update(f)
    for folder in find_results(results_dir, "calibration.parquet"):
        try:
            h, f = calibration_html(folder, results_dir)
        except DAMAGED as exc:
            parts.append(f"<p>calibration {html.escape(str(folder))}: unreadable ({html.escape(str(exc))}), skipped</p>")
            continue
        parts.append(h)
        figs.update(f)
    if not parts:
        return "", {}
    return "\n".join(parts), figs


def calibration_html(folder: Path, results_dir: Path) -> tuple[str, dict[str, bytes]]:
    """HTML of a calibration: the fitted vs held-out table with D before/after, and its convergence plot."""
    s = json.loads(read_text(Path(folder) / "calibration.json"))
    rel = Path(folder).relative_to(results_dir).as_posix() or "."
    stem = rel.replace("/", "_").strip(".") or "calibration"
    figs = {}
    if (Path(folder) / "convergence.png").is_file():
        figs[f"calibration_{stem}.png"] = read_bytes(Path(folder) / "convergence.png")
    sc_ = s["check"]["scores"]
    d, c = sc_["defaults"], sc_["calibrated"]
    def f(x):
        return "-" if x is None else f"{abs(x):.3g}"

    rows = "".join(f"<tr><td>{SHORT[k]}</td><td>{'fitted' if k in s['targets'] else 'held out'}</td>"
                   f"<td>{d['all']['paper'][k]:g}</td><td>{f(d['numbers'][k])}</td><td>{f(c['numbers'][k])}</td></tr>"
                   for k in KEYS)

    def dd(x):
        return "-" if x is None else f"{x['D']:.3f}" if x.get("D") is not None else "-"

    rows += (f"<tr><th colspan=3>D fitted</th><td>{dd(d['fitted'])}</td><td>{dd(c['fitted'])}</td></tr>"
             f"<tr><th colspan=3>D held out</th><td>{dd(d['held_out'])}</td><td>{dd(c['held_out'])}</td></tr>"
             f"<tr><th colspan=3>D all seven</th><td>{dd(d['all'])}</td><td>{dd(c['all'])}</td></tr>")
    best = ", ".join(f"{html.escape(k)} = {v:g}" for k, v in s["best"].items())
    w = s["check"]["seed_walks"]
    doc = (f"<h3>Calibration {html.escape(s['name'])} ({html.escape(rel)})</h3><p>{html.escape(s['description'])}. "
           f"Best: {best} after {s['evaluations']} evaluations; the calibrated config walked {w['duration_s']:g} s "
           f"from {w['walked']} of {w['of']} seeds. Numbers on the full push grid.</p>"
           f"<table><tr><th>number</th><th>role</th><th>paper</th><th>defaults</th><th>calibrated</th></tr>{rows}"
           f"</table>" + "".join(f'<img src="{n}" style="max-width:100%">' for n in figs))
    return doc, figs


def studies_section(data: ReportData) -> Section | None:
    """What the silent assumptions do: every study and calibration under the results folder (``biped study``,
    ``biped calibrate``), where there is one."""
    text, pngs = studies_html(data.root)
    if not text:
        return None
    return Section("What the silent assumptions do", text,
                   figures=[Figure(name, name, lambda png=png: png) for name, png in pngs.items()])

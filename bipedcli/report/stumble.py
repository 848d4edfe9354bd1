"""The report's stumble section (the paper's future work): every stumble sweep under the results folder
(``biped perturb stumble``), its curves beside the push's, with and without phase resetting in numbers."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from bipedcli.experiments.stumble_summary import comparison
from bipedcli.graphics.stumble_plot import stumble_figure
from bipedcli.infra.files import read_text, regular
from bipedcli.report.data import DAMAGED, Figure, ReportData, Section, Table, col
from bipedcli.report.html import esc
from bipedcli.report.studies import find_results

TITLE = "3b. Stumble (the paper's future work)"


@dataclass
class StumbleRow:
    condition: str = col("condition")
    min_n: float = col("smallest tolerated (N)", 2)
    min_bw: float = col("(body weights)", 3)
    mean_n: float = col("mean (N)", 2)
    mean_bw: float = col("(body weights)", 3)
    max_n: float = col("largest (N)", 2)
    in_air: str = col("foot in the air at")


def _rows(df: pd.DataFrame, bw: float) -> list[StumbleRow]:
    out = []
    for reset in (True, False):
        sel = df[df["phase_reset"] == reset]
        if not len(sel):
            continue
        mag = sel["max_force_n"].abs()
        air = sel["foot_in_air"].fillna(False).astype(bool).sum() if "foot_in_air" in sel else 0
        out.append(StumbleRow("with phase resetting" if reset else "without phase resetting", float(mag.min()),
                              float(mag.min() / bw), float(mag.mean()), float(mag.mean() / bw), float(mag.max()),
                              f"{int(air)} of {len(sel)} phases"))
    return out


def comparison_text(c: dict, bw: float) -> str:
    """The with/without-resetting comparison in numbers."""
    if not c:
        return "<p>Only one condition was swept: no comparison of with and without phase resetting.</p>"
    ratio = f" (ratio {c['ratio_of_means']:.2f})" if c.get("ratio_of_means") is not None else ""
    return (f"<p><b>With against without phase resetting:</b> the mean tolerated stumble is {c['mean_with_n']:.2f} N "
            f"({c['mean_with_n'] / bw:.3f} body weights) with resetting and {c['mean_without_n']:.2f} N "
            f"({c['mean_without_n'] / bw:.3f}) without{ratio}; the smallest {c['min_with_n']:.2f} N against "
            f"{c['min_without_n']:.2f} N. Resetting tolerates more at {c['phases_with_more']}, less at "
            f"{c['phases_with_less']} and the same (within {c.get('equal_within_n', 0):g} N) at {c['phases_equal']} "
            f"of {c['n_phases']} phases.</p>")


def _push_text(push_df: pd.DataFrame | None) -> str:
    if push_df is None:
        return "<p>No push sweep in these results: the push curves are not drawn beside.</p>"
    parts = []
    for d in ("forward", "backward"):
        for reset in (True, False):
            sel = push_df[(push_df["direction"] == d) & (push_df["phase_reset"] == reset)]
            if len(sel):
                parts.append(f"{d} {'with' if reset else 'without'} resetting {sel['max_force_n'].abs().mean():.2f} N")
    return f"<p>Beside it, the push on the torso (section 3), mean tolerated: {esc('; '.join(parts))}.</p>"


def stumble_section(data: ReportData) -> Section | None:
    """Each stumble sweep under the results folder; None (no section) without one."""
    folders = find_results(data.root, "stumble.parquet")
    if not folders:
        return None
    push = data.of_kind("sweep")
    push_df = push[0].got["df"] if push else None
    texts, figures = [], []
    tables = []
    for k, folder in enumerate(folders):
        rel = Path(folder).relative_to(data.root).as_posix() or "."
        try:
            s = json.loads(read_text(folder / "summary.json"))
            df = pd.read_parquet(regular(folder / "stumble.parquet"))
            bw = float(s["body_weight_n"])
            rows = _rows(df, bw)
            c = comparison(df, float(s.get("resolution_n") or 0.0))
            what, search = str(s.get("stumble", "")), str(s.get("search", ""))
        except DAMAGED as exc:
            data.results.skipped.append((rel, f"stumble sweep unreadable ({type(exc).__name__})"))
            continue
        except Exception as exc:  # noqa: BLE001  (pyarrow's errors on a damaged table)
            data.results.skipped.append((rel, f"stumble.parquet unreadable ({type(exc).__name__})"))
            continue
        name = "stumble.png" if k == 0 else f"stumble_{k + 1}.png"
        dur = (s.get("duration_s") if isinstance(s.get("duration_s"), (int, float)) else None)
        figures.append(Figure(name, "stumble tolerance beside the push",
                              lambda df=df, bw=bw, dur=dur: stumble_figure(df, push_df, bw, dur)))
        tables.append(Table(f"stumble-{k + 1}", rows, StumbleRow))
        texts.append(f"<h3>{esc(rel)}</h3><p>{esc(what)}; {esc(search)}. Survival: "
                     f"{esc(s.get('survival_definition'))}. The robot weighs {bw:.2f} N. {s.get('series')} series, "
                     f"{s.get('trials_total')} stumbles.</p>" + comparison_text(c, bw))
    if not texts:
        return None
    intro = ("<p>The paper names phase-dependent resetting against perturbations such as stumbling as future work "
             "and runs no stumble: here the swinging foot is held back for a moment (every <code>stumble.*</code> "
             "key is our assumption), at every reference phase of the push grid, with and without (the paper's, "
             "phase-independent) phase resetting.</p>")
    return Section(TITLE, intro + _push_text(push_df) + "".join(texts), tables=tables, figures=figures)

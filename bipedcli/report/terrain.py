"""The report's "Terrain (Section 6)": every terrain study under the results folder, its table and figure."""

from __future__ import annotations

import html
import json
from pathlib import Path

from bipedcli.experiments.terrain_table import limits_line, table_rows, terrain_figure
from bipedcli.infra.files import read_text
from bipedcli.report.data import Figure, ReportData, Section
from bipedcli.report.studies import find_results
from bipedcli.settings import paper


def terrain_html(results_dir: Path) -> tuple[str, dict[str, bytes], list[tuple[str, str]]]:
    """HTML of "Terrain (Section 6)", its figures (name -> PNG, drawn from each terrain_table.json) and the
    terrain studies skipped with the reason, for every terrain study under ``results_dir``; empty without one."""
    parts, figs, skipped = [], {}, []
    for folder in find_results(results_dir, "terrain_table.json"):
        rel = folder.relative_to(results_dir).as_posix() or "."
        try:
            res = json.loads(read_text(folder / "terrain_table.json"))
            summ = json.loads(read_text(folder / "summary.json"))
        except (OSError, ValueError) as exc:
            skipped.append((rel, f"terrain study unreadable ({exc})"))
            continue
        try:
            header, body = table_rows(res)
            limits = [(label, limits_line(r), r.get("seeds_falling_on_flat")) for label, r in res["conditions"].items()]
            png = terrain_figure(res)
            seeds = summ.get("seeds") or []
            title = summ.get("study") or rel
        except (AttributeError, KeyError, TypeError, ValueError):
            skipped.append((rel, "terrain_table.json is not a terrain table"))
            continue
        stem = "terrain_" + (rel.replace("/", "_").strip(".") or "study")
        name, k = f"{stem}.png", 2
        while name in figs:  # a/b and a_b
            name, k = f"{stem}_{k}.png", k + 1
        figs[name] = png
        parts.append(
            f"<h3>{html.escape(str(title))} ({html.escape(rel)})</h3>"
            f"<p>{html.escape(str(summ.get('description', '')))}; seeds {html.escape(str(seeds))}. A terrain is walked "
            "when the walk does not fall and gets over its feature ('not over it in time': still walking when the "
            "walk ended); each condition counts the seeds that walk flat ground under it. 'Without phase resetting': "
            "resetting and frequency adaptation off.</p>"
            + "".join(f"<p><b>{html.escape(label)}</b>: {html.escape(line)}"
                      + (f" Seeds falling on flat ground too (left out): {html.escape(str(bad))}." if bad else "")
                      + "</p>" for label, line, bad in limits)
            + f'<img src="{name}" style="max-width:100%">'
            + "<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header) + "</tr>"
            + "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in body)
            + "</table>")
    return "\n".join(parts), figs, skipped


def terrain_section(data: ReportData) -> Section | None:
    """Terrain (Section 6): every terrain study under the results folder (``biped study
    configs/studies/terrain.yaml``), where there is one."""
    text, pngs, skipped = terrain_html(data.root)
    data.results.skipped.extend(skipped)
    if not text:
        return None
    intro = (f"<p>The paper walked the real robot over carpet, a {1000 * paper.CORK_SHEET_THICKNESS_M:g} mm cork sheet "
             f"and a seesaw-like metal plate ({1000 * paper.SEESAW_PLATE_THICKNESS_M:g} mm, centre "
             f"{1000 * paper.SEESAW_CENTRE_HEIGHT_M:g} mm high), with phase resetting. Here every surface, the seesaw, "
             "slopes and steps are walked "
             "in simulation from several seeds, with and without phase resetting; the surfaces' friction and "
             "softness are our estimates (<code>bipedcli/robot/terrain.py</code>).</p>")
    return Section("Terrain (Section 6)", intro + text,
                   figures=[Figure(name, name, lambda png=png: png) for name, png in pngs.items()])

"""`biped report`: the paper's Section 5 beside ours, from finished outputs only (no simulation).

A results folder holds stage folders, found by what they contain:
a learn folder (weights.json + summary.json), walk folders (steps.parquet +
summary.json with n_steps; one per adaptation gain K for Fig. 5) and a sweep folder
(sweep.parquet). ``biped reproduce`` lays them out as learn/, walk_K0.2/,
walk_K0.5/, walk_K0.8/ and sweep/. The paper's numbers come from ``bipedcli.settings.paper``,
the assumptions from the config fields' metadata (``bipedcli.settings.assumptions``).

How a report is made: ``build(root)`` is ``discover`` -> ``collect`` -> ``figures`` -> ``render``.

- ``discover(root)`` (``report.data``) reads every stage folder once (``Results``; a damaged one is
  skipped with its reason, and the report is partial).
- ``collect(results)`` gives a ``ReportData``: the stages used (``Stage``: summary, config,
  provenance), the assumptions table, and one ``Section`` per function of ``SECTIONS``.
- ``figures(data)`` draws every section's figures (PNG bytes by file name; the drawing is
  in ``bipedcli.graphics.plots``).
- ``render(data, figs)`` writes the page: the paper-vs-ours table (every section's
  ``PaperRow``s, in order), then each section: its title, text, tables and figures
  (``report.html``). ``ReportData.to_json`` is report.json.

One module per section or group of sections: ``paper_sections`` (Section 5: demonstration,
walk, push test, Section 6's hardware settings), ``robustness``, ``terrain``, ``stability``, ``studies``,
``provenance``. To add a section:

1. write ``def my_section(data: ReportData) -> Section`` in a module of its own, returning its
   title, ``paper_rows`` (rows of the paper-vs-ours table), ``text`` (HTML, escape with
   ``html.esc``/``html.fmt``), ``tables`` (``Table(id, rows)``: rows are a dataclass whose fields
   carry ``col(header, digits)``; report.json gets them under "tables") and ``figures``
   (``Figure(file name, alt text, a function that returns PNG bytes)``), or
   ``Section(title, missing="no results (run ...)")`` without its inputs, or None to leave the
   page without it (an optional section); the text may place a figure itself with
   ``<img src="FILE NAME">`` (embedded there, not again below);
2. put it into ``SECTIONS`` where it belongs on the page, and its figure file names into
   ``data.REPORT_FILES`` (``figures`` refuses names not listed: the report stage removes the
   listed files of an older report);
3. if it reads a new kind of folder, either find its folders under ``data.root`` itself
   (as ``studies.studies_html`` does) or teach ``data._load`` to recognise it (a new kind) and
   ``discover`` where to file it in ``Results``; ``Results.missing`` lists only the stages
   without which the report is partial.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from bipedcli import __version__
from bipedcli.graphics.plots import figure_format, image_format
from bipedcli.report.data import (
    PaperRow,
    ReportData,
    Results,
    Section,
    Table,
    _assumed,
    _stages,
    discover,
    is_report_file,
)
from bipedcli.report.html import STYLE, esc, section_html, table_html
from bipedcli.report.paper_sections import (
    demo_section,
    experiment_section,
    sweep_section,
    walk_section,
)
from bipedcli.report.robustness import robustness_section
from bipedcli.report.provenance import assumptions_section, provenance_section
from bipedcli.report.score import score_section
from bipedcli.report.stability import stability_section
from bipedcli.report.studies import studies_section
from bipedcli.report.stumble import stumble_section
from bipedcli.report.terrain import terrain_section
from bipedcli.report.variants import variants_section
from bipedcli.settings import assumptions


def collect(res: Results) -> ReportData:
    """Everything the report shows, read from the discovered results (no figures drawn yet)."""
    stages = _stages(res)
    data = ReportData(res.root, res, stages, assumptions.rows({st.name: _assumed(st) for st in stages}))
    data.sections = [s for s in (make(data) for make in SECTIONS) if s is not None]
    return data

SECTIONS: list[Callable[[ReportData], Section | None]] = [score_section, demo_section, walk_section, sweep_section,
                                                    stumble_section, variants_section, robustness_section,
                                                    experiment_section, terrain_section, stability_section,
                                                    studies_section,
                                                    assumptions_section, provenance_section]


# --------------------------------------------------------------------------- figures
def figures(data: ReportData, fmt: str = "png") -> tuple[dict[str, bytes], dict[str, bytes]]:
    """Every section's figures, drawn: (the files by name, in ``fmt`` where the report draws them; the images the
    page embeds, by the figure's name). A PDF page cannot embed PDF: its images are drawn again as PNG. Figures
    copied from a stage's folder (the analyses', a study's) stay PNG, as their stage wrote them."""
    files, page = {}, {}
    for section in data.sections:
        for fig in section.figures:
            if not is_report_file(fig.name):
                raise ValueError(f"report figure {fig.name} is not in REPORT_FILES")
            with figure_format(fmt):
                made = fig.make()
            kind = image_format(made)  # a figure copied from a stage's folder stays PNG
            files[f"{fig.name.rsplit('.', 1)[0]}.{kind}"] = made
            page[fig.name] = fig.make() if kind == "pdf" else made
    return files, page


def render(data: ReportData, figs: dict[str, bytes]) -> str:
    """The self-contained report.html (figures embedded)."""
    missing = data.results.missing
    banner = f"<p class='missing'>Partial report, missing: {esc('; '.join(missing))}</p>\n" if missing else ""
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>bipedcli report: Nakanishi et al. (2004) reproduced</title>
<style>{STYLE}</style></head><body>
<h1>Learning from demonstration and adaptation of biped locomotion: reproduction report</h1>
<p>Nakanishi, Morimoto, Endo, Cheng, Schaal, Kawato (2004), Robotics and Autonomous Systems 47, 79-91,
reproduced by bipedcli {__version__} from the results in <code>{esc(data.root)}</code>.</p>
{_robot_line(data)}{banner}<h2>The paper's Section 5 beside ours</h2>
{table_html(Table("paper-vs-ours", data.paper_rows, PaperRow))}{''.join(section_html(s, figs) for s in data.sections)}
</body></html>
"""


def _robot_line(data: ReportData) -> str:
    """Which robot the results are of: its model file and that file's sha256 (from the stages' provenance)."""
    if not data.robots:
        return ""
    names = "; ".join(f"<code>{esc(name)}</code> (sha256 <code>{esc(sha[:16])}</code>)" for name, sha in data.robots)
    return f"<p class='robot'>Robot: {names}.</p>\n"


def build(root: Path, fmt: str = "png") -> tuple[str, dict[str, bytes], dict]:
    """The report's HTML, its figures (as ``fmt``: png, svg or pdf) by file name, and report.json's content."""
    data = collect(discover(root))
    files, page = figures(data, fmt)
    return render(data, page), files, data.to_json()

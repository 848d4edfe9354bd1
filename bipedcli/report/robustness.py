"""The report's "How robust is the gait": the robustness set's table (``biped robustness``: RESULTS/robustness, or
the results folder's sibling ``robustness`` where that command writes by default) and each boom variant's
(``biped variants``: RESULTS/variants/<variant>/robustness), conditions down, runs across."""

from __future__ import annotations

import json
from pathlib import Path

from bipedcli.infra.files import read_bytes, read_text
from bipedcli.report.data import DAMAGED, Figure, ReportData, Section
from bipedcli.report.html import esc
from bipedcli.report.variants import FOLDER as VARIANTS
from bipedcli.settings import paper
from bipedcli.settings.variants import NAMES

FOLDER = "robustness"


def _summary(folder: Path) -> dict | None:
    try:
        s = json.loads(read_text(folder / "summary.json"))
    except (OSError, ValueError):
        return None
    return s if isinstance(s, dict) and isinstance(s.get("conditions"), dict) else None


def find_runs(root: Path) -> list[tuple[str, Path, dict]]:
    """(label, folder, summary) of every robustness run the report shows, the config's own first."""
    runs, seen = [], set()
    for folder, label in ((root / FOLDER, "this config"), (root.parent / FOLDER, "results/robustness")):
        if folder.resolve() in seen or not (folder / "robustness.parquet").is_file():
            continue
        s = _summary(folder)
        if s is not None:
            seen.add(folder.resolve())
            runs.append((label if not s.get("config") else f"{label} ({Path(s['config']).name})", folder, s))
    vdir = root / VARIANTS
    if vdir.is_dir():
        for name in sorted((p.name for p in vdir.iterdir() if p.is_dir()), key=lambda n: (NAMES + [n]).index(n)):
            s = _summary(vdir / name / FOLDER)
            if s is not None:
                runs.append((f"variant {name}", vdir / name / FOLDER, s))
    return runs


def _cell(c: dict | None) -> str:
    if c is None:
        return "-"
    fall = f"; falls from {c['earliest_fall_s']:.1f} s" if c.get("earliest_fall_s") is not None else ""
    off = c.get("walked", c["passed"]) - c["passed"]
    return f"{c['passed']}/{c['of']}" + (f"; {off} walked but failed the check" if off > 0 else "") + fall


def _table(runs: list[tuple[str, Path, dict]]) -> str:
    conds = list(dict.fromkeys(n for _, _, s in runs for n in s["conditions"]))
    head = "".join(f"<th>{esc(label)}<br><small>seeds 1..{len(s.get('seeds') or [])}, {s.get('duration_s', 0):g} s"
                   f"</small></th>" for label, _, s in runs)
    body = "".join("<tr><td>" + esc(n) + "</td>" + "".join(f"<td>{esc(_cell(s['conditions'].get(n)))}</td>"
                                                            for _, _, s in runs) + "</tr>" for n in conds)
    frac = "".join(f"<td><b>{100 * (s.get('fraction_passed') or 0):.0f} %</b> "
                   f"({100 * (s.get('fraction_walked') or 0):.0f} % walked)</td>" for _, _, s in runs)
    worst = "".join(f"<td>{esc(s.get('worst_condition') or 'none')}</td>" for _, _, s in runs)
    return (f"<table id='robustness'><tr><th>condition</th>{head}</tr>{body}"
            f"<tr><td><b>passed</b></td>{frac}</tr><tr><td><b>worst condition</b></td>{worst}</tr></table>")


def robustness_section(data: ReportData) -> Section | None:
    """How robust is the gait: every robustness run found (optional: None without one)."""
    try:
        runs = find_runs(data.root)
    except DAMAGED as exc:
        data.results.skipped.append((FOLDER, f"unreadable ({exc})"))
        return None
    if not runs:
        return None
    skipped = sorted({f"{s['condition']}: {s['why']}" for _, _, r in runs for s in r.get("skipped") or []})
    text = ("<p>The paper's claim is that phase resetting makes walking robust. Each column walked the robustness "
            "set (<code>configs/robustness.yaml</code>: Fig. 5's gains from omega0 = "
            f"{paper.OMEGA0_RAD_S} rad/s, which must end within 3 % of {paper.STEP_PERIOD_S.value} s and "
            f"{paper.OMEGA_RAD_S.value} rad/s; the recordings at hand; the seesaw, which must be crossed; a "
            "stop, at rest at the end; the hardware settings; small changes of the model) from the seeds shown; a "
            "cell is passed/walks (walked, not fallen, and met the condition's check) and the earliest fall. "
            "Made by <code>biped robustness</code> and <code>biped "
            "variants</code> (the variants: a subset of seeds and shorter walks, see <code>biped variants -h</code>)."
            "</p>" + _table(runs))
    if skipped:
        text += "<p>Skipped: " + esc("; ".join(skipped)) + "</p>"
    figs = []
    grid = next((f / "robustness.png" for _, f, _ in runs if (f / "robustness.png").is_file()), None)
    if grid is not None:
        text += '<img src="robustness.png" alt="robustness grid: condition x seed">'
        figs.append(Figure("robustness.png", "robustness grid: condition x seed", lambda: read_bytes(grid)))
    return Section("How robust is the gait", text, figures=figs)

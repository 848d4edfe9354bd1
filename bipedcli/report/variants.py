"""The report's "Which robot the paper had": the boom variants of ``biped variants`` side by side (walks from how
many seeds, period, omega, D) with their push curves over the paper's points."""

from __future__ import annotations

import html
import json
from pathlib import Path

import pandas as pd

from bipedcli.graphics.plots import variants_figure
from bipedcli.infra.files import read_text, regular
from bipedcli.report.data import Figure, ReportData, Section
from bipedcli.report.html import fmt
from bipedcli.settings.variants import NAMES

FOLDER = "variants"  # under the results folder: what `biped variants` writes by default


def _read(folder: Path) -> tuple[list[dict], list[tuple[str, str]]]:
    """variant.json of each variant folder, in VARIANTS order, and the folders skipped with why."""
    found, skipped = [], []
    for d in sorted((p for p in folder.iterdir() if p.is_dir()), key=lambda p: (NAMES + [p.name]).index(p.name)):
        try:
            v = json.loads(read_text(d / "variant.json"))
            if not isinstance(v, dict) or not isinstance(v.get("score"), dict):
                raise ValueError("not a variant's summary")
        except (OSError, ValueError) as exc:
            skipped.append((f"{FOLDER}/{d.name}", f"variant.json unreadable ({exc})"))
            continue
        try:
            v["table"] = pd.read_parquet(regular(d / "sweep" / "sweep.parquet")) if v.get("sweep") else None
        except (OSError, ValueError) as exc:
            v["table"] = None
            skipped.append((f"{FOLDER}/{d.name}/sweep", f"sweep.parquet unreadable ({exc})"))
        found.append(v)
    return found, skipped


def _row(v: dict) -> str:
    s = v["score"]
    parts = "; ".join(v.get("parts_not_in_paper") or []) or "none"
    d = "n/a" if s.get("D") is None else f"{s['D']:.3f}" + ("" if s.get("complete") else f" ({s['n_terms']} of 7)")
    why = f" ({v['sweep_not_computed']})" if v.get("sweep_not_computed") else ""
    rob = v.get("robustness") or {}
    passed = f"{100 * rob['fraction_passed']:.0f} % of {rob.get('walks')}" if rob.get("fraction_passed") is not None \
        else "not run"
    cells = [v.get("variant"), parts, f"{v.get('walked')} of {v.get('of')}", fmt(v.get("step_period_s")),
             fmt(v.get("omega_final_rad_s")), d + why, passed, rob.get("worst_condition") or ("none" if rob else "")]
    return "<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in cells) + "</tr>"


def variants_section(data: ReportData) -> Section | None:
    """Which robot the paper had: RESULTS/variants (``biped variants``), where it is."""
    folder = data.root / FOLDER
    if not folder.is_dir():
        return None
    found, skipped = _read(folder)
    data.results.skipped.extend(skipped)
    if not found:
        return None
    quick = any(v.get("quick") for v in found)
    panels = [(f"{v['variant']}: D {'n/a' if v['score'].get('D') is None else format(v['score']['D'], '.3f')}",
               v["table"]) for v in found]
    text = ("<p>The paper's robot is \"constrained within the sagittal plane by a tether boom\"; it says nothing of a "
            "spring or a lock on the torso's pitch. Each variant below walked from seeds "
            f"{html.escape(str(found[0].get('seeds')))} (period and omega: the mean over the walks that did not "
            "fall) and took the push sweep from its own config" + (" (quick settings: 20 s walks, a 0.5 rad grid)"
                                                                   if quick else "") + ". "
            "D is the distance to the paper's seven numbers (0 = equal). The robustness columns: the share of the "
            "robustness set's walks that passed (quick settings, see \"How robust is the gait\") and the condition "
            "with the fewest passes. Made by <code>biped variants</code>.</p>"
            "<p>Which is the default, and why: the rule is the fewest parts the paper does not have, then the share "
            "of the robustness set walked, then D. The free boom has no such part, so it is the default; its silent "
            "parameters are the robustness search's point (<code>configs/studies/robust_search.yaml</code>: it walks "
            "more of the set than the point fitted to the push numbers, kept as <code>configs/push_fit.yaml</code>, "
            "at a larger D). No free-boom point found crosses the seesaw or walks the hardware settings (a stop comes "
            "to rest since the stop's last step, sim.stop_posture); the locked boom does, but its period is the "
            "oscillator's and resetting does not "
            "change what push it survives, and the lock is a part the paper does not have.</p>"
            "<table id='variants'><tr><th>variant</th><th>parts the paper does not have</th><th>walks (seeds)</th>"
            "<th>period (s)</th><th>omega (rad/s)</th><th>D</th><th>robustness set passed</th>"
            "<th>worst condition</th></tr>" + "".join(_row(v) for v in found) + "</table>"
            '<img src="variants.png" alt="push curves of the variants">')
    return Section("Which robot the paper had", text, figures=[Figure("variants.png", "push curves of the variants",
                                                                      lambda: variants_figure(panels))])

"""The report's "Distance to the paper": the score D and its seven terms, computed by the CLI's own code
(``experiments.score.results_score``), so the page and `biped reproduce` print the same D."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from bipedcli.experiments.score import KEYS, SHORT, results_score
from bipedcli.infra.errors import BipedError
from bipedcli.report.data import ReportData, Section, Table, col
from bipedcli.report.html import esc, fmt
from bipedcli.settings.config import load_config


@dataclass
class ScoreRow:
    number: str = col("number")
    paper: float = col("paper", 3)
    ours: float | None = col("ours", 3)
    term: float | None = col("ln(ours / paper)", 3)


def _config(root: Path):
    """The sweep's config (its push resolution is the floor of the score's push terms), else the walk's, else None."""
    for folder in ("sweep", "walk_K0.5"):
        path = Path(root) / folder / "config.yaml"
        if path.is_file():
            try:
                return load_config(path)
            except BipedError:
                continue
    return None


def score_section(data: ReportData) -> Section | None:
    """D = RMS of ln(ours / paper) over the seven numbers (period, omega, the five pushes), with every term."""
    s = results_score(data.root, _config(data.root))
    if s is None:
        return None
    rows = [ScoreRow(SHORT.get(k, k), s["paper"][k], None if s["ours"][k] is None else abs(s["ours"][k]),
                     s["terms"][k]) for k in KEYS]
    partial = "" if s["complete"] else (
        f"<p class='missing'>D over {s['n_terms']} of {len(KEYS)} numbers only: the missing ones have no result "
        "(a walk that fell, or no sweep); it is not comparable with a complete D.</p>")
    text = (f"<p>D = <b id='score-d'>{fmt(s['D'])}</b>: the root mean square of ln(ours / paper) over the paper's "
            f"seven Section 5 numbers (0 = the paper exactly; 0.1 is about 10% off on average). The same code gives "
            f"`biped reproduce`'s score line. Period and omega from walk_K0.5, the pushes from "
            f"{esc('sweep/sweep.parquet')} (a push below the sweep's resolution counts as that resolution).</p>"
            + partial)
    return Section("Distance to the paper: D", text, tables=[Table("score", rows, ScoreRow)])

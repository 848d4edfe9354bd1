"""The paper's numbers live in bipedcli/settings/paper.py only: the report, the plots and the tests read them there."""

import re
import tokenize
from pathlib import Path

from bipedcli.graphics import plots
from bipedcli.report import paper_sections
from bipedcli.settings import paper

PKG = Path(paper.__file__).parents[1]
#: modules that compare with the paper: they must take its numbers from bipedcli.settings.paper
READERS = tuple(sorted(str(p.relative_to(PKG)) for p in (PKG / "report").glob("*.py"))) + (
    "graphics/plots.py", "settings/assumptions.py")


def distinctive_numbers() -> set[str]:
    """The paper's result numbers (and their phases) as written, with at least two significant digits
    (0.1 or 2.0 are everywhere)."""
    out = set()
    for n in paper.SECTION_5_RESULTS + (paper.EXPERIMENT_STEP_PERIOD_S,):
        for x in (abs(n.value), *n.at_phase_rad):
            out.add(f"{x:g}")
    out |= {f"{x:g}" for x in (paper.OMEGA0_RAD_S, paper.EXPERIMENT_OMEGA0_RAD_S)}
    return {s for s in out if len(s.replace(".", "").strip("0")) >= 2}


def literals(path: Path):
    """(kind, text) of every number and string literal of a module."""
    with open(path, "rb") as fh:
        for tok in tokenize.tokenize(fh.readline):
            if tok.type in (tokenize.NUMBER, tokenize.STRING):
                yield tok.type, tok.string


def test_no_paper_number_is_written_outside_paper_py():
    numbers = distinctive_numbers()
    assert {"1.17", "0.855", "0.387", "8.12", "9.1", "2.2", "2.4", "3.9", "4.83", "5.71"} <= numbers
    pattern = re.compile(r"(?<![\d.])(" + "|".join(re.escape(n) for n in numbers) + r")(?![\d])")
    found = []
    for name in READERS:
        for kind, text in literals(PKG / name):
            if (kind == tokenize.NUMBER and f"{float(text):g}" in numbers) or (kind == tokenize.STRING and
                                                                              pattern.search(text)):
                found.append(f"{name}: {text[:60]}")
    assert not found, found


def test_the_push_numbers_cover_the_sweep_series():
    pushes = [n for numbers in paper.PUSH_NUMBERS.values() for n in numbers]
    assert set(pushes) == {n for n in paper.SCORE_NUMBERS if n.unit == "N"}
    assert all(n.at_phase_rad for n in pushes)
    for (condition, direction), numbers in paper.PUSH_NUMBERS.items():
        assert all((n.value > 0) == (direction == "forward") for n in numbers)
        assert condition in ("phase_reset", "no_phase_reset")
    # the figure's paper points are these numbers at their phases
    assert plots.PAPER_PUSH[("phase_reset", "backward")] == [
        (p, n.value) for n in (paper.BWD_RESET_MAX_N, paper.BWD_RESET_MIN_N) for p in n.at_phase_rad]


def test_every_section_5_number_has_a_row_in_the_report():
    rows = {n.key for n in paper.SECTION_5_RESULTS}
    assert len(rows) == len(paper.SECTION_5_RESULTS) == 9
    assert {n for n, _, _ in paper_sections.RESET_PUSHES} | {paper.FWD_NO_RESET_AT_1_1_N} == set(
        x for numbers in paper.PUSH_NUMBERS.values() for x in numbers)
    assert all(n.unit and n.where and n.what for n in paper.SECTION_5_RESULTS)

"""`biped report`: sections, figures and the paper-vs-ours table; missing inputs (`biped reproduce` in test_reproduce.py)."""

import json
import re
import shutil

import pytest
from typer.testing import CliRunner

from bipedcli.cli.app import app
from bipedcli.report import data as rdata
from bipedcli.report import paper_sections, report
from bipedcli.settings import paper

runner = CliRunner()
TINY_SWEEP = ["--set", "sweep.phase_step_rad=3.0", "--set", "sweep.warmup_s=8", "--set", "sweep.judge_s=1.5",
              "--set", "sweep.progress_window_s=1.0", "--set", "sweep.min_progress_m=0.2",
              "--set", "sweep.force_max_n=9", "--set", "sweep.coarse_step_n=3", "--set", "sweep.resolution_n=1"]


def ok(*args):
    res = runner.invoke(app, [str(a) for a in args])
    assert res.exit_code == 0, res.output
    return res


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    root = tmp_path_factory.mktemp("results")
    ok("learn", "--out", root / "learn")
    w = root / "learn" / "weights.json"
    for k in (0.5, 0.8):
        ok("walk", "--weights", w, "--duration", "8", "--set", f"cpg.adaptation_gain={k}", "--out", root / f"walk_K{k}")
    ok("perturb", "sweep", "--weights", w, *TINY_SWEEP, "--workers", "2", "--out", root / "sweep")
    return root


@pytest.mark.slow
def test_report_sections_figures_and_table(results, tmp_path):
    out = tmp_path / "rep"
    res = ok("report", "--results", results, "--out", out)
    doc = (out / "report.html").read_text()
    for title in ("The paper's Section 5 beside ours", "1. Demonstration, power spectrum and DMP fit",
                  "2. Walking (Fig. 2-5)", "3. Push test", "Assumptions where the paper is silent", "Provenance"):
        assert f">{title}<" in doc
    # images are embedded, nothing is linked from outside
    imgs = re.findall(r'<img alt="([^"]+)" src="data:image/png;base64,', doc)
    assert {"demonstration, spectrum and fit", "Fig. 2", "Fig. 3", "Fig. 4 filmstrip", "Fig. 5",
            "push tolerance"} <= set(imgs)
    assert "src=\"http" not in doc and "href=\"http" not in doc
    for png in ("fig_demo.png", "fig2.png", "fig3.png", "fig4.png", "fig5.png", "push.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # every number of the paper's Section 5 sits in the table beside ours
    table = doc[doc.index('id="paper-vs-ours"'):doc.index("</table>", doc.index('id="paper-vs-ours"'))]
    for number in paper.SECTION_5_RESULTS:
        assert f"<td>{number.value:.3f}</td>" in table, number.key
    data = json.loads((out / "report.json").read_text())
    assert data["missing"] == []
    by_q = {r["quantity"]: r for r in data["paper_vs_ours"]}
    s = json.loads((results / "walk_K0.5" / "summary.json").read_text())
    assert by_q["stepping period, K = 0.5 (s)"]["ours"] == pytest.approx(s["step_period_s"])
    # the assumptions table: every assumption field some stage used, with the value it used
    a = data["assumptions"]
    assert a["robot.boom.pitch_stiffness"]["value"] == 10.0 and a["sweep.judge_s"]["value"] == 1.5
    assert set(a["dmp.n_kernels"]["values"]) == {"learn", "walk_K0.5", "walk_K0.8", "sweep"}
    assert set(a["sweep.judge_s"]["values"]) == {"sweep"}  # a walk does not use the sweep section
    assert "not the paper's mechanism" in a["robot.boom.pitch_stiffness"]["assumption"]
    rows = doc[doc.index('id="assumptions"'):doc.index("</table>", doc.index('id="assumptions"'))]
    assert "<td>robot.boom.pitch_stiffness</td><td>10</td>" in rows and "<td>sweep.judge_s</td><td>1.5</td>" in rows
    assert [r["run"] for r in data["tables"]["walks"]] == ["walk_K0.5", "walk_K0.8"]
    prov = doc[doc.index('id="provenance"'):]
    assert prov.count("<tr>") >= 1 + 4  # header + learn, two walks, sweep
    assert "paper" in res.output and "ratio" in res.output


@pytest.mark.slow
def test_the_figures_as_svg_or_pdf(results, tmp_path):
    for fmt, magic, embedded in (("svg", b"<?xml", "svg+xml"), ("pdf", b"%PDF", "png")):
        out = tmp_path / fmt
        ok("report", "--results", results, "--out", out, "--figure-format", fmt)
        for name in ("fig2", "fig3", "fig5", "push"):  # drawn by the report: in the format asked for
            assert (out / f"{name}.{fmt}").read_bytes().startswith(magic)
            assert not (out / f"{name}.png").exists()
        assert (out / "fig4.png").read_bytes()[:4] == b"\x89PNG"  # the walk's own filmstrip, as it wrote it
        assert f'alt="Fig. 2" src="data:image/{embedded};base64,' in (out / "report.html").read_text()
    ok("report", "--results", results, "--out", out)  # back to PNG: the PDF files of before are replaced
    assert (out / "fig2.png").is_file() and not (out / "fig2.pdf").exists()
    res = runner.invoke(app, ["report", "--results", str(results), "--out", str(out), "--figure-format", "gif"])
    assert res.exit_code == 2 and "'gif' is not one of" in res.output


@pytest.mark.parametrize("fmt", ["svg", "pdf"])
def test_a_figure_drawn_twice_is_the_same_file(fmt):
    """No date and no random ids in SVG or PDF: the same figure, the same bytes (reproducible outputs)."""
    from bipedcli.graphics import plots

    def draw():
        fig, ax = plots.plt.subplots()
        ax.plot([0, 1], [1, 0], label="a")
        plots.outside_legend(ax)
        return plots.to_png(fig)

    with plots.figure_format(fmt):
        one, two = draw(), draw()
    assert one == two and plots.image_format(one) == fmt
    with pytest.raises(ValueError, match="not one of png, svg, pdf"):
        with plots.figure_format("gif"):
            pass


@pytest.mark.slow
def test_partial_report_says_what_is_missing(results, tmp_path):
    part = tmp_path / "part"
    shutil.copytree(results / "learn", part / "learn")
    res = ok("report", "--results", part)
    doc = (part / "report" / "report.html").read_text()
    assert "Partial report, missing" in doc and "biped walk" in doc and "biped perturb sweep" in doc
    assert "missing" in res.output


def test_missing_inputs_name_what_to_run_first(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    res = runner.invoke(app, ["report", "--results", str(empty)])
    assert res.exit_code == 2 and "biped reproduce" in res.output and "Traceback" not in res.output
    res = runner.invoke(app, ["report", "--results", str(tmp_path / "nope")])
    assert res.exit_code == 2 and "results folder not found" in res.output


# --------------------------------------------------------------------------- stale and damaged inputs (issue 9)
def copy_results(results, dest):
    for name in ("learn", "walk_K0.5", "walk_K0.8", "sweep"):
        shutil.copytree(results / name, dest / name)
    return dest


@pytest.mark.slow
def test_a_partial_report_leaves_no_figure_of_an_older_one(results, tmp_path):
    out = tmp_path / "rep"
    ok("report", "--results", results, "--out", out)
    assert (out / "push.png").is_file() and (out / "fig2.png").is_file()
    part = tmp_path / "part"
    shutil.copytree(results / "learn", part / "learn")
    ok("report", "--results", part, "--out", out)
    assert sorted(p.name for p in out.iterdir()) == ["fig_demo.png", "report.html", "report.json"]
    assert "Partial report, missing" in (out / "report.html").read_text()


@pytest.mark.slow
@pytest.mark.parametrize("damage,folder,reason", [
    (lambda d: (d / "summary.json").write_text('{"n_steps": 3, '), "walk_K0.8", "summary.json is corrupt"),
    (lambda d: (d / "timeseries.parquet").write_bytes((d / "timeseries.parquet").read_bytes()[:2000]),
     "walk_K0.5", "timeseries.parquet is truncated or corrupt"),
    (lambda d: (d / "sweep.parquet").write_bytes((d / "sweep.parquet").read_bytes()[:-100]),
     "sweep", "sweep.parquet is truncated or corrupt"),
    (lambda d: (d / "summary.json").unlink(), "sweep", "no summary.json"),
], ids=["corrupt-summary", "truncated-timeseries", "truncated-sweep", "unfinished-sweep"])
def test_a_damaged_input_is_skipped_with_its_reason(results, tmp_path, damage, folder, reason):
    root = copy_results(results, tmp_path / "r")
    damage(root / folder)
    res = ok("report", "--results", root)
    assert "Traceback" not in res.output and f"{folder} skipped: {reason}" in res.output
    data = json.loads((root / "report" / "report.json").read_text())
    assert [s["folder"] for s in data["skipped"]] == [folder] and data["skipped"][0]["reason"].startswith(reason)
    assert any(m.startswith(f"{folder} skipped: {reason}") for m in data["missing"])
    doc = (root / "report" / "report.html").read_text()
    assert "Partial report, missing" in doc and f"{folder} skipped: {reason}" in doc
    provenance = doc[doc.index('id="provenance"'):]
    assert f"<td>{folder}</td>" not in provenance  # nothing of it went into the report


@pytest.mark.slow
def test_only_damaged_inputs_is_one_line_with_the_reasons(results, tmp_path):
    root = tmp_path / "r"
    shutil.copytree(results / "walk_K0.5", root / "walk_K0.5")
    p = root / "walk_K0.5" / "timeseries.parquet"
    p.write_bytes(p.read_bytes()[:100])
    res = runner.invoke(app, ["report", "--results", str(root)])
    assert res.exit_code == 2 and "Traceback" not in res.output and len(res.output.strip().splitlines()) == 1
    assert "skipped walk_K0.5: timeseries.parquet is truncated or corrupt (ArrowInvalid" in res.output
    assert not (root / "report").exists()


@pytest.mark.slow
def test_an_extra_section_is_one_function(results, monkeypatch):
    """The hook for later sections: a function returning a Section, placed by its position in SECTIONS."""
    def extra(data):
        rows = [rdata.PaperRow.vs("stepping period on the real robot (s)", paper.EXPERIMENT_STEP_PERIOD_S.value,
                                   None, "no experiment here")]
        return rdata.Section("Terrain (Section 6)", "<p>terrain</p>", paper_rows=rows,
                              tables=[rdata.Table("terrain", [rdata.WalkRow("t", 0.5, False, 1.0, 3, 0.4, 8.0, 0.3)])],
                              figures=[rdata.Figure("fig5.png", "terrain figure", lambda: b"\x89PNG\r\n\x1a\n")])

    def placed(data):  # its text places its figure itself
        return rdata.Section("Stability", '<p>see <img src="fig4.png"></p>',
                              figures=[rdata.Figure("fig4.png", "x", lambda: b"\x89PNG-stability")])

    after = report.SECTIONS.index(paper_sections.sweep_section) + 1  # after "3. Push test"
    monkeypatch.setattr(report, "SECTIONS", report.SECTIONS[:after] + [extra, placed, lambda data: None]
                        + report.SECTIONS[after:])
    data = report.collect(rdata.discover(results))
    figs, page = report.figures(data)
    doc = report.render(data, page)
    assert doc.index(">3. Push test<") < doc.index(">Terrain (Section 6)<") < doc.index(">Assumptions where")
    assert '<table id="terrain">' in doc and "<td>stepping period on the real robot (s)</td>" in doc
    assert data.to_json()["tables"]["terrain"][0]["run"] == "t"
    assert data.to_json()["paper_vs_ours"][-1]["quantity"] == "stepping period on the real robot (s)"
    assert set(figs) <= set(rdata.REPORT_FILES)
    stability = doc[doc.index(">Stability<"):doc.index(">Assumptions where")]
    assert stability.count("<img") == 1 and '<p>see <img src="data:image/png;base64,' in stability
    assert len(data.sections) == 8  # the None section is left out (D, 1-3, the two extra, assumptions, provenance)
    bad = rdata.Section("x", figures=[rdata.Figure("unlisted.png", "x", lambda: b"")])
    monkeypatch.setattr(report, "SECTIONS", [lambda data: bad])
    with pytest.raises(ValueError, match="unlisted.png is not in REPORT_FILES"):
        report.figures(report.collect(rdata.discover(results)))


def test_the_report_says_whether_resetting_helps_backward_pushes():
    """Issue 17: the report says, with numbers, whether phase resetting helps backward pushes."""
    import pandas as pd

    rows = [{"phase_rad": ph, "direction": "backward", "phase_reset": r, "max_force_n": f}
            for ph in (0.0, 1.0, 2.0) for r, f in ((True, -2.0 - ph / 10), (False, -1.0))]
    text = paper_sections._backward_text(pd.DataFrame(rows))
    assert "phase resetting helps" in text and "2.10 N on average" in text and "at 3 of 3 phases" in text
    flipped = pd.DataFrame([dict(r, phase_reset=not r["phase_reset"]) for r in rows])
    assert "does not help" in paper_sections._backward_text(flipped)

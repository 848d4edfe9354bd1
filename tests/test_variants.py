"""`biped variants` (issue 17: which robot the paper had) and the report's section on it."""

import json

import pytest
from typer.testing import CliRunner

from bipedcli.cli.app import app

runner = CliRunner()


@pytest.mark.slow
def test_variants_walk_sweep_and_stand_side_by_side_in_the_report(tmp_path, monkeypatch):
    """The free variant and one that falls (the defaults with a locked pitch, as a variant of this test: the
    bundled locked variant is the locked boom's own point, which walks) side by side."""
    from bipedcli.runs import variants as rv
    from bipedcli.settings.variants import VARIANTS

    assert dict((v[0], v[1]) for v in VARIANTS)["locked"] == "locked_boom.yaml"
    falls = ("locked", "default.yaml", ["robot.boom.pitch=locked"], ["a locked pitch on the defaults"])
    monkeypatch.setattr(rv, "VARIANTS", (VARIANTS[0], falls))
    out = tmp_path / "results" / "variants"
    (tmp_path / "set.yaml").write_text(  # the robustness columns from a small set (the bundled one takes minutes)
        "quick: {seeds: 1, duration_s: 3}\nconditions:\n  - name: as configured\n  - name: com x +1 cm\n"
        "    overrides: {robot.torso.com_x_m: {add: 0.01}}\n")
    res = runner.invoke(app, ["variants", "--quick", "--seeds", "2", "--only", "free", "--only", "locked",
                              "--workers", "2", "--out", str(out), "--robustness-set", str(tmp_path / "set.yaml")])
    assert res.exit_code == 0, res.output
    free = json.loads((out / "free" / "variant.json").read_text())
    locked = json.loads((out / "locked" / "variant.json").read_text())
    assert free["parts_not_in_paper"] == [] and locked["parts_not_in_paper"]
    assert free["seeds"] == [1, 2] and free["walked"] == 2 and free["of"] == 2  # the defaults walk
    assert 0.3 < free["step_period_s"] < 0.5 and free["score"]["n_terms"] == 7
    assert (out / "free" / "sweep" / "sweep.parquet").is_file() and free["sweep"] == "sweep"
    assert locked["walked"] == 0 and locked["falls_at_s"] and locked["sweep"] is None  # a locked pitch falls
    assert "warm-up" in locked["sweep_not_computed"] and locked["score"]["D"] is None
    assert not (out / "spring").exists()  # --only
    rob = json.loads((out / "free" / "robustness" / "summary.json").read_text())
    assert free["robustness"]["fraction_passed"] == rob["fraction_passed"] and rob["walks"] == 2
    assert locked["robustness"]["fraction_passed"] == 0 and locked["robustness"]["worst_condition"]
    rep = runner.invoke(app, ["report", "--results", str(tmp_path / "results"), "--out", str(tmp_path / "rep")])
    assert rep.exit_code == 0, rep.output
    doc = (tmp_path / "rep" / "report.html").read_text()
    table = doc[doc.index("id='variants'"):doc.index("</table>", doc.index("id='variants'"))]
    assert table.index("<td>free</td>") < table.index("<td>locked</td>")
    assert "<td>2 of 2</td>" in table and "<td>0 of 2</td>" in table and f"<td>{free['score']['D']:.3f}</td>" in table
    assert (tmp_path / "rep" / "variants.png").read_bytes()[:4] == b"\x89PNG"
    assert f"<td>{100 * free['robustness']['fraction_passed']:.0f} % of 2</td>" in table
    rob_table = doc[doc.index("id='robustness'"):doc.index("</table>", doc.index("id='robustness'"))]
    assert "variant free" in rob_table and "variant locked" in rob_table and "com x +1 cm" in rob_table


def test_an_unknown_variant_is_one_line(tmp_path):
    res = runner.invoke(app, ["variants", "--only", "bouncy", "--out", str(tmp_path / "v")])
    assert res.exit_code == 2 and "unknown variant 'bouncy'; the variants are free, spring, locked" in res.output
    assert not (tmp_path / "v").exists()

"""The stability analyses as study stages: max |lambda| against the reset gain k (issue 12, item 6)."""

import json

import pandas as pd
import pytest
from typer.testing import CliRunner

from bipedcli.cli.app import app

runner = CliRunner()


@pytest.mark.slow
def test_floquet_as_a_study_stage_maps_max_lambda_against_k(tmp_path):
    out = tmp_path / "k"
    # K on the spring-boom variant (0.886 and 0.836 there); a partial reset (cpg.reset_gain < 1) fails the
    # Floquet self-check (error ~1: the linearisation does not predict that map), so it is no test of the map
    args = ["study", "--stages", "walk,floquet", "--config", "spring_boom.yaml", "--set", "cpg.adaptation_gain=0.5,0.8",
            "--set", "sim.duration_s=8", "--out", str(out), "-q"]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    df = pd.read_parquet(out / "study.parquet").sort_values("cpg.adaptation_gain")
    assert list(df["cpg.adaptation_gain"]) == [0.5, 0.8]
    lam = df["max_abs_lambda_phase_reset"].to_numpy()
    assert ((lam > 0) & (lam < 1)).all()  # both walk, both stable
    assert lam[0] > lam[1]  # a larger K: a faster adaptation mode
    for _, row in df.iterrows():  # floquet.json's check against the walk, in the table
        fq = json.loads((out / "floquet" / row["sweep_fp"] / "floquet.json").read_text())["conditions"]["phase_reset"]
        assert row["walk_decay_phase_reset"] == fq["walk_decay"]["decay_per_stride"]
        assert row["map_decay_phase_reset"] == fq["walk_decay_predicted"]["decay_per_stride"]
        assert row["walk_check_agrees_phase_reset"] == float(fq["walk_agreement"]["agrees"])
    folders = sorted(p for p in (out / "floquet").iterdir() if not p.name.startswith("."))
    assert [p.name for p in folders] == sorted(set(df["sweep_fp"]))
    stamps = [(p / "floquet.json").stat().st_mtime_ns for p in folders]
    again = runner.invoke(app, args)  # a rerun recomputes nothing and gives the same table
    assert again.exit_code == 0
    assert [(p / "floquet.json").stat().st_mtime_ns for p in folders] == stamps
    pd.testing.assert_frame_equal(pd.read_parquet(out / "study.parquet").sort_values("cpg.adaptation_gain"), df)

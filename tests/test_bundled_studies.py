"""Every bundled study file (configs/studies/*.yaml) loads and makes valid points (its keys exist, its values
pass the config's bounds), on the defaults and, for the 7-link's, on configs/biped7.yaml."""

from pathlib import Path

import pytest

from bipedcli.runs.study_design import load_study, make_points

STUDIES = sorted((Path(__file__).resolve().parent.parent / "configs" / "studies").glob("*.yaml"))
MANY_POINTS = {"free_pitch", "free_pitch_map", "terrain"}  # hundreds of points: validated in the full suite


@pytest.mark.parametrize("path", [pytest.param(p, marks=pytest.mark.slow) if p.stem in MANY_POINTS else p
                                  for p in STUDIES], ids=lambda p: p.stem)
def test_a_bundled_study_makes_its_points(path):
    study = load_study(path)
    if path.stem.startswith("biped7"):
        study.config = "biped7.yaml"
    points = make_points(study)
    assert points and all(p.cfg is not None for p in points)
    if path.stem == "biped7_stability":
        assert {(p.cfg.robot.contact_dmin, p.cfg.cpg.reference_gain) for p in points} == {
            (d, k) for d in (0.01, 0.9) for k in (3.0, 5.0, 8.0, 11.4346)}
        assert all(p.cfg.robot.model == "biped7.xml" for p in points)

"""Config loading and --set overrides: strict, finite, one-line errors (property tests with hypothesis)."""

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bipedcli.infra.errors import BipedError
from bipedcli.settings.config import (
    MAX_MESSAGE,
    Config,
    config_to_yaml,
    load_config,
    parse_override,
    safe_yaml,
)

FLOAT_KEYS = ["cpg.coupling_gain", "pd.kp_hip", "robot.foot_friction", "sweep.force_max_n", "sim.duration_s",
              "cpg.knee_offset_rad", "demo.max_gap_s", "period.max_period_s", "sweep.phase_step_rad"]
SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@pytest.mark.slow
@SETTINGS
@given(key=st.sampled_from(FLOAT_KEYS), value=st.floats(allow_nan=True, allow_infinity=True))
def test_any_float_override_is_valid_or_one_line(key, value):
    """Every float either validates to a finite value equal to what was given, or is a one-line BipedError."""
    text = repr(value) if math.isfinite(value) else {"nan": ".nan", "inf": ".inf", "-inf": "-.inf"}[repr(value)]
    try:
        cfg = load_config(None, [f"{key}={text}"])
    except BipedError as err:
        msg = str(err)
        assert "\n" not in msg and len(msg) <= MAX_MESSAGE and key in msg
        return
    section, name = key.split(".")
    got = getattr(getattr(cfg, section), name)
    assert math.isfinite(got) and got == pytest.approx(value)


@pytest.mark.slow
@SETTINGS
@given(text=st.text(max_size=40))
def test_any_override_text_is_valid_or_one_line(text):
    """Whatever follows --set, the result is a Config or a one-line BipedError (never another exception)."""
    try:
        cfg = load_config(None, [text])
    except BipedError as err:
        assert "\n" not in str(err) and len(str(err)) <= MAX_MESSAGE
    else:
        assert isinstance(cfg, Config)


@pytest.mark.slow
@SETTINGS
@given(seed=st.integers(min_value=0, max_value=10**6), k=st.floats(min_value=0, max_value=1))
def test_overrides_round_trip_through_the_written_config(tmp_path_factory, seed, k):
    """A resolved config written as config.yaml reads back to the same config (what every output folder holds)."""
    cfg = load_config(None, [f"seed={seed}", f"cpg.adaptation_gain={k!r}"])
    path = tmp_path_factory.mktemp("cfg") / "config.yaml"
    path.write_text(config_to_yaml(cfg))
    assert load_config(path) == cfg


def test_unknown_keys_and_sections_are_named():
    with pytest.raises(BipedError, match="unknown config key 'cpg.kappa'"):
        load_config(None, ["cpg.kappa=1"])
    with pytest.raises(BipedError, match="is not a section"):
        load_config(None, ["seed.x=1"])
    with pytest.raises(BipedError, match="key=value"):
        load_config(None, ["cpg..kappa=1"])


def test_values_are_typed_not_yaml():
    cfg = load_config(None, [], {"demo.path": "null"})
    assert cfg.demo.path == "null"
    assert parse_override("demo.path=null") == ("demo.path", None)  # --set is YAML, on purpose


def test_yaml_without_aliases():
    assert safe_yaml("a: [1, 2]") == {"a": [1, 2]}
    with pytest.raises(Exception, match="aliases"):
        safe_yaml("a: &x [1]\nb: *x\n")


def test_the_bundled_default_config_is_the_models_defaults():
    assert load_config(None) == Config()


def test_bundled_configs_are_found_by_name_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cfg = load_config("configs/experiment.yaml")
    assert (cfg.cpg.omega0_rad_s, cfg.cpg.anneal, cfg.cpg.anneal_k0, cfg.cpg.reset_offset_rad) == (5.71, True, 0.05, 0.8)
    assert load_config("experiment") == cfg
    (tmp_path / "experiment.yaml").write_text("seed: 4\n")  # a file of the user's wins over the bundled one
    assert load_config("experiment.yaml").seed == 4
    with pytest.raises(BipedError, match="config file not found"):
        load_config("no_such_config.yaml")
    # an absolute path is the user's file: missing, it is an error, never the bundled file of that name
    with pytest.raises(BipedError, match="config file not found"):
        load_config(str(tmp_path / "elsewhere" / "configs" / "experiment.yaml"))

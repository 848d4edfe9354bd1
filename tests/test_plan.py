"""reproduce's stage selection (runs/plan.py): --only / --skip repeated or as comma lists."""

import pytest

from bipedcli.infra.errors import BipedError
from bipedcli.runs.plan import STAGES, selected


def test_only_and_skip_take_repeats_and_comma_lists_in_chain_order():
    assert selected(None, None) == list(STAGES)
    assert selected(["floquet,learn"], None) == ["learn", "floquet"]
    assert selected(["learn", "floquet"], None) == selected(["learn, floquet"], None)
    assert selected(None, ["prc,gsn", "report"]) == [s for s in STAGES if s not in ("prc", "gsn", "report")]


def test_an_unknown_stage_in_a_list_is_named():
    with pytest.raises(BipedError, match="unknown stage 'florquet'"):
        selected(["learn,florquet"], None)

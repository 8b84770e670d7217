"""Ground truth of ``openfmnav run`` for a free-form instruction."""

from __future__ import annotations

import pytest

from openfmnav.envs.sim.instruction_episode import check_simulable, target_matches
from openfmnav.types import ObjectLabel, TargetObject


def test_attributes_are_respected():
    red = ObjectLabel("chair", {"color": "red"})
    blue = ObjectLabel("chair", {"color": "blue"})
    want = TargetObject("chair", {"color": "red"})
    assert target_matches(red, want) and not target_matches(blue, want)
    assert target_matches(blue, TargetObject("chair"))
    # Material is not modelled by the simulator: it cannot rule an object out.
    assert target_matches(red, TargetObject("chair", {"material": "wooden"}))
    assert not target_matches(red, TargetObject("couch"))


def test_impossible_instructions_are_refused_with_what_can_exist():
    check_simulable("find the red chair", [TargetObject("chair", {"color": "red"})])
    with pytest.raises(ValueError, match="can never contain.*categories.*aquarium.*colours.*red"):
        check_simulable("find the zebra", [TargetObject("zebra")])
    with pytest.raises(ValueError, match="can never contain"):
        check_simulable("the gold chair", [TargetObject("chair", {"color": "gold"})])
    with pytest.raises(ValueError, match="nothing"):
        check_simulable("asdkj", [])
